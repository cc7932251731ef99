"""Collision checking: carried objects and their riders, hollow cabinets, both checkers."""

import numpy as np
import pytest
from pydrake.math import RigidTransform

from drake_scenes.collision import SELF_SKIP_AFTER, FastChecker, ValidationChecker, grasp, validation_checker
from drake_scenes.robot_model import Q_READY, Q_TUCKED
from drake_scenes.world import build_world, start_q9
from tamp.scenes import load_scene

pytestmark = pytest.mark.drake

FRUITS = {"apple": (-0.12, 0.08), "orange": (0.0, 0.08), "banana": (0.1, -0.08)}


@pytest.fixture(scope="module")
def home():
    return load_scene("home", 1)


def _facing_minus_x(x, y):
    return np.concatenate([[x, y, np.pi], Q_READY])


def _tray_with_fruits(world, ctx, q, tray_bottom):
    """Put the tray (with three fruits) 0.3 m ahead of the tool at `tray_bottom` and grasp it."""
    world.set_robot(q, 0.0, ctx)
    tool = world.tool_pose(ctx).translation()
    X_tray = RigidTransform([tool[0] - 0.30, tool[1], tray_bottom])
    world.set_object_pose("tray", X_tray, ctx)
    for f, (dx, dy) in FRUITS.items():
        world.set_object_pose(f, X_tray @ RigidTransform([dx, dy, 0.01]), ctx)
    with_fruits = grasp(world, "tray", ctx, riders=list(FRUITS))
    alone = grasp(world, "tray", ctx, riders=[])
    return with_fruits, alone


def test_carried_tray_with_fruits_collides_with_shelf(home):
    """Driving at the shelf: the tray passes under its top, the fruits on it do not."""
    world = build_world(home)
    ctx = world.new_context()
    y = home.poses["shelf"].y
    # The top slab's underside is at 1.08 m: the tray
    # (4 cm) clears it, apples (9 cm) standing on its 1 cm base do not.
    held, alone = _tray_with_fruits(world, ctx, _facing_minus_x(2.0, y), tray_bottom=0.99)
    drive = [_facing_minus_x(x, y) for x in np.linspace(2.0, 1.5, 26)]
    fast, val = FastChecker(home), ValidationChecker(home)
    for checker in (fast, val):
        assert all(checker.free(q) for q in drive)        # the robot alone drives up freely
        checker.set_held(alone)
        assert all(checker.free(q) for q in drive)        # the empty tray slides in under the top
        checker.set_held(held)
        hits = [q for q in drive if not checker.free(q)]
        assert hits, "carried fruits must collide with the shelf"
        assert checker.free(drive[0])
        assert not checker.edge_free(drive[0], drive[-1])
    pairs = fast.colliding_pairs(drive[-1])
    assert any(("apple" in a or "orange" in a or "apple" in b or "orange" in b) and ("shelf" in a + b)
               for a, b in pairs), pairs
    fast.set_held(None)
    assert fast.free(drive[0])


def test_tray_into_shelf_side_collides(home):
    world = build_world(home)
    ctx = world.new_context()
    shelf = home.poses["shelf"]
    # Low enough that the tray itself meets the middle shelf board.
    held, alone = _tray_with_fruits(world, ctx, _facing_minus_x(1.3, shelf.y), tray_bottom=0.74)
    fc = FastChecker(home)
    fc.set_held(alone)
    assert not fc.free(_facing_minus_x(1.3, shelf.y))
    fc.set_held(None)
    assert fc.free(_facing_minus_x(1.3, shelf.y))


def _reach_into_fridge(home, world, ctx):
    """Robot facing the fridge's door side with the tool 0.25 m inside it, between shelves."""
    fridge = home.poses["fridge"]
    l = home.catalogue["fridge"].size[0]
    q = _facing_minus_x(0.0, fridge.y)
    world.set_robot(q, 0.0, ctx)
    reach = world.tool_pose(ctx).translation()[0]  # tool x when the base is at x = 0
    q[0] = fridge.x + l / 2 - 0.25 - reach
    world.set_robot(q, 0.0, ctx)
    return q


def test_cabinet_is_hollow_arm_enters_only_when_open(home):
    world = build_world(home)
    ctx = world.new_context()
    q = _reach_into_fridge(home, world, ctx)
    for checker in (FastChecker(home), ValidationChecker(home)):
        assert not checker.free(q)                 # closed: the arm meets the door
        checker.set_state("fridge", "open", True)
        assert checker.free(q)                     # open: the arm fits inside
        checker.set_state("fridge", "open", False)
        assert not checker.free(q)


def test_object_inside_cabinet_does_not_touch_walls(home):
    world = build_world(home)
    ctx = world.new_context()
    q = _reach_into_fridge(home, world, ctx)
    tool = world.tool_pose(ctx).translation()
    world.set_object_pose("milk", RigidTransform([tool[0], tool[1], 0.68]), ctx)
    inside = grasp(world, "milk", ctx, riders=[])
    world.set_object_pose("milk", RigidTransform([tool[0], tool[1] + 0.33, 0.68]), ctx)
    into_wall = grasp(world, "milk", ctx, riders=[])
    fc, vc = FastChecker(home), ValidationChecker(home)
    for checker in (fc, vc):
        checker.set_state("fridge", "open", True)
        checker.set_held(inside)
        assert checker.free(q)
        checker.set_held(into_wall)
        assert not checker.free(q)
    assert vc.clearance(q) < 0.0
    vc.set_held(inside)
    assert vc.clearance(q) > 0.0


