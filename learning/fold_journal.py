"""The journal of a cross-validation or ablation run: each trained fold's result appended as soon as
it is done, so that an interrupted `tamp eval --ablation` resumes where it stopped.

A fold is reused only when everything that decides its result is the same: the domain, the variant,
the held-out scene, the training settings, the data set's digest, the model code's version and the
labels of the GenTest cases it scores. Anything else trains the fold again (the old line stays; the
newest matching line wins).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path

from learning.checkpoint import CODE_VERSION
from learning.gentest_score import CaseScore, GenTestScores, LoadedCase

FILE = "folds.jsonl"
FORMAT = "toolnet-folds-1"


def cases_digest(cases: list[LoadedCase]) -> str:
    """A digest of the GenTest cases a fold scores: their ids and labels (empty list: '-')."""
    if not cases:
        return "-"
    rows = sorted([c.case.id, sorted(c.labels.acceptable), sorted(c.labels.fastest), sorted(c.labels.lenient)]
                  for c in cases)
    return hashlib.sha256(json.dumps(rows).encode()).hexdigest()[:16]


class FoldJournal:
    """`<folder>/folds.jsonl`: finished folds, keyed by what decides them. With `checkpoints` (the
    `--fold-checkpoints` folder), a fold is reused only if its checkpoint is there too."""

    def __init__(self, folder: str | Path, checkpoints: str | Path | None = None):
        from tamp.files import read_records

        self.path = Path(folder) / FILE
        self.checkpoints = Path(checkpoints) if checkpoints is not None else None
        try:
            records = read_records(self.path)
        except ValueError as e:
            from tamp.errors import TampError

            raise TampError(str(e)) from None
        self._done = {json.dumps(r["key"], sort_keys=True): r for r in records
                      if r.get("format") == FORMAT and "key" in r}
        self.reused = 0

    @staticmethod
    def key(domain: str, variant: str, held_out: int, tc, data_digest: str, cases: list[LoadedCase]) -> dict:
        return {"domain": domain, "variant": variant, "held_out": int(held_out), "train": tc.to_dict(),
                "data": data_digest, "code": CODE_VERSION, "gentest": cases_digest(cases)}

    def get(self, key: dict):
        """(FoldResult, GenTestScores | None) of a finished fold with this key, or None."""
        from learning.evaluate import FoldResult

        rec = self._done.get(json.dumps(key, sort_keys=True))
        if rec is None:
            return None
        if self.checkpoints is not None:
            from learning.gentest_score import fold_checkpoint_path

            if not fold_checkpoint_path(self.checkpoints, key["domain"], key["variant"], key["held_out"]).exists():
                return None
        self.reused += 1
        rows = rec.get("gentest_rows")
        scores = None if rows is None else GenTestScores(rows=[
            CaseScore(**{**r, **{k: tuple(r[k]) for k in ("acceptable", "fastest", "lenient")}}) for r in rows])
        return FoldResult(**rec["fold"]), scores

    def put(self, key: dict, fold, scores: GenTestScores | None) -> None:
        """Append a finished fold (fsynced before this returns)."""
        from tamp.files import append_record

        rec = {"format": FORMAT, "key": key, "fold": asdict(fold),
               "gentest_rows": None if scores is None else [asdict(r) for r in scores.rows]}
        append_record(self.path, rec)
        self._done[json.dumps(key, sort_keys=True)] = rec


__all__ = ["FILE", "FORMAT", "FoldJournal", "cases_digest"]
