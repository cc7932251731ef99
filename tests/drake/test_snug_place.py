"""A crate goes snugly into a corner of the platform when the crate already there leaves no roomier spot.

factory/8: crate_peach stands in the middle of the 1.4 x 1.5 m platform, out of the arm's reach from
every level, so it cannot be moved aside. The strips beside it are 0.475 m wide for 0.45 m crates:
no spot has the usual clearance (3 cm to the oracle, 2 cm to the refiner), and a random spot almost
never lands in the 5 mm of room there is. The corners (grasps.corner_spots) take both other crates.
The refiner also tries the corners after the random free spots (factory/5: a part onto a crowded
assembly station, where the fingers reach neither of the two random spots).
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

import numpy as np

from drake_scenes import grasps as gr
from drake_scenes.reach import DrakeOracle
from tamp.footprint import Footprint
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def factory8():
    scene = load_scene("factory", 8)
    return scene, DrakeOracle(scene, cache=False), initial_state(scene)


def _platform(scene, state):
    p, s = state.poses["platform"], scene.catalogue["platform"]
    return Footprint(p.x, p.y, s.size[0], s.size[1], p.yaw), p.z + s.size[2]


def test_beside_a_crate_in_the_middle_only_the_corners_have_room(factory8):
    scene, _, state = factory8
    rect, z = _platform(scene, state)
    crate = scene.catalogue["crate_green"]
    peach = state.footprint("crate_peach")
    rng = np.random.default_rng(0)
    assert gr.free_spots(crate, rect, z, [peach], rng, tries=2000) == []          # 3 cm clearance
    assert gr.free_spots(crate, rect, z, [peach], rng, tries=2000, gap=0.04) == []
    spots = gr.corner_spots(crate, rect, z, [peach])
    assert len(spots) == 4 and all(s.yaw == 0.0 for s in spots)   # turned, a crate is as deep as the strip
    for s in spots:
        fp = Footprint(s.x, s.y, crate.size[0], crate.size[1], s.yaw)
        assert rect.contains(fp) and not fp.overlaps(peach)
        assert fp.gap(peach) == pytest.approx(0.02)      # 2.5 cm of room, 5 mm of it at the edge
    # two crates fit along one strip: the second corner on that side stays free of the first
    first = spots[0]
    taken = Footprint(first.x, first.y, crate.size[0], crate.size[1], first.yaw)
    assert len(gr.corner_spots(crate, rect, z, [peach, taken])) == 3


def test_corner_spots_respect_the_support_turn_and_clearance():
    crate = load_scene("factory", 8).catalogue["crate_green"]
    rect = Footprint(1.0, 2.0, 1.4, 1.5, np.pi / 2)
    spots = gr.corner_spots(crate, rect, 0.3, [])
    assert len(spots) == 8                             # both turns fit an empty platform
    for s in spots:
        assert rect.contains(Footprint(s.x, s.y, crate.size[0], crate.size[1], s.yaw))
    wall = Footprint(1.0, 2.0, 2.0, 2.0)               # a neighbour over the whole platform
    assert gr.corner_spots(crate, rect, 0.3, [wall]) == []


def test_the_place_fact_holds_at_a_corner_from_the_upper_level(factory8):
    scene, oracle, state = factory8
    held = state.replace(remove=[f for f in state.facts if f[0] == "on" and f[1] == "crate_green"])
    ans = oracle.place(held, "crate_green", "on", "platform", "upper_floor")
    assert ans.ok and ans.place_pose is not None
    rect, z = _platform(scene, state)
    crate = scene.catalogue["crate_green"]
    fp = Footprint(ans.place_pose.x, ans.place_pose.y, crate.size[0], crate.size[1], ans.place_pose.yaw)
    assert ans.place_pose.z == pytest.approx(z)
    assert rect.contains(fp) and not fp.overlaps(state.footprint("crate_peach"))
    # crate_peach itself cannot be taken off to make room: no grasp of it from any level
    assert not any(oracle.grasp(state, "crate_peach", lv).ok for lv in ("upper_floor", "lift", "ladder", "stool"))


@pytest.mark.slow
def test_all_crates_end_on_the_platform_in_a_validated_plan():
    from planners.tamp_search import plan_tamp
    from planners.validate import symbolic_states, validate_plan

    scene = load_scene("factory", 8)
    goal = goal_from_key("factory", "crates_on_platform", initial_state(scene))
    res = plan_tamp(scene, goal, seed=0, time_limit=120)
    assert res.solved, res.reason
    r = res.refined
    rep = validate_plan(scene, r, goal, symbolic_states(scene, r.plan)[1:])
    assert rep.ok, str(rep)
    final = r.steps[-1].after.poses
    cat = scene.catalogue
    fps = {c: Footprint(final[c].x, final[c].y, cat[c].size[0], cat[c].size[1], final[c].yaw)
           for c in ("crate_green", "crate_red", "crate_peach")}
    rect, z = _platform(scene, initial_state(scene))
    for c, fp in fps.items():
        assert rect.contains(fp) and final[c].z == pytest.approx(z), c
    names = sorted(fps)
    assert all(not fps[a].overlaps(fps[b]) for i, a in enumerate(names) for b in names[i + 1:])


# the first 25 steps of the search's first proposal for factory/5 assemble_parts: part_2 goes onto the
# assembly station beside the paper, the toolbox, part_1 and the welder
FACTORY_5_PARTS = (
    ("move_to", "table", "floor"), ("pick_from", "welder", "table", "floor"), ("move_to_object", "ramp", "floor"),
    ("drop", "welder", "ramp", "floor"), ("place_ramp", "ramp", "floor", "upper_floor"),
    ("drive_up", "ramp", "floor", "upper_floor"), ("move_to", "worktable", "upper_floor"),
    ("pick_from", "part_1", "worktable", "upper_floor"), ("move_to_ramp_top", "ramp", "upper_floor"),
    ("drive_down_holding", "ramp", "floor", "upper_floor", "part_1"), ("move_to", "assembly_station", "floor"),
    ("place_on", "part_1", "assembly_station", "floor"), ("move_to_object", "welder", "floor"),
    ("pick_up", "welder", "floor"), ("move_to", "assembly_station", "floor"),
    ("weld", "part_1", "assembly_station", "floor", "welder"), ("place_on", "welder", "assembly_station", "floor"),
    ("move_to_object", "ramp", "floor"), ("drive_up", "ramp", "floor", "upper_floor"),
    ("move_to", "worktable", "upper_floor"), ("pick_from", "part_2", "worktable", "upper_floor"),
    ("move_to_ramp_top", "ramp", "upper_floor"), ("drive_down_holding", "ramp", "floor", "upper_floor", "part_2"),
    ("move_to", "assembly_station", "floor"), ("place_on", "part_2", "assembly_station", "floor"),
)


@pytest.mark.slow
def test_on_a_crowded_station_a_part_goes_into_a_corner_where_no_random_spot_is_reached():
    # the random sampler finds two free spots there, and the fingers (1.5 cm beside the part on two
    # sides) reach neither; before the corners this proposal failed at step 25 and the search took
    # five more (66 actions instead of 50)
    from _plans import refine_steps  # tests/drake is on sys.path (rootdir-relative import mode)
    from planners.motion_plan import RefinedPlan

    scene = load_scene("factory", 5)
    r = refine_steps(scene, FACTORY_5_PARTS)
    assert isinstance(r, RefinedPlan), str(r)
    p, st = r.steps[-1].after.poses["part_2"], initial_state(scene).poses["assembly_station"]
    station, part = scene.catalogue["assembly_station"], scene.catalogue["part_2"]
    corner = (0.5 * (station.size[0] - part.size[0]) - gr.SNUG_EDGE, 0.5 * (station.size[1] - part.size[1]) - gr.SNUG_EDGE)
    assert abs(abs(p.x - st.x) - corner[0]) < 1e-6 and abs(abs(p.y - st.y) - corner[1]) < 1e-6
