"""Scene builder: every scene builds, shapes are real, the robot starts collision free."""

import numpy as np
import pytest

from drake_scenes.collision import FastChecker, validation_checker
from drake_scenes.world import build_world, start_q9
from tamp.scenes import list_scenes, load_scene

pytestmark = pytest.mark.drake

ALL_SCENES = [(d, n) for d in ("home", "factory") for n in list_scenes(d)]


@pytest.mark.parametrize("domain,number", ALL_SCENES)
def test_scene_builds_and_start_is_free(domain, number):
    scene = load_scene(domain, number)
    world = build_world(scene)
    for name in scene.objects:  # every present object is in the world
        assert name in world.bodies
    q = start_q9(scene)
    assert FastChecker(scene).free(q), FastChecker(scene).colliding_pairs(q)
    vc = validation_checker(scene)
    assert vc.free(q)
    assert vc.clearance(q) > 0.0


def test_world_is_cached_and_contexts_independent():
    scene = load_scene("home", 1)
    w = build_world(scene)
    assert build_world(scene) is w
    a, b = w.new_context(), w.new_context()
    q = start_q9(scene)
    q[0] += 1.0
    w.set_robot(q, 0.25, a)
    qa, la = w.robot_q(a)
    qb, lb = w.robot_q(b)
    assert np.allclose(qa, q) and la == 0.25
    assert np.allclose(qb, start_q9(scene)) and lb == 0.0


def test_door_state_is_a_joint():
    scene = load_scene("home", 1)
    w = build_world(scene)
    ctx = w.new_context()
    closed = w.plant.EvalBodyPoseInWorld(w.plant_context(ctx), w.joints["fridge"].child_body()).rotation()
    w.set_state("fridge", "open", True, ctx)
    opened = w.plant.EvalBodyPoseInWorld(w.plant_context(ctx), w.joints["fridge"].child_body()).rotation()
    assert abs(np.trace(closed.matrix().T @ opened.matrix()) - 1.0) < 1e-9  # turned by 90 degrees
    with pytest.raises(ValueError, match="no geometric state"):
        w.set_state("table_big", "open", True, ctx)


def test_fixed_furniture_cannot_move():
    scene = load_scene("home", 1)
    w = build_world(scene)
    with pytest.raises(ValueError, match="fixed furniture"):
        w.set_object_pose("fridge", w.object_pose("fridge"))
    with pytest.raises(ValueError, match="no object 'fridg'"):
        w.object_pose("fridg")


def test_base_drives_partly_under_a_table():
    scene = load_scene("home", 1)
    fc = FastChecker(scene)
    pose = scene.poses["table_big"]
    l, w, _ = scene.catalogue["table_big"].size
    # Face the table's long side (its -x edge) with the chassis front 8 cm under the top.
    x = pose.x - l / 2 - 0.495 + 0.08
    q = np.concatenate([[x, pose.y, 0.0], start_q9(scene)[3:]])
    assert fc.free(q), fc.colliding_pairs(q)
    q[0] += 0.4  # the mast and arm would have to pass under the top: blocked
    assert not fc.free(q)
