"""A new object made from a mesh file in the Drake world: its convex pieces collide, inflated too, and
the mesh itself is drawn."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from drake_scenes.collision import FastChecker, validation_checker
from drake_scenes.shapes import object_geometry
from drake_scenes.world import build_world, start_q9
from tamp.scenes import load_scene_file, scene_path
from tamp.yaml_io import load_yaml

pytestmark = pytest.mark.drake
trimesh = pytest.importorskip("trimesh")


@pytest.fixture
def mesh_scene(tmp_path):
    """home/1 with the stool replaced by a wedge-shaped step of one's own (an OBJ written here)."""
    pts = np.array([[0, 0, 0], [0.5, 0, 0], [0, 0.3, 0], [0.5, 0.3, 0], [0, 0, 0.25], [0, 0.3, 0.25]], float)
    trimesh.convex.convex_hull(pts).export(tmp_path / "wedge.obj")
    raw = load_yaml(scene_path("home", 1).read_text())
    raw["scene"] = 101
    raw["objects"]["wedge_step"] = raw["objects"].pop("stool")
    raw["absent"] = ["stool"]
    raw["new_objects"] = {"wedge_step": {"mesh": "wedge.obj", "properties": ["surface", "climbable"], "tool": True}}
    p = tmp_path / "mine.yaml"
    p.write_text(yaml.safe_dump(raw, sort_keys=False))
    return load_scene_file(p)


def test_the_mesh_collides_as_its_convex_pieces(mesh_scene):
    sc = mesh_scene
    w = build_world(sc)
    ids = w.geometry_ids["wedge_step"]
    assert len(ids) == len(sc.catalogue["wedge_step"].get("mesh").pieces) == 1
    inspector = w.scene_graph.model_inspector()
    assert inspector.GetShape(ids[0]).__class__.__name__ == "Convex"
    names = {inspector.GetName(g) for g in inspector.GetAllGeometryIds()}
    assert any(n.endswith("wedge_step/mesh") for n in names), sorted(n for n in names if "wedge" in n)   # drawn
    q = start_q9(sc)
    fast, val = FastChecker(sc), validation_checker(sc)
    assert fast.free(q) and val.free(q)
    p = sc.poses["wedge_step"]
    q[0], q[1] = p.x, p.y                       # the base driven onto the wedge
    assert any(b == "wedge_step/piece_0" for _, b in fast.colliding_pairs(q))
    assert not val.free(q)
    # the collision piece sits where the scene placed it: its lowest point on the floor
    X = w.object_pose("wedge_step")
    v = np.array(sc.catalogue["wedge_step"].get("mesh").pieces[0].vertices)
    world_v = (X.rotation().matrix() @ v.T).T + X.translation()
    assert world_v[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    assert world_v[:, :2].mean(axis=0) == pytest.approx([p.x, p.y], abs=0.2)


def test_inflated_pieces_grow_by_the_inflation(mesh_scene):
    o = mesh_scene.catalogue["wedge_step"]
    plain = [p for p in object_geometry(o).parts if p.collide]
    grown = [p for p in object_geometry(o, 0.02).parts if p.collide]
    assert len(plain) == len(grown) == 1
    lo = plain[0].shape.GetConvexHull()
    hi = grown[0].shape.GetConvexHull()
    pts = lambda h: np.array([h.vertex(i) for i in range(h.num_vertices())])   # noqa: E731
    assert pts(hi).min(axis=0) == pytest.approx(pts(lo).min(axis=0) - 0.02)
    assert pts(hi).max(axis=0) == pytest.approx(pts(lo).max(axis=0) + 0.02)
    assert build_world(mesh_scene, 0.02).geometry_ids["wedge_step"]
