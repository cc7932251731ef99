"""The load-time check of a scene on its real shapes (drake_scenes/scene_check.py)."""

from __future__ import annotations

import dataclasses

import pytest

from drake_scenes.scene_check import check_scene_shapes, shape_conflicts
from tamp.errors import SceneError
from tamp.scenes import load_scene
from tamp.state import Pose

pytestmark = pytest.mark.drake


@pytest.mark.parametrize("domain, n", [(d, n) for d in ("home", "factory") for n in range(1, 11)])
def test_shipped_scenes_have_no_overlapping_shapes(domain, n):
    assert shape_conflicts(load_scene(domain, n)) == []


def test_an_object_inside_another_is_named_with_the_depth():
    sc = load_scene("home", 1)
    chair = sc.poses["chair"]
    # the vacuum moved into the chair, past the footprint checks (they ran at load)
    poses = dict(sc.poses, vacuum=Pose(chair.x + 0.3, chair.y, chair.z, 0.0))
    bad = dataclasses.replace(sc, poses=poses, path=sc.path + "#edited")
    assert any({a, b} == {"chair", "vacuum"} and d > 0.01 for a, b, d in shape_conflicts(bad))
    with pytest.raises(SceneError, match=r"overlaps .*cm on the real geometry"):
        check_scene_shapes(bad)

