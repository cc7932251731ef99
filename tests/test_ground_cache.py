"""The disk cache of lazily grounded operators: same operators as grounding afresh, keyed by its inputs."""

from __future__ import annotations

from tamp.actions import SCHEMAS, ActionModel
from tamp.actions import ground_cache
from tamp.actions.ground_cache import grounding_key
from tamp.actions.statics import StaticFacts
from tamp.geometry_oracle import MetricFactTable
from tamp.scenes import initial_state, load_scene


def _ops(model: ActionModel) -> list[tuple]:
    return [(o.name, o.args, o.pre, o.neg, o.neg_patterns, o.add, o.delete, o.del_patterns, o.cost, o.geo)
            for o in model.operators]


def _model(state, cache: bool) -> ActionModel:
    return ActionModel(state, MetricFactTable(state.catalogue), lazy_geometry=True, cache_grounding=cache)


def test_cached_grounding_gives_the_fresh_operators(tmp_path, monkeypatch):
    monkeypatch.setenv("TOOLNET_CACHE", str(tmp_path))
    st = initial_state(load_scene("home", 1))
    fresh = _model(st, cache=False)
    first = _model(st, cache=True)             # grounds and writes the file
    files = list((tmp_path / "grounding").iterdir())
    assert len(files) == 1
    ground_cache._MEMO.clear()                  # (else this process's copy answers)
    again = _model(st, cache=True)             # reads it back
    assert _ops(fresh) == _ops(first) == _ops(again)
    assert again.reachable == fresh.reachable
    lib = {s.name: s for s in SCHEMAS}
    assert all(o.schema is lib[o.name] for o in again.operators)


def test_a_corrupt_cache_file_is_ground_again(tmp_path, monkeypatch):
    monkeypatch.setenv("TOOLNET_CACHE", str(tmp_path))
    st = initial_state(load_scene("home", 1))
    fresh = _model(st, cache=False)
    _model(st, cache=True)
    (f,) = (tmp_path / "grounding").iterdir()
    f.write_bytes(f.read_bytes()[:100])       # a torn write
    ground_cache._MEMO.clear()
    assert _ops(_model(st, cache=True)) == _ops(fresh)


def test_the_key_changes_with_the_scene():
    a = initial_state(load_scene("home", 1))
    b = initial_state(load_scene("home", 2))
    ka = grounding_key(a.facts, SCHEMAS, StaticFacts(a, MetricFactTable(a.catalogue)))
    kb = grounding_key(b.facts, SCHEMAS, StaticFacts(b, MetricFactTable(b.catalogue)))
    assert ka != kb
    assert ka == grounding_key(a.facts, SCHEMAS, StaticFacts(a, MetricFactTable(a.catalogue)))
    assert ka != grounding_key(a.facts, SCHEMAS[:-1], StaticFacts(a, MetricFactTable(a.catalogue)))


def test_a_scenes_second_model_in_a_process_shares_the_operators_not_the_lists(tmp_path, monkeypatch):
    monkeypatch.setenv("TOOLNET_CACHE", str(tmp_path))
    st = initial_state(load_scene("home", 1))
    first = _model(st, cache=True)
    (f,) = (tmp_path / "grounding").iterdir()
    f.unlink()                                 # the second model reads neither the disk nor grounds
    second = _model(st, cache=True)
    assert not list((tmp_path / "grounding").iterdir())
    assert [id(o) for o in first.operators] == [id(o) for o in second.operators]
    assert first.operators is not second.operators and first.reachable is not second.reachable
