"""Carrying a held object into its place posture at a standoff (refine.manip `_carry_at_standoff`).

home/9 milk_in_fridge: the milk, held as it was picked off the shelf, hits the fridge's shelf at
the place base, and raised for the place it fits neither where the robot stands nor on a
whole-body path; the robot drives to a standoff behind the base and changes posture there.
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from planners.motion_plan import RefinedPlan
from planners.tamp_search import plan_tamp
from planners.validate import symbolic_states, validate_plan
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake


def test_milk_reaches_the_fridge_home_9():
    scene = load_scene("home", 9)
    goal = goal_from_key("home", "milk_in_fridge", initial_state(scene))
    # before: "no base path to fridge ... (goal configuration is invalid)", then the time limit
    res = plan_tamp(scene, goal, seed=0, time_limit=60)
    assert res.solved, res.reason
    assert isinstance(res.refined, RefinedPlan)
    rep = validate_plan(scene, res.refined, goal, symbolic_states(scene, res.refined.plan)[1:])
    assert rep.ok, str(rep)
    # the posture changed at a standoff: a drive ends short of the place base, then the arm moves
    kinds = [[s.kind for s in rs.segments] for rs in res.refined.steps
             if rs.step.action == "move_to" and rs.step.args[0] == "fridge"]
    assert any("arm" in k and "base" in k[:k.index("arm")] and "base" in k[k.index("arm"):] for k in kinds[1:]), kinds
