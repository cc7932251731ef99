"""A disk cache of lazily grounded operator sets, keyed by everything grounding reads.

Lazy grounding asks no geometric fact, so its result is a function of the state's facts,
the enumerable static tables and the schemas alone: the same scene grounds to the same
operators for every goal. Grounding a factory scene costs about 2.3 s of pure Python, writing
its operators about 0.4 s and loading them back about 0.3 s (0.5 MB compressed). The key is a digest of those inputs (and
GROUNDING_VERSION, for changes to the grounding code itself), so an edited scene or
schema grounds afresh; a missing, torn or unreadable file is only lost time.
"""

from __future__ import annotations

import gc
import hashlib
import os
import pickle
import tempfile
import zlib
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path

from tamp.actions.grounding import Fact, Operator, ground
from tamp.actions.schema import Schema
from tamp.actions.statics import StaticFacts

GROUNDING_VERSION = 1     # bump when ground() would give other operators from the same inputs


def cache_dir() -> Path:
    """$TOOLNET_CACHE, else ~/.cache/toolnet-tamp (the IK answers live there too)."""
    env = os.environ.get("TOOLNET_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "toolnet-tamp"


def grounding_key(facts: frozenset[Fact], schemas: Sequence[Schema], st: StaticFacts) -> str:
    """A digest of every input of lazy grounding."""
    h = hashlib.sha256()
    h.update(f"v{GROUNDING_VERSION}\n".encode())
    h.update(repr(sorted(facts)).encode())
    h.update(repr(sorted((p, sorted(ts)) for p, ts in st.table.items())).encode())
    h.update(repr(list(schemas)).encode())
    return h.hexdigest()[:32]


def _read(path: Path, schemas: Sequence[Schema]) -> tuple[list[Operator], set[Fact]] | None:
    try:
        raw = zlib.decompress(path.read_bytes())
    except (OSError, zlib.error):
        return None
    gc_was = gc.isenabled()
    gc.disable()     # unpickling ~20k small objects with the collector on costs 4x longer
    try:
        ops, reach = pickle.loads(raw)
    except Exception:  # noqa: BLE001 - any unreadable cache file is ground again, never trusted
        return None
    finally:
        if gc_was:
            gc.enable()
    if not isinstance(ops, list) or not all(isinstance(o, Operator) for o in ops):
        return None
    # each operator gets the caller's own schema object back (pickled by value, once each)
    own = {s.name: s for s in schemas}
    swap: dict[int, Schema] = {}
    for o in ops:
        sc = swap.get(id(o.schema))
        if sc is None:
            sc = own.get(o.schema.name)
            if sc != o.schema:
                return None
            swap[id(o.schema)] = sc
        object.__setattr__(o, "schema", sc)
    return ops, reach


def _write(path: Path, ops: list[Operator], reach: set[Fact]) -> None:
    gc_was = gc.isenabled()
    gc.disable()
    try:
        data = zlib.compress(pickle.dumps((ops, reach), protocol=pickle.HIGHEST_PROTOCOL), 1)
    finally:
        if gc_was:
            gc.enable()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)      # atomic: a reader sees the old file or the whole new one
    except OSError:
        return                     # a read-only or full cache only costs the next run time


def ground_lazily_cached(facts: frozenset[Fact], schemas: Sequence[Schema], st: StaticFacts,
                         directory: Path | None = None) -> tuple[list[Operator], set[Fact]]:
    """`ground(facts, schemas, st, None, lazy_geometry=True)`, read from the disk cache when it holds it.

    Only valid while `st` has answered no geometric fact (the lazy operators then carry every one
    of their geometric facts as pending); otherwise it grounds without the cache.
    """
    if st.geo:
        return ground(facts, schemas, st, None, True)
    path = (directory or cache_dir()) / "grounding" / f"{grounding_key(facts, schemas, st)}.pkl.z"
    # operators are frozen and compared by identity, so the pairs of one scene in a process
    # share them (reading them back cost ~0.3 s a pair); keyed by the schema objects they hold
    key = (str(path), tuple(id(s) for s in schemas))
    got = _MEMO.get(key)
    if got is None:
        got = _read(path, schemas) if path.exists() else None
        if got is None:
            got = ground(facts, schemas, st, None, True)
            _write(path, *got)
        _MEMO[key] = got
        while len(_MEMO) > MEMO_SCENES:
            _MEMO.popitem(last=False)
    _MEMO.move_to_end(key)
    return list(got[0]), set(got[1])


MEMO_SCENES = 2      # operator sets kept in memory (one scene's is ~20k objects)
_MEMO: OrderedDict = OrderedDict()


__all__ = ["GROUNDING_VERSION", "cache_dir", "ground_lazily_cached", "grounding_key"]
