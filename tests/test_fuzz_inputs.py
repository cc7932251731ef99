"""Property-based tests (Hypothesis) of the inputs: random mutations of the shipped scene files and of a plan
file never crash, hang or print a traceback; each loads (and is then valid) or is refused with one line naming
the file. A mutated plan file is never accepted with a changed claim. Through the command line, mutated scene
files, plan files and goal texts end with exit code 0, 1 (no plan) or 2 (bad input, one `error:` line), never 3
(an internal error) or a traceback.

A few hundred examples run in `make test`; TAMP_FUZZ_LONG=1 runs 20x more (a few minutes).
"""

from __future__ import annotations

import copy
import json
import math
import os
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planners.plan_file import load_plan_file, save_plan_file, scene_digest
from tamp.errors import TampError
from tamp.scenes import load_scene, load_scene_file, room_areas, scene_path
from tamp.footprint import Footprint
from tamp.yaml_io import load_yaml
from test_plan_json import _result

LONG = os.environ.get("TAMP_FUZZ_LONG") == "1"
N = 20 if LONG else 1
FUZZ = settings(max_examples=100 * N, deadline=4000, derandomize=not LONG,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
# through the CLI (each example a whole command: Drake's shape check for a scene that loads)
FUZZ_CLI = settings(FUZZ, max_examples=40 * N, deadline=20000)
EXIT_CODES = {0, 1, 2}          # README "Exit codes": planned / no plan / bad input; never 3

SHIPPED = [(d, n) for d in ("home", "factory") for n in range(1, 11)]
HUGE = [1e308, -1e308, 10**30, 2**63, -(2**63), 1e-320]
WEIRD_TEXT = ["", " ", "fridge ", "FRIDGE", "milk\n", "ミルク", "m\u0301ilk", "\u202e", "x" * 500, "null", "~",
              "on", "yes", "no", "0x10", ".nan", "1e999", "[", "{", "*", "&a", "!!python/object:os.system"]

leaf = (st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.sampled_from(HUGE)
        | st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(WEIRD_TEXT) | st.text(max_size=12))
value = st.recursive(leaf, lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=6), c, max_size=3),
                     max_leaves=6)


def _mutate(data, draw):
    """One random mutation somewhere in a nested dict/list: replace a value, delete a key, add a key."""
    data = copy.deepcopy(data)
    parent, key, node = None, None, data
    path = []
    while isinstance(node, (dict, list)) and node and draw(st.integers(0, 3)) > 0:
        keys = list(node) if isinstance(node, dict) else list(range(len(node)))
        k = keys[draw(st.integers(0, len(keys) - 1))]
        parent, key, node = node, k, node[k]
        path.append(k)
    action = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
    if action == "delete" and parent is not None:
        del parent[key]
    elif action == "add" and isinstance(node, dict):
        node[draw(st.text(max_size=8) | st.sampled_from(["on", "at", "yaw", "level", "states", "extra"]))] = draw(value)
    elif parent is not None:
        parent[key] = draw(value)
    else:
        data = draw(value)
    return data, tuple(path), action


def _one_line(e: Exception, fname: str) -> None:
    msg = str(e)
    assert "\n" not in msg and "Traceback" not in msg and msg.strip(), msg
    assert fname in msg or "not found" in msg, msg


def _valid_scene(sc) -> None:
    """What a loaded scene promises: every movable object placed or absent, finite poses inside the world."""
    cat = sc.catalogue
    for n, o in cat.objects.items():
        if not o.fixed:
            assert (n in sc.poses) != (n in sc.absent), n
    areas = room_areas(cat)
    for n, p in sc.poses.items():
        assert all(math.isfinite(v) for v in p.as_list()), n
        if n in sc.supports and sc.supports[n][1] == "floor" and cat[n].shape not in ("wall", "door", "switch"):
            fp = Footprint(p.x, p.y, cat[n].size[0], cat[n].size[1], p.yaw)
            assert any(a.contains(fp, -1e-6) for a in areas), n


# ------------------------------------------------------------------------------- scene files

@FUZZ
@given(which=st.sampled_from(SHIPPED), data=st.data())
def test_mutated_scene_files_load_valid_or_fail_in_one_line(tmp_path, which, data):
    raw = load_yaml(scene_path(*which).read_text())
    mutated = raw
    for _ in range(data.draw(st.integers(1, 3))):
        mutated, _, _ = _mutate(mutated, data.draw)
    p = tmp_path / "fuzz.yaml"
    try:
        text = yaml.safe_dump(mutated, allow_unicode=True)
    except yaml.YAMLError:
        return
    p.write_text(text, encoding="utf-8")
    try:
        sc = load_scene_file(p)
    except TampError as e:
        _one_line(e, str(p))
        return
    _valid_scene(sc)


