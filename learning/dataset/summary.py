"""`tamp data summary`: counts, the tool table in brief, execution times, and a plot."""

from __future__ import annotations

import statistics
from collections import Counter, defaultdict
from pathlib import Path

from learning.dataset import records
from learning.dataset.labels import pair_labels


def domain_folders(folder: Path) -> list[Path]:
    """`folder` itself if it holds a data set, else its sub-folders that do."""
    folder = Path(folder)
    if (folder / records.MANIFEST).exists():
        return [folder]
    subs = sorted(p for p in folder.glob("*") if (p / records.MANIFEST).exists()) if folder.is_dir() else []
    if not subs:
        raise records.DataError(f"{folder}: no data set here (no {records.MANIFEST}, nor in its sub-folders); "
                                "collect one with `tamp collect --domain home`")
    return subs


def tool_table(ds: records.DataSet) -> dict[str, Counter]:
    """Per goal: how often each tool set is the fastest across the scenes."""
    out: dict[str, Counter] = defaultdict(Counter)
    for (_, goal), lab in sorted(pair_labels(ds.cells, ds.plans).items()):
        out[goal]["+".join(sorted(lab.fastest))] += 1
    return out


def distinct_tool_sets(ds: records.DataSet) -> int:
    """Pairs with two or more distinct tool sets among their validated plans."""
    sets: dict[tuple, set] = defaultdict(set)
    for p in ds.plans:
        if not p.get("removed") and p.get("source") in ("table", "diverse"):
            sets[(p["scene"], p["goal"]["key"])].add(frozenset(p["tools"]))
    return sum(len(v) >= 2 for v in sets.values())


def summarise(folder: Path, console, plot: Path | None = None) -> None:
    from rich.table import Table

    rows = []
    for f in domain_folders(folder):
        ds = records.load(f)
        fails = Counter(c["failure"] for c in ds.cells if c["status"] != "planned")
        src = Counter(p["source"] for p in ds.plans)
        times = [p["execution_time"] for p in ds.plans if p["source"] in ("table", "diverse")]
        console.print(f"[bold]{ds.domain}[/bold] ({f}): {len(ds.pairs)} pairs, {len(ds.cells)} cells "
                      f"({sum(c['status'] == 'planned' for c in ds.cells)} planned; failed: "
                      + (", ".join(f"{k} {v}" for k, v in sorted(fails.items())) or "none") + "), "
                      f"{len(ds.plans)} plans (" + ", ".join(f"{k} {v}" for k, v in sorted(src.items())) + "), "
                      f"{distinct_tool_sets(ds)} pairs with >= 2 distinct tool sets"
                      + (f", execution time median {statistics.median(times):.1f} s" if times else ""))
        t = Table(title=f"{ds.domain}: fastest tools per goal (scenes)")
        t.add_column("goal")
        t.add_column("fastest tool sets (count of scenes)")
        for goal, cnt in tool_table(ds).items():
            t.add_row(goal, ", ".join(f"{k or 'no tool'} {v}" for k, v in cnt.most_common()))
        console.print(t)
        rows.append(ds)
    if plot is not None:
        _plot(rows, plot)
        console.print(f"wrote {plot}")


def _plot(sets: list[records.DataSet], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(sets), 1, figsize=(10, 4 * len(sets)), squeeze=False)
    for ax, ds in zip(axes[:, 0], sets):
        per_goal: dict[str, list[float]] = defaultdict(list)
        for p in ds.plans:
            if p["source"] in ("table", "diverse"):
                per_goal[p["goal"]["key"]].append(p["execution_time"])
        goals = sorted(per_goal)
        ax.boxplot([per_goal[g] for g in goals], labels=goals) if goals else None
        ax.set_title(f"{ds.domain}: execution time of validated plans per goal")
        ax.set_ylabel("execution time (s)")
        ax.tick_params(axis="x", rotation=30)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
