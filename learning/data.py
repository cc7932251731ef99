"""The collected data set as ToolNet reads it: records, labels per (scene, goal), +W weights, splits.

Reading and labelling are `learning.dataset.records.load` and `learning.dataset.labels.pair_labels`
(docs/dataset_schema.md); this module adds what training needs on top: a digest of the records (a
checkpoint names the data it was trained on), labels restricted to the tools present in a state, the
fastest plans for +W, and the held-out-scene splits.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import random
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from learning.dataset import records
from learning.dataset.labels import ACCEPT_RATIO, NO_TOOL, PairLabels, pair_labels
from tamp.errors import TampError

Labels = PairLabels


@dataclass
class PlanData:
    """One domain's plan records and tool-table cells, where they came from and their digest."""

    domain: str
    plans: list[dict]
    cells: list[dict] = field(default_factory=list)
    digest: str = ""
    source: str = ""
    complete: bool = True      # the manifest's `complete` (False while `tamp collect` still runs)
    pairs: int = 0             # (scene, goal) pairs collected so far


def records_digest(plans: Iterable[dict], cells: Iterable[dict]) -> str:
    """The first 16 hex digits of the SHA-256 of the records (sorted by kind and id, canonical JSON):
    the same records give the same digest whether they are packed or still in the journal."""
    h = hashlib.sha256()
    for r in sorted([*plans, *cells], key=lambda r: (r["kind"], r["id"])):
        h.update(json.dumps(r, sort_keys=True, separators=(",", ":")).encode())
        h.update(b"\n")
    return h.hexdigest()[:16]


def domain_folder(folder: str | Path, domain: str) -> Path:
    """`folder` itself when it holds a data set (a manifest), else `folder/<domain>` (data/plans ->
    data/plans/home)."""
    folder = Path(folder)
    return folder if (folder / records.MANIFEST).exists() else folder / domain


def load_dataset(folder: str | Path, domain: str) -> PlanData:
    """The data set of `domain` under `folder` (data/plans or data/plans/<domain>), packed files and
    journal alike; a folder without a manifest or of another domain is a DataError naming it."""
    where = domain_folder(folder, domain)
    ds = records.load(where, domain)
    m = records.read_manifest(where) or {}
    return PlanData(domain, ds.plans, ds.cells, records_digest(ds.plans, ds.cells), str(where),
                    bool(m.get("complete", False)), len(ds.pairs))


def goal_key(rec: dict) -> str:
    """The goal id of a plan record (its `goal.key`)."""
    g = rec["goal"]
    return g["key"] if isinstance(g, dict) else str(g)


def restrict(lab: PairLabels, present: Iterable[str]) -> PairLabels:
    """The labels with tools absent from a state dropped ("no tool" always stays possible)."""
    keep = set(present) | {NO_TOOL}
    return dataclasses.replace(lab, fastest=lab.fastest & keep, acceptable=lab.acceptable & keep,
                               lenient=lab.lenient & keep)


def own_labels(scene: int, goal: str, plans: list[dict]) -> PairLabels:
    """Labels of a state that has no tool-table cells (a removal copy, a fixture): its own plans'
    tools, the fastest by execution time."""
    best = min(float(p["execution_time"]) for p in plans)
    sets = [(float(p["execution_time"]), frozenset(p["tools"] or [NO_TOOL])) for p in plans]
    fastest = frozenset().union(*(s for t, s in sets if t <= best + 1e-9))
    ok = frozenset().union(*(s for t, s in sets if t <= ACCEPT_RATIO * best + 1e-9))
    return PairLabels(scene, goal, best, fastest, ok, frozenset().union(*(s for _, s in sets)))


def labels_by_pair(ds: PlanData) -> dict[tuple[int, str], PairLabels]:
    """Labels per (scene, goal key) from the tool table (learning.dataset.labels.pair_labels)."""
    return pair_labels(ds.cells, ds.plans)


def fastest_ids(ds: PlanData) -> set[str]:
    """Ids of the plans that are the fastest of their (scene, removed, goal): +W's weight 1.0."""
    def key(p: dict) -> tuple:
        return int(p["scene"]), tuple(sorted(p.get("removed") or ())), goal_key(p)

    best: dict[tuple, float] = {}
    for p in ds.plans:
        best[key(p)] = min(best.get(key(p), float("inf")), float(p["execution_time"]))
    return {p["id"] for p in ds.plans if float(p["execution_time"]) <= best[key(p)] + 1e-9}


@dataclass(frozen=True)
class Split:
    """One fold: train on 9 scenes; the held-out scene's goals split between validation and test."""

    held_out: int
    val_goals: tuple[str, ...]
    test_goals: tuple[str, ...]

    def part(self, scene: int, goal: str) -> str:
        """'train', 'val' or 'test' for a (scene, goal)."""
        if scene != self.held_out:
            return "train"
        return "val" if goal in self.val_goals else "test"


def make_split(held_out: int, goals: Iterable[str], seed: int) -> Split:
    """The fold holding out `held_out`: its goals shuffled by `seed`, the first half validation."""
    gs = sorted(set(goals))
    if not gs:
        raise TampError(f"held-out scene {held_out} has no evaluation cases")
    random.Random(f"{seed}/{held_out}").shuffle(gs)
    half = len(gs) // 2
    return Split(held_out, tuple(sorted(gs[:half])), tuple(sorted(gs[half:])))


__all__ = ["NO_TOOL", "Labels", "PlanData", "records_digest", "domain_folder", "load_dataset", "goal_key",
           "restrict", "own_labels", "labels_by_pair", "fastest_ids", "Split", "make_split"]
