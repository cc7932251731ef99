"""Refinement of the factory's own actions: the ramp, the lift, the board, fasteners, fuel.

Each refiner's motions are refined and validated on the real geometry of factory scene 1
(planners/validate.py); the slow tests refine whole goals from the symbolic search.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.refine import Refiner, family, initial_geo, refine_plan, symbolic_states
from tamp.ramps import RAMP_GAP
from planners.refine.skills import skill_for
from planners.surface import samples, stance_at, surface_of
from planners.task_search import search
from planners.validate import validate_plan
from tamp.actions import ActionModel
from tamp.actions.library import BY_NAME
from tamp.goals import canonical_goals, ground_goal
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake

# actions of the factory with a refiner of their own here (the rest: move / manipulation families)
FACTORY_ACTIONS = ("place_ramp", "place_ramp_clear", "move_aside", "push_aside", "drive_up", "drive_down", "drive_up_holding", "drive_down_holding",
                   "move_to_ramp_top", "board_lift", "board_raised_lift", "leave_lift", "leave_raised_lift",
                   "lift_up", "lift_down", "move_to_lift_gate", "hold_against", "insert_nail", "insert_screw",
                   "drive", "drill", "fuel", "fuel_wood")


def _steps(*specs: tuple) -> tuple[Step, ...]:
    return tuple(Step(s[0], tuple(s[1:]), 0.0) for s in specs)


def _refine(scene, steps, oracle=None):
    plan = Plan(steps, scene.domain, scene.name, "")
    return refine_plan(scene, plan, None, seed=0, time_limit=120, oracle=oracle or DrakeOracle(scene),
                       simplify=False, validate=True)


@pytest.fixture(scope="module")
def factory1():
    scene = load_scene("factory", 1)
    return scene, DrakeOracle(scene)


# ---------------------------------------------------------------------- the dispatch


def test_every_factory_action_reaches_a_refiner():
    for name in FACTORY_ACTIONS:
        assert name in BY_NAME, name
        assert skill_for(name) is not None and family(name) != "unsupported", name
    # the tool-at-work and insert steps share the manipulation motions' families
    assert family("drive") == family("drill") == "operate"
    assert family("insert_nail") == family("insert_screw") == "place"


# ---------------------------------------------------------------------- the ramp


def test_ramp_spot_puts_its_high_end_against_the_upper_level(factory1):
    scene, oracle = factory1
    ref = Refiner(scene, oracle, 0, time.perf_counter() + 30, False, None)
    geo = initial_geo(scene)
    spots = ref.ramps.ramp_spots("ramp", "upper_floor", geo)
    assert spots
    s = spots[0]
    up, ramp = scene.poses["upper_floor"], scene.catalogue["ramp"]
    edge = up.x - 0.5 * scene.catalogue["upper_floor"].size[0]        # the side facing the room
    assert s.x + 0.5 * ramp.size[0] == pytest.approx(edge - RAMP_GAP)
    assert math.cos(s.yaw) == pytest.approx(1.0)                        # rising toward the level
    assert s.y == pytest.approx(scene.poses["ramp"].y)                  # where the ramp already is along it


def test_ramp_placed_then_driven_up_and_down_validates(factory1):
    scene, oracle = factory1
    r = _refine(scene, _steps(("move_to_object", "ramp", "floor"), ("place_ramp", "ramp", "floor", "upper_floor"),
                              ("drive_up", "ramp", "floor", "upper_floor"), ("move_to", "worktable", "upper_floor"),
                              ("move_to_ramp_top", "ramp", "upper_floor"), ("drive_down", "ramp", "floor", "upper_floor")),
                oracle)
    assert isinstance(r, RefinedPlan), str(r)
    placed = r.steps[1].after.poses["ramp"]
    assert placed.x > scene.poses["ramp"].x + 0.5          # pushed toward the upper level
    up = r.steps[2]
    assert up.after.level == "upper_floor" and up.after.level_z == pytest.approx(1.0)
    # one drive on the ramp's surface, the ramp checked (not ignored): the height and pitch follow
    # the slope from the floor to the upper level (planners.surface)
    (climb,) = [s for s in up.segments if s.kind == "climb"]
    assert climb.surface == "ramp" and "ramp" not in climb.ignored
    surf = surface_of(scene, up.after, "ramp")
    st = [stance_at(surf, q) for _, q in samples(climb.path.waypoints)]
    assert st[0].z == pytest.approx(0.0) and st[-1].z == pytest.approx(1.0)
    assert max(s.pitch for s in st) == pytest.approx(math.atan2(1.0, 2.3))
    down = r.steps[5]
    assert down.after.level == "floor" and down.after.level_z == 0.0
    (climb,) = [s for s in down.segments if s.kind == "climb"]
    assert climb.surface == "ramp"
    assert min(stance_at(surf, q).pitch for _, q in samples(climb.path.waypoints)) == pytest.approx(-math.atan2(1.0, 2.3))


# ---------------------------------------------------------------------- the lift


def test_lift_round_trip_validates(factory1):
    scene, oracle = factory1
    r = _refine(scene, _steps(("move_to_lift", "lift", "floor"), ("board_lift", "lift", "floor"), ("lift_up", "lift"),
                              ("leave_raised_lift", "lift", "upper_floor"), ("move_to", "worktable", "upper_floor"),
                              ("move_to_lift_gate", "lift", "upper_floor"), ("board_raised_lift", "lift", "upper_floor"),
                              ("lift_down", "lift"), ("leave_lift", "lift", "floor")), oracle)
    assert isinstance(r, RefinedPlan), str(r)
    on, raised, off = r.steps[1].after, r.steps[2].after, r.steps[3].after
    assert on.level == "lift" and on.level_z == pytest.approx(0.1)
    assert raised.level_z == pytest.approx(1.1) and raised.joints[("lift", "up")]
    assert off.level == "upper_floor" and off.base[0] > 8.5            # on the upper level past its side
    assert len([s for s in r.steps[2].segments if s.kind == "lift"]) > 1   # checked on the way up
    assert r.final.level == "floor" and not r.final.joints[("lift", "up")]


def test_a_base_height_that_jumps_between_segments_is_rejected(factory1):
    """The base height changes only in place, by a climb or lift segment (or along a ramp): a drive
    on the upper level replayed at the lift's raised height, with nothing carrying it there, fails."""
    import dataclasses
    scene, oracle = factory1
    r = _refine(scene, _steps(("move_to_lift", "lift", "floor"), ("board_lift", "lift", "floor"), ("lift_up", "lift"),
                              ("leave_raised_lift", "lift", "upper_floor"), ("move_to", "worktable", "upper_floor")), oracle)
    assert isinstance(r, RefinedPlan), str(r)
    states = symbolic_states(scene, r.plan)[1:]
    assert validate_plan(scene, r, None, states).ok
    drive = r.steps[4]
    k = next(i for i, s in enumerate(drive.segments) if s.kind == "base")
    lifted = dataclasses.replace(drive.segments[k], level_z=drive.segments[k].level_z + 0.3)
    segs = drive.segments[:k] + (lifted,) + drive.segments[k + 1:]
    bad = dataclasses.replace(r, steps=r.steps[:4] + (dataclasses.replace(drive, segments=segs),))
    rep = validate_plan(scene, bad, None, states)
    assert any("step 5 move_to" in f and f"segment {k + 1} (base) starts at base height" in f for f in rep.failures), str(rep)


