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


def anytime_gain(ds: records.DataSet) -> dict[str, float] | None:
    """Over the table plans planned anytime: the execution-time gain of the returned plan over the
    first validated one (1 - best/first), and the planning time spent after the first plan."""
    rows = [p for p in ds.plans if p["source"] == "table" and p.get("stats", {}).get("anytime")
            and p["stats"].get("first_duration")]
    if not rows:
        return None
    gains = [1.0 - p["execution_time"] / p["stats"]["first_duration"] for p in rows]
    extra = [max(0.0, p["stats"]["total_s"] - p["stats"]["first_s"]) for p in rows]
    first = [p["stats"]["first_s"] for p in rows]
    # execution times are stored to the millisecond: a gain under 0.1 % is none
    return {"plans": len(rows), "improved": sum(g > 1e-3 for g in gains),
            "median_gain": statistics.median(gains), "best_gain": max(gains), "worst_gain": min(gains), "mean_gain": statistics.fmean(gains),
            "median_extra_s": statistics.median(extra), "max_extra_s": max(extra),
            "median_first_s": statistics.median(first),
            "extra_share": sum(extra) / max(1e-9, sum(p["stats"]["total_s"] for p in rows))}


def attempts(ds: records.DataSet, method: str) -> tuple[int, int]:
    """(attempts of `method` tried, kept): replay or diverse."""
    rows = [a for a in ds.attempts if a.get("method") == method]
    return len(rows), sum(bool(a["kept"]) for a in rows)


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
        (rt, rk), (dt, dk) = attempts(ds, "replay"), attempts(ds, "diverse")
        console.print(f"datapoints {len(ds.plans)}; cross-scene replays kept {rk} of {rt} tried; "
                      f"diverse plans kept {dk} of {dt} tried")
        g = anytime_gain(ds)
        if g:
            console.print(f"anytime: {g['improved']} of {g['plans']} table plans improved on their first plan; "
                          f"execution-time gain median {100 * g['median_gain']:.1f} %, mean {100 * g['mean_gain']:.1f} %, "
                          f"largest {100 * g['best_gain']:.1f} %, smallest {100 * g['worst_gain']:.1f} %; planning after the first plan median "
                          f"{g['median_extra_s']:.1f} s, max {g['max_extra_s']:.1f} s "
                          f"({100 * g['extra_share']:.0f} % of all planning time; first plan median {g['median_first_s']:.1f} s)")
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
        if goals:
            ax.boxplot([per_goal[g] for g in goals], tick_labels=goals)
        ax.set_title(f"{ds.domain}: execution time of validated plans per goal")
        ax.set_ylabel("execution time (s)")
        ax.tick_params(axis="x", rotation=30)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
