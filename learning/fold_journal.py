"""The journal of a cross-validation or ablation run: each trained fold's result appended as soon as
it is done, so that an interrupted `tamp eval --ablation` resumes where it stopped.

A fold is reused only when everything that decides its training is the same: the domain, the
variant, the held-out scene, the training settings, the data set's digest, the model code's
version, torch's thread count and, for the MiniLM variants, the phrase vectors' version. Anything
else trains the fold again (the old line stays; the newest matching line wins). The fold's
predictions for every GenTest case of its held-out scene, labelled or not, are kept, so a fold
read back scores them against the labels as they are now; a labelled case the fold never
predicted (journalled before folds predicted every case, or added to the folder since) is counted
as not scored (`after_fold`) rather than training the fold again.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

from learning.checkpoint import CODE_VERSION
from learning.gentest_score import LoadedCase, scored

FILE = "folds.jsonl"
FORMAT = "toolnet-folds-2"    # 2: GenTest predictions kept per case, not a digest of the labels in the key


def _id(key: dict) -> str:
    """A key as the journal indexes it (the same whatever the order of its fields)."""
    return json.dumps(key, sort_keys=True)


class FoldJournal:
    """`<folder>/folds.jsonl`: finished folds, keyed by what decides them. With `checkpoints` (the
    `--fold-checkpoints` folder), a fold is reused only if its checkpoint is there too."""

    def __init__(self, folder: str | Path, checkpoints: str | Path | None = None):
        from tamp.files import read_records

        self.path = Path(folder) / FILE
        self.checkpoints = Path(checkpoints) if checkpoints is not None else None
        self._done = {_id(r["key"]): r for r in read_records(self.path) if r.get("format") == FORMAT and "key" in r}
        self.reused = 0

    @staticmethod
    def key(domain: str, variant: str, held_out: int, tc, data_digest: str) -> dict:
        """What decides a fold, torch's thread count included: a fold is reproduced exactly only at
        the thread count it trained at (the order of the sums differs). A fold trained at one thread,
        the default, keeps the key it had before threads were keyed, so older journals stay valid.
        A MiniLM variant's key names the phrase vectors' version (learning.phrase_cache.VERSION): its
        folds of before version 2 trained on vectors that depended on how they were batched."""
        import torch

        from learning import phrase_cache
        from learning.models import variant as variant_of

        key = {"domain": domain, "variant": variant, "held_out": int(held_out), "train": tc.to_dict(),
               "data": data_digest, "code": CODE_VERSION}
        if torch.get_num_threads() != 1:
            key["threads"] = torch.get_num_threads()
        if variant_of(variant).embedding == "minilm":
            key["vectors"] = phrase_cache.VERSION
        return key

    def get(self, key: dict, cases: list[LoadedCase]):
        """(FoldResult, GenTestScores | None) of a finished fold with this key, or None; `cases`:
        the GenTest cases of its held-out scene, the labelled ones scored by its kept predictions."""
        from learning.evaluate import FoldResult

        rec = self._done.get(_id(key))
        if rec is None:
            return None
        if self.checkpoints is not None:
            from learning.gentest_score import fold_checkpoint_path

            if not fold_checkpoint_path(self.checkpoints, key["domain"], key["variant"], key["held_out"]).exists():
                return None
        self.reused += 1
        said = rec.get("predictions") or {}
        scores = scored(said, cases) if cases else None
        return FoldResult(**rec["fold"]), scores

    def put(self, key: dict, fold, predictions: dict[str, str] | None) -> None:
        """Append a finished fold and its GenTest predictions (case id -> tool: every case of its
        held-out scene, labelled or not) fsynced before this returns."""
        from tamp.files import append_record

        rec = {"format": FORMAT, "key": key, "fold": asdict(fold), "predictions": dict(predictions or {})}
        append_record(self.path, rec)
        self._done[_id(key)] = rec


__all__ = ["FILE", "FORMAT", "FoldJournal"]
