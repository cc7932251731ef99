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
                                 help="comma-separated: none, blind, toolnet, relaxed, ploi, random, oracle, and the "
                                 "classical peers lama-first, pyperplan (symbolic part only, own table)"),
    out: Path = typer.Option(..., "--out", "-o", help="folder for journal.jsonl, summary.md/json, time.png, branching.png"),
    time_limit: float = typer.Option(60.0, "--time-limit", "-t", help="seconds per run, the same for every planner"),
    seed: int = typer.Option(0, "--seed", help="seed of every run (and of the random guide)"),
    scenes: str = typer.Option(None, "--scenes", help="scene numbers, e.g. 1,2 (default: all)"),
    goals: str = typer.Option(None, "--goals", help="goal ids, e.g. light_off,milk_in_fridge (default: all)"),
    checkpoint: Path = typer.Option(None, "--checkpoint", "-c", help="toolnet's checkpoint (default learning/checkpoints/<domain>.pt)"),
    data: Path = typer.Option(None, "--data", help="the oracle's collected tool table (default data/plans, or with "
                              "--gentest the cases' labels)"),
    warm_up: bool = typer.Option(True, "--warm-up/--no-warm-up",
                                 help="plan each problem once, unrecorded, before the measured runs (warm disk caches for all)"),
    isolate: bool = typer.Option(True, "--isolate/--in-process", help="each run in a fresh process (default) or in this one"),
    preload: bool = typer.Option(True, "--preload/--no-preload", help="import the planner's modules (Drake, OMPL, the "
                                 "refiner) before each run's clock starts (default), or on it as journals before "
                                 "2026-12-24 22:30 did"),
    clutter: str = typer.Option("1", "--clutter", help="clutter factors, e.g. 1,2,4: each scene with about that many "
                                "times its movable objects (tamp.clutter); several factors run in <out>/x<k> and "
                                "add growth.md and cost_vs_size.png"),
    anytime: bool = typer.Option(False, "--anytime", help="every planner searches on after its first plan; the report "
                                 "adds the time to a good plan (within 5 % of the best known)"),
    gentest: Path = typer.Option(None, "--gentest", help="a GenTest folder (tamp gentest): its cases' scenes and goals "
                                 "are the problems, the oracle reads its labels, the report adds a table per type"),
    types: str = typer.Option(None, "--types", help="with --gentest: GenTest types, e.g. I,IV (default: all)"),
    merge: list[Path] = typer.Option(None, "--merge", help="a folder of another part of this run (same settings, "
                                     "e.g. other --scenes in parallel): its results join --out's journal first; "
                                     "repeatable"),
    journal_only: bool = typer.Option(False, "--journal-only", help="plan nothing: the report of the journal in --out "
                                      "as it stands (a run stopped part-way, or merged), under its own settings"),
) -> None:
    """Every planner on the same (goal, scene) problems, same time limit: solved, times, speed-up vs none,
    execution time, attempts, b*; a rerun with the same settings resumes."""
    from learning import guided_bench as gb
    from tamp.catalogue import load_catalogue

    load_catalogue(domain)
    names = gb.parse_planners(planners)
    if not (time_limit > 0) or not math.isfinite(time_limit):
        raise TampError(f"--time-limit must be a positive number of seconds, got {time_limit}")
    goal_ids = [g.strip() for g in goals.split(",") if g.strip()] if goals else None
    if gentest is not None:
        from learning.gentest_bench import gentest_problems, labels_folder

        if scenes or clutter.strip() != "1":
            raise TampError("--gentest runs the cases' own scenes: drop --scenes and --clutter (narrow with --types, --goals)")
        todo = gentest_problems(gentest, domain, [t.strip() for t in types.split(",") if t.strip()] if types else None,
                                goal_ids)
        data = data or labels_folder(gentest)
    else:
        if types:
            raise TampError("--types needs --gentest FOLDER")
        todo = gb.problems(domain, scene_numbers(scenes, "--scenes"), goal_ids)
    data = data or Path("data/plans")
    if out.exists() and not out.is_dir():
        raise TampError(f"--out {out} is a file; give a folder")
    factors = _factors(clutter)
    from tamp.cli.console import console

    con = console()
    if merge and len(factors) > 1:
        raise TampError("--merge joins one folder's journal: give one --clutter factor (its own --out x<k> folder)")
    runs = []
    for k in factors:
        settings = gb.BenchSettings(domain, names, time_limit, seed, str(checkpoint) if checkpoint else None,
                                    str(data), warm_up, isolate, anytime, k, str(gentest) if gentest else None,
                                    preload)
        where = out if len(factors) == 1 else out / f"x{k}"
        if merge:
            if not journal_only:            # a run resumes under these settings: the journal must hold them
                gb.open_journal(where, settings)
            added = gb.merge_journals(where, merge)
            con.print(f"merged {added} problem(s) from {', '.join(map(str, merge))} into {where / gb.JOURNAL}")
        runs.append((k, *(_report(con, gb, where, domain) if journal_only else _run(con, gb, settings, todo, where))))
    if len(factors) > 1:
        _, paths = gb.growth_report(out, runs, names, time_limit)
        from rich.markup import escape

        con.print(escape((out / "growth.md").read_text()), soft_wrap=True)
        for p in paths:
            con.print(f"wrote {p}")


