"""`tamp bench`: the guided-planning speed-up benchmark (learning/guided_bench.py), every planner on the
same problems in one run, resumable, with a table, JSON and plots. Heavy imports stay inside the command."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from tamp.cli.app import app
from tamp.cli.scene_args import scene_numbers
from tamp.errors import TampError


@app.command()
def bench(
    domain: str = typer.Option(..., "--domain", "-d", help="home or factory"),
    planners: str = typer.Option(",".join(("none", "toolnet", "relaxed", "random", "oracle")), "--planners", "-p",
                                 help="comma-separated: none, blind, toolnet, relaxed, random, oracle, and the "
                                 "classical peers lama-first, pyperplan (symbolic part only, own table)"),
    out: Path = typer.Option(..., "--out", "-o", help="folder for journal.jsonl, summary.md/json, time.png, branching.png"),
    time_limit: float = typer.Option(60.0, "--time-limit", "-t", help="seconds per run, the same for every planner"),
    seed: int = typer.Option(0, "--seed", help="seed of every run (and of the random guide)"),
    scenes: str = typer.Option(None, "--scenes", help="scene numbers, e.g. 1,2 (default: all)"),
    goals: str = typer.Option(None, "--goals", help="goal ids, e.g. light_off,milk_in_fridge (default: all)"),
    checkpoint: Path = typer.Option(None, "--checkpoint", "-c", help="toolnet's checkpoint (default learning/checkpoints/<domain>.pt)"),
    data: Path = typer.Option(Path("data/plans"), "--data", help="the oracle's collected tool table"),
    warm_up: bool = typer.Option(True, "--warm-up/--no-warm-up",
                                 help="plan each problem once, unrecorded, before the measured runs (warm disk caches for all)"),
    isolate: bool = typer.Option(True, "--isolate/--in-process", help="each run in a fresh process (default) or in this one"),
    anytime: bool = typer.Option(False, "--anytime", help="every planner searches on after its first plan; the report "
                                 "adds the time to a good plan (within 5 % of the best known)"),
) -> None:
    """Every planner on the same (goal, scene) problems, same time limit: solved, times, speed-up vs none,
    execution time, attempts, b*; a rerun with the same settings resumes."""
    from learning import guided_bench as gb
    from tamp.catalogue import load_catalogue

    load_catalogue(domain)
    names = gb.parse_planners(planners)
    if not (time_limit > 0) or not math.isfinite(time_limit):
        raise TampError(f"--time-limit must be a positive number of seconds, got {time_limit}")
    todo = gb.problems(domain, scene_numbers(scenes, "--scenes"), [g.strip() for g in goals.split(",") if g.strip()]
                       if goals else None)
    if out.exists() and not out.is_dir():
        raise TampError(f"--out {out} is a file; give a folder")
    settings = gb.BenchSettings(domain, names, time_limit, seed, str(checkpoint) if checkpoint else None, str(data),
                                warm_up, isolate, anytime)
    gb.check_planners(settings)
    from tamp.cli.console import console

    con = console()
    con.print(f"{domain}: {len(todo)} problem(s) x {len(names)} planner(s) ({', '.join(names)}), {time_limit:g} s "
              f"per run{', anytime' if anytime else ''}{', warm-up run first' if warm_up else ''}; journal {out / gb.JOURNAL}")

    def show(done: int, total: int, row: dict) -> None:
        parts = []
        for p in names:
            r = row["results"][p]
            a = (r.get("stats") or {}).get("guide_attempt")
            parts.append(f"{p} {r['planning_s']:.1f} s" + (f" (attempt {a})" if a else "") if r.get("solved")
                         else f"{p} no plan")
        con.print(f"{done}/{total} {row['id']}: " + ", ".join(parts))

    rows = gb.run_bench(out, settings, todo, show)
    _, paths = gb.write_report(out, rows, settings)
    from rich.markup import escape

    con.print(escape((out / "summary.md").read_text()), soft_wrap=True)
    for p in paths:
        con.print(f"wrote {p}")
