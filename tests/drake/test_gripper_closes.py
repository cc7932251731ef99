"""A pick closes the gripper on what it takes (issue 20, docs/gripper.md): the grasp records the
opening at the pads' first contact, and the carry is planned and validated with the fingers there."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from drake_scenes.closing import close_on
from drake_scenes.shapes import object_geometry
from planners.geo_state import as_matrix
from planners.tamp_search import plan_tamp
from planners.validate import symbolic_states, validate_plan
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake


def test_the_mop_is_carried_with_the_fingers_closed_on_its_handle():
    scene = load_scene("home", 2)
    goal = goal_from_key("home", "clean_dirt", initial_state(scene))
    res = plan_tamp(scene, goal, seed=0, time_limit=90.0, fast_facts=True)
    assert res.solved, res.reason
    refined = res.refined
    rep = validate_plan(scene, refined, goal, symbolic_states(scene, refined.plan)[1:])
    assert rep.ok, str(rep)
    held = [seg.grasp for st in refined.steps for seg in st.segments if seg.grasp is not None]
    assert held and {g.name for g in held} == {"mop"}
    mop = object_geometry(scene.catalogue["mop"], 0.0).all_parts()
    for g in held:
        closing = close_on(mop, RigidTransform(as_matrix(g.X_GO)))
        # closed to the first pad's contact on the 6 cm handle, both fingers outside it
        assert closing.clear and g.opening == pytest.approx(closing.opening, abs=1e-9)
        assert scene.catalogue["mop"].size[0] - 1e-6 <= g.opening < rm.GRIPPER_OPENING - 0.02
