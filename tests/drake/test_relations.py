"""OnTop / Inside / Near from Drake geometry agree with the symbolic state of every scene."""

import pytest
from pydrake.math import RigidTransform

from drake_scenes.relations import compare_with_symbolic, relations, support_of
from drake_scenes.world import build_world
from tamp.scenes import list_scenes, load_scene
from tamp.state import IN, NEAR, ON

pytestmark = pytest.mark.drake

ALL_SCENES = [(d, n) for d in ("home", "factory") for n in list_scenes(d)]


@pytest.mark.parametrize("domain,number", ALL_SCENES)
def test_relations_agree_with_symbolic_state(domain, number):
    diff = compare_with_symbolic(load_scene(domain, number))
    assert diff.ok, str(diff)


def test_relations_follow_the_geometry_not_the_scene_file():
    scene = load_scene("home", 1)
    w = build_world(scene)
    ctx = w.new_context()
    assert support_of(w, "milk", ctx) == (ON, "fridge")
    # Move the milk onto the fridge's middle shelf: now it is inside.
    fridge = w.object_pose("fridge")
    w.set_object_pose("milk", fridge @ RigidTransform([0.0, 0.0, 0.62]), ctx)
    assert support_of(w, "milk", ctx) == (IN, "fridge")
    # Into the air: no support at all.
    w.set_object_pose("milk", fridge @ RigidTransform([0.0, 0.0, 0.9]), ctx)
    assert support_of(w, "milk", ctx) is None
    facts = relations(w, ctx)
    assert not any(f[1] == "milk" for f in facts if f[0] in (ON, IN))


def test_near_follows_footprints():
    scene = load_scene("home", 1)
    w = build_world(scene)
    ctx = w.new_context()
    cup = w.object_pose("cupboard").translation()
    l = scene.catalogue["cupboard"].size[0]
    box_l = scene.catalogue["box"].size[0]
    w.set_object_pose("box", RigidTransform([cup[0] + l / 2 + box_l / 2 + 0.3, cup[1], 0.0]), ctx)
    assert (NEAR, "box", "cupboard") in relations(w, ctx)
    w.set_object_pose("box", RigidTransform([cup[0] + l / 2 + box_l / 2 + 0.8, cup[1], 0.0]), ctx)
    assert (NEAR, "box", "cupboard") not in relations(w, ctx)
