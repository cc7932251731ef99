"""Tool guidance for the combined planner: tool scorers and incremental object sets (PLOI's schedule).

A `ToolScorer` gives a likelihood to every candidate tool of a (goal, scene) and to "no tool"
(`NO_TOOL`). `plan_guided` turns it into a sequence of planning attempts over growing object sets,
complete by construction:

- The candidates are the tools present that the goal does not name (goal objects, required
  instruments and the caller's `require` are always allowed; the caller's `exclude` never is).
- `tool_schedule` (pure logic) orders them by likelihood and builds the attempts as PLOI does:
  scores are normalised by the most likely tool's (p_t / max p, floored at `epsilon`); a threshold
  starts at `gamma` and is multiplied by `gamma` until some tool not yet allowed scores at least
  that much; those tools are added and the next attempt is planned. When "no tool" is strictly the
  most likely, a first attempt allows no tool at all. Once the threshold falls below `epsilon`,
  or after `max_attempts - 1` reduced attempts, the last attempt is the full problem (no tool kept
  out). Each set contains the previous one, so the attempts widen in likelihood order.
- An attempt is `plan_tamp(exclude=<candidates not allowed>)`: the tools kept out stay in the
  world as obstacles and are never acted on. It fails when there is no symbolic plan, when every
  proposal fails refinement or validation, or when its time is up; then the next attempt runs.
  A wrong prediction costs time, never a plan the full problem would have found in its time.
- Time (`TimeSplit`): the scorer runs first, inside the limit. Of what is left, `full_share` (half
  by default) is kept for the full problem whatever happens; the reduced attempts divide the rest
  evenly among those still to run, and time an attempt does not use (a reduced set with no
  symbolic plan fails in milliseconds) passes on to the next ones and finally to the full problem.
  So the full problem gets at least `full_share` of the limit (less the scoring time), and the
  first attempt, the likeliest, gets the most a reduced attempt can. A reduced attempt whose
  share would be under `min_attempt_s` is skipped.
- Within every attempt's searches, actions on likely tools come first (`ToolPreference`, a
  refinement of the method's own order) unless `prefer_tools=False`.

Same seed, same scores: the same attempts and the same plan. The scorers here need no learning:
`RandomScorer` (a seeded random order, the floor), `RelaxedScorer` (relaxed-plan relevance from
`planners.tool_use.analyse_tools`, PLOI-like without learning). ToolNet's scorer and the tool
table's oracle live in learning/guide.py (`planners` never imports torch or `learning`).
"""

from __future__ import annotations

import math
import random
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from planners.tamp_search import TampResult, TampStats
from tamp.errors import TampError
from tamp.goals import Goal
from tamp.scenes import Scene
from tamp.state import State

NO_TOOL = "no_tool"     # the same name as learning.dataset.labels.NO_TOOL (a test keeps them equal)


# ------------------------------------------------------------------------------- the scorer interface


@dataclass(frozen=True)
class ToolQuery:
    """What a scorer is asked about: a scene, its initial state, the goal, the candidate tools (in the
    catalogue's order) and the geometric oracle the planner uses (Drake facts, or the metric stand-in
    with fast facts), for scorers that ask geometric questions (answers are shared with planning)."""

    scene: Scene
    state: State
    goal: Goal
    candidates: tuple[str, ...]
    oracle: Any = None


@runtime_checkable
class ToolScorer(Protocol):
    """Likelihoods of the candidate tools and of NO_TOOL for a query. `name` names the guide in the
    planner's output (toolnet, relaxed, random, oracle...). A candidate left out scores 0."""

    name: str

    def score(self, query: ToolQuery) -> Mapping[str, float]: ...


