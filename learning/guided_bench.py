"""The speed-up benchmark of tool guidance (`tamp bench`, bench/guided_speedup.py).

Every planner plans the same (goal, scene) problems in one run with the same time limit:

- `none`: today's combined planner (weighted A* with h_FF over every object, plan_tamp);
- `blind`: the same with uniform-cost search (the paper's uninformed baseline);
- `toolnet`, `relaxed`, `random`, `oracle`: plan_guided with that scorer (learning.guide), the same
  schedule, time split and in-search preference, so only the scorer differs.

Each run is one (problem, planner) in a fresh process (spawned; `isolate=False` runs in this one),
so its peak memory is its own and no run inherits another's in-memory caches. The disk caches of IK
answers and groundings are shared, so by default (`warm_up`) each problem is planned once with
`none` before the measured runs, unrecorded: every planner then meets the same warm caches (the
geometric questions each asks are still counted). The planners' order rotates from problem to
problem. Planning time runs from loading the scene to the validated plan, the scorer's prediction
included; loading ToolNet's checkpoint (torch, the model) and its word model (MiniLM, which embeds a new
object's name) is setup, recorded apart as `setup_s`, as a
planner that serves many problems holds its model loaded.

Results go to `<out>/journal.jsonl`: a settings line, then one line per problem holding every
planner's result, appended in one fsynced write as soon as the problem is done. A rerun with the same
settings skips the problems already there (an interrupted run resumes with nothing lost or
duplicated); other settings are refused. The report (`summary.md`, `summary.json`, `time.png`,
`branching.png`) covers every problem in the journal.

Effective branching factor: b* solves N = b* + b*^2 + ... + b*^d, N the nodes generated over every
search of the run, d the plan's length (steps); its limit for a perfectly informed search is 1.0.
Successors per expansion (generated / expanded) is given beside it: the paper's 37.29 -> 4.24 most
likely counted that.
"""

from __future__ import annotations

import json
import math
import resource
import statistics
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from tamp.errors import TampError

# the classical peers solve the symbolic part only (planners.classical_peers): reported in their own table
PEER_PLANNERS = {"lama-first": "lama", "pyperplan": "pyperplan"}
PLANNERS = ("none", "blind", "toolnet", "relaxed", "ploi", "random", "oracle", *PEER_PLANNERS)
DEFAULT_PLANNERS = ("none", "toolnet", "relaxed", "random", "oracle")
# where a run's time goes (TampStats; ik_s covers geometric facts in search and refinement)
TIME_PARTS = ("ground_s", "search_s", "ik_s", "motion_s", "refine_other_s", "validation_s", "simplify_s",
              "guide_score_s")
GOOD_WITHIN = 1.05     # anytime: a plan is good once its execution time is within 5 % of the best known
JOURNAL = "journal.jsonl"
FORMAT = "toolnet-guided-bench"
VERSION = 1
B_STAR = ("b* solves N = b* + b*^2 + ... + b*^d (N: nodes generated over every search of the run, d: the plan's "
          "steps; 1.0 is a perfectly informed search); succ/exp: nodes generated per node expanded")


@dataclass(frozen=True)
class BenchSettings:
    """What every run of a benchmark shares; a journal is resumed only under the same settings."""

    domain: str
    planners: tuple[str, ...] = DEFAULT_PLANNERS
    time_limit: float = 60.0
    seed: int = 0
    checkpoint: str | None = None       # toolnet's (None: learning/checkpoints/<domain>.pt)
    data: str = "data/plans"            # the oracle's tool table
    warm_up: bool = True
    isolate: bool = True
    anytime: bool = False               # every planner searches on after its first plan (time to a good plan)
    clutter: int = 1                    # each scene with about this many times its movable objects (tamp.clutter)
    gentest: str | None = None          # a GenTest folder: its cases' scene files are the problems (gentest_bench)
    preload: bool = True                # the planner's modules imported before the clock (preload_planner)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["planners"] = list(self.planners)
        return d


def parse_planners(text: str) -> tuple[str, ...]:
    """'none,toolnet' -> ('none', 'toolnet'); an unknown or repeated name is a TampError naming it."""
    from tamp.errors import suggest

    names = [n.strip() for n in (text or "").split(",") if n.strip()]
    if not names:
        raise TampError(f"--planners is empty; valid: {', '.join(PLANNERS)}")
    for n in names:
        if n not in PLANNERS:
            raise TampError(f"unknown planner '{n}' in --planners" + suggest(n, PLANNERS) + f"; valid: {', '.join(PLANNERS)}")
        if names.count(n) > 1:
            raise TampError(f"--planners names {n} twice")
    return tuple(names)


def problems(domain: str, scenes: Iterable[int] | None = None, goals: Iterable[str] | None = None) \
        -> list[tuple[int, str]]:
    """(scene, goal id) pairs, scene-major, every shipped scene and canonical goal unless narrowed; an
    unknown scene or goal is a TampError naming the valid ones."""
    from tamp.errors import suggest
    from tamp.goals import canonical_goals
    from tamp.scenes import list_scenes

    have = list_scenes(domain)
    keys = list(canonical_goals(domain))
    sc = list(dict.fromkeys(scenes)) if scenes else have
    for n in sc:
        if n not in have:
            raise TampError(f"no scene {n} in domain '{domain}'; valid: {', '.join(map(str, have))}")
    gs = list(dict.fromkeys(goals)) if goals else keys
    for g in gs:
        if g not in keys:
            raise TampError(f"unknown goal '{g}' for domain '{domain}'" + suggest(g, keys) + f"; valid: {', '.join(keys)}")
    return [(n, g) for n in sc for g in gs]