@FUZZ
@given(which=st.sampled_from(SHIPPED), data=st.data())
def test_mutated_scene_text_loads_valid_or_fails_in_one_line(tmp_path, which, data):
    lines = scene_path(*which).read_text().splitlines()
    i = data.draw(st.integers(0, len(lines) - 1))
    op = data.draw(st.sampled_from(["drop", "duplicate", "insert", "cut"]))
    if op == "drop":
        del lines[i]
    elif op == "duplicate":
        lines.insert(i, lines[i])
    elif op == "insert":
        j = data.draw(st.integers(0, len(lines[i])))
        lines[i] = lines[i][:j] + data.draw(st.text(max_size=6) | st.sampled_from(WEIRD_TEXT)) + lines[i][j:]
    else:
        lines = lines[:i]
    p = tmp_path / "fuzz.yaml"
    p.write_text("\n".join(lines) + "\n", encoding="utf-8", errors="surrogatepass")
    try:
        sc = load_scene_file(p)
    except TampError as e:
        _one_line(e, str(p))
        return
    _valid_scene(sc)


# ------------------------------------------------------------------------------- plan files

_ORIG = None


def _original(tmp: Path):
    global _ORIG
    if _ORIG is None:
        res = _result(load_scene("home", 1))
        path = save_plan_file(res, tmp / "orig.json")
        _ORIG = json.loads(path.read_text()), load_plan_file(path)
    return _ORIG


def _content(pf) -> tuple:
    """What a plan file claims and replay --check relies on (the planner's own stats are informational)."""
    r = dict(pf.refined.to_dict())
    r.pop("stats")
    return (json.dumps(r, sort_keys=True), tuple(map(str, pf.goal.constraints)), pf.goal.requires, pf.seed,
            scene_digest(pf.scene), pf.scene.name)


