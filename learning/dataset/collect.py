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
        workers: int = 1, scheduler: str | None = None,
        on_pair: Callable[[Job, list[dict[str, Any]], int, int], None] | None = None) -> records.DataSet:
    """Collect `jobs` into `folder` (serially for one worker without a scheduler, else on dask).

    Without `resume` the folder must not hold records of these jobs already. `on_pair(job, recs,
    done, total)` is called as each pair is written (the progress bar)."""
    folder = Path(folder)
    domain = jobs[0].domain if jobs else ""
    m, done = check_resume(folder, jobs, resume)
    if m is None:
        records.write_manifest(folder, domain, complete=False, settings=settings.to_dict())
    todo = [j for j in jobs if j.id not in done]
    total, count = len(jobs), len(jobs) - len(todo)
    if on_pair:
        on_pair(None, [], count, total)

    def write(job: Job, recs: list[dict[str, Any]]) -> None:
        nonlocal count
        records.append_pair(folder, recs)
        count += 1
        if on_pair:
            on_pair(job, recs, count, total)

    if workers <= 1 and scheduler is None:
        for job in todo:
            write(job, _run_job(job, settings))
    else:
        _run_dask(todo, settings, workers, scheduler, write)
    ds = records.load(folder, domain)
    finished = all(records.pair_id(domain, s, g) in ds.done for s, g in _domain_pairs(domain))
    if finished:
        ds = records.pack(folder)
    records.write_manifest(folder, domain, complete=finished, settings=settings.to_dict(),
                           counts={"pairs": len(ds.pairs), "plans": len(ds.plans), "cells": len(ds.cells)})
    return ds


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


def _run_dask(todo: list[Job], settings: CollectSettings, workers: int, scheduler: str | None, write) -> None:
    """The jobs on a dask cluster: a LocalCluster on the loopback interface, or `scheduler`."""
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        # one single-threaded process per worker: the planners hold the GIL, and each process keeps
        # its own geometric-fact caches; loopback only, no dashboard
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, silence_logs=50)
    client = Client(cluster if cluster is not None else scheduler)
    try:
        futures = {client.submit(_run_job, job, settings, key=f"pair-{job.id}-{time.time_ns()}", pure=False): job
                   for job in todo}
        for fut in as_completed(futures):
            job = futures[fut]
            try:
                recs = fut.result()
            except Exception as e:  # noqa: BLE001 - a killed worker: the pair is recorded as failed
                recs = _crashed(job, e)
            write(job, recs)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _crashed(job: Job, e: BaseException) -> list[dict[str, Any]]:
    base = {"schema": records.SCHEMA, "domain": job.domain, "scene": job.scene,
            "code_version": records.CODE_VERSION, "goal": job.goal}
    return [dict(base, kind="cell", id=f"{job.id}/error", cell="error", allowed=[], status="failed",
                 failure="error", reason=f"worker lost: {type(e).__name__}: {e}", tools=[],
                 execution_time=None, plan_id=None, planning_s=0.0),
            dict(base, kind="pair", id=job.id, cells=1, planned=0, plans=0, wall_s=0.0, settings={})]


__all__ = ["Job", "jobs_for", "run", "check_resume"]