def problem_id(domain: str, scene: int, goal: str) -> str:
    return f"{domain}/{scene}/{goal}"


def check_planners(settings: BenchSettings) -> None:
    """Build each guided planner's scorer once, so a missing checkpoint or tool table is an error
    before any run starts."""
    from learning.guide import make_scorer

    for p in settings.planners:
        if p not in ("none", "blind", *PEER_PLANNERS):
            make_scorer(p, settings.domain, seed=settings.seed, checkpoint=settings.checkpoint, data=settings.data)


# ------------------------------------------------------------------------------- one run


# what a journal written before a setting existed ran under, where that is not the setting's default
LEGACY = {"preload": False}

# The modules the combined planner imports lazily: Drake's multibody, geometry and planning bindings,
# OMPL, the refiner and the validator (measured: 140 modules, 1.0-1.5 s, more in a process that
# has loaded torch first, whose many shared libraries slow every later extension's loading).
PLANNER_MODULES = ("drake_scenes.reach", "drake_scenes.world", "drake_scenes.ik", "drake_scenes.collision",
                   "drake_scenes.grasps", "drake_scenes.sweeps", "planners.tamp_search", "planners.task_search",
                   "planners.refine.plan", "planners.refine.context", "planners.refine.manip",
                   "planners.refine.move", "planners.refine.placing", "planners.refine.pull",
                   "planners.refine.ramp", "planners.refine.tip", "planners.refine.tools",
                   "planners.refine.printer", "planners.refine.level", "planners.refine.worlds",
                   "planners.motion", "planners.validate", "planners.simplify_plan", "planners.plan_prune",
                   "planners.tool_use", "planners.door_sweep", "planners.pull_path", "planners.routes",
                   "planners.surface", "planners.geo_drake", "planners.move_costs", "tamp.stance",
                   "ompl.geometric", "numpy.random")


def preload_planner() -> None:
    """Import what the combined planner would import on its first problem, so that a run's clock
    measures planning and not a process's start-up (as in a planner that serves many problems);
    the same for every planner."""
    import importlib

    for m in PLANNER_MODULES:
        importlib.import_module(m)


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0   # Linux: KiB


def run_one(settings: BenchSettings, scene: int, goal: str, planner: str) -> dict[str, Any]:
    """Plan one problem with one planner in this process: a record of what happened (never raises for
    a planning failure or a bad problem; those are recorded)."""
    import logging

    import pydrake.common  # noqa: F401  (its logger hook carries the level to Drake's C++ log)

    logging.getLogger("drake").setLevel(logging.WARNING)
    from planners.search_stats import effective_branching_factor
    from planners.tamp_search import plan_tamp, tools_used
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state

    rec: dict[str, Any] = {"planner": planner, "solved": False}
    if planner in PEER_PLANNERS:
        rec.update(_run_peer(settings, scene, goal, planner))
        rec["peak_mb"] = round(_peak_mb(), 1)
        return rec
    try:
        ts = time.perf_counter()
        scorer = None
        if planner not in ("none", "blind"):
            from learning.guide import make_scorer

            scorer = make_scorer(planner, settings.domain, seed=settings.seed, checkpoint=settings.checkpoint,
                                 data=settings.data)
            if hasattr(scorer, "warm"):
                scorer.warm()   # the word model for new names is part of the loaded guide, like its checkpoint
        if settings.clutter > 1:
            bench_scene(settings, scene)    # generated and shape-checked before the clock starts (then cached)
        if settings.preload:
            preload_planner()
        rec["setup_s"] = round(time.perf_counter() - ts, 3)
        t0, c0 = time.perf_counter(), time.process_time()
        sc = bench_scene(settings, scene)
        g = goal_from_key(settings.domain, goal, initial_state(sc))
        if scorer is None:
            res = plan_tamp(sc, g, seed=settings.seed, time_limit=settings.time_limit, started=t0,
                            method="ucs" if planner == "blind" else "wastar", anytime=settings.anytime)
            attempts: list = []
        else:
            from planners.guidance import plan_guided

            gr = plan_guided(sc, g, scorer, time_limit=settings.time_limit, seed=settings.seed, started=t0,
                             anytime=settings.anytime)
            res, attempts = gr.result, [a.to_dict() for a in gr.attempts]
        rec["planning_s"] = round(time.perf_counter() - t0, 3)
        rec["cpu_s"] = round(time.process_time() - c0, 3)
        s = res.stats
        rec.update(solved=res.solved, reason=res.reason, stats=s.to_dict(), attempts=attempts)
        if res.solved:
            r = res.refined
            rec.update(actions=len(r.steps), duration=round(r.duration, 3), tools=tools_used(sc, r.plan, g),
                       steps=[str(x.step) for x in r.steps],
                       b_star=effective_branching_factor(s.nodes_generated, len(r.steps)) if r.steps else None)
    except TampError as e:      # a scorer without an answer for this problem (the oracle), a bad input
        rec.update(reason=f"input: {e}", error=True)
    except Exception as e:  # noqa: BLE001 - one run's crash is a recorded failure, not the end of the benchmark
        rec.update(reason=f"crash: {type(e).__name__}: {e}", error=True)
    rec["peak_mb"] = round(_peak_mb(), 1)
    return rec