def checked_scores(scorer: ToolScorer, query: ToolQuery) -> dict[str, float]:
    """The scorer's likelihoods of the candidates and NO_TOOL, each a finite number >= 0 (others dropped)."""
    raw = scorer.score(query)
    if not isinstance(raw, Mapping):
        raise TampError(f"tool scorer {getattr(scorer, 'name', scorer)!r} returned {type(raw).__name__}, "
                        "not a mapping of tool names to likelihoods")
    out: dict[str, float] = {}
    for name in (*query.candidates, NO_TOOL):
        if name not in raw:
            continue
        v = raw[name]
        try:
            p = float(v)
        except (TypeError, ValueError):
            p = math.nan
        if not (p >= 0) or not math.isfinite(p):
            raise TampError(f"tool scorer {getattr(scorer, 'name', scorer)!r} gave {name} the likelihood "
                            f"{v!r}; valid: a finite number >= 0")
        out[name] = p
    return out


def ranked(scores: Mapping[str, float]) -> list[tuple[str, float]]:
    """(name, likelihood) pairs, most likely first; ties by name (a stable, seed-free order)."""
    return sorted(scores.items(), key=lambda x: (-x[1], x[0]))


# ------------------------------------------------------------------------------- the schedule


@dataclass(frozen=True)
class Schedule:
    """PLOI's geometric threshold schedule over normalised tool likelihoods (module docstring)."""

    gamma: float = 0.5          # the threshold's start and factor
    epsilon: float = 0.02       # the scores' floor; a threshold below it adds every tool left
    max_attempts: int = 4       # attempts in all, the full problem included

    def __post_init__(self):
        if not (0 < self.gamma < 1):
            raise TampError(f"schedule gamma must lie strictly between 0 and 1, got {self.gamma!r}")
        if not (0 < self.epsilon < 1):
            raise TampError(f"schedule epsilon must lie strictly between 0 and 1, got {self.epsilon!r}")
        if not (isinstance(self.max_attempts, int) and self.max_attempts >= 1):
            raise TampError(f"schedule max_attempts must be an integer >= 1, got {self.max_attempts!r}")


@dataclass(frozen=True)
class Attempt:
    """One object set of the schedule: the tools it allows (most likely first), whether it is the full
    problem (nothing kept out), and the threshold that admitted its last tools (None: no-tool or full)."""

    allowed: tuple[str, ...]
    full: bool = False
    threshold: float | None = None

    def describe(self) -> str:
        if self.full:
            return "full problem (every tool)"
        return ", ".join(self.allowed) if self.allowed else "no tool"


def tool_schedule(scores: Mapping[str, float], candidates: Sequence[str],
                  schedule: Schedule = Schedule()) -> list[Attempt]:
    """The attempts for these likelihoods: growing tool sets in likelihood order, the last the full problem.

    `scores`: likelihood per candidate tool and NO_TOOL (missing ones score 0). Pure logic: no planner.
    """
    cands = list(dict.fromkeys(candidates))
    if not cands:
        return [Attempt((), True)]
    p = {t: max(0.0, float(scores.get(t, 0.0))) for t in cands}
    order = sorted(cands, key=lambda t: (-p[t], t))
    top = p[order[0]]
    norm = {t: max(p[t] / top if top > 0 else 0.0, schedule.epsilon) for t in cands}
    out: list[Attempt] = []
    if float(scores.get(NO_TOOL, 0.0)) > top:      # "no tool" wins: plan with no tool first
        out.append(Attempt(()))
    allowed: list[str] = []
    threshold = schedule.gamma
    while True:
        if len(out) >= schedule.max_attempts - 1:
            break
        if threshold < schedule.epsilon:
            break
        add = [t for t in order if t not in allowed and norm[t] >= threshold - 1e-12]
        if add:
            allowed += add
            if len(allowed) == len(cands):
                break
            out.append(Attempt(tuple(allowed), False, round(threshold, 6)))
        threshold *= schedule.gamma
    out.append(Attempt(tuple(order), True))
    return out


