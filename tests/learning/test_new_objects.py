"""A scene file's `new_objects:` (tamp.scenes.with_new_objects): a node of its own and a prediction."""

from __future__ import annotations

import json

import pytest
import yaml
from typer.testing import CliRunner

from learning.graph import PROPS, scene_graph
from tamp.errors import SceneError
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene_file, scene_path
from tamp.yaml_io import load_yaml

LADDER = {"shape": "box", "size": [0.4, 0.35, 0.45], "properties": ["surface", "climbable"], "tool": True,
          "words": ["step ladder"]}


def write_scene(tmp_path, new_objects, drop="stool", place=True) -> str:
    raw = load_yaml(scene_path("home", 1).read_text())
    raw["scene"] = 101
    where = raw["objects"].pop(drop)
    raw["absent"] = [drop]
    raw["new_objects"] = new_objects
    if place:
        for n in new_objects:
            raw["objects"][n] = where
    p = tmp_path / "mine.yaml"
    p.write_text(yaml.safe_dump(raw, sort_keys=False))
    return str(p)


def test_a_new_object_gets_a_node_with_its_own_features(tmp_path):
    sc = load_scene_file(write_scene(tmp_path, {"step_ladder": LADDER}))
    st = initial_state(sc)
    assert "step_ladder" in sc.poses and "stool" not in sc.poses
    g = scene_graph(st, goal_from_key("home", "milk_in_fridge", st).objects, sc.robot_start)
    i = g.names.index("step_ladder")
    assert g.tool[i] and "step_ladder" in g.candidates and "stool" not in g.names
    assert {p for p, v in zip(PROPS, g.props[i]) if v} == {"surface", "climbable", "movable"}
    assert g.metric[i, 2] == pytest.approx(0.45)
    assert ("step_ladder", "floor") in g.edges("on")


@pytest.mark.parametrize("entry, match", [
    ({"stool": LADDER}, "already an object of home"),
    ({"ladder2": {"shape": "box"}}, "give at least shape and size"),
    ({"ladder2": {**LADDER, "shape": "blob"}}, "unknown shape 'blob'"),
    ({"ladder2": {**LADDER, "size": [0.4, 0.0, 0.4]}}, "every size must be positive"),
    ({"Ladder": LADDER}, "lower-case"),
])
def test_bad_new_objects_are_refused_naming_them(tmp_path, entry, match):
    with pytest.raises(SceneError, match=match):
        load_scene_file(write_scene(tmp_path, entry, place=False))


def test_an_unplaced_new_object_is_an_error(tmp_path):
    with pytest.raises(SceneError, match="neither placed nor listed"):
        load_scene_file(write_scene(tmp_path, {"step_ladder": LADDER}, place=False))


def test_predict_scores_the_new_object(tiny_data, tmp_path):
    from tamp.cli.main import app

    ck = tmp_path / "l.pt"
    r = CliRunner().invoke(app, ["train", "-d", "home", "--data", str(tiny_data), "-v", "l", "--epochs", "2",
                                 "-o", str(ck)])
    assert r.exit_code == 0, r.output
    out = tmp_path / "p.json"
    r = CliRunner().invoke(app, ["predict", "--scene-file", write_scene(tmp_path, {"step_ladder": LADDER}),
                                 "-g", "put the milk in the fridge", "-c", str(ck), "--json", str(out)])
    assert r.exit_code == 0, r.output
    p = json.loads(out.read_text())
    assert "step_ladder" in [x["tool"] for x in p["likelihoods"]]
    assert p["new_embeddings"]["name:step_ladder"] == "glove mean of parts: step, ladder"
    assert "new name 'step_ladder': embedded now (glove mean of parts: step, ladder)" in r.stdout


def test_a_mesh_object_gets_a_node_of_its_resting_size(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    trimesh.creation.box([0.2, 0.45, 0.1]).export(tmp_path / "block.obj")
    entry = {"mesh": "block.obj", "properties": ["surface", "climbable"], "tool": True, "words": ["step"]}
    sc = load_scene_file(write_scene(tmp_path, {"step_block": entry}))
    st = initial_state(sc)
    g = scene_graph(st, goal_from_key("home", "milk_in_fridge", st).objects, sc.robot_start)
    i = g.names.index("step_block")
    assert g.tool[i] and "step_block" in g.candidates
    assert g.metric[i, :3].tolist() == pytest.approx([0.45, 0.2, 0.1])