def test_moved_object_collides_where_it_was_put(home):
    fc = FastChecker(home)
    q = start_q9(home)
    assert fc.free(q)
    # Put the box right where the robot stands: now it is in the way.
    fc.set_object_pose("box", RigidTransform([q[0], q[1], 0.0]))
    assert not fc.free(q)
    assert any("box" in a + b for a, b in fc.colliding_pairs(q))


def test_fast_and_validation_agree_on_random_configs(home):
    rng = np.random.default_rng(7)
    fc, vc = FastChecker(home), validation_checker(home)
    n_fast_free = n_both = 0
    for _ in range(300):
        q = np.concatenate([[rng.uniform(0.5, 6.5), rng.uniform(0.5, 9.5), rng.uniform(-np.pi, np.pi)],
                            rng.uniform(-np.pi, np.pi, 6)])
        f, v = fc.free(q), vc.free(q)
        n_fast_free += f
        n_both += f and v
        # Inflation only adds collisions: a config free with 2 cm to spare is free for real.
        assert v or not f, q
    assert n_fast_free > 10 and n_both == n_fast_free


def test_uninflated_fast_checker_agrees_with_validation(home):
    """The refiner plans on the real geometry with FastChecker(inflate=0): it must say what the validator says."""
    rng = np.random.default_rng(11)
    fc, vc = FastChecker(home, 0.0), validation_checker(home)
    verdicts = []
    for _ in range(300):
        q = np.concatenate([[rng.uniform(0.5, 6.5), rng.uniform(0.5, 9.5), rng.uniform(-np.pi, np.pi)],
                            rng.uniform(-np.pi, np.pi, 6)])
        verdicts.append((fc.free(q), vc.free(q)))
    assert all(f == v for f, v in verdicts)
    assert 20 < sum(f for f, _ in verdicts) < 280


def test_self_collision_is_caught_after_a_long_drive(home):
    """Self pairs are skipped while the arm stays at a known free posture; a new posture is checked again."""
    rng = np.random.default_rng(3)
    fc = FastChecker(home)
    q0 = start_q9(home)
    selfish = []
    for _ in range(400):
        q = np.concatenate([q0[:3], rng.uniform(-np.pi, np.pi, 6)])
        pairs = fc.colliding_pairs(q)
        if pairs and all(a.startswith("mobile_ur5") and b.startswith("mobile_ur5") for a, b in pairs):
            selfish.append(q)
    assert len(selfish) >= 5
    assert not any(fc.free(q) for q in selfish)
    for k in range(SELF_SKIP_AFTER + 20):      # a drive: the same arm, the base creeping along
        q = q0.copy()
        q[0] += 1e-4 * k
        assert fc.free(q)
    assert not any(fc.free(q) for q in selfish)
    vc = validation_checker(home)
    assert all(not vc.free(q) for q in selfish[:3])


def test_bad_input_is_named(home):
    fc = FastChecker(home)
    with pytest.raises(ValueError, match="9 entries"):
        fc.free([0.0] * 8)
    with pytest.raises(ValueError, match="fixed furniture"):
        fc.set_object_pose("fridge", RigidTransform())
    with pytest.raises(ValueError, match="no object"):
        fc.set_ignored(["stoool"])


def test_reach_radius_covers_the_robot_and_what_it_carries(home):
    """The drive metric's reach: every robot part within it of the base's centre; a carried tray adds to it."""
    world = build_world(home)
    ctx = world.new_context()
    fc = FastChecker(home)
    q = _facing_minus_x(3.0, 5.0)
    tucked = np.r_[q[:3], Q_TUCKED]
    r_tucked, r_ready = fc.reach_radius(tucked), fc.reach_radius(q)
    assert 0.55 < r_tucked < r_ready     # the chassis' half-diagonal is 0.6 m in the plane
    _, alone = _tray_with_fruits(world, ctx, q, 0.8)
    fc.set_held(alone)
    assert fc.reach_radius(q) > r_ready


def test_fingers_stand_where_the_held_object_has_them(home):
    """Both checkers put the fingers at the opening the held object records (the validation
    checker's are joints; the planner's, welded open, are stood in for by boxes where they close).

    A book stands on edge between the open fingers, 4 cm thick across their 13 cm gap: the open
    gripper clears it, fingers closed onto a 2 cm thing go through it."""
    from drake_scenes import grasps as gr
    from drake_scenes import robot_model as rm
    from drake_scenes.collision import Held
    from pydrake.math import RotationMatrix

    assert gr.GRIPPER_OPENING == rm.GRIPPER_OPENING
    world = build_world(home)
    ctx = world.new_context()
    q = np.r_[start_q9(home)[:3], Q_READY]
    world.set_robot(q, 0.0, ctx)
    # the book's thickness (its z) across the fingers (tool y), its 25 cm along the tool axis from
    # the fingertips' middle on
    X_TB = RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2), [0.0, 0.02, -0.01 + 0.125])
    X_WB = world.tool_pose(ctx) @ X_TB
    beside = Held("banana", RigidTransform([0.0, 0.35, 0.05]))        # out of the way, 35 cm aside
    for checker in (ValidationChecker(home), FastChecker(home)):
        checker.set_object_pose("book", X_WB)
        checker.set_held(beside)
        assert checker.free(q), type(checker).__name__
        checker.set_held(Held("banana", beside.X_GO, opening=0.02))
        assert not checker.free(q), type(checker).__name__
        checker.set_held(None)
        assert checker.free(q), type(checker).__name__
    # ... and the fast checker's closed fingers hit nothing the open ones would not, away from the book
    fast, open_ = FastChecker(home), FastChecker(home)
    fast.set_held(Held("banana", beside.X_GO, opening=0.02))
    open_.set_held(beside)
    assert fast.free(q) and fast.reach_radius(q) <= open_.reach_radius(q) + 1e-9
