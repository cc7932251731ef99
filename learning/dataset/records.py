"""The collected data set's files (docs/dataset_schema.md): manifest, journal, packed JSON Lines.

A run appends each finished pair's records to `journal.jsonl` in one write, closed by a `pair`
line, flushed and fsynced; a torn or unclosed tail is dropped on reading, so an interrupted run
resumes with whole pairs only. `pack` writes `plans.jsonl.gz` and `table.jsonl.gz` atomically.
"""

from __future__ import annotations

import gzip
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator

from tamp.errors import TampError

FORMAT = "toolnet-tamp-dataset"
SCHEMA = 1
CODE_VERSION = "collect-1"
MANIFEST, JOURNAL, PLANS, TABLE = "manifest.json", "journal.jsonl", "plans.jsonl.gz", "table.jsonl.gz"
KINDS = ("plan", "cell", "pair")


class DataError(TampError):
    """A data folder or file that cannot be used (wrong domain or schema, corrupt line)."""


def pair_id(domain: str, scene: int, goal: str) -> str:
    return f"{domain}/{scene}/{goal}"


def _atomic_write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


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
    _atomic_write(Path(folder) / MANIFEST, (json.dumps(m, indent=1, sort_keys=True) + "\n").encode())


def _parse(lines: Iterable[str], where: str, strict: bool) -> Iterator[dict[str, Any]]:
    for k, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            if strict:
                raise DataError(f"{where}: line {k} is not valid JSON (a corrupt data file; "
                                "regenerate it with `tamp collect`)") from None
            return                      # a torn journal tail: the pair it belongs to is redone
        if not isinstance(r, dict) or r.get("kind") not in KINDS or r.get("schema") != SCHEMA:
            raise DataError(f"{where}: line {k} is not a schema-{SCHEMA} record (kind one of {', '.join(KINDS)})")
        yield r


def read_journal(folder: Path) -> list[dict[str, Any]]:
    """The journal's records of whole pairs (each closed by its `pair` line), in order."""
    p = Path(folder) / JOURNAL
    if not p.exists():
        return []
    with open(p, encoding="utf-8", errors="replace") as f:
        pending: list[dict[str, Any]] = []
        out: list[dict[str, Any]] = []
        for r in _parse(f, str(p), strict=False):
            pending.append(r)
            if r["kind"] == "pair":
                out += pending
                pending = []
    return out


def append_pair(folder: Path, records: list[dict[str, Any]]) -> None:
    """Append one pair's records (its `pair` line last) in one write, flushed and fsynced."""
    if not records or records[-1].get("kind") != "pair":
        raise ValueError("a pair's records end with its 'pair' line")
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

    @property
    def done(self) -> set[str]:
        return {r["id"] for r in self.pairs}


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
        {"plan": ds.plans, "cell": ds.cells, "pair": ds.pairs}[r["kind"]].append(r)
    return ds


def pack(folder: str | Path) -> DataSet:
    """Write the data set's plans and cells (pair lines go with the cells) as sorted .jsonl.gz files,
    atomically, and drop the journal."""
    folder = Path(folder)
    ds = load(folder)

    def gz(rows: list[dict[str, Any]]) -> bytes:
        text = "".join(json.dumps(r, sort_keys=True) + "\n" for r in sorted(rows, key=lambda r: (r["kind"], r["id"])))
        return gzip.compress(text.encode(), mtime=0)

    _atomic_write(folder / PLANS, gz(ds.plans))
    _atomic_write(folder / TABLE, gz(ds.cells + ds.pairs))
    j = folder / JOURNAL
    if j.exists():
        j.unlink()
    return ds


__all__ = ["FORMAT", "SCHEMA", "CODE_VERSION", "DataError", "DataSet", "pair_id", "load", "pack",
           "append_pair", "read_journal", "read_packed", "read_manifest", "check_folder", "write_manifest"]
