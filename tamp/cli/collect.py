"""`tamp collect` (tool tables and plans collected in Drake) and `tamp data summary`.

The data set's files are documented in docs/dataset_schema.md; the work is done by
learning/dataset (imported inside the commands, so `tamp --help` stays fast).
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path

import typer

from tamp.cli.app import app
from tamp.cli.console import console
from tamp.cli.scene_args import scene_numbers
from tamp.errors import TampError

data_app = typer.Typer(help="Inspect collected data sets.", no_args_is_help=True)
app.add_typer(data_app, name="data")


@contextmanager
def pair_progress(label: str, total: int):
    """A progress bar over tool-table pairs (done / total, plans found, plans an hour, elapsed, ETA)
    and the `on_pair` callback of learning.dataset.collect.run that advances it and prints each
    pair's cells; yields (the rich Progress, on_pair)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    found = {"plans": 0}
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("{task.fields[plans]} plans"), TextColumn("{task.fields[rate]}"),
                  TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                  console=console(), transient=False) as bar:
        task = bar.add_task(label, total=total, plans=0, rate="")

        def on_pair(job, recs, done, total):
            found["plans"] += sum(r["kind"] == "plan" for r in recs)
            el = bar.tasks[0].elapsed or 0.0
            rate = f"{found['plans'] / el * 3600:.0f} plans/h" if el > 1 and found["plans"] else ""
            bar.update(task, completed=done, plans=found["plans"], rate=rate)
            if job is not None:
                bar.console.print(f"{job.id}: " + ", ".join(
                    f"{r['cell']} {r['execution_time']:.1f} s" if r["status"] == "planned" else f"{r['cell']} ({r['failure']})"
                    for r in recs if r["kind"] == "cell"))

        yield bar, on_pair


@app.command()
def collect(
    domain: str = typer.Option(None, "--domain", "-d", help="home or factory"),
    out: Path = typer.Option(None, "--out", help="data folder (default data/plans/<domain>)"),
    workers: int = typer.Option(1, "--workers", "-w", min=1, help="worker processes (a dask LocalCluster on loopback)"),
    scheduler: str = typer.Option(None, "--scheduler", help="address of an existing dask scheduler, e.g. tcp://HOST:8786"),
    resume: bool = typer.Option(False, "--resume", help="continue an interrupted run in the same folder"),
    scenes: str = typer.Option(None, "--scenes", help="scene numbers, e.g. 1,2 (default: all)"),
    goals: str = typer.Option(None, "--goals", help="goal ids separated by commas (default: all 8)"),
    scene_file: Path = typer.Option(None, "--scene-file", help="one scene of your own (with --goal)"),
    goal: str = typer.Option(None, "--goal", "-g", help="with --scene-file: a goal id or text"),
    time_limit: float = typer.Option(45.0, "--time-limit", min=1.0, help="seconds per tool-table cell"),
    seed: int = typer.Option(0, "--seed", help="motion-planning seed"),
    anytime: bool = typer.Option(True, "--anytime/--first-plan", help="search on for better plans after the first"),
    replays: int = typer.Option(0, "--replays", min=0,
                                help="cross-scene replay attempts in all (augmentation; drawn with --seed)"),
    diverse: int = typer.Option(0, "--diverse", min=0,
                                help="table plans planned again with seed+1 and the plain search, kept where they differ"),
) -> None:
    """Plan the tool table of (goal, scene) pairs in Drake and store every validated plan."""
    from learning.dataset.collect import Job, check_resume, jobs_for, run
    from learning.dataset.table import CollectSettings

    if scene_file is not None:
        from tamp.scenes import load_scene_file

        if not goal:
            raise TampError("--scene-file needs --goal (a goal id such as milk_in_fridge, or a goal text)")
        if scenes or goals:
            raise TampError("give either --scene-file with --goal, or --scenes/--goals, not both")
        sc = load_scene_file(scene_file)
        if domain is not None and domain != sc.domain:
            raise TampError(f"--domain {domain} but {scene_file} is a {sc.domain} scene")
        domain = sc.domain
        jobs = [Job(domain, sc.number, goal, str(scene_file.resolve()))]
    else:
        if goal:
            raise TampError("--goal goes with --scene-file; for shipped scenes use --goals id,id")
        if domain is None:
            raise TampError("give --domain home or --domain factory (or --scene-file PATH --goal ...)")
        jobs = jobs_for(domain, scene_numbers(scenes, "--scenes"), goals.split(",") if goals else None)
    folder = out if out is not None else Path("data/plans") / domain
    settings = CollectSettings(time_limit=time_limit, seed=seed, anytime=anytime)
    check_resume(folder, jobs, resume)       # bad folders fail before any work or progress bar
    with pair_progress(f"{domain} pairs", len(jobs)) as (bar, on_pair):
        aug: dict = {}

        def on_attempt(phase, key, recs, done, total):
            # two phases, one bar each: the replays (refinement), then the removal copies
            if phase not in aug:        # a bar of its own per phase, its plans counted on the bar itself
                label = {"diverse": "diversity", "replay": "replays"}.get(phase, "removals")
                aug[phase] = bar.add_task(label, total=total, plans=0, rate="")
            t = aug[phase]
            bar.update(t, completed=done, total=total,
                       plans=bar.tasks[t].fields["plans"] + sum(r["kind"] == "plan" for r in recs))

        ds = run(folder, jobs, settings, resume=resume, workers=workers, scheduler=scheduler, replays=replays,
                 diverse=diverse, on_pair=on_pair, on_attempt=on_attempt)
    from collections import Counter

    tried = Counter(a.get("method") for a in ds.attempts)
    kept = Counter(a.get("method") for a in ds.attempts if a["kept"])
    console().print(f"{folder}: {len(ds.pairs)} pairs, {len(ds.cells)} tool-table cells, {len(ds.plans)} plans ("
                    + ", ".join(f"{k} {v}" for k, v in sorted(Counter(p["source"] for p in ds.plans).items()))
                    + f"); replays kept {kept['replay']} of {tried['replay']}, diverse kept {kept['diverse']} "
                    f"of {tried['diverse']}")