def _moves(seg) -> bool:
    w = seg.path.waypoints
    return bool(np.max(np.abs(w[:, :2] - w[0, :2])) > 1e-6)


def test_boarding_the_lowered_lift_drives_onto_its_top_not_through_it(factory1):
    """The robot steps up onto the platform's top at its floor-side end and drives on at that
    height, the lift checked (not ignored) while the base moves; the old boarding, at floor height
    through the platform with the lift ignored, is rejected by the validator."""
    import dataclasses

    from planners.validate import validate_plan
    scene, oracle = factory1
    r = _refine(scene, _steps(("move_to_lift", "lift", "floor"), ("board_lift", "lift", "floor"),
                              ("leave_lift", "lift", "floor")), oracle)
    assert isinstance(r, RefinedPlan), str(r)
    board, leave = r.steps[1], r.steps[2]
    top = scene.poses["lift"].z + scene.catalogue["lift"].size[2]
    for rs in (board, leave):
        assert all("lift" not in s.ignored for s in rs.segments if _moves(s))
    (on,) = [s for s in board.segments if s.kind == "climb" and _moves(s)]
    assert on.level_z == pytest.approx(top)                     # on at the top's height
    (off,) = [s for s in leave.segments if s.kind == "climb" and _moves(s)]
    assert off.level_z == pytest.approx(top)
    assert board.after.level == "lift" and board.after.level_z == pytest.approx(top)
    # the old model: the same drive on at floor height, the lift ignored
    k = next(i for i, s in enumerate(board.segments) if s is on)
    old_on = dataclasses.replace(on, level_z=0.0, ignored=("lift",))
    segs = [s for s in board.segments[:k] if _moves(s) or s.kind != "climb"] + [old_on]
    old = dataclasses.replace(r, steps=(r.steps[0], dataclasses.replace(board, segments=tuple(segs))))
    rep = validate_plan(scene, old, None, symbolic_states(scene, old.plan)[1:])
    assert any(f.startswith("step 2 board_lift") and "climb segment" in f and "collides on the real geometry" in f
               for f in rep.failures), str(rep)