@FUZZ
@given(data=st.data())
def test_mutated_plan_files_are_refused_in_one_line_or_claim_the_same(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("plans")
    orig, pf0 = _original(tmp)
    mutated, path, action = _mutate(orig, data.draw)
    p = tmp / "fuzz.json"
    p.write_text(json.dumps(mutated), encoding="utf-8")
    try:
        pf = load_plan_file(p)
    except TampError as e:
        _one_line(e, str(p))
        return
    # loaded: the mutation may only have touched what nothing follows from (the planner's statistics, the
    # goal's wording, a stored path that still finds the same scene, keys the reader ignores), or the
    # motions themselves, which `replay --check` re-validates on the real geometry
    motions = len(path) >= 4 and path[0] == "refined" and path[1] == "steps" and path[3] in ("segments", "after")
    motions = motions or path[:2] == ("refined", "initial") and (len(path) < 3 or path[2] not in ("poses",))
    if not motions:
        assert _content(pf) == _content(pf0), (path, action)


def test_fuzzer_inputs_seen_by_hand(tmp_path):
    """The inputs the issue names, through the CLI: exit 2, one line on stderr, no traceback."""
    from typer.testing import CliRunner
    from tamp.cli.main import app

    base = scene_path("home", 1).read_text()
    cases = {
        "wall": base.replace("box: {on: floor, at: [4.5, 6.5]}", "box: {on: floor, at: [0.1, 3.0]}"),
        "outside": base.replace("vacuum: {on: floor, at: [6.5, 0.6]}", "vacuum: {on: floor, at: [-0.3, 0.6]}"),
        "switch": base + "  light_switch: {at: [2.2, 9.99], height: -0.5}\n",
        "at": base.replace("at: [4.5, 6.5]", "at: [a, b]"),
        "yaw": base.replace("at: [4.5, 6.5]}", "at: [4.5, 6.5], yaw: north}"),
        "domain": base.replace("domain: home\n", ""),
        "duplicate": base + "  milk: {on: table_big}\n",
        "level": base.replace("book: {on: shelf}", "book: {on: shelf, level: 0.5}"),
        "nan": base.replace("at: [4.5, 6.5]", "at: [.nan, 2.8]"),
    }
    runner = CliRunner()
    for name, text in cases.items():
        p = tmp_path / f"{name}.yaml"
        p.write_text(text)
        r = runner.invoke(app, ["show", "--scene-file", str(p)])
        lines = r.stderr.strip().splitlines()
        assert r.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error: ") and str(p) in lines[0], \
            (name, r.exit_code, r.stderr, r.exception)


# ------------------------------------------------------------------------------- the command line

def _cli(args: list[str]):
    from typer.testing import CliRunner
    from tamp.cli.main import app

    return CliRunner().invoke(app, args)


def _exit_ok(r, codes: set[int], fname: str | None = None) -> None:
    """An exit code the README promises; a refusal is one `error:` line (naming the file), no traceback."""
    assert r.exit_code in codes and r.exit_code in EXIT_CODES, (r.exit_code, r.stderr, r.exception)
    assert "Traceback" not in r.output and "internal error" not in r.output, r.output
    if r.exit_code == 2:
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
        assert fname is None or fname in lines[0], lines[0]


@FUZZ_CLI
@given(which=st.sampled_from(SHIPPED), data=st.data())
def test_mutated_scene_files_through_the_cli_exit_0_or_2(tmp_path, which, data):
    raw = load_yaml(scene_path(*which).read_text())
    mutated, _, _ = _mutate(raw, data.draw)
    p = tmp_path / "fuzz.yaml"
    try:
        p.write_text(yaml.safe_dump(mutated, allow_unicode=True), encoding="utf-8")
    except yaml.YAMLError:
        return
    _exit_ok(_cli(["show", "--scene-file", str(p)]), {0, 2}, str(p))


@FUZZ_CLI
@given(data=st.data())
def test_mutated_plan_files_through_replay_exit_0_or_2(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("replay")
    orig, _ = _original(tmp)
    mutated, _, _ = _mutate(orig, data.draw)
    p = tmp / "fuzz.json"
    p.write_text(json.dumps(mutated), encoding="utf-8")
    _exit_ok(_cli(["replay", str(p)]), {0, 2}, str(p))


GOAL_TEXTS = ["put the milk in the fridge", "tape the poster to the wall", "stick the paper with glue",
              "put the fruits in the cupboard using the tray", "clean the dirt with the mop", "switch off the light",
              "weigh the paper down with the book", "put the milk on the fridge with the stool",
              '{"key": "stick_paper", "requires": ["tape"]}', '["in(milk, fridge)", "not open(fridge)"]']
GOAL_WORDS = ["with", "using", "the", "and", "then", "tape", "glue", "stool", "tray", "apple", "milk", "fridge",
              "wall", "not", "it", "them", "all", "on", "off", "in", "near", "something", "nail", "screw", "vacuum",
              "requires", '"', "[", "]", "{", "}", ",", ":", "?", "*", "forall", "fruit", "under"] + WEIRD_TEXT


@st.composite
def _goal_text(draw) -> str:
    """A goal text with a few words dropped, doubled, swapped or inserted."""
    words = draw(st.sampled_from(GOAL_TEXTS)).split(" ")
    for _ in range(draw(st.integers(0, 3))):
        i = draw(st.integers(0, max(0, len(words) - 1)))
        op = draw(st.sampled_from(["drop", "insert", "replace", "double"]))
        if op == "drop" and words:
            del words[i]
        elif op == "double" and words:
            words.insert(i, words[i])
        elif op == "replace" and words:
            words[i] = draw(st.sampled_from(GOAL_WORDS) | st.text(max_size=6))
        else:
            words.insert(i, draw(st.sampled_from(GOAL_WORDS) | st.text(max_size=6)))
    return " ".join(words)


@settings(FUZZ, max_examples=100 * N)
@given(text=_goal_text(), scene=st.sampled_from([("home", 1), ("home", 7), ("factory", 9)]))
def test_mutated_goal_texts_through_show_exit_0_or_2(text, scene):
    d, n = scene
    _exit_ok(_cli(["show", "-d", d, "-s", str(n), "-g", text]), {0, 2})


@settings(FUZZ, max_examples=25 * N, deadline=20000)
@given(text=_goal_text())
def test_mutated_goal_texts_through_plan_exit_0_1_or_2(text):
    """The symbolic planner on the metric stand-in within a small budget: planned, no plan, or a bad goal."""
    _exit_ok(_cli(["plan", "--symbolic", "--fast-facts", "-d", "home", "-s", "1", "-g", text,
                   "--time-limit", "2", "--node-budget", "300"]), {0, 1, 2})


def test_an_unexpected_exception_is_one_line_exit_3_and_no_traceback(monkeypatch):
    """The catch-all every command shares (tamp/cli/app.py): a bug, never an input, gives exit 3."""
    import tamp.cli.render as render

    def boom(*_a, **_k):
        raise ZeroDivisionError("a planted bug")

    monkeypatch.delenv("TAMP_DEBUG", raising=False)
    monkeypatch.setattr(render, "print_state", boom)
    r = _cli(["show", "-d", "home", "-s", "1"])
    lines = r.stderr.strip().splitlines()
    assert r.exit_code == 3 and len(lines) == 1 and "Traceback" not in r.output
    assert lines[0] == "error: internal error: ZeroDivisionError: a planted bug (a bug; set TAMP_DEBUG=1 for the traceback)"
