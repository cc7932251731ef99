"""learning.gentest: GenTest I-V as real scene files that load, with goals that still hold meaning."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from learning.gentest import TYPES, generate, label_jobs, read_cases
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene_file


@pytest.mark.parametrize("domain", ["home", "factory"])
def test_each_type_gives_valid_scene_files(domain, tmp_path):
    cases, _ = generate(domain, tmp_path, per_type=2, scenes=[1])
    assert {c.type for c in cases} == set(TYPES)
    assert read_cases(tmp_path) == cases and len({c.number for c in cases}) == len(cases)
    for c in cases:
        sc = load_scene_file(tmp_path / c.file)
        st = initial_state(sc)
        goal = goal_from_key(domain, c.goal, st)
        assert sc.number == c.number and c.base_scene == 1
        if c.type in ("III", "IV", "V"):
            added = [n for n in sc.poses if n not in _shipped(domain)]
            assert len(added) == 1, c
            if c.type == "V":
                assert added[0] in goal.objects
            else:
                assert sc.catalogue[added[0]].tool
        if c.type == "II":
            gone = c.change.split()[0]
            assert gone not in sc.poses and gone not in goal.objects
    jobs = label_jobs(tmp_path, cases)
    assert sorted(j.id for j in jobs) == sorted(f"{domain}/{c.number}/{c.goal}" for c in cases)
    # the types are labelled in turn, so a labelling stopped early has cases of every type
    first = {c.type for c in cases}
    by_id = {f"{domain}/{c.number}/{c.goal}": c.type for c in cases}
    assert {by_id[j.id] for j in jobs[:len(first)]} == first


def _shipped(domain):
    from tamp.catalogue import load_catalogue

    return load_catalogue(domain).objects


def test_the_same_seed_gives_the_same_cases(tmp_path):
    a, _ = generate("home", tmp_path / "a", per_type=1, scenes=[2])
    b, _ = generate("home", tmp_path / "b", per_type=1, scenes=[2])
    assert a == b
    assert (tmp_path / "a" / a[0].file).read_text() == (tmp_path / "b" / b[0].file).read_text()


def test_more_cases_extend_a_folder_and_keep_the_cases_there(tmp_path):
    """Asking for more cases per type keeps every case the folder holds (its number, file and so
    its labels) and adds new ones after them, none a repeat of one there."""
    first, _ = generate("home", tmp_path, per_type=1, scenes=[2, 3])
    files = {c.file: (tmp_path / c.file).read_text() for c in first}
    more, _ = generate("home", tmp_path, per_type=3, scenes=[2, 3])
    assert more[:len(first)] == first
    assert all((tmp_path / f).read_text() == text for f, text in files.items())
    added = more[len(first):]
    assert added and min(c.number for c in added) > max(c.number for c in first)
    keys = [(c.type, c.base_scene, c.change, c.goal) for c in more]
    assert len(set(keys)) == len(keys)
    assert all(sum(c.type == t for c in more) <= 3 for t in TYPES)
    assert read_cases(tmp_path) == more
    # asking for fewer drops nothing
    assert generate("home", tmp_path, per_type=1, scenes=[2, 3])[0] == more


def test_the_cli_generates_and_a_missing_folder_is_an_error(tmp_path):
    from tamp.cli.main import app

    r = CliRunner().invoke(app, ["gentest", "-d", "home", "--out", str(tmp_path / "g"), "--per-type", "1"])
    assert r.exit_code == 0, r.output
    assert "type I 1, type II 1, type III 1, type IV 1, type V 1" in " ".join(r.stdout.split())
    assert len(read_cases(tmp_path / "g")) == 5
    r = CliRunner().invoke(app, ["gentest", "-d", "home", "--out", str(tmp_path / "none"), "--label"])
    assert r.exit_code == 2 and "cases.jsonl not found" in r.stderr