def test_lift_called_from_beside_it_leaves_the_robot_on_the_floor(factory1):
    scene, oracle = factory1
    r = _refine(scene, _steps(("move_to_lift", "lift", "floor"), ("lift_up", "lift")), oracle)
    assert isinstance(r, RefinedPlan), str(r)
    assert r.final.level == "floor" and r.final.level_z == 0.0 and r.final.joints[("lift", "up")]


# ---------------------------------------------------------------------- goals (slow)


def _goal(goal_name: str, objects: list[str]):
    scene = load_scene("factory", 1)
    state = initial_state(scene)
    oracle = DrakeOracle(scene)
    goal = ground_goal(canonical_goals("factory")[goal_name], state)
    res = search(state, goal, model=ActionModel(state, oracle, objects=objects), time_budget=120)
    assert res.solved, res.stats.reason
    return scene, res.plan, goal, oracle


@pytest.mark.slow
@pytest.mark.parametrize("goal_name,objects,uses", [
    ("fix_board", ["board", "nail", "brick", "toolbox", "wall_north"], {"hold_against", "insert_nail", "drive"}),
    ("generator_on", ["ramp", "gasoline", "generator"], {"place_ramp", "drive_up", "fuel"}),
])
def test_factory_goal_refines_and_validates_on_scene_1(goal_name, objects, uses):
    scene, plan, goal, oracle = _goal(goal_name, objects)
    assert uses <= {s.action for s in plan.steps}, [s.action for s in plan.steps]
    r = refine_plan(scene, plan, goal, seed=0, time_limit=120, oracle=oracle)
    assert isinstance(r, RefinedPlan), str(r)
    rep = validate_plan(scene, r, goal, symbolic_states(scene, plan)[1:])
    assert rep.ok, str(rep)


# ---------------------------------------------------------------------- the validator


def test_fuel_let_go_far_from_the_generator_is_reported(factory1):
    from types import SimpleNamespace

    from drake_scenes import robot_model as rm
    from drake_scenes.world import build_world
    from planners.geo_state import Grasp
    from planners.validate import _consume_error
    scene, _ = factory1
    world = build_world(scene)
    ctx = world.new_context()
    grasp = Grasp("gasoline", tuple(np.eye(4).reshape(-1)))
    rs = SimpleNamespace(step=Step("fuel", ("generator", "gasoline"), 0.0), after=initial_geo(scene))
    q = np.r_[4.0, 5.0, 0.0, rm.Q_TUCKED]          # the robot's start, 7 m from the generator
    errs = _consume_error(world, ctx, q, 0.0, grasp, rs, scene, {"gasoline"})
    assert errs and "from what consumes it" in errs[0]


def test_a_robot_raised_over_nothing_is_reported_and_on_the_upper_level_is_not(factory1):
    from types import SimpleNamespace

    from drake_scenes import robot_model as rm
    from planners.paths import Path
    from planners.validate import _support_error
    scene, _ = factory1
    geo = initial_geo(scene)

    def seg(x, y, z, ignored=()):
        q = np.r_[x, y, 0.0, rm.Q_TUCKED]
        return SimpleNamespace(kind="base", level_z=z, ignored=ignored, path=Path(np.array([q, q])))

    assert _support_error(scene, seg(5.0, 5.0, 1.0), geo)            # 1 m above the lower floor
    assert _support_error(scene, seg(10.5, 5.0, 1.0), geo) is None   # on the upper level
    assert _support_error(scene, seg(7.7, 2.5, 0.6, ("lift",)), geo) is None   # riding the lift
    assert _support_error(scene, seg(5.0, 5.0, 0.05), geo) is None   # on the floor


def test_wall_window_answer_is_the_same_when_cached():
    # the cached answer was a one-element list whose truth value is always True: a second
    # ActionModel in one process grounded boards held against wall_east (behind the upper level)
    from tamp.catalogue import load_catalogue
    from tamp.geometry_oracle import _wall_window
    cat = load_catalogue("factory")
    first = _wall_window(cat, "wall_east")
    assert _wall_window(cat, "wall_east") == first is False


def test_ramp_pushed_beside_an_object_validates(factory1):
    scene, oracle = factory1
    r = _refine(scene, _steps(("move_to_object", "ramp", "floor"), ("push_to_object", "ramp", "trolley", "floor")),
                oracle)
    assert isinstance(r, RefinedPlan), str(r)
    assert r.final.poses["ramp"] != scene.poses["ramp"] and r.final.grasp is None
