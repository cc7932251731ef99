"""Plan every (goal, scene) pair with geometry and report successes, times, memory and a per-goal table.

    .venv/bin/python bench/plan_all.py [--out bench/results/plan_all.jsonl] [--time-limit 60]
        [--fast-facts] [--workers N] [--domain home|factory] [--scenes 1,2] [--goals id,id] [--seed 0]

Each pair is planned by planners.tamp_search.plan_tamp in a worker process (a fresh one
every `--per-process` pairs, so one process's peak memory stays one scene's worth) and
its record is appended to the JSONL file as soon as it finishes (one line, flushed and
fsynced; a torn last line is dropped on the next start). A restart skips the pairs already
in the file, so an interrupted run resumes. The summary printed at the end (and written
beside the JSONL as .summary.json) covers every pair in the file that matches the options.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import resource
import statistics
import sys
import time
from collections import Counter, defaultdict
import multiprocessing as mp
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

# The paper's human demonstrations (DOMAIN_FACTS.md): actions per plan, per domain.
PAPER_ACTIONS = {"home": (2.0, 7.5), "factory": (5.0, 23.0)}
TARGETS = {"median_s": 5.0, "max_s": 60.0, "peak_mb": 2048.0}
SPLIT = ("ground_s", "search_s", "ik_s", "motion_s", "refine_other_s", "simplify_s", "validation_s")
# refine_failed_s: the part of ik / motion / refine_other spent in refinements that failed


def pairs(domains, scenes, goals) -> list[tuple[str, int, str]]:
    """Every (domain, scene, goal id) selected, in a stable order: scene-major with the domains
    interleaved (home 1, factory 1, home 2, ...), so caches are reused and a run stopped early
    still covers both domains."""
    from tamp.goals import canonical_goals
    from tamp.scenes import list_scenes

    per_domain = {d: [(n, list(canonical_goals(d))) for n in list_scenes(d) if not scenes or n in scenes]
                  for d in domains}
    out = []
    for k in range(max((len(v) for v in per_domain.values()), default=0)):
        for d in domains:
            if k < len(per_domain[d]):
                n, keys = per_domain[d][k]
                out += [(d, n, g) for g in keys if not goals or g in goals]
    return out


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0   # Linux: KiB


def plan_file_name(domain: str, number: int, goal_id: str) -> str:
    """The name of a pair's saved refined plan (`--save-plans`; bench/fidelity_audit.py --plans reads it)."""
    return f"{domain}_{number}_{goal_id}.json.gz"


def save_plan(folder: Path, name: str, refined) -> None:
    """A refined plan written as gzipped JSON under `folder`, atomically (a temporary file renamed)."""
    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / (name + ".tmp")
    with gzip.open(tmp, "wt") as f:
        json.dump(refined.to_dict(), f)
    tmp.replace(folder / name)


def plan_pair(domain: str, number: int, goal_id: str, seed: int, time_limit: float, fast_facts: bool,
              guided: bool = False, save_dir: str | None = None) -> dict:
    """Plan one pair in this process; a record of the outcome (never raises for a planning failure).
    `save_dir`: where to write the refined plan of a solved pair (`plan_file_name`)."""
    import logging

    import pydrake.common  # noqa: F401  (its logger hook carries the level to Drake's C++ log)

    logging.getLogger("drake").setLevel(logging.WARNING)
    from planners.tamp_search import plan_tamp, tools_used
    from tamp.errors import TampError
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    t0, c0 = time.perf_counter(), time.process_time()
    rec = {"domain": domain, "scene": number, "goal": goal_id, "seed": seed, "time_limit": time_limit,
           "mode": "fast-facts" if fast_facts else ("drake-guided" if guided else "drake")}
    try:
        sc = load_scene(domain, number)
        goal = goal_from_key(domain, goal_id, initial_state(sc))
        res = plan_tamp(sc, goal, seed=seed, time_limit=time_limit, fast_facts=fast_facts, guided=guided,
                        started=t0)   # the limit covers loading too: planning_s is what it bounds
        rec.update(solved=res.solved, reason=res.reason, stats=res.stats.to_dict())
        if res.solved:
            r = res.refined
            rec.update(actions=len(r.steps), duration=round(r.duration, 3),
                       tools=tools_used(sc, r.plan, goal), steps=[str(s.step) for s in r.steps])
            if save_dir:
                save_plan(Path(save_dir), plan_file_name(domain, number, goal_id), r)
    except TampError as e:       # e.g. a goal whose object is absent from the scene: a correct "no plan"
        rec.update(solved=False, reason=f"input: {e}", stats={})
    except Exception as e:  # noqa: BLE001 - one pair's crash is a recorded failure, not the end of the run
        rec.update(solved=False, reason=f"crash: {type(e).__name__}: {e}", stats={})
    rec["planning_s"] = round(time.perf_counter() - t0, 3)
    # CPU time of this process: wall time less the time it waited for a CPU (another process or the
    # host), so runs on a loaded machine can be compared on it
    rec["cpu_s"] = round(time.process_time() - c0, 3)
    rec["peak_mb"] = round(_peak_mb(), 1)
    rec["pid"] = os.getpid()
    return rec


