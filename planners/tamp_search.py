"""The combined task-and-motion search: symbolic proposals, lazy motion refinement, backtracking.

`plan_tamp(scene, goal)` runs the symbolic best-first search (planners.task_search)
over an action model whose geometric facts come from the DrakeOracle (or, with
`fast_facts`, the metric stand-in), refines the proposed plan step by step with
OMPL (planners.refine, steps cached across proposals), and on a RefinementFailure
forbids the failed grounded action in the state it failed in (everywhere once IK
has failed it in two states, or when no refiner exists for it) and searches again. It returns only plans that pass the
independent validator (planners.validate). `save_plan_file` / `load_plan_file`
write and read the plan file documented in docs/plan_schema.md.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import re
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Iterable

from planners.blocked import FACT_KINDS, MOVE_KINDS, Blocked, Kind
from planners.motion_plan import SCHEMA_VERSION as REFINED_VERSION
from planners.motion_plan import RefinedPlan, RefinementFailure
from tamp.errors import TampError
from tamp.geometry_oracle import FLOOR_LEVELS, ORACLE_QUESTIONS, GeometricOracle
from tamp.goals import Goal
from tamp.plan import Plan
from tamp.scenes import Scene
from tamp.state import HOLDING, IN, NEAR, ON, OPEN, ROBOT_AT, ROBOT_ON

SEARCH_METHODS = ("wastar", "gbfs", "ucs")
GLOBAL_BAN_AFTER = 2      # a grounded action whose IK failed in this many states is dropped everywhere
MOTION_BAN_AFTER = 3      # ... a manipulation whose motions failed in this many states
# seconds kept for validating a proposed plan (refinement and simplification stop this much
# earlier): a base plus a share per step, since validation replays every step's motions at 1 cm
# (0.1-0.3 s per step in the benchmark, up to 0.7 s on long factory drives)
VALIDATION_RESERVE_S = 0.5
VALIDATION_PER_STEP_S = 0.25
FINISH_MARGIN_S = 0.5       # kept at the end for returning: freeing a large search takes ~0.2-0.3 s after it ends
# an IK fact question takes up to ~0.75 s on a cold factory scene; the searches that ended past the limit
# had started one just before it (bench/plan_all.py: 7 pairs 0.03-0.50 s over)
QUESTION_MARGIN_S = 0.75
ANYTIME_WEIGHTS = (3.0, 2.0, 1.5, 1.0)   # LAMA-like: the first search's weight, then lower ones
# expansions an improving search may take: the bound prunes on g only (h_FF is not admissible), so
# a low-weight search under a tight bound can expand tens of thousands of states at ~2 ms each
# (home/1 milk_in_fridge with the stool: 22k in 42 s at weight 1.5); past this the best plan stands
ANYTIME_NODES = 2000


# ------------------------------------------------------------------------------- statistics


@dataclass
class TampStats:
    """What one combined search did; times in seconds (ik: oracle questions, in search and refinement)."""

    mode: str = "drake"              # "drake" (IK facts) or "fast-facts" (metric stand-in facts)
    method: str = "wastar"
    nodes_expanded: int = 0
    nodes_generated: int = 0
    searches: int = 0
    replans: int = 0
    refinements_tried: int = 0
    refinements_failed: int = 0
    validations_failed: int = 0
    steps_refined: int = 0
    step_cache_hits: int = 0
    motions: int = 0
    operators: int = 0
    blocked_in_state: int = 0
    blocked_everywhere: int = 0
    geometric_questions: int = 0     # facts asked of the oracle (grounding and lazily in search)
    guided: bool = False             # the search proposed over the stand-in's operators first
    guide_fallback: bool = False     # ... found nothing, and went on over every operator
    facts_rejected: int = 0          # proposals whose geometric facts Drake rejected (no motion planned)
    steps_eliminated: int = 0        # steps dropped from proposals as the goal does not need them (plan_prune)
    pointless_banned: int = 0        # `require`: groundings banned for using a required tool in steps the goal does not need
    ground_s: float = 0.0
    search_s: float = 0.0
    ik_s: float = 0.0
    motion_s: float = 0.0
    refine_other_s: float = 0.0
    refine_failed_s: float = 0.0     # wall time of refinements that failed (also split into ik/motion/other)
    validation_s: float = 0.0
    simplify_s: float = 0.0          # the accepted plan's paths shortcut in place
    total_s: float = 0.0
    simplified: bool = False
    anytime: bool = False            # searched on after the first validated plan (lower weights, a cost bound)
    plans_accepted: int = 0          # validated plans found (the best one is returned)
    anytime_searches: int = 0        # searches after the first validated plan
    first_s: float = 0.0             # wall time to the first validated plan
    first_duration: float = 0.0      # its execution time (s); the returned plan's is the RefinedPlan's
    priority: str = ""               # a custom search priority's label (e.g. "tools": ToolPreference), "" if none
    # tool guidance (planners.guidance.plan_guided); guide "" = unguided, the counts above then cover every attempt
    guide: str = ""                  # the scorer: toolnet, relaxed, random, oracle, ...
    guide_attempts: int = 0          # object-set attempts run (the last of the schedule is the full problem)
    guide_attempt: int = 0           # the schedule's attempt that found the plan (1-based; 0: none did)
    guide_allowed: list[str] = field(default_factory=list)    # the tools that attempt allowed (the others kept out)
    guide_full: bool = False         # ... it was the full problem (no tool kept out)
    guide_score_s: float = 0.0       # seconds the scorer took (inside total_s)
    guide_likelihoods: list = field(default_factory=list)     # [[tool or "no_tool", p], ...], most likely first
    failures: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in d.items()}

    @staticmethod
    def from_dict(d: dict[str, Any]) -> "TampStats":
        known = {k: v for k, v in d.items() if k in TampStats.__dataclass_fields__}
        return TampStats(**known)


@dataclass
class TampResult:
    """A validated refined plan (or None) with the reason and the statistics."""

    refined: RefinedPlan | None
    stats: TampStats
    reason: str
    scene: Scene
    goal: Goal
    seed: int = 0

    @property
    def solved(self) -> bool:
        return self.refined is not None

    @property
    def plan(self) -> Plan | None:
        return self.refined.plan if self.refined is not None else None


# ------------------------------------------------------------------------------- timed oracle


class OutOfTime(Exception):
    """Raised by a TimedOracle asked a question after its deadline (grounding cannot stop otherwise)."""


class TimedOracle:
    """Wraps a GeometricOracle, adding up the seconds its answers take (the IK time in search);
    past `deadline` (perf_counter seconds) every question raises OutOfTime. It answers exactly
    the protocol's questions (tamp.geometry_oracle.ORACLE_QUESTIONS), each by the inner oracle."""

    def __init__(self, inner, deadline: float = math.inf):
        self.inner = inner
        self.deadline = deadline
        self.seconds = 0.0
        self.calls = 0

    def _timed(self, fn, *args, **kwargs):
        t0 = time.perf_counter()
        if t0 > self.deadline:
            raise OutOfTime()
        try:
            return fn(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t0
            self.calls += 1


def _timed_question(name: str):
    def ask(self, *args, **kwargs):
        return self._timed(getattr(self.inner, name), *args, **kwargs)
    ask.__name__ = ask.__qualname__ = name
    ask.__doc__ = getattr(GeometricOracle, name).__doc__
    return ask


for _q in ORACLE_QUESTIONS:
    setattr(TimedOracle, _q, _timed_question(_q))


# ------------------------------------------------------------------------------- blocking


class BlockedModel:
    """An ActionModel view without blocked groundings: some forbidden in one state, some everywhere.

    The search asks it for operators and successors like the model it wraps; the
    relaxed task (heuristic) is rebuilt only when the everywhere-set changes.
    """

    def __init__(self, base, banned: frozenset = frozenset(), pairs: frozenset = frozenset(),
                 schemas: frozenset = frozenset(), contexts: frozenset = frozenset(),
                 grasps: frozenset = frozenset(), prev: BlockedModel | None = None,
                 sealed: frozenset = frozenset()):
        self._base = base
        self.banned = banned          # {(name, args)}: everywhere
        self.pairs = pairs            # {(name, args, facts)}: in that state only
        self.schemas = schemas        # {name}: every grounding of the schema (no refiner for it)
        self.contexts = contexts      # {(name, args, move_context(facts))}: wherever that context holds
        self.grasps = grasps          # {(name, args, grasp_context(facts, obj))}: likewise, for picks
        self.sealed = sealed          # {(name, args, hold_context(facts), doors)}: moves sealed off by doors
        self.operators = [o for o in base.operators if not self._out(o)]
        self._relaxed = None          # the heuristic's task over these operators (task_search builds it)
        if prev is not None and prev._base is base and prev._relaxed is not None \
                and prev.banned <= banned and prev.schemas <= schemas:
            # more blocked than the previous view: take the newly blocked operators out of its
            # task (the same heuristic as a task rebuilt without them, without the rebuild)
            task = prev._relaxed
            dead = getattr(base, "dead", ())
            for o in base.operators:
                k = task.index_of(o)
                if k is None:             # blocked before the task was built: not in it
                    continue
                if self._out(o) and not prev._out(o):
                    task.exclude(k)
                elif id(o) in dead:       # geometry found infeasible since (a rebuilt task disables these)
                    task.disable(k)
            self._relaxed = task

    def _out(self, o) -> bool:
        return o.name in self.schemas or (o.name, o.args) in self.banned

    def __getattr__(self, name):       # everything else (apply, plan, cat, reachable...) is the base model's
        return getattr(self._base, name)

    def applicable(self, facts):
        out = self._base.applicable(facts)
        if not self.banned and not self.pairs and not self.schemas and not self.contexts and not self.grasps \
                and not self.sealed:
            return out
        ctx = move_context(facts) if self.contexts else None
        return [o for o in out if not self._out(o) and (o.name, o.args, facts) not in self.pairs
                and (ctx is None or (o.name, o.args, ctx) not in self.contexts)
                and not (self.grasps and _grasp_blocked(self.grasps, o, facts))
                and not (self.sealed and _sealed_off(self.sealed, o, facts))]


def _grasp_blocked(grasps: frozenset, o, facts: frozenset) -> bool:
    # the context is computed only for the few picks that failed somewhere
    return any(g[0] == o.name and g[1] == o.args for g in grasps) and \
        (o.name, o.args, grasp_context(facts, o.args[0])) in grasps


def _sealed_off(sealed: frozenset, o, facts: frozenset) -> bool:
    # computed only for the few moves whose drive an open door sealed off somewhere
    hold = None
    for name, args, ctx, doors in sealed:
        if name != o.name or args != o.args:
            continue
        hold = hold_context(facts) if hold is None else hold
        if ctx == hold and outside_doors(facts, doors):
            return True
    return False


def hold_context(facts: frozenset) -> frozenset:
    """What the robot holds and stands on (the width and height it drives with)."""
    return frozenset(f for f in facts if f[0] in (HOLDING, ROBOT_ON))


def outside_doors(facts: frozenset, doors: Iterable[str]) -> bool:
    """Whether every door in `doors` is open and the robot stands away from them: at neither a door's
    furniture, nor a thing near one, nor a thing it holds (picked up where it stands, unknown here)."""
    # a drive an open door sealed off fails from every such start; from beside the door the robot
    # may already stand in front of it (the milk set down by the fridge, picked up again)
    doors = tuple(doors)
    if not all((OPEN, d) in facts for d in doors):
        return False
    at = [f[1] for f in facts if f[0] == ROBOT_AT]
    if not at:
        return False
    x = at[0]
    return x not in doors and (HOLDING, x) not in facts and not any((NEAR, x, d) in facts for d in doors)


def move_context(facts: frozenset) -> frozenset:
    """What a drive's feasibility depends on symbolically: what the robot holds and stands on,
    and which doors are open (a base pose by the fridge with the stool in the hand fails in
    every state that agrees on these)."""
    return frozenset(f for f in facts if f[0] in (HOLDING, ROBOT_ON, OPEN))


def grasp_context(facts: frozenset, obj: str) -> frozenset:
    """What a grasp's IK depends on symbolically: the objects resting on / in the grasped object's
    support (its neighbours, which may stand in the way), whether that support is open, and what
    the robot holds and stands on (a grasp that fails beside the red and grey bottles fails in
    every state that has them there, and may hold once one is gone)."""
    sup = _support(facts, obj)
    return frozenset(f for f in facts if f[0] in (HOLDING, ROBOT_ON)
                     or (f[0] in (ON, IN) and f[2] == sup) or (f[0] == OPEN and f[1] == sup))


def _support(facts: frozenset, obj: str) -> str | None:
    return next((f[2] for f in facts if f[0] in (ON, IN) and f[1] == obj), None)


@dataclass
class _Blocker:
    """The blocked groundings collected from refinement failures."""

    banned: set = field(default_factory=set)
    pairs: set = field(default_factory=set)
    schemas: set = field(default_factory=set)
    contexts: set = field(default_factory=set)
    grasps: set = field(default_factory=set)
    sealed: set = field(default_factory=set)
    strikes: dict = field(default_factory=dict)
    _view: BlockedModel | None = None

    def block(self, op, facts: frozenset, why: Blocked, out_of_reach=None) -> str:
        """Block `op` for the failure `why` (RefinementFailure.blocked); says where it is blocked.
        `out_of_reach` (a callable, asked only for a failure that would be blocked state by state):
        whether no state can make this grounding refine (`_never_from_floor`)."""
        kind = why.kind
        key = (op.name, op.args)
        if kind is Kind.UNREFINABLE and why.action == op.name and why.obj is None:
            self.schemas.add(op.name)
            return f"everywhere (every {op.name} action)"
        if kind is Kind.UNREFINABLE:
            self.banned.add(key)
            return "everywhere"
        from planners.skills import family
        if family(op.name) == "move" and kind is Kind.NO_PATH and why.sealed:
            # the open doors alone seal the goal off (the refiner found a path with them shut): the
            # other doors do not matter, and from beside those doors the drive may hold
            doors = why.doors
            self.sealed.add((op.name, op.args, hold_context(facts), doors))
            where = f"wherever the robot holds and stands on the same and stands away from the open {', '.join(doors)}"
            if not outside_doors(facts, doors):
                # the facts say it stood beside the door (it stepped out of the door's swing to the
                # far side): this state too, or the search proposes the same plan again
                self.pairs.add((op.name, op.args, facts))
                where += ", and in that state"
            return where
        if family(op.name) == "move" and kind in MOVE_KINDS:
            self.contexts.add((op.name, op.args, move_context(facts)))
            return "wherever the robot holds and stands on the same and the same doors are open"
        if family(op.name) == "pick" and kind is Kind.CANNOT_GRASP and _support(facts, op.args[0]) not in FLOOR_LEVELS:
            # a grasp's IK depends on the neighbours on the same support: never banned everywhere
            self.grasps.add((op.name, op.args, grasp_context(facts, op.args[0])))
            return "wherever the same objects rest on its support"
        self.pairs.add((op.name, op.args, facts))
        # an IK failure is about the action's geometry; a manipulation whose motions keep failing
        # (its goal posture collides, no approach) is too, once seen in several states; a move's
        # failure depends on what the robot carries, so moves stay blocked state by state
        # (a grasp from the floor, where everything else rests too, is banned after three states)
        limit = (GLOBAL_BAN_AFTER + (kind is Kind.CANNOT_GRASP)) if kind in FACT_KINDS else (
            MOTION_BAN_AFTER if family(op.name) not in ("move", "level", "door") and kind is not Kind.INVALID_PLAN else 0)
        if limit:
            self.strikes[key] = self.strikes.get(key, 0) + 1
            if self.strikes[key] >= limit:
                self.banned.add(key)
                return "everywhere"
        if out_of_reach is not None and out_of_reach():
            self.banned.add(key)
            return "everywhere (Drake finds no grasp from the floor even with the neighbours taken away)"
        return "in that state"

    def view(self, base) -> BlockedModel:
        v = self._view
        if v is None or v._base is not base or v.banned != frozenset(self.banned) \
                or v.schemas != frozenset(self.schemas):
            self._view = BlockedModel(base, frozenset(self.banned), frozenset(self.pairs), frozenset(self.schemas),
                                      frozenset(self.contexts), frozenset(self.grasps), prev=v,
                                      sealed=frozenset(self.sealed))
        else:   # same operator set: keep the relaxed task, refresh the state-specific blocks
            v.pairs, v.contexts, v.grasps = frozenset(self.pairs), frozenset(self.contexts), frozenset(self.grasps)
            v.sealed = frozenset(self.sealed)
        return self._view


def _failed_index(f: RefinementFailure, n_steps: int) -> int:
    """The step a failure is about; validation failures name it in their text ('step 3 ...'); a
    motion that cannot start because the robot stands in collision blames the step that left it so."""
    if f.blocked is not None and f.blocked.kind is Kind.INVALID_PLAN:
        m = re.search(r"step (\d+) ", f.reason)
        if m:
            return max(0, min(n_steps - 1, int(m.group(1)) - 1))
    i = f.step_index
    if "start configuration is invalid" in f.reason and i > 0:
        i -= 1
    return max(0, min(n_steps - 1, i))


# ------------------------------------------------------------------------------- the search


def _unreachable_reason(model, goal: Goal, state) -> str:
    """Which goal constraints no action sequence can reach, even ignoring deletes."""
    from planners.heuristics import compile_goal
    from planners.task_search import relaxed_task

    from planners.task_search import required_parts

    parts = compile_goal(goal, model.reachable, model.cat) + required_parts(model)
    task = relaxed_task(model).with_goal(parts)
    costs, _ = task.fact_costs(state.facts)
    bad = []
    names = [str(c) for c in goal.constraints] + [f"a step acting on {x}" for x in getattr(model, "required", ())]
    for c, ids in zip(names, task.goal_ids):
        if not ids or all(costs[i] == math.inf for i in ids):
            bad.append(str(c))
    return ", ".join(bad)


def plan_tamp(scene: Scene, goal: Goal, *, seed: int = 0, time_limit: float = 60.0, method: str = "wastar",
              fast_facts: bool = False, max_replans: int = 60, node_budget: int = 200_000,
              oracle=None, cache=None, final_simplify: bool = True, lazy_geometry: bool = True,
              guided: bool = False, started: float | None = None,
              exclude: Iterable[str] = (), require: Iterable[str] = (), anytime: bool = False,
              travel_costs: bool = False,
              weights: tuple[float, ...] = ANYTIME_WEIGHTS, priority=None) -> TampResult:
    """Plan `goal` in `scene`: a validated refined plan, or None with the reason, within `time_limit` s.

    The limit counts from `started` (a `time.perf_counter()` reading: a caller that loads the scene
    first passes when it began) or else from this call, so the whole call, imports included, ends
    within it; only one IK question or motion query in progress at the limit can run past it.

    Deterministic for a seed. The oracle's IK facts use its own fixed seed so that its
    disk cache serves every run; `seed` drives motion planning. With `lazy_geometry` (the
    default) a geometric fact is asked only when the search reaches an operator needing it;
    with `guided` (Drake facts only) the search first proposes over the metric
    stand-in's operators and Drake checks each proposal's facts (falling back to every operator).
    `exclude`: objects the plan may not act on (tools kept out of a tool-table cell or a guided
    object set); they stay in the world as obstacles. `require`: objects the plan must use
    (tamp.actions.uses: climb, operate, apply, drive up, carry on/in), as in "the best plan with
    the tray"; the search asks for a step using each beside the goal. A goal that requires
    instruments (`goal.requires`) requires them so, with their substitutes kept out too, and a
    plan that does not use every one of them is no plan (the reason says so). `travel_costs`: the search costs a move by
    the base's travel distance (planners.move_costs) instead of a flat duration. `anytime`: after
    the first validated plan, search again with the next lower weight of `weights` (the first
    is the initial search's) and a bound below the best plan's symbolic cost, refining and
    validating each new plan, until the weight-1 search finds none under the bound or time is
    up; the plan with the lowest execution time is returned. `priority`: a search priority for every
    symbolic search (planners.task_search.Priority; one with `over`, such as ToolPreference, refines
    the method's own order and keeps its agenda and preferred operators).
    """
    if method not in SEARCH_METHODS:
        raise TampError(f"unknown search method '{method}'; valid: {', '.join(SEARCH_METHODS)}")
    if not (time_limit > 0):
        raise TampError(f"the time limit must be a positive number of seconds, got {time_limit!r}")
    t0 = time.perf_counter() if started is None else started
    deadline = t0 + time_limit - FINISH_MARGIN_S
    from drake_scenes.reach import DrakeOracle
    from planners.plan_prune import eliminate
    from planners.refine import RefinementCache, refine_plan
    from planners.simplify_plan import simplify_refined
    from planners.task_search import search
    from planners.validate import symbolic_states, validate_plan
    from tamp.actions import ActionModel
    from tamp.geometry_oracle import MetricFactTable
    from tamp.scenes import initial_state

    stats = TampStats(mode="fast-facts" if fast_facts else "drake", method=method,
                      priority="" if priority is None else str(getattr(priority, "label", "custom")))
    drake = oracle or DrakeOracle(scene)
    cache = cache if cache is not None else RefinementCache()
    state = initial_state(scene)
    from planners.tool_use import instrument_exclusions, instrument_shortfall, pointless_uses
    from tamp.actions.uses import step_uses

    kept_out = instrument_exclusions(goal, scene.catalogue, state.objects)
    exclude = frozenset(exclude) | kept_out

    def finish(refined: RefinedPlan | None, reason: str) -> TampResult:
        stats.total_s = time.perf_counter() - t0
        if refined is None or refined.steps:        # (a goal that holds already needs no instrument)
            why = instrument_shortfall(goal, refined.plan if refined is not None else None, reason, kept_out, state)
            if why is not None:
                refined, reason = None, why
        return TampResult(refined, stats, reason, scene, goal, seed)

    best: list = []           # anytime: the validated plan with the lowest execution time so far

    def stop(reason: str) -> TampResult:
        """End the search: the best validated plan if there is one, else no plan for `reason`."""
        if best:
            return _done_ik(finish, stats, timed, best[0], "solved")
        return _done_ik(finish, stats, timed, None, reason)

    require = tuple(dict.fromkeys((*require, *getattr(goal, "requires", ()))))
    for x in require:
        if x not in state.objects or x in set(exclude):
            raise TampError(f"the plan cannot be required to use '{x}': "
                            + ("it is kept out (exclude)" if x in state.objects else
                               f"no such object in {scene.name}; present: {', '.join(sorted(state.objects))}"))
    if goal.satisfied(state) and not require:
        empty = Plan((), scene.domain, scene.name, goal.text)
        from planners.refine import initial_geo
        return finish(RefinedPlan(empty, (), initial_geo(scene), seed, {}), "the goal holds already")

    # no geometric question starts in the last QUESTION_MARGIN_S: one cannot be interrupted
    timed = TimedOracle(MetricFactTable(scene.catalogue) if fast_facts else drake, deadline - QUESTION_MARGIN_S)
    tg = time.perf_counter()
    # Drake facts, guided: the search first runs over the metric stand-in's operators (a third
    # of the lazily grounded set, and a better-informed heuristic), and Drake checks every
    # geometric fact of each proposed plan before any motion is planned; if that search finds
    # nothing, the search goes on over every operator with the facts asked of Drake lazily.
    guide = guided and not fast_facts and lazy_geometry
    stats.guided = guide
    drake_facts = None
    try:
        if guide:
            from tamp.actions.statics import StaticFacts
            drake_facts = StaticFacts(state, timed)
            base = ActionModel(state, MetricFactTable(scene.catalogue), exclude=exclude, require=require)
        else:
            base = ActionModel(state, timed, lazy_geometry=lazy_geometry, exclude=exclude, require=require)
    except OutOfTime:
        stats.ground_s = time.perf_counter() - tg - timed.seconds
        return stop(f"time limit ({time_limit:g} s) reached while grounding the "
                        f"actions ({timed.calls} geometric questions answered; IK answers are cached on disk, "
                        "so a second run gets further; --fast-facts grounds without IK)")
    # from here on, a geometric question asked lazily by the search after the deadline raises
    # OutOfTime (one IK question cannot be interrupted, the next is not started)
    stats.operators = len(base.operators)
    stats.ground_s = time.perf_counter() - tg - timed.seconds
    blocker = _Blocker()
    seen_plans: set = set()
    accepted: RefinedPlan | None = None
    from planners.move_costs import TravelCosts

    step_cost = TravelCosts.of(state, scene.robot_start) if travel_costs else None
    stats.anytime = anytime
    wi, bound = 0, math.inf          # anytime: the weight in use and the bound on a plan's symbolic cost
    while True:
        left = deadline - time.perf_counter()
        if left <= 0.05:
            return stop(f"time limit ({time_limit:g} s) reached after "
                            f"{stats.refinements_tried} refinement(s)")
        if stats.replans > max_replans:
            return stop(f"gave up after {max_replans} replans: no proposed plan "
                            "refined; " + "; ".join(stats.failures[-3:]))
        model = blocker.view(base)
        ik_before = timed.seconds
        ts = time.perf_counter()
        try:
            res = search(state, goal, method, model=model, time_budget=left,
                         node_budget=node_budget if not best else min(node_budget, ANYTIME_NODES),
                         weight=weights[wi] if weights else 3.0, cost_bound=bound, step_cost=step_cost,
                         agenda=not best, priority=priority)
        except OutOfTime:
            stats.search_s += time.perf_counter() - ts - (timed.seconds - ik_before)
            return stop(f"time limit ({time_limit:g} s) reached in the search "
                            f"(asking geometric facts) after {stats.refinements_tried} refinement(s); last failures: "
                            + ("; ".join(stats.failures[-3:]) or "none"))
        stats.searches += 1
        stats.search_s += time.perf_counter() - ts - (timed.seconds - ik_before)
        stats.nodes_expanded += res.stats.expanded
        stats.nodes_generated += res.stats.generated
        if not res.solved and guide and not res.stats.reason.startswith("time budget"):
            # the stand-in's operators hold no (more) plan: search every operator, Drake's facts lazily
            guide = False
            stats.guide_fallback = True
            tg = time.perf_counter()
            q0 = timed.seconds
            base = ActionModel(state, timed, lazy_geometry=True, statics=drake_facts, exclude=exclude,
                               require=require)
            stats.ground_s += time.perf_counter() - tg - (timed.seconds - q0)
            stats.operators = len(base.operators)
            continue
        if not res.solved and best and res.stats.reason.startswith("exhausted") and wi + 1 < len(weights):
            wi += 1              # no better plan at this weight under the bound: a lower weight next
            continue
        stats.anytime_searches += bool(best)
        if not res.solved:
            why = res.stats.reason
            if best:             # the weight-1 search under the bound found nothing better, or time ran out
                return stop("solved")
            if stats.refinements_tried == 0:
                if why.startswith("exhausted: the goal is unreachable"):
                    bad = _unreachable_reason(model, goal, state)
                    why = ("no action sequence in this scene reaches " + (bad or "the goal")
                           + " (no object present makes it reachable)")
                return stop(f"no symbolic plan: {why}")
            if why.startswith("time budget"):
                return stop(f"time limit ({time_limit:g} s) reached in the search "
                                f"after {stats.refinements_tried} failed refinement(s); last failures: "
                                + "; ".join(stats.failures[-3:]))
            return stop(f"no plan: every proposal failed refinement and the search "
                            f"found no other ({why}); last failures: " + "; ".join(stats.failures[-3:]))
        plan, ops = res.plan, res.operators
        if guide:
            bad = _drake_check(ops, drake_facts)
            if bad is not None:
                k, atom = bad
                blocker.banned.add((ops[k].name, ops[k].args))
                stats.facts_rejected += 1
                stats.failures.append(f"step {k + 1} {ops[k]}: Drake says {atom[0]}({', '.join(atom[1:])}) "
                                      "does not hold (blocked everywhere)")
                stats.replans += 1
                continue
        if require:
            # a required tool must serve the goal: a proposal that uses one only in steps the goal
            # does not need (a bottle set on the tray beside a plan without it) bans those uses
            idle = pointless_uses(plan, goal, state, require)
            if idle:
                for o in ops:
                    if set(idle) & set(step_uses(o.name, o.args)):
                        blocker.banned.add((o.name, o.args))
                        stats.pointless_banned += 1
                stats.failures.append(f"a plan used {', '.join(idle)} only in steps the goal does not need "
                                      "(those uses banned)")
                stats.replans += 1
                continue
        # detours the search carried in (an object picked up and set down unused) cost refinements
        short = eliminate(model, state, ops, goal)
        if len(short) < len(ops):
            splan = model.plan(short, goal.text)
            if tuple((s.action, s.args) for s in splan.steps) not in seen_plans:
                stats.steps_eliminated += len(ops) - len(short)
                plan, ops = splan, short
        sig = tuple((s.action, s.args) for s in plan.steps)
        if sig in seen_plans:    # cannot happen while every failure blocks a grounding; guards a loop anyway
            return stop("the search proposed a plan that already failed")
        seen_plans.add(sig)
        stats.refinements_tried += 1
        left = deadline - time.perf_counter()
        tr = time.perf_counter()
        # the refinement stops early enough for the accepted plan's validation to fit the limit
        reserve = validation_reserve(len(plan.steps))
        ref = refine_plan(scene, plan, goal, seed=seed, time_limit=max(left - reserve, 0.01),
                          cache=cache, oracle=drake, simplify=False, validate=False)
        _add_refine_stats(stats, ref, time.perf_counter() - tr)
        if isinstance(ref, RefinedPlan):
            syms = symbolic_states(scene, plan)[1:]

            def valid(r: RefinedPlan):
                tv = time.perf_counter()
                rep = validate_plan(scene, r, goal, syms, deadline=deadline)
                stats.validation_s += time.perf_counter() - tv
                return rep

            # the fully simplified plan first (its paths shortcut in place, nothing re-planned):
            # when it validates, one validation is enough
            rep = None
            if final_simplify:
                ts = time.perf_counter()
                # a failed validation of the simplified plan is followed by the plan as refined: both fit
                final, srep = simplify_refined(scene, ref, seed, deadline - 2 * reserve)
                stats.simplify_s += time.perf_counter() - ts
                rep = valid(final) if srep.shortened else None
                if rep is not None and rep.ok:
                    stats.simplified = True
                    accepted = final
            if accepted is None and (rep is None or not rep.timed_out):
                rep = valid(ref)
                if rep.ok:
                    accepted = ref
            if accepted is not None:
                stats.plans_accepted += 1
                if not best:
                    stats.first_s = time.perf_counter() - t0
                    stats.first_duration = round(accepted.duration, 6)
                if not best or accepted.duration < best[0].duration - 1e-9:
                    best[:] = [accepted]
                if not anytime:
                    break
                # search on below this plan's symbolic cost, at the next lower weight
                bound = _symbolic_cost(state, ops, step_cost)
                wi = min(wi + 1, len(weights) - 1)
                accepted = None
                stats.replans += 1
                continue
            if rep.timed_out:
                return stop(f"time limit ({time_limit:g} s) reached while "
                                f"validating a refined plan of {len(plan.steps)} steps")
            stats.validations_failed += 1
            ref = RefinementFailure(len(plan.steps) - 1, plan.steps[-1], "validation failed: "
                                    + "; ".join(rep.failures[:3]), Blocked(Kind.INVALID_PLAN), ())
        stats.refinements_failed += 1
        if ref.blocked.kind is Kind.TIMEOUT:
            return stop(f"time limit ({time_limit:g} s) reached while refining "
                            f"step {ref.step_index + 1} {ref.step}")
        i = _failed_index(ref, len(ops))
        facts = state.facts
        for op in ops[:i]:
            facts = base.successor(facts, op)
        where = blocker.block(ops[i], facts, ref.blocked,
                              out_of_reach=functools.partial(_never_from_floor, base, state, ops, i, ref))
        stats.blocked_in_state = len(blocker.pairs)
        stats.blocked_everywhere = len(blocker.banned) + len(blocker.schemas)
        stats.failures.append(f"step {i + 1} {ops[i]}: {ref.reason} (blocked {where})")
        stats.replans += 1
    return stop("solved")


def _symbolic_cost(state, ops, step_cost) -> float:
    """A plan's cost as the search counts it (the step costs in use along its states)."""
    if step_cost is None:
        return sum(o.cost for o in ops)
    from tamp.actions.model import ActionModel

    facts, total = state.facts, 0.0
    for o in ops:
        total += step_cost(facts, o)
        facts = ActionModel.successor(facts, o)
    return total


def validation_reserve(steps: int) -> float:
    """Seconds kept for validating a plan of `steps` steps."""
    return VALIDATION_RESERVE_S + VALIDATION_PER_STEP_S * steps


FLOOR_PICKS = ("pick_up", "pick_up_heavy")


def _never_from_floor(base, state, ops, i: int, ref) -> bool:
    """Whether a floor pick whose grasp IK failed fails wherever its neighbours are: the object
    still rests where the scene put it (no earlier step touched it) and the oracle finds no grasp
    there even with every holdable thing on that level taken away (the factory's 1.5 m ladder).
    Such a pick is banned at its first failure instead of after one failure per state; where a
    pushed thing alone is in the way (the trolley), pick_up_cleared picks it once push_aside has
    moved that thing (g_grasp_clear)."""
    op = ops[i]
    if op.name not in FLOOR_PICKS or ref.blocked.kind is not Kind.CANNOT_GRASP:
        return False
    obj, level = op.args[0], op.args[1]
    # every move of an object ends in a fact about it (held, on / in / near something)
    moved = any(f[1] == obj and f[0] in (HOLDING, ON, IN, NEAR) for o in ops[:i] for f in o.add)
    if state.support_of(obj) != (ON, level) or moved:
        return False
    st = base.statics
    try:
        return not st.oracle.can_grasp(st.without(state, st.neighbours(state, obj, level, (level,))), obj, level, None)
    except OutOfTime:
        return False


def _drake_check(ops, facts) -> tuple[int, tuple] | None:
    """The first step of a proposed plan whose geometric facts Drake rejects, with the fact (or None)."""
    from tamp.actions.grounding import geometric_atoms
    for k, op in enumerate(ops):
        for atom in sorted(geometric_atoms(op)):
            if not facts.holds(atom):
                return k, atom
    return None


def _add_refine_stats(stats: TampStats, ref, wall: float) -> None:
    """Add one refinement's time split; a failed one's time is also summed in refine_failed_s."""
    st = getattr(ref, "stats", None) or {}
    if not isinstance(ref, RefinedPlan):
        stats.refine_failed_s += wall
    if not st:
        stats.refine_other_s += wall
        return
    stats.steps_refined += int(st.get("steps", 0))
    stats.step_cache_hits += int(st.get("cache_hits", 0))
    stats.motions += int(st.get("motions", 0))
    motion, ik = float(st.get("motion_s", 0.0)), float(st.get("ik_s", 0.0)) + float(st.get("oracle_s", 0.0))
    stats.motion_s += motion
    stats.ik_s += ik
    stats.refine_other_s += max(0.0, wall - motion - ik)


def _done_ik(finish, stats: TampStats, timed: TimedOracle, refined, reason: str) -> TampResult:
    stats.ik_s += timed.seconds
    stats.geometric_questions = timed.calls
    timed.seconds = 0.0
    return finish(refined, reason)


# ------------------------------------------------------------------------------- the plan file
# (its format lives in planners/plan_file.py; these names stay importable from here)
from planners.plan_file import (PLAN_FORMAT, PLAN_VERSION, PlanFile, load_plan_file, plan_record,  # noqa: E402,F401
                                save_plan_file, scene_digest, tools_used)


# ------------------------------------------------------------------------------- summaries


def step_summary(rs) -> tuple[int, float, str]:
    """(segments, path length in configuration space, planners used) of a refined step."""
    segs = rs.segments
    methods = sorted({s.method for s in segs if s.method})
    return len(segs), float(sum(s.path.length for s in segs)), ", ".join(methods)


__all__ = ["PLAN_FORMAT", "PLAN_VERSION", "SEARCH_METHODS", "TampStats", "TampResult", "TimedOracle",
           "BlockedModel", "plan_tamp", "plan_record", "save_plan_file", "load_plan_file", "PlanFile",
           "scene_digest", "tools_used", "step_summary"]
_ = Iterable
