"""A pulled object travels a checked path (issue 20): slid level off its support past the edge,
then down to where it lands, through nothing; the stick's tip drags it as far as that needs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("pydrake")

from planners.motion_plan import RefinedPlan
from planners.pull_path import path_hits, pull_path
from planners.refine.pull import edge_distance
from tamp.footprint import Footprint
from planners.refine import initial_geo
from planners.validate import validate_plan
from drake_scenes.world import pose_to_transform
from tamp.scenes import load_scene
from tamp.state import Pose

from _plans import drag_length, refine_steps  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake


def test_a_cube_slid_through_a_wall_hits_it():
    scene = load_scene("home", 1)
    geo = initial_geo(scene)
    hits = path_hits(scene, "cube_red", Pose(0.3, 6.0, 0.0, 0.0), Pose(-0.4, 6.0, 0.0, 0.0), geo, geo.q, 0.0)
    assert set(hits) == {"wall_west"} and hits["wall_west"] > 0.05
    assert not path_hits(scene, "cube_red", Pose(2.0, 6.0, 0.0, 0.0), Pose(2.4, 6.0, 0.0, 0.0), geo, geo.q, 0.0)


def test_the_path_slides_level_then_drops():
    path = pull_path(pose_to_transform(Pose(0.0, 0.0, 0.7, 0.0)), pose_to_transform(Pose(0.5, 0.0, 0.0, 0.0)))
    z = np.array([X.translation()[2] for X in path])
    x = np.array([X.translation()[0] for X in path])
    assert np.all(np.diff(x) >= -1e-12) and np.all(np.diff(z) <= 1e-12)
    assert np.allclose(z[x < 0.5 - 1e-9], 0.7)                 # level until over the landing spot
    assert max(np.linalg.norm(b.translation() - a.translation()) for a, b in zip(path, path[1:])) <= 0.01 + 1e-9


PULL_NAIL = [("move_to_object", "stick", "floor"), ("pick_up", "stick", "floor"), ("move_to", "table", "floor"),
             ("pull_with", "nail", "table", "floor", "stick", "floor")]


@pytest.mark.slow
def test_a_nail_pulled_through_the_wall_is_rejected():
    scene = load_scene("factory", 3)
    r = refine_steps(scene, PULL_NAIL)
    assert isinstance(r, RefinedPlan), str(r)
    assert validate_plan(scene, r, None, pull_paths=True).ok   # the corrected plan: it lands off the table
    before, pull = r.steps[-2].after, r.steps[-1]
    start, landed = before.poses["nail"], pull.after.poses["nail"]
    table = Footprint(scene.poses["table"].x, scene.poses["table"].y, *scene.catalogue["table"].size[:2],
                      scene.poses["table"].yaw)
    assert start.z > 0.6 and landed.z < 0.05
    assert not table.overlaps(Footprint(landed.x, landed.y, *scene.catalogue["nail"].size[:2]))
    # the stick's tip dragged it until its centre was past the table's edge (not a fixed 8 cm)
    d = np.array([landed.x - start.x, landed.y - start.y])
    assert drag_length(scene, pull, start, landed) >= edge_distance(table, start, d / np.linalg.norm(d))
    # landed beyond the south wall instead, the nail would have slid through it
    bad_after = pull.after.with_poses({"nail": dataclasses.replace(landed, y=-0.3)})
    bad = dataclasses.replace(r, steps=r.steps[:-1] + (dataclasses.replace(pull, after=bad_after),))
    rep = validate_plan(scene, bad, None, pull_paths=True)
    assert any("pulled nail goes" in f and "wall_south" in f for f in rep.failures), rep.failures
