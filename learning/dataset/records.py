"""The collected data set's files (docs/dataset_schema.md): manifest, journal, packed JSON Lines.

A run appends each finished pair's records to `journal.jsonl` in one write, closed by a `pair`
line (an augmentation attempt's by its `attempt` line), flushed and fsynced; a torn or unclosed tail is dropped on reading, so an interrupted run
resumes with whole pairs only. `pack` writes `plans.jsonl.gz` and `table.jsonl.gz` atomically.
"""

from __future__ import annotations

import gzip
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator

from tamp.errors import TampError
from tamp.files import atomic_write

FORMAT = "toolnet-tamp-dataset"
SCHEMA = 1
CODE_VERSION = "collect-2"
MANIFEST, JOURNAL, PLANS, TABLE = "manifest.json", "journal.jsonl", "plans.jsonl.gz", "table.jsonl.gz"
KINDS = ("plan", "cell", "pair", "attempt")
CLOSERS = ("pair", "attempt")     # the record that closes a unit of the journal (a pair, an augmentation attempt)


class DataError(TampError):
    """A data folder or file that cannot be used (wrong domain or schema, corrupt line)."""


def pair_id(domain: str, scene: int, goal: str) -> str:
    return f"{domain}/{scene}/{goal}"


def read_manifest(folder: Path) -> dict[str, Any] | None:
    """The folder's manifest (None if there is none); a foreign or newer one is an error."""
    p = Path(folder) / MANIFEST
    if not p.exists():
        return None
    try:
        m = json.loads(p.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise DataError(f"{p}: not a readable manifest ({e})") from None
    if not isinstance(m, dict) or m.get("format") != FORMAT:
        raise DataError(f"{p}: not a toolnet-tamp data set (expected \"format\": \"{FORMAT}\")")
    if m.get("schema") != SCHEMA:
        raise DataError(f"{p}: data-set schema {m.get('schema')!r}; this build reads schema {SCHEMA} "
                        "(collect into another folder, or regenerate it with `tamp collect`)")
    return m


def check_folder(folder: Path, domain: str) -> dict[str, Any] | None:
    """Refuse a folder that holds another domain's data or another schema; its manifest or None."""
    m = read_manifest(folder)
    if m is not None and m.get("domain") != domain:
        raise DataError(f"{folder} holds {m.get('domain')!r} data, not {domain!r}; give another --out folder")
    return m


def write_manifest(folder: Path, domain: str, **extra: Any) -> None:
    m = {"format": FORMAT, "schema": SCHEMA, "domain": domain, "code_version": CODE_VERSION, **extra}
    atomic_write(Path(folder) / MANIFEST, (json.dumps(m, indent=1, sort_keys=True) + "\n").encode())


def _parse(lines: Iterable[str], where: str, strict: bool) -> Iterator[dict[str, Any] | None]:
    for k, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            if strict:
                raise DataError(f"{where}: line {k} is not valid JSON (a corrupt data file; "
                                "regenerate it with `tamp collect`)") from None
            # a torn line (a killed run): the unit it belongs to is redone; a resumed run's
            # units follow it on fresh lines
            yield None
            continue
        if not isinstance(r, dict) or r.get("kind") not in KINDS or r.get("schema") != SCHEMA:
            raise DataError(f"{where}: line {k} is not a schema-{SCHEMA} record (kind one of {', '.join(KINDS)})")
        yield r


def read_journal(folder: Path) -> list[dict[str, Any]]:
    """The journal's records of whole units (each closed by its `pair` or `attempt` line), in order."""
    p = Path(folder) / JOURNAL
    if not p.exists():
        return []
    with open(p, encoding="utf-8", errors="replace") as f:
        pending: list[dict[str, Any]] = []
        out: list[dict[str, Any]] = []
        for r in _parse(f, str(p), strict=False):
            if r is None:            # a torn line ends the unit it was in: drop what came of it
                pending = []
                continue
            pending.append(r)
            if r["kind"] in CLOSERS:
                # the closer counts its unit's lines: lines left over from a unit whose write was
                # cut at a line's end (no torn line to mark it) are not taken in with the next one
                n = r.get("lines", len(pending))
                out += pending[-n:]
                pending = []
    return out


def append_pair(folder: Path, records: list[dict[str, Any]]) -> None:
    """Append one unit's records (its `pair` or `attempt` line last) in one write, flushed and fsynced."""
    if not records or records[-1].get("kind") not in CLOSERS:
        raise ValueError("a unit's records end with its 'pair' or 'attempt' line")
    records = records[:-1] + [dict(records[-1], lines=len(records))]
    p = Path(folder) / JOURNAL
    p.parent.mkdir(parents=True, exist_ok=True)
    text = "".join(json.dumps(r, sort_keys=True) + "\n" for r in records)
    # a torn tail (a killed run) ends without a newline: start on a fresh line
    fresh = p.exists() and p.stat().st_size > 0 and not p.read_bytes()[-1:] == b"\n"
    with open(p, "a", encoding="utf-8") as f:
        f.write(("\n" if fresh else "") + text)
        f.flush()
        os.fsync(f.fileno())


def read_packed(path: Path) -> list[dict[str, Any]]:
    """Records of a packed .jsonl.gz file (every line must parse)."""
    path = Path(path)
    try:
        with gzip.open(path, "rt", encoding="utf-8") as f:
            return list(_parse(f, str(path), strict=True))
    except (OSError, EOFError, UnicodeDecodeError) as e:
        raise DataError(f"{path}: cannot read ({e}); a corrupt data file: regenerate it with `tamp collect`") from None


@dataclass
class DataSet:
    """One domain's records: plans, tool-table cells and the pairs done."""

    folder: Path
    domain: str
    plans: list[dict[str, Any]] = field(default_factory=list)
    cells: list[dict[str, Any]] = field(default_factory=list)
    pairs: list[dict[str, Any]] = field(default_factory=list)
    attempts: list[dict[str, Any]] = field(default_factory=list)   # augmentation: replays tried, removals made

    @property
    def done(self) -> set[str]:
        return {r["id"] for r in self.pairs}

    @property
    def attempted(self) -> set[str]:
        return {r["id"] for r in self.attempts}


def load(folder: str | Path, domain: str | None = None) -> DataSet:
    """A domain's data set: the packed files, then any journal records of pairs not packed yet."""
    folder = Path(folder)
    m = read_manifest(folder)
    if m is None:
        raise DataError(f"{folder}: no data set here (no {MANIFEST}); collect one with `tamp collect --out {folder}`")
    if domain is not None and m.get("domain") != domain:
        raise DataError(f"{folder} holds {m.get('domain')!r} data, not {domain!r}")
    ds = DataSet(folder, m["domain"])
    recs: list[dict[str, Any]] = []
    for name in (PLANS, TABLE):
        if (folder / name).exists():
            recs += read_packed(folder / name)
    recs += read_journal(folder)
    seen: set[tuple[str, str]] = set()
    for r in recs:
        key = (r["kind"], r["id"])
        if key in seen:
            continue
        seen.add(key)
        {"plan": ds.plans, "cell": ds.cells, "pair": ds.pairs, "attempt": ds.attempts}[r["kind"]].append(r)
    return ds


def portable_path(path: str | None) -> str | None:
    """A shipped scene's path relative to the project (tamp/data/...), so the committed data set does
    not name the folder it was collected in; any other path as it is."""
    if not path:
        return path
    k = path.replace("\\", "/").rfind("/tamp/data/")
    return path[k + 1:] if k >= 0 else path


def pack(folder: str | Path) -> DataSet:
    """Write the data set's plans and cells (pair and attempt lines go with the cells) as sorted
    .jsonl.gz files, atomically, and drop the journal."""
    folder = Path(folder)
    ds = load(folder)

    for p in ds.plans:
        p["scene_file"] = portable_path(p.get("scene_file"))

    def gz(rows: list[dict[str, Any]]) -> bytes:
        text = "".join(json.dumps(r, sort_keys=True) + "\n" for r in sorted(rows, key=lambda r: (r["kind"], r["id"])))
        return gzip.compress(text.encode(), mtime=0)

    atomic_write(folder / PLANS, gz(ds.plans))
    atomic_write(folder / TABLE, gz(ds.cells + ds.pairs + ds.attempts))
    j = folder / JOURNAL
    if j.exists():
        j.unlink()
    return ds


__all__ = ["FORMAT", "SCHEMA", "CODE_VERSION", "DataError", "DataSet", "pair_id", "load", "pack",
           "append_pair", "portable_path", "read_journal", "read_packed", "read_manifest", "check_folder", "write_manifest"]
