"""`tamp data diff`: how two collections of one domain's tool table differ, pair by pair.

After a planner change the tool table is collected again; this says which labels moved (the
fastest tool set, the acceptable ones), which cells started or stopped planning, and how much
faster or slower the best plans got, over the pairs both collections hold (the newer one may be
unfinished).
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from typing import Any

from learning.dataset import records
from learning.dataset.labels import NO_TOOL, PairLabels, pair_labels


@dataclass(frozen=True)
class CellChange:
    """A tool-table cell planned in one collection and failed in the other."""

    cell: str
    old: str      # "planned" or the failure kind
    new: str


@dataclass(frozen=True)
class PairDiff:
    """One (scene, goal) in both collections: its labels there and the cells that changed status."""

    scene: int
    goal: str
    old: PairLabels | None      # None: no cell of the pair planned
    new: PairLabels | None
    cells: tuple[CellChange, ...] = ()

    def labels(self, which: str) -> tuple[frozenset[str], frozenset[str]]:
        """The old and the new label set `which` ('fastest' or 'acceptable'; empty: no plan)."""
        return tuple(frozenset() if lab is None else getattr(lab, which) for lab in (self.old, self.new))

    @property
    def fastest_changed(self) -> bool:
        old, new = self.labels("fastest")
        return old != new

    @property
    def acceptable_changed(self) -> bool:
        old, new = self.labels("acceptable")
        return old != new

    @property
    def time_ratio(self) -> float | None:
        """The best plan's execution time, new over old (None unless both planned)."""
        if self.old is None or self.new is None or self.old.best_time <= 0:
            return None
        return self.new.best_time / self.old.best_time

    @property
    def changed(self) -> bool:
        return self.fastest_changed or self.acceptable_changed or bool(self.cells)


@dataclass
class TableDiff:
    """The pairs both collections hold, and how many each holds alone."""

    domain: str
    pairs: list[PairDiff] = field(default_factory=list)
    only_old: int = 0
    only_new: int = 0
    # per tool ("none" for the no-tool cell): (planned, failed) cells in the old and in the new
    # collection, over the pairs compared (a cell of two tools counts for each)
    tools: dict[str, tuple[int, int, int, int]] = field(default_factory=dict)

    def counts(self) -> dict[str, Any]:
        ratios = [p.time_ratio for p in self.pairs if p.time_ratio is not None]
        return {
            "domain": self.domain,
            "pairs_compared": len(self.pairs),
            "only_old": self.only_old,
            "only_new": self.only_new,
            "fastest_changed": sum(p.fastest_changed for p in self.pairs),
            "acceptable_changed": sum(p.acceptable_changed for p in self.pairs),
            "cells_planned_to_failed": sum(c.old == "planned" for p in self.pairs for c in p.cells),
            "cells_failed_to_planned": sum(c.new == "planned" for p in self.pairs for c in p.cells),
            "best_time_ratio_median": round(statistics.median(ratios), 4) if ratios else None,
        }

    def to_json(self) -> dict[str, Any]:
        return {"counts": self.counts(), "pairs": [_pair_json(p) for p in self.pairs if p.changed],
                "tools": {t: dict(zip(("old_planned", "old_failed", "new_planned", "new_failed"), n))
                          for t, n in sorted(self.tools.items())}}


def _status(cell: dict[str, Any]) -> str:
    return "planned" if cell.get("status") == "planned" else str(cell.get("failure") or "failed")


def label_text(tools: frozenset[str]) -> str:
    """A tool set as the table prints it: names joined by '|', 'no tool' for NO_TOOL, '-' for none."""
    if not tools:
        return "-"
    return " | ".join("no tool" if t == NO_TOOL else t for t in sorted(tools))


def _pair_json(p: PairDiff) -> dict[str, Any]:
    def lab(x: PairLabels | None) -> dict[str, Any] | None:
        return None if x is None else {"fastest": sorted(x.fastest), "acceptable": sorted(x.acceptable),
                                       "best_time": x.best_time}
    return {"scene": p.scene, "goal": p.goal, "old": lab(p.old), "new": lab(p.new),
            "cells": [{"cell": c.cell, "old": c.old, "new": c.new} for c in p.cells]}


def table_diff(old: records.DataSet, new: records.DataSet) -> TableDiff:
    """Compare two collections of the same domain over the pairs both have finished."""
    if old.domain != new.domain:
        raise records.DataError(f"{old.folder} holds {old.domain!r} data and {new.folder} {new.domain!r}: "
                                "compare two collections of the same domain")

    def finished(ds: records.DataSet) -> set[tuple[int, str]]:
        return {(r["scene"], r["goal"]) for r in ds.pairs}

    both = finished(old) & finished(new)
    out = TableDiff(old.domain, only_old=len(finished(old) - both), only_new=len(finished(new) - both))
    lab_old, lab_new = pair_labels(old.cells, old.plans), pair_labels(new.cells, new.plans)

    def cells(ds: records.DataSet) -> dict[tuple[int, str], dict[str, str]]:
        got: dict[tuple[int, str], dict[str, str]] = {}
        for c in ds.cells:
            got.setdefault((c["scene"], c["goal"]), {})[c["cell"]] = _status(c)
        return got

    c_old, c_new = cells(old), cells(new)
    per_tool: dict[str, list[int]] = {}
    for k, got in ((0, c_old), (2, c_new)):
        for key in both:
            for name, status in got.get(key, {}).items():
                for tool in name.split("+"):
                    per_tool.setdefault(tool, [0, 0, 0, 0])[k + (status != "planned")] += 1
    out.tools = {t: tuple(n) for t, n in sorted(per_tool.items())}
    for key in sorted(both):
        a, b = c_old.get(key, {}), c_new.get(key, {})
        moved = tuple(CellChange(name, a[name], b[name]) for name in sorted(set(a) & set(b))
                      if (a[name] == "planned") != (b[name] == "planned"))
        out.pairs.append(PairDiff(key[0], key[1], lab_old.get(key), lab_new.get(key), moved))
    return out


__all__ = ["CellChange", "PairDiff", "TableDiff", "label_text", "table_diff"]
