"""Climbing a stool: the robot drives onto its top from a foot pose beside it and off again, every
wheel on the top (factory/6's stool by the assembly station); a held tool's broad side must clear
the next part in a row (factory/6 assemble_parts); the ramp's lanes (factory/7)."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import grasps as gr
from drake_scenes import robot_model as rm
from drake_scenes.reach import DrakeOracle
from planners.refine import Refiner, StepFailure, initial_geo
from planners.surface import surface_of
from tamp.plan import Step
from tamp.footprint import Footprint
from tamp.scenes import initial_state, load_scene
from tamp.stance import contacts_outside
from tamp.state import Pose

pytestmark = pytest.mark.drake

# facing the assembly station (x 4.9..6.1, y 0.1..0.9, top 0.8 m) from its north-east: on the
# floor the chassis clears it; 0.4 m higher, on the planner's inflated copy, it touches its top
BY_STATION = (6.58, 1.119, 3.882)


@pytest.fixture(scope="module")
def factory6():
    scene = load_scene("factory", 6)
    return scene, DrakeOracle(scene, cache=False), initial_state(scene)


def _refiner(scene, oracle):
    return Refiner(scene, oracle, 0, time.perf_counter() + 60.0, False, None)


def _climb(scene, state):
    geo = initial_geo(scene).with_q(np.r_[BY_STATION, rm.Q_TUCKED])
    geo = geo.with_poses({"stool": Pose(5.39, 1.38, 0.0, 0.0)})
    sym_after = state.replace(remove=[("robot_on", "floor")], add=[("robot_on", "stool")])
    return geo, Step("climb_up", ("stool", "assembly_station", "floor"), 3.0), sym_after


def test_robot_by_the_station_does_not_fit_raised_where_it_stands(factory6):
    scene, oracle, state = factory6
    ref = _refiner(scene, oracle)
    geo, _, _ = _climb(scene, state)
    assert ref.cx.valid(geo, None)(geo.q)                       # fits on the floor
    raised = geo.with_level("stool", 0.4, ("stool",))
    assert not ref.cx.valid(raised, None, ("stool",))(raised.q)  # not 0.4 m higher


def test_climbing_the_stool_ends_centred_on_its_top_every_wheel_on_it(factory6):
    scene, oracle, state = factory6
    ref = _refiner(scene, oracle)
    geo, step, sym_after = _climb(scene, state)
    segs, after = ref.climbing.up(step, state, sym_after, geo)
    stool = geo.poses["stool"]
    assert after.level == "stool" and after.level_z == pytest.approx(0.4)
    assert np.allclose(after.base[:2], (stool.x, stool.y)) and math.cos(after.base[2] - stool.yaw) > 0.9999
    assert contacts_outside(stool.x, stool.y, stool.yaw, scene.catalogue["stool"].size, after.base) == 0.0
    # on the real geometry with the stool checked, not ignored (the wheels clear its top by 5 mm)
    ref.cx.val.sync(after.with_level("stool", 0.4, ()), None)
    assert ref.cx.val.free(after.q, after.level_z)
    # beside it on the floor, rising there in stages, then straight onto the top at its height
    kinds = [s.kind for s in segs]
    assert kinds[-6:] == ["climb"] * 6 and all(not s.ignored for s in segs[-6:])
    assert [round(s.level_z, 3) for s in segs[-6:]] == [0.08, 0.16, 0.24, 0.32, 0.4, 0.4]
    foot = segs[-2].path.waypoints[-1]
    assert np.hypot(*(foot[:2] - after.base[:2])) >= 0.5 * (0.72 + rm.BASE_FOOTPRINT[0]) - 1e-6


def test_climbing_down_leaves_the_stool_to_a_foot_beside_it_on_the_floor(factory6):
    scene, oracle, state = factory6
    ref = _refiner(scene, oracle)
    geo, step, sym_after = _climb(scene, state)
    _, on_top = ref.climbing.up(step, state, sym_after, geo)
    segs, after = ref.climbing.down(Step("climb_down", ("stool", "floor"), 3.0), sym_after, state, on_top)
    assert after.level == "floor" and after.level_z == 0.0 and not after.ignored
    stool = geo.poses["stool"]
    assert Footprint(stool.x, stool.y, 0.72, 0.72, stool.yaw).gap(
        Footprint(after.base[0], after.base[1], *rm.BASE_FOOTPRINT, after.base[2])) > 0.0
    assert segs[0].kind == "climb" and segs[0].level_z == pytest.approx(0.4)   # off the top at its height first


def test_the_old_stool_cannot_be_climbed(factory6):
    scene, oracle, state = factory6
    small = dataclasses.replace(scene.catalogue["stool"], size=(0.27, 0.27, 0.4))
    cat = dataclasses.replace(scene.catalogue, objects={**scene.catalogue.objects, "stool": small})
    scene2 = dataclasses.replace(scene, catalogue=cat)
    ref = _refiner(scene2, DrakeOracle(scene2, cache=False))
    geo, step, sym_after = _climb(scene2, state)
    with pytest.raises(StepFailure, match="cannot hold the robot's base"):
        ref.climbing.up(step, state, sym_after, geo)


def test_held_wide_axis_is_the_broader_cross_section_side():
    X = np.eye(4)
    a = gr.held_wide_axis((0.3, 0.1, 0.2), X)     # a welder: tip along x, broad along z
    assert a is not None and np.allclose(np.abs(a), (0.0, 0.0, 1.0))
    assert gr.held_wide_axis((0.06, 0.06, 1.7), X) is None   # a mop handle: square section


def test_wide_tool_gets_turned_tip_targets(factory6):
    scene, _, state = factory6
    part = scene.catalogue["part_3"]
    pose = state.poses["part_3"]
    free = gr.tool_tip_targets(part, pose, (0.0, 0.0, 0.3), (0.0, 0.0, 1.0))
    turned = gr.tool_tip_targets(part, pose, (0.0, 0.0, 0.3), (0.0, 0.0, 1.0), wide_in_tool=(0.0, 1.0, 0.0))
    assert len(free) == 1 and [t.label for t in turned] == ["tool_tip", "tool_tip_wide_x", "tool_tip_wide_y"]
    assert all(t.lower == free[0].lower and t.upper == free[0].upper for t in turned)
    assert all(len(t.align) == 2 for t in turned[1:])


# ---- the ramp: factory/7's drill stands on the upper level right by the ramp's high end

@pytest.fixture(scope="module")
def factory7():
    scene = load_scene("factory", 7)
    return scene, DrakeOracle(scene, cache=False), initial_state(scene)


def _drive_up(state):
    sym_after = state.replace(remove=[("robot_on", "floor")], add=[("robot_on", "upper_floor")])
    return Step("drive_up", ("ramp", "floor", "upper_floor"), 5.0), sym_after


def test_ramp_centre_line_is_blocked_by_the_drill(factory7):
    scene, oracle, state = factory7
    ref = _refiner(scene, oracle)
    step, sym_after = _drive_up(state)
    with pytest.raises(StepFailure, match="climb motion collides"):
        ref.levels.ramp_lane(step, state, sym_after, initial_geo(scene), 0.0, True)


def test_drive_up_takes_another_lane_of_the_ramp(factory7):
    scene, oracle, state = factory7
    ref = _refiner(scene, oracle)
    step, sym_after = _drive_up(state)
    segs, after = ref.levels.ramp_drive(step, state, sym_after, initial_geo(scene), up=True)
    assert after.level == "upper_floor" and after.level_z == pytest.approx(1.0)
    ramp = scene.poses["ramp"]
    assert abs(after.base[1] - ramp.y) > 0.3        # off the centre line
    climbs = [s for s in segs if s.kind == "climb"]
    assert len(climbs) == 1 and climbs[0].surface == "ramp" and "ramp" not in climbs[0].ignored
    # the drive is free on the real geometry, the base on the ramp's surface and the ramp checked
    surf = surface_of(scene, after, "ramp")
    ref.cx.val.sync(after, None)
    assert ref.cx.val.first_collision_on(climbs[0].path, surf) is None


def test_ramp_lanes_keep_the_base_on_the_ramp(factory7):
    scene, oracle, _ = factory7
    ref = _refiner(scene, oracle)
    lanes = ref.levels.ramp_lanes("ramp")
    width = scene.catalogue["ramp"].size[1]
    assert lanes[0] == 0.0 and len(lanes) > 1
    assert all(abs(d) + 0.5 * rm.BASE_FOOTPRINT[1] <= 0.5 * width for d in lanes)


def test_the_front_a_climbable_is_cleared_off_covers_its_spot_the_way_out_and_the_side_it_stood_by():
    """clear_swing by furniture without a door (factory/4's long shelf, 0.9 x 0.9 m at (0.5, 5.0)):
    the stool stood by it at (1.49, 5.1) is set down off the front a climb there needs. Set down
    just behind itself (3.29, 5.1), the ladder's climb down backed into it; just beside itself
    (1.49, 4.2), it took the ladder's spot."""
    from planners.refine.climb import climb_front

    scene = load_scene("factory", 4)
    cat = scene.catalogue
    front = climb_front(cat, "stool", Pose(1.49, 5.1, 0.0, -2.98), "long_shelf", scene.poses["long_shelf"])
    stool = lambda x, y: Footprint(x, y, 0.72, 0.72, 0.0)  # noqa: E731
    shelf = scene.poses["long_shelf"]
    assert front.overlaps(stool(1.49, 5.1))             # its own spot
    assert front.overlaps(stool(3.29, 5.1))             # behind it: the way a climb down backs out
    assert front.overlaps(stool(1.49, 4.2))             # beside it, along the shelf's side
    assert not front.overlaps(Footprint(shelf.x, shelf.y, 0.8, 0.8, 0.0))   # not the shelf itself
    assert not front.overlaps(stool(1.49, 6.9)) and not front.overlaps(stool(1.49, 3.2))   # past the side's ends
