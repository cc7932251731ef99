"""GenTest cases as guided-benchmark problems: the speed-up on scenes none of the planners was tuned on.

`tamp bench --gentest data/gentest/home` plans each case of a GenTest folder (`tamp gentest`) with
every planner: its scene is the case's own file (objects moved, removed or replaced by new ones), its
goal the case's, and the oracle reads the case's labels (`tamp gentest --label`, `<folder>/labels`).
The report adds a table per GenTest type.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from tamp.errors import TampError


def gentest_problems(folder: str | Path, domain: str, types: Iterable[str] | None = None,
                     goals: Iterable[str] | None = None) -> list[tuple[int, str]]:
    """(case scene number, goal id) of the folder's cases, types in turn as the labelling takes them;
    a folder of another domain, or a type or goal with no case, is a TampError naming what is there."""
    from learning.gentest import TYPES, label_jobs, read_cases

    cases = read_cases(folder)
    other = sorted({c.domain for c in cases} - {domain})
    if other:
        raise TampError(f"--gentest {folder} holds {', '.join(other)} cases, not {domain}'s")
    for label, want, have in (("type", types, {c.type for c in cases}), ("goal", goals, {c.goal for c in cases})):
        for w in want or ():
            if w not in have:
                valid = [t for t in TYPES if t in have] if label == "type" else sorted(have)
                raise TampError(f"--gentest {folder} has no case of {label} '{w}'; valid: {', '.join(valid)}")
    keep = [c for c in cases if (not types or c.type in set(types)) and (not goals or c.goal in set(goals))]
    if not keep:
        raise TampError(f"--gentest {folder}: no case left to run")
    number = {j.id: (j.scene, j.goal) for j in label_jobs(folder, keep)}
    return list(number.values())


def case_types(folder: str | Path) -> dict[int, str]:
    """case scene number -> its GenTest type."""
    from learning.gentest import read_cases

    return {c.number: c.type for c in read_cases(folder)}


def labels_folder(folder: str | Path) -> Path:
    """Where `tamp gentest --label` wrote the cases' tool tables (the oracle's data)."""
    return Path(folder) / "labels"


@functools.cache
def case_clutter(folder: str, domain: str, number: int):
    """A case's scene, as a tamp.clutter.Clutter with nothing added (cached per process)."""
    from learning.gentest import read_cases
    from tamp.clutter import Clutter
    from tamp.scenes import load_scene_file
    from tamp.yaml_io import load_yaml

    case = next((c for c in read_cases(folder) if c.number == number and c.domain == domain), None)
    if case is None:
        raise TampError(f"--gentest {folder} has no {domain} case numbered {number}")
    path = Path(folder) / case.file
    sc = load_scene_file(path)
    movable = sum(1 for n in sc.objects if not sc.catalogue[n].fixed)
    return Clutter(sc, 1, movable, {}, load_yaml(path.read_text()))


def by_type(rows: Sequence[dict[str, Any]], planners: Sequence[str], time_limit: float,
            types: dict[int, str]) -> dict[str, Any]:
    """Per GenTest type: the problems, and per planner (peers aside) solved, median time and median
    speed-up vs none (guided_bench.summarise over that type's problems)."""
    from learning.gentest import TYPES
    from learning.guided_bench import PEER_PLANNERS, summarise

    ours = [p for p in planners if p not in PEER_PLANNERS]
    out: dict[str, Any] = {}
    for t in TYPES:
        sub = [r for r in rows if types.get(int(r["scene"])) == t]
        if not sub:
            continue
        s = summarise(sub, ours, time_limit)
        out[t] = {"problems": len(sub),
                  "planners": {p: {k: s["planners"][p][k] for k in ("runs", "solved", "median_s", "speedup_vs_none")}
                               for p in ours}}
    return out


def by_type_markdown(table: dict[str, Any]) -> list[str]:
    """The per-type table's Markdown lines (empty when no type has a problem)."""
    if not table:
        return []
    planners = list(next(iter(table.values()))["planners"])

    def cell(x: dict[str, Any]) -> str:
        sp = "-" if x["speedup_vs_none"] is None else f"{x['speedup_vs_none']:.2f}x"
        med = "-" if x["median_s"] is None else f"{x['median_s']:.2f}"
        return f"{x['solved']}/{x['runs']}, {med} s, {sp}"

    lines = ["## By GenTest type", "",
             "Each cell: solved, median seconds, median speed-up vs none (over the problems both solved). "
             "I moved, II removed, III replaced by an unseen alternative, IV by an unrelated object, V a goal "
             "object replaced by an unseen one of its class.", "",
             "| type | problems | " + " | ".join(planners) + " |", "|---|---|" + "---|" * len(planners)]
    for t, x in table.items():
        lines.append(f"| {t} | {x['problems']} | " + " | ".join(cell(x["planners"][p]) for p in planners) + " |")
    return lines + [""]


__all__ = ["gentest_problems", "case_types", "labels_folder", "case_clutter", "by_type", "by_type_markdown"]