@dataclass(frozen=True)
class TimeSplit:
    """How the limit is shared between the attempts (module docstring)."""

    full_share: float = 0.5        # of the time left after scoring, kept for the full problem
    min_attempt_s: float = 1.0     # a reduced attempt with less than this is skipped

    def __post_init__(self):
        if not (0 <= self.full_share <= 1):
            raise TampError(f"time split full_share must lie in [0, 1], got {self.full_share!r}")
        if not (self.min_attempt_s >= 0):
            raise TampError(f"time split min_attempt_s must be >= 0, got {self.min_attempt_s!r}")

    def budget(self, left: float, available: float, reduced_left: int) -> float:
        """Seconds for the next reduced attempt: the time `left` less the full problem's reserve
        (`full_share` of `available`, the time after scoring), shared by the `reduced_left` reduced
        attempts still to run (this one included)."""
        return self.pool(left, available) / max(1, reduced_left)

    def pool(self, left: float, available: float) -> float:
        """Seconds the reduced attempts still to run may use between them: the time `left` less the
        full problem's reserve."""
        return max(0.0, left - self.full_share * available)


# ------------------------------------------------------------------------------- guided planning


@dataclass
class AttemptRecord:
    """What one attempt did."""

    allowed: list[str]
    full: bool
    budget_s: float
    wall_s: float
    solved: bool
    reason: str
    skipped: bool = False      # its share was under TimeSplit.min_attempt_s: not run
    grace_s: float = 0.0       # past its share, a plan under refinement could take this long (plan_tamp's refine_grace)

    def to_dict(self) -> dict[str, Any]:
        return {"allowed": self.allowed, "full": self.full, "budget_s": round(self.budget_s, 3),
                "grace_s": round(self.grace_s, 3), "wall_s": round(self.wall_s, 3), "solved": self.solved,
                "reason": self.reason, "skipped": self.skipped}


@dataclass
class GuidedResult:
    """The guided planner's answer: the plan (`result`, its stats summed over every attempt and
    carrying the guide's fields), the scorer's likelihoods, the schedule and what each attempt did."""

    result: TampResult
    guide: str
    likelihoods: list[tuple[str, float]]
    schedule: list[Attempt]
    attempts: list[AttemptRecord] = field(default_factory=list)
    score_s: float = 0.0

    @property
    def solved(self) -> bool:
        return self.result.solved

    @property
    def stats(self) -> TampStats:
        return self.result.stats

    @property
    def succeeded(self) -> int:
        """The attempt of the schedule whose plan is returned (1-based; anytime: the best of those that
        found one), 0 when none did."""
        return self.result.stats.guide_attempt if self.result.solved else 0

    @property
    def run(self) -> int:
        """Attempts run (skipped ones not counted)."""
        return sum(not a.skipped for a in self.attempts)

    def summary(self) -> str:
        """One line: the guide, which attempt succeeded and the tools it allowed."""
        k = self.succeeded
        if not k:
            return f"guide {self.guide}: no attempt found a plan ({self.run} of {len(self.schedule)} run)"
        a = self.attempts[k - 1]
        what = "the full problem" if a.full else ("no tool" if not a.allowed else ", ".join(a.allowed))
        return f"guide {self.guide}: attempt {k} of {len(self.schedule)} found the plan, allowing {what}"


def guide_candidates(scene: Scene, state: State, goal: Goal, exclude: Iterable[str] = (),
                     require: Iterable[str] = (), objects: str = "tools") -> tuple[str, ...]:
    """What a schedule may keep out: the catalogue's tools present (`objects="all"`: every movable
    object present), less the goal's objects and instruments (and the substitutes its instruments
    keep out), the required and the excluded ones."""
    from planners.tool_use import goal_objects, instrument_exclusions, keepable_tools

    if objects not in ("tools", "all"):
        raise TampError(f"a scorer's candidate objects are 'tools' or 'all', not {objects!r}")
    cat = scene.catalogue
    keep = keepable_tools(cat, state.objects, goal) if objects == "tools" else \
        {n for n in state.objects if not cat[n].fixed} - goal_objects(goal)
    fixed = set(goal.requires) | set(require) | set(exclude) | instrument_exclusions(goal, cat, state.objects)
    return tuple(n for n in state.objects if n in keep and n not in fixed)


