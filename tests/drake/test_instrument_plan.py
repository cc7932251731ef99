"""A goal that names its instrument, planned for real (issue 21): "tape the poster to the wall" in home/1, where
glue could serve as well, plans with the tape (the glue kept out), validates, and its plan file keeps the claim."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from planners.plan_file import load_plan_file, save_plan_file
from planners.tamp_search import plan_tamp
from planners.tool_use import tools_in_plan
from planners.validate import symbolic_states, validate_plan
from tamp.goal_parser import parse_goal
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake


def test_tape_the_poster_plans_with_the_tape(tmp_path):
    scene = load_scene("home", 1)
    goal = parse_goal("tape the poster to the wall", initial_state(scene))
    assert goal.requires == ("tape",)
    res = plan_tamp(scene, goal, seed=0, time_limit=90.0)
    assert res.solved, res.reason
    used = tools_in_plan(res.refined.plan, goal, scene.catalogue)
    assert "tape" in used and "glue" not in used, used
    rep = validate_plan(scene, res.refined, goal, symbolic_states(scene, res.refined.plan)[1:])
    assert rep.ok, str(rep)
    pf = load_plan_file(save_plan_file(res, tmp_path / "tape.json"))
    assert pf.goal.requires == ("tape",) and pf.record["goal"]["requires"] == ["tape"]
