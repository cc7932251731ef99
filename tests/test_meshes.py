"""A scene file's new object made from a mesh of one's own (tamp.meshes): read, checked, rested, sized,
cut into convex pieces and placed like any object; broken meshes refused in one line. No Drake here
(tests/drake/test_mesh_objects.py builds the world)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml

from tamp.errors import SceneError
from tamp.scenes import initial_state, load_scene_file, scene_path
from tamp.yaml_io import load_yaml

trimesh = pytest.importorskip("trimesh")

STEP = {"properties": ["surface", "climbable"], "tool": True, "words": ["step"]}


def wedge(l=0.5, w=0.3, h=0.25):
    """A wedge rising along +x (a closed, convex solid) made with trimesh itself."""
    pts = np.array([[0, 0, 0], [l, 0, 0], [0, w, 0], [l, w, 0], [0, 0, h], [0, w, h]], float)
    return trimesh.convex.convex_hull(pts)


def write_scene(tmp_path, entry: dict, where: dict | None = None, name: str = "step_block") -> str:
    raw = load_yaml(scene_path("home", 1).read_text())
    raw["scene"] = 101
    stool = raw["objects"].pop("stool")
    raw["absent"] = ["stool"]
    raw["new_objects"] = {name: entry}
    raw["objects"][name] = where or stool
    p = tmp_path / "scenes" / "mine.yaml"
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(yaml.safe_dump(raw, sort_keys=False))
    return str(p)


def test_a_box_mesh_rests_on_its_largest_face_and_is_placed(tmp_path):
    (tmp_path / "scenes" / "meshes").mkdir(parents=True)
    trimesh.creation.box([0.2, 0.45, 0.1]).export(tmp_path / "scenes" / "meshes" / "block.obj")
    sc = load_scene_file(write_scene(tmp_path, {"mesh": "meshes/block.obj", **STEP}))   # relative to the file
    o = sc.catalogue["step_block"]
    m = o.get("mesh")
    assert o.shape == "mesh" and o.tool and o.has("climbable") and o.has("movable")
    assert o.size == pytest.approx((0.45, 0.2, 0.1))       # at rest on its largest face, longer side along x
    assert m.scale == (1.0, 1.0, 1.0) and 0 < m.pose_probability <= 1 and len(m.pieces) == 1
    v = np.array(m.pieces[0].vertices)
    assert v.min(axis=0) == pytest.approx([-0.225, -0.1, 0.0]) and v.max(axis=0) == pytest.approx([0.225, 0.1, 0.1])
    p = sc.poses["step_block"]
    assert (p.x, p.y, p.z) == pytest.approx((1.6, 7.6, 0.0)) and sc.supports["step_block"][:2] == ("on", "floor")
    st = initial_state(sc)
    assert "step_block" in st.objects


def test_a_wedge_takes_its_most_probable_stable_pose_and_the_given_size(tmp_path):
    wedge().export(tmp_path / "wedge.stl")
    (tmp_path / "scenes").mkdir()
    raw = {"mesh": "../wedge.stl", "size": [0.6, 0.3, 0.2], **STEP}
    sc = load_scene_file(write_scene(tmp_path, raw, {"on": "table_big"}))
    o = sc.catalogue["step_block"]
    m = o.get("mesh")
    _, probs = trimesh.poses.compute_stable_poses(wedge())
    assert m.pose_probability == pytest.approx(float(probs[0]))
    assert o.size == (0.6, 0.3, 0.2)
    v = np.array(m.vertices)
    assert v.max(axis=0) - v.min(axis=0) == pytest.approx([0.6, 0.3, 0.2]) and v[:, 2].min() == pytest.approx(0.0)
    # on the table: its base at the table top
    assert sc.supports["step_block"][:2] == ("on", "table_big")
    assert sc.poses["step_block"].z == pytest.approx(sc.surface("table_big").z)


def test_a_mesh_of_two_bodies_gets_two_convex_pieces(tmp_path):
    two = trimesh.util.concatenate([trimesh.creation.box([0.1, 0.1, 0.1]),
                                    trimesh.creation.box([0.1, 0.1, 0.1]).apply_translation([0.3, 0, 0])])
    (tmp_path / "scenes").mkdir()
    two.export(tmp_path / "scenes" / "two.glb")
    m = load_scene_file(write_scene(tmp_path, {"mesh": "two.glb"})).catalogue["step_block"].get("mesh")
    assert len(m.pieces) == 2 and m.size == pytest.approx((0.4, 0.1, 0.1))


def _open_box():
    b = trimesh.creation.box([0.3, 0.3, 0.3])
    return trimesh.Trimesh(b.vertices, b.faces[:-1], process=False)


@pytest.mark.parametrize("write, entry, match", [
    (lambda d: _open_box().export(d / "m.obj"), {"mesh": "m.obj"}, r"mesh m\.obj: is not a closed solid: not watertight"),
    (lambda d: (d / "m.obj").write_text(""), {"mesh": "m.obj"}, "mesh m.obj: holds no triangles"),
    (lambda d: None, {"mesh": "gone.obj"}, "mesh gone.obj: mesh file not found"),
    (lambda d: (d / "m.ply").write_text("ply"), {"mesh": "m.ply"}, "valid: OBJ, STL, GLB"),
    (lambda d: wedge().export(d / "m.obj"), {"mesh": "m.obj", "size": [0.2, -1, 0.1]}, "three positive numbers"),
    (lambda d: wedge().export(d / "m.obj"), {"mesh": "m.obj", "shape": "box"}, "either shape .* or mesh .*, not both"),
    (lambda d: None, {"mesh": 3}, "mesh: give the path of an OBJ, STL or GLB file"),
    (lambda d: None, {"shape": "mesh", "size": [0.2, 0.2, 0.2]}, "shape 'mesh' comes from a mesh file"),
])
def test_bad_meshes_are_refused_in_one_line_naming_file_and_entry(tmp_path, write, entry, match):
    (tmp_path / "scenes").mkdir()
    write(tmp_path / "scenes")
    path = write_scene(tmp_path, entry)
    with pytest.raises(SceneError, match=match) as e:
        load_scene_file(path)
    msg = str(e.value)
    assert "\n" not in msg and path in msg and "new_objects: step_block" in msg


def test_a_mesh_in_millimetres_without_a_size_is_refused(tmp_path):
    (tmp_path / "scenes").mkdir()
    trimesh.creation.box([400.0, 200.0, 100.0]).export(tmp_path / "scenes" / "mm.obj")
    with pytest.raises(SceneError, match=r"is 400 m across \(a file in millimetres\?\); give size"):
        load_scene_file(write_scene(tmp_path, {"mesh": "mm.obj"}))
    sc = load_scene_file(write_scene(tmp_path, {"mesh": "mm.obj", "size": [0.4, 0.2, 0.1]}))
    assert sc.catalogue["step_block"].size == (0.4, 0.2, 0.1)


def test_scenes_without_meshes_do_not_import_trimesh():
    code = ("import sys; from tamp.scenes import initial_state, load_scene; initial_state(load_scene('home', 1)); "
            "print('trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
