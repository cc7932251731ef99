"""ToolNet's evaluation labels from the tool table: fastest, acceptable and lenient tools per pair."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from typing import Any, Iterable

NO_TOOL = "no_tool"
ACCEPT_RATIO = 1.25


@dataclass(frozen=True)
class PairLabels:
    """The labels of one (scene, goal): tool names, NO_TOOL standing for a plan without tools."""

    scene: int
    goal: str
    best_time: float
    fastest: frozenset[str]
    acceptable: frozenset[str]
    lenient: frozenset[str]

    def correct(self, prediction: str) -> bool:
        return prediction in self.acceptable

    def strict(self, prediction: str) -> bool:
        return prediction in self.fastest


def _names(tools: Iterable[str]) -> frozenset[str]:
    tools = list(tools)
    return frozenset(tools) if tools else frozenset({NO_TOOL})


def pair_labels(cells: Iterable[dict[str, Any]], plans: Iterable[dict[str, Any]] = (),
                ratio: float = ACCEPT_RATIO) -> dict[tuple[int, str], PairLabels]:
    """Labels per (scene, goal) from the planned tool-table cells (and, for the lenient set, every
    plan of the pair, removal and replay records excluded: they belong to other scenes' states)."""
    by_pair: dict[tuple[int, str], list[tuple[float, frozenset[str]]]] = defaultdict(list)
    for c in cells:
        if c.get("status") == "planned":
            by_pair[(c["scene"], c["goal"])].append((float(c["execution_time"]), _names(c["tools"])))
    lenient: dict[tuple[int, str], set[str]] = defaultdict(set)
    for p in plans:
        if not p.get("removed") and p.get("source") in ("table", "diverse"):
            lenient[(p["scene"], p["goal"]["key"])].update(_names(p["tools"]))
    out = {}
    for key, rows in by_pair.items():
        best = min(t for t, _ in rows)
        fastest = frozenset().union(*(s for t, s in rows if t <= best + 1e-9))
        ok = frozenset().union(*(s for t, s in rows if t <= ratio * best + 1e-9))
        out[key] = PairLabels(key[0], key[1], best, fastest, ok, frozenset(lenient[key] | set().union(*(s for _, s in rows))))
    return out


__all__ = ["NO_TOOL", "ACCEPT_RATIO", "PairLabels", "pair_labels"]
