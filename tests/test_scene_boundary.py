"""Scene files as a trusted boundary: the schema's errors, duplicate keys, the geometric checks at load,
and automatic placement that does not depend on file order (issue 21)."""

from __future__ import annotations

import copy

import pytest
import yaml

from tamp.errors import SceneError, TampError
from tamp.scenes import load_scene_file, scene_path

SHIPPED = [(d, n) for d in ("home", "factory") for n in range(1, 11)]


def _raw(domain: str = "home", n: int = 1) -> dict:
    # (PyYAML's safe_load reads the key `on` as True: quote it back)
    return yaml.safe_load(scene_path(domain, n).read_text().replace("{on:", "{'on':"))


def _error(tmp_path, raw=None, text=None) -> SceneError:
    p = tmp_path / "mine.yaml"
    p.write_text(text if text is not None else yaml.safe_dump(raw))
    with pytest.raises(SceneError) as e:
        load_scene_file(p)
    msg = str(e.value)
    assert "\n" not in msg and str(p) in msg
    return e.value


def _with(**entries) -> dict:
    raw = _raw()
    raw["objects"].update(entries)
    return raw


@pytest.mark.parametrize("entry, field, value", [
    ({"on": "floor", "at": ["a", "b"]}, "at", "['a', 'b']"),
    ({"on": "floor", "at": [4.5, 6.5], "yaw": "north"}, "yaw", "'north'"),
    ({"on": "floor", "at": [float("nan"), 2.8]}, "at", "[nan, 2.8]"),
    ({"on": "floor", "at": [1e300, 2.8]}, "at", "[1e+300, 2.8]"),
    ({"on": "floor", "at": [4.5]}, "at", "[4.5]"),
    ({"on": "floor", "at": [True, 2.0]}, "at", "[True, 2.0]"),
])
def test_bad_values_name_entry_field_value_and_what_is_valid(tmp_path, entry, field, value):
    err = _error(tmp_path, _with(box=entry))
    assert err.entry == "box"
    assert f"field '{field}'" in err.reason and value in err.reason and "valid:" in err.reason


def test_a_fractional_level_is_refused_not_rounded(tmp_path):
    err = _error(tmp_path, _with(book={"on": "shelf", "level": 0.5}))
    assert err.entry == "book" and "field 'level'" in err.reason and "0.5" in err.reason and "whole number" in err.reason


def test_state_values_must_be_booleans(tmp_path):
    raw = _raw()
    raw["objects"]["fridge"] = {"states": {"open": "yes"}}
    err = _error(tmp_path, raw)
    assert err.entry == "fridge" and "states.open" in err.reason and "true or false" in err.reason


def test_missing_domain_is_a_scene_error_not_a_type_error(tmp_path):
    raw = _raw()
    del raw["domain"]
    err = _error(tmp_path, raw)
    assert "missing 'domain'" in err.reason and "home, factory" in err.reason


def test_unknown_keys_are_refused_with_the_valid_ones(tmp_path):
    raw = _raw()
    raw["colour"] = "red"
    assert "valid keys: domain, scene" in _error(tmp_path, raw).reason
    err = _error(tmp_path, _with(milk={"on": "fridge", "colour": "white"}))
    assert err.entry == "milk" and "'colour'" in err.reason and "on, inside, at" in err.reason


def test_duplicate_keys_are_refused(tmp_path):
    text = scene_path("home", 1).read_text() + "  milk: {on: table_big}\n"
    err = _error(tmp_path, text=text)
    assert "duplicate key 'milk'" in err.reason


def test_a_box_in_the_west_wall_is_refused(tmp_path):
    err = _error(tmp_path, _with(box={"on": "floor", "at": [0.1, 3.0]}))
    assert err.entry == "box" and "wall_west" in err.reason and "leaves the room" in err.reason


def test_a_vacuum_outside_the_room_is_refused(tmp_path):
    err = _error(tmp_path, _with(vacuum={"on": "floor", "at": [-0.3, 0.6]}))
    assert err.entry == "vacuum" and "leaves the room" in err.reason


def test_the_outside_area_is_part_of_the_world(tmp_path):
    raw = _with(vacuum={"on": "floor", "at": [5.2, 12.2]})       # outside the door, beside the dumpster
    p = tmp_path / "ok.yaml"
    p.write_text(yaml.safe_dump(raw))
    assert load_scene_file(p).poses["vacuum"].y == pytest.approx(12.2)


