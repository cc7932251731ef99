"""A pick's pre-grasp posture is solved with the picked object counted (refine_manip `_manipulate_at`).

factory/6: part_2 (0.15 m square, wider than the fingers close around) is taken by an edge grasp.
Backed off 8 cm with the part ignored by IK, the tilted hand kept a fingertip in the part's top, so
no pre-grasp posture was free and the arm motion aimed at the grasp itself ('goal configuration is
invalid'). The oracle's approach check counts the object; the refiner now does too.
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan
from tamp.plan import Plan, Step
from tamp.scenes import load_scene

pytestmark = pytest.mark.drake


def test_middle_part_is_picked_from_the_row_factory_6():
    scene = load_scene("factory", 6)
    steps = (("move_to", "assembly_station", "floor"), ("pick_from", "part_2", "assembly_station", "floor"))
    plan = Plan(tuple(Step(s[0], tuple(s[1:]), 0.0) for s in steps), scene.domain, scene.name, "")
    r = refine_plan(scene, plan, None, seed=0, time_limit=120, oracle=DrakeOracle(scene), simplify=False,
                    validate=True)
    # before: "no arm path within the time limit (goal configuration is invalid)"
    assert isinstance(r, RefinedPlan), str(r)
    pick = r.steps[1]
    assert [s.kind for s in pick.segments][:2] == ["arm", "approach"]   # a pre-grasp, then straight in