def _cpu_ticks() -> list[int] | None:
    """The machine's CPU time counters (Linux /proc/stat: user, nice, system, idle, iowait, irq,
    softirq, steal), or None where there is none."""
    try:
        with open("/proc/stat") as f:
            return [int(v) for v in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None


def _steal(before: list[int] | None, after: list[int] | None) -> float | None:
    """The share of this machine's CPU time that its host gave to others between two readings
    (a virtual machine's steal time: it slows every planner alike, so runs differ by it)."""
    if before is None or after is None or len(before) < 8 or len(after) < 8:
        return None
    d = [b - a for a, b in zip(before, after)]
    return round(d[7] / sum(d), 4) if sum(d) > 0 else None


def _plan_args(args: tuple) -> dict:
    """plan_pair on a tuple of its arguments (for Pool.imap_unordered)."""
    return plan_pair(*args)


# ------------------------------------------------------------------------------- results file


def load_results(path: Path) -> dict[tuple[str, int, str], dict]:
    """Records by pair; a torn last line (an interrupted write) is dropped and the file rewritten."""
    if not path.exists():
        return {}
    good, torn = [], False
    for line in path.read_text().splitlines():
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
            good.append(rec)
        except json.JSONDecodeError:
            torn = True
    if torn:
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("".join(json.dumps(r) + "\n" for r in good))
        tmp.replace(path)
    return {(r["domain"], int(r["scene"]), r["goal"]): r for r in good}


def append_result(path: Path, rec: dict) -> None:
    """Append one record as one line, flushed and fsynced (a crash leaves at most a torn last line)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as f:
        f.write(json.dumps(rec) + "\n")
        f.flush()
        os.fsync(f.fileno())


# ------------------------------------------------------------------------------- summary


def summarise(recs: list[dict]) -> dict:
    """Success count, planning-time median / max, time split, peak memory, and per-goal figures."""
    times = [r["planning_s"] for r in recs]
    solved = [r for r in recs if r.get("solved")]
    split = {k: round(sum(float(r.get("stats", {}).get(k, 0.0)) for r in recs), 2) for k in SPLIT}
    failed_refine = round(sum(float(r.get("stats", {}).get("refine_failed_s", 0.0)) for r in recs), 2)
    goals = defaultdict(list)
    for r in recs:
        goals[(r["domain"], r["goal"])].append(r)
    per_goal = []
    for (d, g), rs in sorted(goals.items()):
        ok = [r for r in rs if r.get("solved")]
        tools = Counter(t for r in ok for t in r.get("tools", []))
        per_goal.append({"domain": d, "goal": g, "pairs": len(rs), "solved": len(ok),
                         "mean_actions": round(statistics.mean(r["actions"] for r in ok), 2) if ok else None,
                         "mean_execution_s": round(statistics.mean(r["duration"] for r in ok), 2) if ok else None,
                         "median_planning_s": round(statistics.median(r["planning_s"] for r in rs), 2),
                         "tools": dict(tools.most_common()),
                         "paper_actions": PAPER_ACTIONS.get(d)})
    failed = [{"pair": f"{r['domain']}/{r['scene']} {r['goal']}", "reason": r.get("reason", "")}
              for r in recs if not r.get("solved")]
    cpu = [r["cpu_s"] for r in recs if "cpu_s" in r]
    return {"pairs": len(recs), "solved": len(solved),
            "median_planning_s": round(statistics.median(times), 3) if times else None,
            "median_cpu_s": round(statistics.median(cpu), 3) if cpu else None,
            "cpu_share": round(sum(cpu) / max(sum(r["planning_s"] for r in recs if "cpu_s" in r), 1e-9), 3)
            if cpu else None,
            "max_planning_s": round(max(times), 3) if times else None,
            "peak_mb": round(max((r.get("peak_mb", 0.0) for r in recs), default=0.0), 1),
            "time_split_s": split, "in_failed_refinements_s": failed_refine, "per_goal": per_goal, "failed": failed,
            "modes": sorted({r.get("mode", "") for r in recs}), "targets": TARGETS}


def print_summary(s: dict, console) -> None:
    from rich.table import Table

    console.print(f"[bold]{s['solved']} of {s['pairs']} pairs planned and validated[/bold] "
                  f"(mode: {', '.join(s['modes'])})")
    if s["pairs"]:
        console.print(f"planning time: median {s['median_planning_s']:.2f} s (target <= {TARGETS['median_s']:g}), "
                      f"max {s['max_planning_s']:.2f} s (target <= {TARGETS['max_s']:g}); "
                      f"peak memory of a planning process {s['peak_mb']:.0f} MB (target <= {TARGETS['peak_mb']:.0f})")
        if s.get("median_cpu_s") is not None:
            console.print(f"CPU time: median {s['median_cpu_s']:.2f} s per pair; the planners were on a CPU "
                          f"{100 * s['cpu_share']:.0f}% of their wall time"
                          + (f"; the host took {100 * s['steal']:.1f}% of this machine's CPU time (steal)"
                             if s.get("steal") is not None else ""))
        tot = sum(s["time_split_s"].values()) or 1.0
        console.print("time split: " + ", ".join(f"{k[:-2]} {v:.1f} s ({100 * v / tot:.0f}%)"
                                                 for k, v in s["time_split_s"].items())
                      + f"; of the refinement time, {s['in_failed_refinements_s']:.1f} s "
                        f"({100 * s['in_failed_refinements_s'] / tot:.0f}% of all) went to refinements that failed")
    t = Table(title="per goal (solved pairs) beside the paper's human demonstrations")
    for col in ("domain", "goal", "solved", "mean actions", "paper actions (domain range)", "mean execution (s)",
                "median planning (s)", "tools used (pairs)"):
        t.add_column(col, justify="right" if col not in ("domain", "goal", "tools used (pairs)") else "left")
    for g in s["per_goal"]:
        lo, hi = g["paper_actions"] or (None, None)
        t.add_row(g["domain"], g["goal"], f"{g['solved']}/{g['pairs']}",
                  "-" if g["mean_actions"] is None else f"{g['mean_actions']:.1f}",
                  "-" if lo is None else f"{lo:g}-{hi:g}",
                  "-" if g["mean_execution_s"] is None else f"{g['mean_execution_s']:.1f}",
                  f"{g['median_planning_s']:.1f}",
                  ", ".join(f"{k} ({v})" for k, v in g["tools"].items()) or "none")
    console.print(t)
    for f in s["failed"]:
        console.print(f"  no plan: {f['pair']}: {f['reason'][:300]}")


# ------------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "plan_all.jsonl")
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds per pair (default 60)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fast-facts", action="store_true", help="FAST MODE: stand-in facts for the symbolic search")
    ap.add_argument("--guided", action="store_true",
                    help="Drake facts, the search proposing over the stand-in's operators first")
    ap.add_argument("--workers", type=int, default=1, help="planning processes in parallel (0: in this process)")
    ap.add_argument("--per-process", type=int, default=8, help="pairs planned by one process before a fresh one")
    ap.add_argument("--domain", choices=("home", "factory"), action="append")
    ap.add_argument("--scenes", type=str, default="", help="comma-separated scene numbers")
    ap.add_argument("--goals", type=str, default="", help="comma-separated goal ids")
    ap.add_argument("--summary-only", action="store_true", help="print the summary of the file, plan nothing")
    ap.add_argument("--save-plans", type=Path, help="write each solved pair's refined plan here "
                    "(<domain>_<scene>_<goal>.json.gz; bench/fidelity_audit.py --plans DIR --pairs all replays them)")
    a = ap.parse_args(argv)
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    console = Console(width=None if sys.stdout.isatty() else 160)
    if not (a.time_limit > 0) or a.workers < 0 or a.per_process < 1:
        console.print("error: --time-limit must be > 0, --workers >= 0, --per-process >= 1")
        return 2
    try:
        scenes = {int(x) for x in a.scenes.split(",") if x.strip()}
    except ValueError:
        console.print(f"error: --scenes must be comma-separated numbers, got '{a.scenes}'")
        return 2
    goals = {x.strip() for x in a.goals.split(",") if x.strip()}
    todo_all = pairs(a.domain or ("home", "factory"), scenes, goals)
    if goals and not todo_all:
        console.print(f"error: no pair matches --goals {a.goals}")
        return 2
    done = load_results(a.out)
    mode = "fast-facts" if a.fast_facts else ("drake-guided" if a.guided else "drake")
    todo = [p for p in todo_all if p not in done or done[p].get("mode") != mode
            or done[p].get("time_limit") != a.time_limit or done[p].get("seed") != a.seed]
    if not a.summary_only:
        console.print(f"{len(todo_all)} pairs selected, {len(todo_all) - len(todo)} already in {a.out}, "
                      f"{len(todo)} to plan ({mode}, {a.time_limit:g} s each, {a.workers} worker(s))")
        cols = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
        cpu0 = _cpu_ticks()
        with Progress(*cols, console=console) as prog:
            task = prog.add_task("planning", total=len(todo))
            save = str(a.save_plans) if a.save_plans else None
            args = lambda p: (p[0], p[1], p[2], a.seed, a.time_limit, a.fast_facts, a.guided, save)  # noqa: E731

            def record(rec: dict) -> None:
                append_result(a.out, rec)
                done[(rec["domain"], rec["scene"], rec["goal"])] = rec
                mark = "ok" if rec["solved"] else "no plan"
                prog.console.print(f"{rec['domain']}/{rec['scene']} {rec['goal']}: {mark} in {rec['planning_s']:.1f} s"
                                   + (f", {rec['actions']} actions, {rec['duration']:.0f} s execution"
                                      if rec["solved"] else f" ({rec['reason'][:160]})"))
                prog.advance(task)

            if a.workers == 0:
                for p in todo:
                    prog.update(task, description=f"{p[0]}/{p[1]} {p[2]}")
                    record(plan_pair(*args(p)))
            else:
                # multiprocessing.Pool replaces a worker after `per_process` pairs (the
                # ProcessPoolExecutor of Python 3.11 can hang doing so with max_tasks_per_child)
                ctx = mp.get_context("spawn")
                with ctx.Pool(processes=a.workers, maxtasksperchild=a.per_process) as pool:
                    for rec in pool.imap_unordered(_plan_args, [args(p) for p in todo]):
                        record(rec)
    recs = [done[p] for p in todo_all if p in done]
    s = summarise(recs)
    if not a.summary_only and todo:
        s["steal"] = _steal(cpu0, _cpu_ticks())
    print_summary(s, console)
    summary_path = a.out.with_suffix(".summary.json")
    tmp = summary_path.with_name(summary_path.name + ".tmp")
    tmp.write_text(json.dumps(s, indent=1))
    tmp.replace(summary_path)
    console.print(f"results: {a.out}; summary: {summary_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
