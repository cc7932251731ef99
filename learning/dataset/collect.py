"""`tamp collect`: the tool tables of many (goal, scene) pairs, serially or on a dask cluster.

Each pair is one task (`table.collect_pair`); its records come back to this process, which alone
writes the journal (one append per pair), so workers share nothing but the scheduler. A run
skips the pairs already in the folder (`--resume`), and packs the folder when every pair is in.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from learning.dataset import records
from learning.dataset.table import CollectSettings, collect_pair


@dataclass(frozen=True)
class Job:
    domain: str
    scene: int
    goal: str
    scene_file: str | None = None     # a scene of one's own instead of the shipped scene `scene`

    @property
    def id(self) -> str:
        return records.pair_id(self.domain, self.scene, self.goal)


def jobs_for(domain: str, scenes: Iterable[int] | None = None, goals: Iterable[str] | None = None) -> list[Job]:
    """Every selected (scene, goal) of a domain, scene-major; unknown names are a TampError."""
    from tamp.errors import TampError, suggest
    from tamp.goals import canonical_goals
    from tamp.scenes import list_scenes

    all_scenes = list_scenes(domain)          # validates the domain
    keys = list(canonical_goals(domain))
    scenes = list(scenes) if scenes else all_scenes
    goals = list(goals) if goals else keys
    for n in scenes:
        if n not in all_scenes:
            raise TampError(f"unknown scene {n} of {domain}; valid: {', '.join(map(str, all_scenes))}")
    for g in goals:
        if g not in keys:
            raise TampError(f"unknown goal id '{g}' for {domain}" + suggest(g, keys) + f"; valid ids: {', '.join(keys)}")
    return [Job(domain, n, g) for n in scenes for g in goals]


def _run_job(job: Job, settings: CollectSettings) -> list[dict[str, Any]]:
    return collect_pair(job.domain, job.scene, job.goal, settings, scene_file=job.scene_file)


def run(folder: str | Path, jobs: list[Job], settings: CollectSettings, *, resume: bool = False,
        workers: int = 1, scheduler: str | None = None, replays: int = 0, diverse: int = 0,
        augmentation: bool = True,
        on_pair: Callable[[Job, list[dict[str, Any]], int, int], None] | None = None,
        on_attempt: Callable[[str, Any, list[dict[str, Any]], int, int], None] | None = None) -> records.DataSet:
    """Collect `jobs` into `folder` (serially for one worker without a scheduler, else on dask),
    then augment what is there: removal copies of every plan, and `replays` cross-scene replay
    attempts drawn with the seed (learning.dataset.augment); `augmentation=False` skips all of it
    (GenTest labels: the cases are scene files of their own, whose plans are not training data). Packs
    the folder once every pair of the domain is in.

    Without `resume` the folder must not hold records of these jobs already. `on_pair(job, recs,
    done, total)` is called as each pair is written (the progress bar), `on_attempt(phase, key, recs,
    done, total)` likewise for each augmentation unit (phase `replay` or `removal`)."""
    t0 = time.perf_counter()
    folder = Path(folder)
    domain = jobs[0].domain if jobs else ""
    m, done = check_resume(folder, jobs, resume)
    if m is None:
        records.write_manifest(folder, domain, complete=False, settings=settings.to_dict())
    before = float((m or {}).get("elapsed_s", 0.0))       # earlier runs of a resumed collection
    todo = [j for j in jobs if j.id not in done]
    _execute(folder, [(j, _run_job, (j, settings)) for j in todo], len(jobs), workers, scheduler, on_pair, _crashed)
    if augmentation:
        augment(folder, settings, replays=replays, diverse=diverse, workers=workers, scheduler=scheduler,
                on_attempt=on_attempt)
    ds = records.load(folder, domain)
    finished = all(records.pair_id(domain, s, g) in ds.done for s, g in _domain_pairs(domain))
    if finished:
        ds = records.pack(folder)
    records.write_manifest(folder, domain, complete=finished, settings=settings.to_dict(), counts=_counts(ds),
                           workers=workers if scheduler is None else scheduler,
                           elapsed_s=round(before + time.perf_counter() - t0, 1))
    return ds


def augment(folder: Path, settings: CollectSettings, *, replays: int = 0, diverse: int = 0, workers: int = 1,
            scheduler: str | None = None, on_attempt=None) -> None:
    """Up to `diverse` diversity attempts (table plans planned again with another seed and the plain
    search) and `replays` cross-scene replay attempts in all (those already made count), then removal
    copies of each plan that has none yet; each unit is journaled, so an interrupted run resumes."""
    from learning.dataset import augment as aug
    from tamp.scenes import list_scenes

    ds = records.load(folder)
    phases = [("diverse", [(d, aug.diverse, (d, settings.time_limit))
                           for d in aug.diverse_jobs(ds.plans, diverse, settings.seed, ds.attempted)]),
              ("replay", [(r, aug.replay, (r, settings.seed, settings.time_limit))
                          for r in aug.replay_jobs(ds.plans, list_scenes(ds.domain), replays, settings.seed,
                                                   ds.attempted)])]
    for phase, tasks in phases:
        if tasks:
            prog = (lambda k, r, d, t, ph=phase: on_attempt(ph, k, r, d, t)) if on_attempt else None
            _execute(folder, tasks, len(tasks), workers, scheduler, prog, _failed_attempt)
    ds = records.load(folder)
    bare = [p for p in ds.plans if p["source"] in ("table", "diverse", "replay")
            and f"{p['id']}/removal" not in ds.attempted]
    # removal needs no planning (see augment): done here, in this process
    for k, p in enumerate(bare, 1):
        recs = aug.removal_unit(p, settings.seed)
        records.append_pair(folder, recs)
        if on_attempt:
            on_attempt("removal", p["id"], recs, k, len(bare))


def _counts(ds: records.DataSet) -> dict[str, Any]:
    from collections import Counter

    src = Counter(p["source"] for p in ds.plans)
    out = {"pairs": len(ds.pairs), "cells": len(ds.cells), "plans": len(ds.plans), "by_source": dict(src)}
    from learning.dataset.summary import attempts

    for m in ("replay", "diverse"):
        out[f"{m}_tried"], out[f"{m}_kept"] = attempts(ds, m)
    return out


def _execute(folder: Path, tasks: list[tuple[Any, Callable, tuple]], total: int, workers: int,
             scheduler: str | None, progress, crashed) -> None:
    """Run `tasks` ((key, fn, args) each) serially or on dask; journal each result as it comes."""
    count = total - len(tasks)
    if progress:
        progress(None, [], count, total)

    def write(key: Any, recs: list[dict[str, Any]]) -> None:
        nonlocal count
        records.append_pair(folder, recs)
        count += 1
        if progress:
            progress(key, recs, count, total)

    if not tasks:
        return
    if workers <= 1 and scheduler is None:
        for key, fn, args in tasks:
            write(key, fn(*args))
    else:
        _run_dask(tasks, workers, scheduler, write, crashed)


def check_resume(folder: Path, jobs: list[Job], resume: bool) -> tuple[dict[str, Any] | None, set[str]]:
    """(the folder's manifest or None, the pairs done); a TampError for a folder of another domain or
    schema, or one that already holds some of `jobs` without `resume`."""
    from tamp.errors import TampError

    if not jobs:
        raise TampError("nothing to collect: no (scene, goal) pair selected")
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise TampError(f"--out {folder} is a file, not a folder")
    m = records.check_folder(folder, jobs[0].domain)
    done = records.load(folder).done if m is not None else set()
    already = [j for j in jobs if j.id in done]
    if already and not resume:
        raise TampError(f"{folder} already holds {len(already)} of these pairs (e.g. {already[0].id}); "
                        "pass --resume to continue the run, or give another --out folder")
    return m, done


def _domain_pairs(domain: str) -> list[tuple[int, str]]:
    from tamp.goals import canonical_goals
    from tamp.scenes import list_scenes

    return [(n, g) for n in list_scenes(domain) for g in canonical_goals(domain)]


def _run_dask(tasks: list[tuple[Any, Callable, tuple]], workers: int, scheduler: str | None, write,
              crashed) -> None:
    """The tasks on a dask cluster: a LocalCluster on the loopback interface, or `scheduler`."""
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        # one single-threaded process per worker: the planners hold the GIL, and each process keeps
        # its own geometric-fact caches; loopback only, no dashboard
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, silence_logs=50)
    client = Client(cluster if cluster is not None else scheduler)
    try:
        futures = {client.submit(fn, *args, key=f"{fn.__name__}-{getattr(key, 'id', key)}-{time.time_ns()}",
                                 pure=False): key for key, fn, args in tasks}
        for fut in as_completed(futures):
            key = futures[fut]
            try:
                recs = fut.result()
            except Exception as e:  # noqa: BLE001 - a killed worker: the unit is recorded as failed
                recs = crashed(key, e)
            write(key, recs)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _failed_attempt(job, e: BaseException) -> list[dict[str, Any]]:
    o = job.origin
    return [{"schema": records.SCHEMA, "kind": "attempt", "id": job.id, "method": job.method, "domain": o["domain"],
             "scene": job.scene, "origin": o["id"], "kept": False, "reason": f"worker lost: {type(e).__name__}: {e}",
             "plans": 0, "wall_s": 0.0, "code_version": records.CODE_VERSION}]


def _crashed(job: Job, e: BaseException) -> list[dict[str, Any]]:
    base = {"schema": records.SCHEMA, "domain": job.domain, "scene": job.scene,
            "code_version": records.CODE_VERSION, "goal": job.goal}
    return [dict(base, kind="cell", id=f"{job.id}/error", cell="error", allowed=[], status="failed",
                 failure="error", reason=f"worker lost: {type(e).__name__}: {e}", tools=[],
                 execution_time=None, plan_id=None, planning_s=0.0),
            dict(base, kind="pair", id=job.id, cells=1, planned=0, plans=0, wall_s=0.0, settings={})]


__all__ = ["Job", "jobs_for", "run", "augment", "check_resume"]