def bench_clutter(settings: BenchSettings, scene: int):
    """The problem's scene as a tamp.clutter.Clutter: the shipped scene at clutter 1, else its
    cluttered variant with the extras in a shape conflict on Drake's geometry dropped; the same
    settings give the same scene in every run (cached per process)."""
    from tamp.clutter import cluttered

    if settings.gentest is not None:
        from learning.gentest_bench import case_clutter

        return case_clutter(settings.gentest, settings.domain, int(scene))
    conflicts = None
    if settings.clutter > 1:
        from drake_scenes.scene_check import shape_conflicts as conflicts
    return cluttered(settings.domain, scene, settings.clutter, settings.seed, conflicts)


def bench_scene(settings: BenchSettings, scene: int):
    """The problem's scene (bench_clutter's)."""
    return bench_clutter(settings, scene).scene


def clutter_counts(settings: BenchSettings, scenes: Iterable[int]) -> dict[int, tuple[int, int]]:
    """scene -> (movable objects in the shipped scene, in the benchmark's variant)."""
    return {n: (c.movable, c.objects) for n in dict.fromkeys(scenes) for c in [bench_clutter(settings, n)]}


def _run_peer(settings: BenchSettings, scene: int, goal: str, planner: str) -> dict[str, Any]:
    """A classical peer on the problem's symbolic part (the metric stand-in deciding the geometric facts,
    as `tamp plan --symbolic --fast-facts`): the time covers loading the scene, grounding the export
    and the peer's own run; `solved` means its plan replays to the goal in our action model."""
    from planners.classical_peers import solve_with_peer
    from planners.search_stats import effective_branching_factor
    from tamp.actions import model_for
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state

    try:
        if settings.clutter > 1:
            bench_scene(settings, scene)
        t0 = time.perf_counter()
        st = initial_state(bench_scene(settings, scene))
        model = model_for(st)
        g = goal_from_key(settings.domain, goal, st)
        model_s = time.perf_counter() - t0
        ours = _our_symbolic(st, g, model, settings.time_limit)
        ours["time_s"] = round(ours["time_s"] + model_s, 4)
        t0 = time.perf_counter() - model_s      # the peer's time counts the same scene loading, not our search
        r = solve_with_peer(model, st, g, PEER_PLANNERS[planner], max(1.0, settings.time_limit - (time.perf_counter() - t0)))
        wall = time.perf_counter() - t0
    except TampError as e:
        return {"reason": f"input: {e}", "error": True}
    except Exception as e:  # noqa: BLE001 - one run's crash is a recorded failure, not the end of the benchmark
        return {"reason": f"crash: {type(e).__name__}: {e}", "error": True}
    out: dict[str, Any] = {"symbolic_only": True, "peer": r, "ours": ours, "planning_s": round(wall, 3),
                           "solved": r.get("status") == "solved" and r.get("replayed") is True,
                           "reason": r.get("status") if r.get("replayed", True) is True else f"replay: {r['replayed']}"}
    if out["solved"]:
        out.update(actions=r["length"], cost=r["cost"])
        if r.get("generated") and r["length"]:
            out["b_star"] = effective_branching_factor(r["generated"], r["length"])
    return out


def _our_symbolic(state, goal, model, time_limit: float) -> dict[str, Any]:
    """Our weighted A* (h_FF) on the same symbolic problem as a peer, for the symbolic table."""
    from planners.task_search import search

    t = time.perf_counter()
    res = search(state, goal, "wastar", model=model, time_budget=time_limit)
    s = res.stats
    return {"status": "solved" if res.solved else s.reason, "time_s": time.perf_counter() - t,
            "expanded": s.expanded, "generated": s.generated, "length": s.depth if res.solved else None,
            "cost": round(s.cost, 6) if res.solved else None,
            "b_star": s.branching_factor if res.solved else None}


