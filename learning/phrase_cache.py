"""A disk cache of MiniLM phrase vectors, so that a scene file's new object names and new goal texts
cost the sentence model's load (seconds) once per machine, not once per `tamp predict` or `tamp plan`.

One JSON file per model version under the project's cache folder ($TOOLNET_CACHE, else
~/.cache/toolnet-tamp; the IK answers and groundings live there too): phrase -> vector. A vector is
MiniLM's own output for that phrase encoded on its own (learning.embeddings._encode_each), stored
exactly (float32 through JSON's doubles), so a hit gives what encoding would. A missing, torn or
foreign file is only lost time: it is read as empty and replaced on the next write, which merges
with what is on disk and replaces the file atomically.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

FORMAT = "toolnet-phrase-vectors"
VERSION = 2    # 2: each vector encoded on its own (version 1's depended on the phrases batched with it)


def cache_file(model: str, dim: int) -> Path:
    """Where the vectors of `model` (a name with its package version) are kept."""
    from tamp.actions.ground_cache import cache_dir

    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in model)
    return cache_dir() / "embeddings" / f"{safe}-{dim}d-v{VERSION}.json"


def read(path: Path, dim: int) -> dict[str, np.ndarray]:
    """The phrase vectors in `path`; {} for a missing or unreadable file, and entries of another
    shape or with non-finite values left out."""
    try:
        raw = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(raw, dict) or raw.get("format") != FORMAT or not isinstance(raw.get("vectors"), dict):
        return {}
    out: dict[str, np.ndarray] = {}
    for phrase, vec in raw["vectors"].items():
        try:
            v = np.asarray(vec, dtype=np.float32)
        except (TypeError, ValueError):
            continue
        if v.shape == (dim,) and np.isfinite(v).all():
            out[phrase] = v
    return out


def write(path: Path, dim: int, new: dict[str, np.ndarray]) -> None:
    """Add `new` to the file (merged with what another process may have written meanwhile),
    atomically; a write that fails (read-only home, full disk) is skipped."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    except OSError:
        return
    merged = read(path, dim) | {p: np.asarray(v, dtype=np.float32) for p, v in new.items()}
    body = {"format": FORMAT, "version": VERSION, "dim": dim,
            "vectors": {p: [float(x) for x in v] for p, v in sorted(merged.items())}}
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(body, f)
        os.replace(tmp, path)
    except OSError:
        Path(tmp).unlink(missing_ok=True)


__all__ = ["FORMAT", "VERSION", "cache_file", "read", "write"]
