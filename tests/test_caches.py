"""The process-wide caches are bounded and owned (tamp.caches)."""

from __future__ import annotations

import gc

import pytest

from tamp.caches import BoundedCache, IdentityCache


def test_bounded_cache_evicts_the_least_recently_used():
    c = BoundedCache(2, "test")
    made = []
    make = lambda k: (lambda: made.append(k) or k * 10)  # noqa: E731
    assert c.get_or_make(1, make(1)) == 10
    assert c.get_or_make(2, make(2)) == 20
    assert c.get_or_make(1, make(1)) == 10        # a hit: 1 is now the most recent
    c.get_or_make(3, make(3))                    # evicts 2
    assert len(c) == 2 and 2 not in c and 1 in c
    assert made == [1, 2, 3]
    assert "owner='test'" in repr(c)
    with pytest.raises(ValueError):
        BoundedCache(0, "test")


class _Thing:
    pass


def test_identity_cache_never_answers_for_a_new_object_at_a_freed_id():
    c = IdentityCache(8, "test")
    a = _Thing()
    assert c.get_or_make(a, "k", lambda: "a") == "a"
    assert c.get_or_make(a, "k", lambda: "other") == "a"
    ids = {id(a)}
    del a
    gc.collect()
    for _ in range(50):                          # some new object soon reuses the freed id
        b = _Thing()
        value = c.get_or_make(b, "k", lambda: "b")
        assert value == "b"
        if id(b) in ids:
            break
        del b


def test_the_module_caches_are_bounded():
    pytest.importorskip("pydrake")
    import drake_scenes.collision as col
    import drake_scenes.world as w
    import planners.refine.worlds as rw
    import tamp.geometry_oracle as go
    for cache in (w._WORLDS, col._FAST_WORLDS, col._VALIDATION, rw._FAST, rw._VAL):
        assert isinstance(cache, BoundedCache) and cache.owner and cache.maxsize <= 64
    for cache in (go._LAYOUT, go._EDGES):
        assert isinstance(cache, IdentityCache)
