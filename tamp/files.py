"""Writing files so that a reader never sees half of one: a temporary file beside the target,
flushed and fsynced, then renamed over it; and append-only JSON-lines journals that long jobs resume
from (a torn last line, left by an interrupted write, is dropped)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path


def atomic_write(path: str | Path, data: bytes | str) -> Path:
    """Write `data` to `path` atomically (its folder created); the file gets the permissions any
    new file gets here (mkstemp would leave it 0600)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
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
    return path


def read_records(path: str | Path) -> list[dict]:
    """The JSON records of the journal at `path` (none when it does not exist). A last line that is
    not JSON (a write cut short) is dropped and the file rewritten without it; any other bad line is
    a TampError naming the file and the line."""
    from tamp.errors import TampError

    path = Path(path)
    if not path.exists():
        return []
    lines = path.read_text().splitlines()
    good: list[str] = []
    out: list[dict] = []
    torn = False
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            if i == len(lines) - 1:
                torn = True
                continue
            raise TampError(f"{path}: line {i + 1} is not JSON; the journal is damaged (move it away to "
                             "start over)") from None
        good.append(line)
    if torn:
        atomic_write(path, "".join(x + "\n" for x in good))
    return out


def append_record(path: str | Path, record: dict) -> None:
    """Append `record` to the journal at `path` as one JSON line, flushed and fsynced, so that an
    interruption loses at most the record being written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as f:
        f.write(json.dumps(record, sort_keys=True) + "\n")
        f.flush()
        os.fsync(f.fileno())


__all__ = ["atomic_write", "read_records", "append_record"]