def test_a_switch_below_the_floor_or_off_its_wall_is_refused(tmp_path):
    raw = _raw()
    raw["objects"]["light_switch"] = {"at": [2.2, 9.99], "height": -0.5}
    err = _error(tmp_path, raw)
    assert err.entry == "light_switch" and "field 'height'" in err.reason and "-0.5" in err.reason
    raw["objects"]["light_switch"] = {"at": [2.2, 5.0], "height": 1.2}
    err = _error(tmp_path, raw)
    assert "field 'at'" in err.reason and "wall" in err.reason


def test_an_object_too_tall_for_its_shelf_gap_is_refused(tmp_path):
    err = _error(tmp_path, _with(mop={"inside": "fridge", "level": 0}))
    assert err.entry == "mop" and "fridge level 0" in err.reason


def test_automatic_placement_does_not_depend_on_file_order(tmp_path):
    # the issue's case: in file order the first paper takes the middle of the shelf and the second
    # finds no room; placed largest first from a corner, both fit
    raw = _with(paper={"on": "shelf"}, paper_2={"on": "shelf"}, book={"on": "table_big"},
                tape={"on": "table_big"}, tray_2={"on": "table_small"})
    p = tmp_path / "papers.yaml"
    p.write_text(yaml.safe_dump(raw))
    sc = load_scene_file(p)
    a, b = sc.poses["paper"], sc.poses["paper_2"]
    assert sc.supports["paper"][1] == sc.supports["paper_2"][1] == "shelf"
    assert abs(a.y - b.y) >= 0.51       # side by side, not overlapping
    # ... and the same placement whichever of the two comes first in the file
    objs = dict(raw["objects"])
    raw["objects"] = {"paper_2": objs.pop("paper_2"), **objs}
    p.write_text(yaml.safe_dump(raw, sort_keys=False))
    sc2 = load_scene_file(p)
    assert {sc2.poses["paper"], sc2.poses["paper_2"]} == {a, b}


def test_a_scene_with_no_placement_names_the_objects_in_conflict(tmp_path):
    raw = _with(paper={"on": "shelf"}, paper_2={"on": "shelf"}, book={"on": "shelf"}, tape={"on": "shelf"},
                tray_2={"on": "shelf"}, big_tray={"on": "shelf"})
    err = _error(tmp_path, raw)
    assert "does not fit on shelf" in err.reason and "no order of placing it with" in err.reason


@pytest.mark.parametrize("domain, n", SHIPPED)
def test_shipped_scenes_pass_the_symbolic_checks(domain, n):
    load_scene_file(scene_path(domain, n))       # the checks run on every load: this raises if one fails


def test_a_folder_or_binary_file_is_a_clear_error(tmp_path):
    with pytest.raises(TampError, match="is a folder"):
        load_scene_file(tmp_path)
    p = tmp_path / "bin.yaml"
    p.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(SceneError, match="UTF-8"):
        load_scene_file(p)


@pytest.mark.parametrize("key", ["]", "x[1]", "none", "nullable", "EntryModel", "function-after[f()]"])
def test_a_key_that_looks_like_a_schema_tag_is_named(tmp_path, key):
    """(Found by the fuzzer: a top-level key ']' lost its place in the error and crashed the message.)"""
    raw = _raw()
    raw[key] = None
    e = _error(tmp_path, raw)
    assert e.entry == "(file)" and e.reason.startswith(f"unknown key {key!r}; valid keys: domain")
    raw = _raw()
    raw["objects"]["milk"] = {"on": "fridge", key: 1}
    e = _error(tmp_path, raw)
    assert e.entry == "milk" and e.reason.startswith(f"unknown key {key!r}; valid: on, inside")


def test_a_value_with_a_newline_stays_on_one_line(tmp_path):
    """(Found by an undirected fuzz run: 'on: "milk\\n"' broke the message over two lines.)"""
    raw = _raw()
    raw["objects"]["apple"] = {"on": "milk\n"}
    e = _error(tmp_path, raw)      # (_error asserts the message is one line)
    assert "'on: milk\\n' names an unknown object" in str(e)
    raw = _raw()
    raw["objects"]["milk\n"] = raw["objects"].pop("milk")
    assert "entry 'milk\\n': unknown object" in str(_error(tmp_path, raw))