@data_app.command("summary")
def summary(
    folder: Path = typer.Argument(Path("data/plans"), help="a data folder, or a folder of domain folders"),
    plot: Path = typer.Option(None, "--plot", help="write a PNG of execution times per goal and tool"),
) -> None:
    """Counts, tools per goal and execution times of collected data sets."""
    from learning.dataset.summary import summarise

    summarise(folder, console(), plot)


@data_app.command("diff")
def diff(
    old: Path = typer.Argument(..., help="a data folder of one domain (e.g. data/plans/home)"),
    new: Path = typer.Argument(..., help="another collection of the same domain (finished or not)"),
    json_out: Path = typer.Option(None, "--json", help="write the counts and every changed pair as JSON"),
) -> None:
    """Which labels and tool-table cells two collections of one domain disagree on, pair by pair."""
    import json

    from rich.table import Table

    from learning.dataset import records
    from learning.dataset.diff import label_text, table_diff
    from tamp.files import atomic_write

    d = table_diff(records.load(old), records.load(new))
    out = console()
    t = Table(title=f"{d.domain}: {old} -> {new}")
    for col in ("pair", "fastest (old -> new)", "acceptable (old -> new)", "best plan (s)", "cells that changed"):
        t.add_column(col)
    for p in d.pairs:
        if p.changed:
            t.add_row(f"{d.domain}/{p.scene}/{p.goal}",
                      *(" -> ".join(map(label_text, p.labels(which))) for which in ("fastest", "acceptable")),
                      " -> ".join("-" if lab is None else f"{lab.best_time:.1f}" for lab in (p.old, p.new)),
                      ", ".join(f"{c.cell} {c.old} -> {c.new}" for c in p.cells))
    out.print(t)
    per = Table(title="cells per tool: planned / failed")
    for col in ("tool", "old", "new"):
        per.add_column(col)
    for tool, (op, of, np_, nf) in d.tools.items():
        per.add_row(tool, f"{op} / {of}", f"{np_} / {nf}")
    out.print(per)
    c = d.counts()
    ratio = "-" if c["best_time_ratio_median"] is None else f"{c['best_time_ratio_median']:.3f}"
    out.print(f"{c['pairs_compared']} pairs in both ({c['only_old']} only in {old}, {c['only_new']} only in {new}): "
              f"fastest tools changed in {c['fastest_changed']}, acceptable in {c['acceptable_changed']}; "
              f"cells planned -> failed {c['cells_planned_to_failed']}, failed -> planned "
              f"{c['cells_failed_to_planned']}; best plan's execution time new/old, median {ratio}")
    if json_out is not None:
        atomic_write(json_out, (json.dumps(d.to_json(), indent=1, sort_keys=True) + "\n").encode())