_SUMMED = ("nodes_expanded", "nodes_generated", "searches", "replans", "refinements_tried", "refinements_failed",
           "validations_failed", "steps_refined", "step_cache_hits", "motions", "blocked_in_state",
           "blocked_everywhere", "geometric_questions", "facts_rejected", "steps_eliminated", "pointless_banned",
           "plans_accepted", "anytime_searches", "ground_s", "search_s", "ik_s", "motion_s", "refine_other_s",
           "refine_failed_s", "validation_s", "simplify_s")


def _combined(parts: list[tuple[float, TampStats]], last: TampStats) -> TampStats:
    """The stats of every attempt summed (counts and times); the flags of `last` (the attempt whose plan
    is returned, else the one that ended the run); the first plan's figures from the first attempt that
    found one, its time counted from the run's start; every attempt's validated plans, in time order.
    `parts`: (offset of the attempt's start from the run's start, its stats)."""
    out = TampStats.from_dict(last.to_dict())
    for k in _SUMMED:
        setattr(out, k, sum(getattr(s, k) for _, s in parts))
    out.operators = last.operators
    out.failures = [f for _, s in parts for f in s.failures][-20:]
    first = next(((o, s) for o, s in parts if s.plans_accepted), None)
    out.first_s = first[0] + first[1].first_s if first else 0.0
    out.first_duration = first[1].first_duration if first else last.first_duration
    out.accepted = [[round(o + t, 4), d] for o, s in parts for t, d in s.accepted]
    return out