def _factors(text: str) -> list[int]:
    """'1,2,4' -> [1, 2, 4]; anything but distinct whole numbers >= 1 is a TampError naming it."""
    out = []
    for part in (text or "").split(","):
        part = part.strip()
        if not part:
            continue
        if not part.isdigit() or int(part) < 1:
            raise TampError(f"--clutter takes whole numbers >= 1 (1: the shipped scenes), e.g. 1,2,4; got '{part}'")
        if int(part) in out:
            raise TampError(f"--clutter names {part} twice")
        out.append(int(part))
    if not out:
        raise TampError("--clutter is empty; give factors such as 1,2,4")
    return out


def _report(con, gb, out: Path, domain: str) -> tuple[list, dict]:
    """The report of `out`'s journal as it stands, under the settings it was written with."""
    settings, rows = gb.read_run(out)
    if settings.domain != domain:
        raise TampError(f"{out / gb.JOURNAL} is a {settings.domain} benchmark, not {domain}: give -d {settings.domain}")
    con.print(f"{settings.domain}: {len(rows)} problem(s) in {out / gb.JOURNAL}; nothing planned (--journal-only)")
    _print_report(con, gb, out, rows, settings)
    return rows, gb.clutter_counts(settings, sorted({r["scene"] for r in rows}))


def _print_report(con, gb, out: Path, rows: list, settings) -> None:
    _, paths = gb.write_report(out, rows, settings)
    from rich.markup import escape

    con.print(escape((out / "summary.md").read_text()), soft_wrap=True)
    for p in paths:
        con.print(f"wrote {p}")


def _run(con, gb, settings, todo, out: Path) -> tuple[list, dict]:
    """One benchmark run (one clutter factor) with its progress lines and report: its journal's rows
    and the movable objects per scene (shipped, in the run)."""
    names = settings.planners
    gb.check_planners(settings)
    counts = gb.clutter_counts(settings, sorted({s for s, _ in todo}))
    if settings.clutter > 1:
        con.print(f"clutter x{settings.clutter}: movable objects per scene " +
                  ", ".join(f"{n}: {a} -> {b}" for n, (a, b) in counts.items()))
    con.print(f"{settings.domain}: {len(todo)} problem(s) x {len(names)} planner(s) ({', '.join(names)}), "
              f"{settings.time_limit:g} s per run{', anytime' if settings.anytime else ''}"
              f"{', warm-up run first' if settings.warm_up else ''}; journal {out / gb.JOURNAL}")

    def show(done: int, total: int, row: dict) -> None:
        parts = []
        for p in names:
            r = row["results"][p]
            a = (r.get("stats") or {}).get("guide_attempt")
            parts.append(f"{p} {r['planning_s']:.1f} s" + (f" (attempt {a})" if a else "") if r.get("solved")
                         else f"{p} no plan")
        con.print(f"{done}/{total} {row['id']}: " + ", ".join(parts))

    rows = gb.run_bench(out, settings, todo, show)
    _print_report(con, gb, out, rows, settings)
    return rows, counts