def _run_isolated(settings: BenchSettings, scene: int, goal: str, planner: str) -> dict[str, Any]:
    """run_one in a fresh spawned process (its own memory, no in-memory cache from earlier runs)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn")) as ex:
        try:
            return ex.submit(run_one, settings, scene, goal, planner).result()
        except Exception as e:  # noqa: BLE001 - a worker that died (memory) is a recorded failure
            return {"planner": planner, "solved": False, "reason": f"crash: the worker died ({type(e).__name__}: {e})",
                    "error": True}


# ------------------------------------------------------------------------------- the journal


def read_journal(out: Path) -> tuple[dict[str, Any] | None, list[dict[str, Any]]]:
    """(settings line, problem lines) of `<out>/journal.jsonl`; a torn last line (an interrupted
    write) is dropped and the file rewritten without it."""
    from tamp.files import read_records

    records = read_records(out / JOURNAL)
    head = None
    for r in records:
        if r.get("kind") == "settings":
            head = r
    return head, [r for r in records if r.get("kind") == "problem"]


def _append(out: Path, rec: dict[str, Any]) -> None:
    from tamp.files import append_record

    append_record(out / JOURNAL, rec)


def open_journal(out: Path, settings: BenchSettings) -> list[dict[str, Any]]:
    """The problem lines already in `out`'s journal (a new journal gets the settings line); a journal
    written under other settings is a TampError naming what differs."""
    out.mkdir(parents=True, exist_ok=True)
    head, rows = read_journal(out)
    want = settings.to_dict()
    if head is None:
        if rows:
            raise TampError(f"{out / JOURNAL} has results but no settings line; move it away to start over")
        _append(out, {"kind": "settings", "format": FORMAT, "version": VERSION, **want})
        return []
    if head.get("format") != FORMAT:
        raise TampError(f"{out / JOURNAL} is not a guided-planning benchmark journal")
    diff = _settings_diff(head, settings)
    if diff:
        raise TampError(f"{out / JOURNAL} was written with other settings ({'; '.join(diff)}): give another --out "
                        "or the same settings to resume")
    return rows


def _settings_diff(head: dict[str, Any], settings: BenchSettings, ours: str = "now") -> list[str]:
    """What a journal's settings line says that `settings` do not ('time_limit 30.0 there, 60.0 now';
    `ours` names where `settings` come from)."""
    # a journal from before a setting existed ran under that setting's default (or its LEGACY value)
    defaults = {**BenchSettings(settings.domain).to_dict(), **LEGACY}
    return [f"{k} {head.get(k, defaults[k])!r} there, {v!r} {ours}" for k, v in settings.to_dict().items()
            if head.get(k, defaults[k]) != v]


def read_run(out: Path) -> tuple[BenchSettings, list[dict[str, Any]]]:
    """(the settings `out`'s journal was written under, its problem lines); a setting it predates
    reads as its default or LEGACY value; no journal there is a TampError."""
    head, rows = read_journal(out)
    if head is None:
        raise TampError(f"no benchmark journal at {out / JOURNAL}: run `tamp bench` with --out {out} first")
    if head.get("format") != FORMAT:
        raise TampError(f"{out / JOURNAL} is not a guided-planning benchmark journal")
    names = {f.name for f in fields(BenchSettings)}
    kept = {**LEGACY, **{k: v for k, v in head.items() if k in names}}
    kept["planners"] = tuple(kept.get("planners", DEFAULT_PLANNERS))
    return BenchSettings(**kept), rows


def journal_settings(out: Path) -> BenchSettings:
    """The settings a journal was written under; no journal there is a TampError."""
    return read_run(Path(out))[0]


def merge_journals(out: Path, others: Sequence[Path]) -> int:
    """Append to `out`'s journal the problem lines of other journals written under the same settings
    (parts of one benchmark run in parallel, each in its own folder); a problem `out` already holds
    keeps its own line. Returns how many lines were added; other settings are a TampError naming them."""
    out = Path(out)
    settings, rows = read_run(out)
    have = {r["id"] for r in rows}
    added = 0
    for other in others:
        other = Path(other)
        if other.resolve() == out.resolve():
            raise TampError(f"--merge {other} is the --out folder itself")
        head, theirs = read_journal(other)
        if head is None:
            raise TampError(f"no benchmark journal at {other / JOURNAL} to merge")
        diff = _settings_diff(head, settings, ours="in --out")
        if diff:
            raise TampError(f"{other / JOURNAL} was written with other settings than {out / JOURNAL} "
                            f"({'; '.join(diff)}): only parts of one run merge")
        for r in theirs:
            if r["id"] not in have:
                _append(out, r)
                have.add(r["id"])
                added += 1
    return added


# ------------------------------------------------------------------------------- the run


def run_bench(out: str | Path, settings: BenchSettings, todo: Sequence[tuple[int, str]],
              on_problem: Callable[[int, int, dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    """Run every planner on every problem of `todo` not yet in the journal; every problem line of the
    journal (earlier runs included) is returned."""
    out = Path(out)
    rows = open_journal(out, settings)
    done = {r["id"] for r in rows}
    run = _run_isolated if settings.isolate else run_one
    for k, (scene, goal) in enumerate(todo):
        pid = problem_id(settings.domain, scene, goal)
        if pid in done:
            continue
        warm = None
        if settings.warm_up:
            tw = time.perf_counter()
            w = run(settings, scene, goal, "none")
            warm = {"solved": w.get("solved"), "wall_s": round(time.perf_counter() - tw, 3)}
        n = len(settings.planners)
        order = list(settings.planners[k % n:] + settings.planners[:k % n])
        results = {p: run(settings, scene, goal, p) for p in order}
        row = {"kind": "problem", "id": pid, "scene": scene, "goal": goal, "order": order, "warm_up": warm,
               "results": {p: results[p] for p in settings.planners}}
        _append(out, row)
        rows.append(row)
        done.add(pid)
        if on_problem is not None:
            on_problem(len(done), len(todo), row)
    return rows


# ------------------------------------------------------------------------------- the report


def _median(xs: list[float]) -> float | None:
    return round(statistics.median(xs), 4) if xs else None


def _pct(xs: list[float], q: float) -> float | None:
    if not xs:
        return None
    ys = sorted(xs)
    return round(ys[min(len(ys) - 1, max(0, math.ceil(q * len(ys)) - 1))], 4)


def summarise(rows: list[dict[str, Any]], planners: Sequence[str], time_limit: float,
              table_best: dict[tuple[int, str], float] | None = None) -> dict[str, Any]:
    """Figures per planner over the problems in `rows`. Times over every problem count an unsolved one
    at the time limit; speed-ups and execution-time ratios are medians over the problems that both
    the planner and `none` solved."""
    out: dict[str, Any] = {"problems": len(rows), "time_limit": time_limit, "b_star": B_STAR, "planners": {}}
    peers = [p for p in planners if p in PEER_PLANNERS]
    planners = [p for p in planners if p not in PEER_PLANNERS]
    if peers:
        out["symbolic"] = symbolic_summary(rows, peers)
    if any((r["results"].get(p) or {}).get("stats", {}).get("anytime") for r in rows for p in planners):
        out["anytime"] = anytime_summary(rows, planners, time_limit, table_best)
    for p in planners:
        every = [r["results"].get(p) for r in rows if r["results"].get(p) is not None]
        # a planner that has no answer for a problem (the oracle without a tool-table entry) is not
        # counted as failing it: the problem is left out of its figures and counted apart
        rs = [x for x in every if not _not_applicable(x)]
        ok = [x for x in rs if x.get("solved")]
        times = [x.get("planning_s", time_limit) if x.get("solved") else time_limit for x in rs]
        st = [x.get("stats") or {} for x in rs]
        speed, qual = [], []
        for r in rows:
            a, b = r["results"].get("none"), r["results"].get(p)
            if a and b and a.get("solved") and b.get("solved") and b.get("planning_s") and not _not_applicable(b):
                speed.append(a["planning_s"] / b["planning_s"])
                if a.get("duration"):
                    qual.append(b["duration"] / a["duration"])
        guided = [s for s in st if s.get("guide")]
        out["planners"][p] = {
            "runs": len(rs), "solved": len(ok), "errors": sum(bool(x.get("error")) for x in rs),
            "not_applicable": len(every) - len(rs),
            "median_s": _median(times), "mean_s": round(statistics.fmean(times), 4) if times else None,
            "p90_s": _pct(times, 0.9), "max_s": round(max(times), 4) if times else None,
            "median_s_solved": _median([x["planning_s"] for x in ok]),
            "speedup_vs_none": _median(speed) if p != "none" else 1.0,
            "execution_s": _median([x["duration"] for x in ok]),
            "execution_ratio_vs_none": _median(qual) if p != "none" else 1.0,
            "attempts_mean": round(statistics.fmean([s.get("guide_attempts", 0) for s in guided]), 3) if guided else None,
            "first_attempt_share": round(sum(s.get("guide_attempt") == 1 for s in guided) / len(guided), 3)
            if guided else None,
            "full_problem_share": round(sum(bool(s.get("guide_full")) for s in guided) / len(guided), 3) if guided else None,
            "b_star": _median([x["b_star"] for x in ok if x.get("b_star")]),
            "successors_per_expansion": _median([s["nodes_generated"] / s["nodes_expanded"]
                                                 for s in st if s.get("nodes_expanded")]),
            "nodes_expanded": _median([s.get("nodes_expanded", 0) for s in st if s]),
            "nodes_generated": _median([s.get("nodes_generated", 0) for s in st if s]),
            "geometric_questions": _median([s.get("geometric_questions", 0) for s in st if s]),
            "refinements_tried": _median([s.get("refinements_tried", 0) for s in st if s]),
            "refinements_failed": _median([s.get("refinements_failed", 0) for s in st if s]),
            "motions": _median([s.get("motions", 0) for s in st if s]),
            "score_s": _median([s.get("guide_score_s", 0.0) for s in guided]),
            "setup_s": _median([x["setup_s"] for x in rs if "setup_s" in x]),
            "peak_mb": _median([x["peak_mb"] for x in rs if "peak_mb" in x]),
            "cpu_s": _median([x["cpu_s"] for x in rs if "cpu_s" in x]),
            "time_split": {**{k: _median([s.get(k, 0.0) for s in st if s]) for k in TIME_PARTS},
                           # loading the scene, building the Drake worlds and oracle, bookkeeping
                           "rest_s": _median([x["planning_s"] - sum(x["stats"].get(k, 0.0) for k in TIME_PARTS)
                                              for x in rs if x.get("stats") and "planning_s" in x])},
        }
    base = out["planners"].get("none", {}).get("median_s")
    for s in out["planners"].values():     # none's median time over the planner's (both over every problem)
        s["median_ratio_vs_none"] = round(base / s["median_s"], 4) if base and s["median_s"] else None
    return out


def _not_applicable(rec: dict[str, Any]) -> bool:
    """A run refused for want of an input the planner needs for this problem (the oracle's table entry)."""
    return bool(rec.get("error")) and str(rec.get("reason", "")).startswith("input: the oracle guide has no")


def symbolic_summary(rows: list[dict[str, Any]], peers: Sequence[str]) -> dict[str, Any]:
    """The symbolic part only: each classical peer and our own search on the same model (run beside
    the first peer), solved (replayed to the goal), time, expansions, plan length and cost."""
    def figures(recs: list[dict[str, Any]]) -> dict[str, Any]:
        ok = [x for x in recs if x.get("status") == "solved" and x.get("replayed", True) is True]
        return {"runs": len(recs), "solved": len(ok), "median_s": _median([x["time_s"] for x in recs if "time_s" in x]),
                "max_s": round(max(x["time_s"] for x in recs if "time_s" in x), 4) if any("time_s" in x for x in recs)
                else None,
                "export_s": _median([x["export_s"] for x in recs if "export_s" in x]),
                "expanded": _median([x["expanded"] for x in ok if x.get("expanded") is not None]),
                "generated": _median([x["generated"] for x in ok if x.get("generated") is not None]),
                "length": _median([x["length"] for x in ok if x.get("length") is not None]),
                "cost": _median([x["cost"] for x in ok if x.get("cost") is not None]),
                "b_star": _median([x["b_star"] for x in ok if x.get("b_star")])}

    out = {"ours (wastar h_FF)": figures([r["results"][peers[0]]["ours"] for r in rows
                                          if (r["results"].get(peers[0]) or {}).get("ours")])}
    for p in peers:
        recs = []
        for r in rows:
            x = r["results"].get(p) or {}
            if x.get("peer") is not None:
                y = dict(x["peer"])
                y["time_s"] = x.get("planning_s", y.get("time_s"))
                y["b_star"] = x.get("b_star")
                recs.append(y)
        out[p] = figures(recs)
    return out


def _good_time(rec: dict[str, Any], ref: float) -> float | None:
    """When a run's first plan within GOOD_WITHIN of `ref` was accepted (None: it never had one)."""
    for t, d in (rec.get("stats") or {}).get("accepted") or []:
        if d <= GOOD_WITHIN * ref + 1e-9:
            return float(t)
    return None


def anytime_summary(rows: list[dict[str, Any]], planners: Sequence[str], time_limit: float,
                    table_best: dict[tuple[int, str], float] | None = None) -> dict[str, Any]:
    """Time to a good plan: per problem the best execution time known (the tool table's best where
    given, and every plan accepted in this run) is the reference; a planner's time is that of its first
    validated plan within 5 % of it, the time limit when it had none. Speed-up: the median over
    problems where both reached one of none's time / the planner's."""
    refs: dict[str, float] = {}
    for r in rows:
        ds = [d for p in planners for _, d in ((r["results"].get(p) or {}).get("stats") or {}).get("accepted") or []]
        if table_best and (r["scene"], r["goal"]) in table_best:
            ds.append(table_best[(r["scene"], r["goal"])])
        if ds:
            refs[r["id"]] = min(ds)
    out: dict[str, Any] = {"within": GOOD_WITHIN, "reference": "table" if table_best else "run", "planners": {}}
    for p in planners:
        times, speed, reached = [], [], 0
        for r in rows:
            if r["id"] not in refs or p not in r["results"]:
                continue
            t = _good_time(r["results"][p], refs[r["id"]])
            reached += t is not None
            times.append(time_limit if t is None else t)
            tn = _good_time(r["results"].get("none") or {}, refs[r["id"]])
            if t and tn:
                speed.append(tn / t)
        out["planners"][p] = {"problems": len(times), "reached": reached, "median_s": _median(times),
                              "p90_s": _pct(times, 0.9), "speedup_vs_none": _median(speed) if p != "none" else 1.0}
    return out


def _f(v, fmt: str = "{:.2f}") -> str:
    return "-" if v is None else fmt.format(v)


def markdown(summary: dict[str, Any], settings: BenchSettings) -> str:
    """The summary as a Markdown table with its definitions."""
    lines = [f"# Guided planning benchmark: {settings.domain}, {summary['problems']} problem(s), "
             f"{settings.time_limit:g} s per run, seed {settings.seed}" + (", anytime" if settings.anytime else "") +
             (f", clutter x{settings.clutter}" if settings.clutter > 1 else "") +
             (f", GenTest cases of {settings.gentest}" if settings.gentest else ""), "",
             "| planner | solved | median s | mean s | p90 s | max s | speed-up vs none | exec s | exec vs none "
             "| attempts | 1st attempt | b* | succ/exp | nodes gen. | geo. questions | refinements (failed) | peak MB |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for p, s in summary["planners"].items():
        lines.append(
            f"| {p} | {s['solved']}/{s['runs']} | {_f(s['median_s'])} | {_f(s['mean_s'])} | {_f(s['p90_s'])} | "
            f"{_f(s['max_s'])} | {_f(s['speedup_vs_none'], '{:.2f}x')} | {_f(s['execution_s'])} | "
            f"{_f(s['execution_ratio_vs_none'], '{:.3f}')} | {_f(s['attempts_mean'])} | "
            f"{_f(s['first_attempt_share'], '{:.0%}')} | {_f(s['b_star'], '{:.3f}')} | "
            f"{_f(s['successors_per_expansion'], '{:.1f}')} | {_f(s['nodes_generated'], '{:.0f}')} | "
            f"{_f(s['geometric_questions'], '{:.0f}')} | {_f(s['refinements_tried'], '{:.0f}')} "
            f"({_f(s['refinements_failed'], '{:.0f}')}) | {_f(s['peak_mb'], '{:.0f}')} |")
    lines += ["", "Where the time goes (median seconds per run, every attempt summed):", "",
              "| planner | " + " | ".join(k[:-2].replace("_", " ") for k in TIME_PARTS) + " | rest |",
              "|---|" + "---|" * (len(TIME_PARTS) + 1)]
    for p, s in summary["planners"].items():
        split = s.get("time_split") or {}
        lines.append(f"| {p} | " + " | ".join(_f(split.get(k)) for k in (*TIME_PARTS, "rest_s")) + " |")
    lines += ["", "rest: loading the scene, building the Drake worlds and the oracle, and bookkeeping (the run's "
              "time less the parts)."]
    na = {p: s["not_applicable"] for p, s in summary["planners"].items() if s.get("not_applicable")}
    if na:
        lines += ["", "Left out (no answer for the problem, e.g. the oracle without a tool-table entry: the collection "
                  "planned no cell of the pair): " + ", ".join(f"{p} {n} problem(s)" for p, n in na.items())]
    lines += ["", "Times: wall seconds from loading the scene to the validated plan (the scorer's prediction "
              "included, loading ToolNet's checkpoint not); an unsolved run counts at the time limit. Speed-up: "
              "the median over problems both solved of none's time / the planner's; exec: the plan's execution "
              "time (median), and its median ratio to none's. Attempts: object-set attempts run (mean); 1st "
              "attempt: the share solved by the first. Medians of nodes, questions and refinements are over "
              "every run, all attempts summed.", "", B_STAR, ""]
    if summary.get("by_gentest_type"):
        from learning.gentest_bench import by_type_markdown

        lines += by_type_markdown(summary["by_gentest_type"])
    if summary.get("anytime"):
        a = summary["anytime"]
        lines += ["## Time to a good plan (anytime)", "",
                  f"A good plan: execution time within {100 * (a['within'] - 1):.0f} % of the best known for the "
                  f"problem ({'the tool table' + chr(39) + 's best and ' if a['reference'] == 'table' else ''}every plan "
                  "accepted in this run); a run without one counts at the time limit.", "",
                  "| planner | reached | median s | p90 s | speed-up vs none |", "|---|---|---|---|---|"]
        for p, x in a["planners"].items():
            lines.append(f"| {p} | {x['reached']}/{x['problems']} | {_f(x['median_s'])} | {_f(x['p90_s'])} | "
                         f"{_f(x['speedup_vs_none'], '{:.2f}x')} |")
        lines.append("")
    if summary.get("symbolic"):
        lines += ["## The symbolic part only (classical peers)", "",
                  "Each peer solves the grounded STRIPS export of the same problem, the metric stand-in deciding "
                  "the geometric facts (`tamp plan --symbolic --fast-facts`); nothing is refined in Drake. Time: "
                  "loading the scene, grounding, the export and the peer's run (ours: our search instead). "
                  "Solved: the plan replays to the goal in our action model.", "",
                  "| planner | solved | median s | max s | export s | expanded | generated | steps | cost | b* |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for p, x in summary["symbolic"].items():
            lines.append(f"| {p} | {x['solved']}/{x['runs']} | {_f(x['median_s'])} | {_f(x['max_s'])} | "
                         f"{_f(x['export_s'])} | {_f(x['expanded'], '{:.0f}')} | {_f(x['generated'], '{:.0f}')} | "
                         f"{_f(x['length'], '{:.0f}')} | {_f(x['cost'], '{:.1f}')} | {_f(x['b_star'], '{:.3f}')} |")
        lines.append("")
    return "\n".join(lines)


def plots(rows: list[dict[str, Any]], summary: dict[str, Any], out: Path, settings: BenchSettings) -> list[Path]:
    """time.png (planning time per planner, every problem) and branching.png (b* and successors per
    expansion per planner)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(summary["planners"])
    paths = []
    fig, ax = plt.subplots(figsize=(1.4 * len(names) + 3, 4))
    data = [[(r["results"][p].get("planning_s", settings.time_limit) if r["results"][p].get("solved")
              else settings.time_limit) for r in rows if p in r["results"]] for p in names]
    ax.boxplot(data, tick_labels=names, showmeans=True)
    ax.axhline(settings.time_limit, color="grey", ls="--", lw=0.8, label="time limit (unsolved)")
    ax.set_yscale("log")
    ax.set_ylabel("planning time (s, log)")
    ax.set_title(f"{settings.domain}: planning time per planner, {len(rows)} problem(s)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    paths.append(out / "time.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(2.4 * len(names) + 2, 3.8))
    for ax, key, label in ((axes[0], "b_star", "b* (median)"),
                           (axes[1], "successors_per_expansion", "successors per expansion (median)")):
        vals = [summary["planners"][p][key] or 0.0 for p in names]
        ax.bar(names, vals, color="tab:blue")
        ax.set_title(label, fontsize=10)
        for i, v in enumerate(vals):
            ax.text(i, v, f"{v:.2f}", ha="center", va="bottom", fontsize=8)
    fig.suptitle(f"{settings.domain}: effective branching factor", fontsize=10)
    fig.tight_layout()
    paths.append(out / "branching.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths


def table_best(settings: BenchSettings) -> dict[tuple[int, str], float] | None:
    """The tool table's best execution time per (scene, goal) of the settings' data set (None when
    there is no collected table: the run's own plans are then the reference)."""
    from learning.data import labels_by_pair, load_dataset

    try:
        ds = load_dataset(settings.data, settings.domain)
    except TampError:
        return None
    return {k: v.best_time for k, v in labels_by_pair(ds).items()} or None


def growth_report(out: str | Path, runs: Sequence[tuple[int, Sequence[dict[str, Any]], dict[int, tuple[int, int]]]],
                  planners: Sequence[str], time_limit: float) -> tuple[dict[str, Any], list[Path]]:
    """How each planner's cost grows with scene size: `runs` holds (clutter factor, its journal rows,
    scene -> (movable objects shipped, in the variant)). Only the problems every factor ran count.
    Writes growth.md, growth.json and cost_vs_size.png (median time per planner against the median
    number of movable objects) under `out`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tamp.files import atomic_write

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    common = set.intersection(*({r["id"] for r in rows} for _, rows, _ in runs)) if runs else set()
    planners = [p for p in planners if p not in PEER_PLANNERS]
    table: dict[str, Any] = {"problems": len(common), "time_limit": time_limit, "factors": []}
    for k, rows, counts in runs:
        rs = [r for r in rows if r["id"] in common]
        summ = summarise(rs, planners, time_limit)
        objs = [counts[r["scene"]][1] for r in rs if r["scene"] in counts]
        base = [counts[r["scene"]][0] for r in rs if r["scene"] in counts]
        table["factors"].append({"clutter": k, "objects": _median(objs), "shipped_objects": _median(base),
                                 "planners": {p: {x: summ["planners"][p][x] for x in
                                                  ("solved", "runs", "median_s", "p90_s", "speedup_vs_none",
                                                   "geometric_questions", "nodes_generated")}
                                              for p in planners}})
    f0 = table["factors"][0] if table["factors"] else None
    lines = [f"# Cost against scene size: {len(common)} problem(s) run at every clutter factor, "
             f"{time_limit:g} s per run", "",
             "| clutter | movable objects (median) | " + " | ".join(f"{p} median s (solved)" for p in planners) +
             " | " + " | ".join(f"{p} vs none" for p in planners if p != "none") + " |",
             "|---|---|" + "---|" * (2 * len(planners) - ("none" in planners))]
    for f in table["factors"]:
        ps = f["planners"]
        lines.append(f"| x{f['clutter']} | {_f(f['objects'], '{:.0f}')} | " +
                     " | ".join(f"{_f(ps[p]['median_s'])} ({ps[p]['solved']}/{ps[p]['runs']})" for p in planners) +
                     " | " + " | ".join(_f(ps[p]["speedup_vs_none"], "{:.2f}x") for p in planners if p != "none") + " |")
    if f0 and len(table["factors"]) > 1:
        lines += ["", "Growth of the median time from the first factor to the last: " + ", ".join(
            f"{p} {_f(table['factors'][-1]['planners'][p]['median_s'] / f0['planners'][p]['median_s'], '{:.2f}x')}"
            for p in planners if f0["planners"][p]["median_s"])]
    lines += ["", "Clutter: tamp.clutter (copies of the scene's tools and distractors placed by the scene loader, "
              "none of a goal's objects or supports; extras in a shape conflict on Drake's geometry dropped). "
              "A factor asks for that many times the movable objects; the table gives what fitted.", ""]
    paths = [atomic_write(out / "growth.md", "\n".join(lines)),
             atomic_write(out / "growth.json", json.dumps(table, indent=1))]
    fig, ax = plt.subplots(figsize=(6, 4))
    for p in planners:
        xs = [f["objects"] for f in table["factors"]]
        ys = [f["planners"][p]["median_s"] for f in table["factors"]]
        ax.plot(xs, ys, marker="o", label=p)
    ax.set_xlabel("movable objects in the scene (median)")
    ax.set_ylabel("median planning time (s)")
    ax.set_title(f"cost against scene size, {len(common)} problem(s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "cost_vs_size.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return table, paths


def write_report(out: str | Path, rows: list[dict[str, Any]], settings: BenchSettings) -> tuple[dict[str, Any], list[Path]]:
    """summary.md, summary.json and the plots under `out`, each written atomically."""
    from tamp.files import atomic_write

    out = Path(out)
    summary = summarise(rows, settings.planners, settings.time_limit, table_best(settings) if settings.anytime else None)
    if settings.gentest is not None:
        from learning.gentest_bench import by_type, case_types

        summary["by_gentest_type"] = by_type(rows, settings.planners, settings.time_limit, case_types(settings.gentest))
    md = markdown(summary, settings)
    paths = [atomic_write(out / "summary.md", md),
             atomic_write(out / "summary.json", json.dumps({"settings": settings.to_dict(), **summary}, indent=1))]
    if rows and summary["planners"]:        # a run of the classical peers alone has only its symbolic table
        paths += plots(rows, summary, out, settings)
    return summary, paths


__all__ = ["PLANNERS", "PEER_PLANNERS", "DEFAULT_PLANNERS", "GOOD_WITHIN", "symbolic_summary", "anytime_summary", "table_best",
           "bench_clutter", "bench_scene", "clutter_counts", "growth_report", "BenchSettings", "parse_planners", "problems", "check_planners", "run_one",
           "run_bench", "read_journal", "open_journal", "journal_settings", "read_run", "merge_journals", "summarise", "markdown", "plots", "write_report"]