def plan_guided(scene: Scene, goal: Goal, scorer: ToolScorer, *, time_limit: float = 60.0, seed: int = 0,
                started: float | None = None, schedule: Schedule = Schedule(), split: TimeSplit = TimeSplit(),
                prefer_tools: bool = True, bonus: float = 4.0, exclude: Iterable[str] = (),
                require: Iterable[str] = (), oracle=None, fast_facts: bool = False, **plan_kw) -> GuidedResult:
    """Plan `goal` in `scene` over growing tool sets chosen by `scorer` (module docstring), within
    `time_limit` seconds counted from `started` (a perf_counter reading; default: now).

    `exclude` / `require`: as plan_tamp's, for every attempt (the schedule never allows an excluded
    tool and never keeps out a required one). `prefer_tools` / `bonus`: within each search, a successor
    reached by an action on the most likely tool is ranked `bonus` seconds earlier (ToolPreference).
    Other keywords (method, anytime, travel_costs, node_budget, max_replans, final_simplify...) go to
    every attempt's plan_tamp. With `anytime`, the attempt that finds a plan improves it in its own
    share, and the schedule then widens on: each later attempt (the full problem last) searches on
    with the tools added, and the best validated plan of all is returned, so a first set that kept the
    better tools out costs the time of that attempt, not the better plan.
    """
    from planners.refine import RefinementCache
    from planners.tamp_search import TimedOracle, OutOfTime, plan_tamp
    from planners.task_search import ToolPreference
    from tamp.scenes import initial_state

    if not (time_limit > 0):
        raise TampError(f"the time limit must be a positive number of seconds, got {time_limit!r}")
    if not isinstance(scorer, ToolScorer):
        raise TampError(f"{scorer!r} is no tool scorer: it needs a `name` and a `score(query)` method")
    for k in ("priority", "cache"):
        if k in plan_kw:
            raise TampError(f"plan_guided sets plan_tamp's {k!r} itself (one per attempt); do not pass it")
    t0 = time.perf_counter() if started is None else started
    deadline = t0 + time_limit
    state = initial_state(scene)
    exclude, require = frozenset(exclude), tuple(require)
    cands = guide_candidates(scene, state, goal, exclude, require, getattr(scorer, "objects", "tools"))
    if oracle is None:
        from drake_scenes.reach import DrakeOracle

        oracle = DrakeOracle(scene)
    # the scorer's geometric questions: Drake's (shared with planning), or the stand-in's in fast mode
    if fast_facts:
        from tamp.geometry_oracle import MetricFactTable

        inner = MetricFactTable(scene.catalogue)
    else:
        inner = oracle
    timed = TimedOracle(inner, deadline - 1.0)
    ts = time.perf_counter()
    scores: dict[str, float] = {}
    if cands:
        try:
            scores = checked_scores(scorer, ToolQuery(scene, state, goal, cands, timed))
        except OutOfTime:
            scores = {}      # no time left to score: the schedule below is then the full problem alone
    score_s = time.perf_counter() - ts
    likes = ranked(scores)
    attempts = tool_schedule(scores, cands, schedule)
    pref = ToolPreference(tuple((t, p) for t, p in likes if t != NO_TOOL), bonus) \
        if prefer_tools and any(p > 0 for t, p in likes if t != NO_TOOL) else None
    available = max(0.0, deadline - time.perf_counter())
    cache = RefinementCache()
    records: list[AttemptRecord] = []
    parts: list[tuple[float, TampStats]] = []
    res: TampResult | None = None
    reduced = [a for a in attempts if not a.full]
    anytime = bool(plan_kw.get("anytime"))
    best: TampResult | None = None       # the validated plan with the lowest execution time so far
    chosen = 0                            # its attempt (1-based, in `records`)
    for att in attempts:
        now = time.perf_counter()
        left = deadline - now
        grace = 0.0
        if att.full:
            budget = left
        else:
            budget = split.budget(left, available, len(reduced) - reduced.index(att))
            # a plan being refined when the share ends may take the later reduced attempts' time,
            # never the full problem's reserve: the share bounds the search, not a refinement under way
            grace = split.pool(left, available) - budget
        if budget < split.min_attempt_s and (not att.full or best is not None):
            records.append(AttemptRecord(list(att.allowed), att.full, budget, 0.0, False,
                                         f"skipped: a share of {budget:.2f} s is under {split.min_attempt_s:g} s",
                                         skipped=True))
            continue
        keep_out = exclude if att.full else exclude | (set(cands) - set(att.allowed))
        ta = time.perf_counter()
        r = plan_tamp(scene, goal, seed=seed, time_limit=max(budget, 0.01), oracle=oracle, cache=cache,
                      exclude=sorted(keep_out), require=require, priority=pref, fast_facts=fast_facts,
                      started=ta, refine_grace=grace, **plan_kw)
        wall = time.perf_counter() - ta
        records.append(AttemptRecord(list(att.allowed), att.full, budget, wall, r.solved, r.reason, grace_s=grace))
        parts.append((ta - t0, r.stats))
        better = r.solved and (best is None or r.refined.duration < best.refined.duration - 1e-9)
        if best is None or better:
            res, chosen = r, len(records)     # the result returned: the best plan, else the last failure
        if better:
            best = r
        if r.solved and not anytime:
            break
    assert res is not None      # the full problem always runs (its budget is whatever is left) unless a plan is in hand
    stats = _combined(parts, res.stats)
    stats.ik_s += timed.seconds
    stats.geometric_questions += timed.calls
    stats.total_s = time.perf_counter() - t0
    stats.guide = getattr(scorer, "name", type(scorer).__name__)
    stats.guide_attempts = sum(not a.skipped for a in records)
    k = chosen if res.solved else 0
    stats.guide_attempt = k
    stats.guide_allowed = list(records[k - 1].allowed) if k else []
    stats.guide_full = bool(k and records[k - 1].full)
    stats.guide_score_s = score_s
    stats.guide_likelihoods = [[t, round(p, 6)] for t, p in likes]
    reason = res.reason
    if not res.solved and stats.guide_attempts > 1:
        reason = f"{reason} (after {stats.guide_attempts - 1} smaller tool set(s) failed too)"
    out = TampResult(res.refined, stats, reason, res.scene, res.goal, seed)
    return GuidedResult(out, stats.guide, likes, attempts, records, score_s)


# ------------------------------------------------------------------------------- scorers without learning


