"""Bounded process-wide caches: the only module-level mutable state the layers keep.

A cache that outlives one call (a scene's Drake world, its collision checkers, a catalogue's
approachable edges) is one of these, created by the module that owns it, with a docstring
saying what it holds and why its bound suffices. Bounded because a long job (collection, the
GenTest and clutter benchmarks) builds one scene variant after another: an unbounded cache
kept every variant's worlds alive for the whole run. An entry that falls out is rebuilt on its
next use, with the same content: eviction costs time, never changes an answer.
"""

from __future__ import annotations

import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, Generic, TypeVar

__all__ = ["BoundedCache", "IdentityCache"]

V = TypeVar("V")


class BoundedCache(Generic[V]):
    """A least-recently-used mapping of at most `maxsize` entries, safe across threads.

    `owner` names the module or object that owns it and `why` what it holds (shown by repr,
    read in tests and by a reader wondering where a world stays alive)."""

    def __init__(self, maxsize: int, owner: str, why: str = ""):
        if maxsize < 1:
            raise ValueError(f"a BoundedCache needs maxsize >= 1, got {maxsize}")
        self.maxsize, self.owner, self.why = int(maxsize), owner, why
        self._data: OrderedDict[Hashable, V] = OrderedDict()
        self._lock = threading.RLock()

    def get_or_make(self, key: Hashable, make: Callable[[], V]) -> V:
        """The entry under `key`, made by `make()` (under the lock: made once) if absent."""
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                return self._data[key]
            value = make()
            self._data[key] = value
            while len(self._data) > self.maxsize:
                self._data.popitem(last=False)
            return value

    def get(self, key: Hashable, default: Any = None) -> V | Any:
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                return self._data[key]
            return default

    def clear(self) -> None:
        with self._lock:
            self._data.clear()

    def __len__(self) -> int:
        return len(self._data)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._data

    def __repr__(self) -> str:
        return f"BoundedCache(owner={self.owner!r}, {len(self)}/{self.maxsize})"


class IdentityCache(Generic[V]):
    """A BoundedCache keyed by an object's identity and a key: for objects that are not
    hashable (a dataclass Catalogue). Each entry keeps a weak reference to its object and
    counts only while that same object is alive, so a new object that reuses a freed one's
    id() never reads the old one's entry (the fault of a plain dict keyed by id())."""

    def __init__(self, maxsize: int, owner: str, why: str = ""):
        self._cache: BoundedCache[tuple[weakref.ref, V]] = BoundedCache(maxsize, owner, why)

    def get_or_make(self, obj: object, key: Hashable, make: Callable[[], V]) -> V:
        k = (id(obj), key)
        hit = self._cache.get(k)
        if hit is not None and hit[0]() is obj:
            return hit[1]
        value = make()
        with self._cache._lock:
            self._cache._data[k] = (weakref.ref(obj), value)
            self._cache._data.move_to_end(k)
            while len(self._cache._data) > self._cache.maxsize:
                self._cache._data.popitem(last=False)
        return value

    def __len__(self) -> int:
        return len(self._cache)

    def __repr__(self) -> str:
        return f"IdentityCache(owner={self._cache.owner!r}, {len(self)}/{self._cache.maxsize})"
