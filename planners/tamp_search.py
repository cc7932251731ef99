"""The combined task-and-motion search: symbolic proposals, lazy motion refinement, backtracking.

`plan_tamp(scene, goal)` runs the symbolic best-first search (planners.task_search)
over an action model whose geometric facts come from the DrakeOracle (or, with
`fast_facts`, the metric stand-in), refines the proposed plan step by step with
OMPL (planners.refine, steps cached across proposals), and on a RefinementFailure
blocks the failed grounded action where its typed Blocked says (planners.blocking: in
that state, wherever the same context holds, or everywhere once IK has failed it in
two states or no refiner exists for it) and searches again. It returns only plans
that pass the independent validator (planners.validate). The geometric facts are asked
through a TimedOracle (planners.timed_oracle); the plan file (docs/plan_schema.md) is
written and read by planners.plan_file, whose names stay importable from here.
"""

from __future__ import annotations

import functools
import math
import re
import time
from dataclasses import asdict, dataclass, field
from typing import Any, Iterable

from planners.blocked import Blocked, Kind
from planners.blocking import BlockedModel, Blocker
from planners.motion_plan import RefinedPlan, RefinementFailure
from planners.timed_oracle import OutOfTime, TimedOracle  # noqa: F401  (importable from here)
from tamp.errors import TampError
from tamp.goals import Goal
from tamp.plan import Plan
from tamp.scenes import Scene
from tamp.state import HOLDING, IN, NEAR, ON

SEARCH_METHODS = ("wastar", "gbfs", "ucs")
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
    accepted: list = field(default_factory=list)   # [[wall s from the start, execution time s], ...] per validated plan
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
              weights: tuple[float, ...] = ANYTIME_WEIGHTS, priority=None, refine_grace: float = 0.0) -> TampResult:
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
    the method's own order and keeps its agenda and preferred operators). `refine_grace`: seconds
    past the limit that a proposal already being refined at the limit may still take to be refined,
    simplified and validated (no search starts after the limit); a guided attempt passes the time of
    the attempts after it, so that a plan its share ran out on is not thrown away.
    """
    if method not in SEARCH_METHODS:
        raise TampError(f"unknown search method '{method}'; valid: {', '.join(SEARCH_METHODS)}")
    if not (time_limit > 0):
        raise TampError(f"the time limit must be a positive number of seconds, got {time_limit!r}")
    if not (refine_grace >= 0) or not math.isfinite(refine_grace):
        raise TampError(f"refine_grace must be a finite number of seconds >= 0, got {refine_grace!r}")
    t0 = time.perf_counter() if started is None else started
    deadline = t0 + time_limit - FINISH_MARGIN_S
    hard = deadline + refine_grace      # a proposal being refined may run on to here (no new search)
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
    blocker = Blocker()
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
        left = hard - time.perf_counter()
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
                rep = validate_plan(scene, r, goal, syms, deadline=hard)
                stats.validation_s += time.perf_counter() - tv
                return rep

            # the fully simplified plan first (its paths shortcut in place, nothing re-planned):
            # when it validates, one validation is enough
            rep = None
            if final_simplify:
                ts = time.perf_counter()
                # a failed validation of the simplified plan is followed by the plan as refined: both fit
                final, srep = simplify_refined(scene, ref, seed, hard - 2 * reserve)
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
                stats.accepted.append([round(time.perf_counter() - t0, 4), round(accepted.duration, 4)])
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
                              out_of_reach=functools.partial(_never_from_floor, base, state, ops, i, ref),
                              operators=base.operators, confirmed=getattr(base, "geo_known", None))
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


__all__ = ["PLAN_FORMAT", "PLAN_VERSION", "SEARCH_METHODS", "TampStats", "TampResult", "TimedOracle", "OutOfTime",
           "BlockedModel", "plan_tamp", "plan_record", "save_plan_file", "load_plan_file", "PlanFile",
           "scene_digest", "tools_used", "step_summary"]