@dataclass(frozen=True)
class RandomScorer:
    """A seeded random order of the candidates and "no tool" (the benchmark's floor): the k-th in the
    order scores `decay`**k, so the default schedule tries the first alone, then the first two, the
    first three, then the full problem, as it would for a decisive predictor (with "no tool" first,
    no tool at all). The same seed, scene and goal give the same order."""

    seed: int = 0
    decay: float = 1.0 / 3.0
    name: str = "random"

    def score(self, query: ToolQuery) -> dict[str, float]:
        rng = random.Random(f"{self.seed}/{query.scene.name}/{query.goal.key or query.goal.text}")
        order = sorted(query.candidates) + [NO_TOOL]
        rng.shuffle(order)
        return {t: self.decay ** k for k, t in enumerate(order)}


@dataclass(frozen=True)
class RelaxedScorer:
    """Relaxed-plan relevance, no learning (PLOI-like): `planners.tool_use.analyse_tools` with the
    query's oracle deciding the geometric facts. A tool whose relaxed plan uses it when it is the only
    tool allowed scores `useful`; a member of a smallest tool set that makes the goal reachable
    `in_set`; a carrier of a goal moving two or more objects `carrier`; the rest 0 (the schedule's
    floor). "No tool" scores `useful` where the goal is relaxed-reachable with no tool and no tool is
    useful, `in_set` where it is reachable but some tool is useful too, else 0."""

    useful: float = 1.0
    in_set: float = 0.6
    carrier: float = 0.5
    name: str = "relaxed"

    def score(self, query: ToolQuery) -> dict[str, float]:
        from planners.tool_use import analyse_tools
        from tamp.actions import ActionModel
        from tamp.geometry_oracle import MetricFactTable

        oracle = query.oracle if query.oracle is not None else MetricFactTable(query.scene.catalogue)
        model = ActionModel(query.state, oracle, lazy_geometry=True)
        a = analyse_tools(model, query.state, query.goal)
        in_sets = {t for s in a.pairs for t in s}
        out = {}
        for t in query.candidates:
            out[t] = self.useful if t in a.useful else self.in_set if t in in_sets else \
                self.carrier if t in a.carriers else 0.0
        out[NO_TOOL] = (self.useful if not a.useful else self.in_set) if a.none_reachable else 0.0
        return out


@dataclass(frozen=True)
class PloiScorer:
    """Object importance without tool semantics: PLOI's incremental planning over every movable object
    the goal does not name (`objects = "all"`), its learned relevance replaced by the relaxed plan's.
    The delete-relaxed plan from the initial state (the query's oracle deciding its geometric facts,
    failed operators taken out until it stands) acts on the objects that score `in_plan`; objects any
    operator relevant to the goal acts on (backward relevance) score `relevant`; the rest 0. "No
    tool" means nothing here and scores 0."""

    in_plan: float = 1.0
    relevant: float = 0.3
    max_repairs: int = 50
    name: str = "ploi"
    objects: str = "all"

    def score(self, query: ToolQuery) -> dict[str, float]:
        from planners.heuristics import compile_goal
        from planners.task_search import relaxed_task, relevant_operators
        from planners.tool_use import standing_relaxed_plan
        from tamp.actions import ActionModel
        from tamp.geometry_oracle import MetricFactTable

        oracle = query.oracle if query.oracle is not None else MetricFactTable(query.scene.catalogue)
        model = ActionModel(query.state, oracle, lazy_geometry=True)
        task = relaxed_task(model).with_goal(compile_goal(query.goal, model.reachable, model.cat))
        chosen = standing_relaxed_plan(task, model, query.state.facts, self.max_repairs) or ()
        used = {a for k in chosen for a in task.ops[k].args}
        near = {a for k in relevant_operators(task) for a in task.ops[k].args}
        out = {c: self.in_plan if c in used else self.relevant if c in near else 0.0 for c in query.candidates}
        out[NO_TOOL] = 0.0
        return out


__all__ = ["NO_TOOL", "ToolQuery", "ToolScorer", "checked_scores", "ranked", "Schedule", "Attempt", "tool_schedule",
           "TimeSplit", "AttemptRecord", "GuidedResult", "guide_candidates", "plan_guided", "RandomScorer",
           "RelaxedScorer", "PloiScorer"]
