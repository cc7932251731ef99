"""Best-first search over symbolic states with a pluggable priority.

Methods: 'ucs' (uniform cost, the uninformed baseline), 'gbfs' (greedy on a
relaxed-plan heuristic) and 'wastar' (g + w*h). A custom `Priority` replaces the
built-in one, or refines it when it has `over(base)` (`ToolPreference`: actions on
likely tools first, from a tool scorer's likelihoods); `objects` restricts the
operators to a subset of objects (fixed furniture always stays). Plan cost is
the summed nominal duration; every search returns `SearchStats`.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from planners.heuristics import INF, GoalPart, HAdd, HFF, RelaxedTask, compile_goal, goal_holds
from planners.search_stats import SearchStats
from tamp.actions.grounding import Operator
from tamp.actions.model import ActionModel, model_for
from tamp.actions.uses import USED
from tamp.errors import TampError
from tamp.goals import Goal
from tamp.plan import Plan
from tamp.state import State

METHODS = ("ucs", "gbfs", "wastar")
HEURISTICS = ("hff", "hadd")


@runtime_checkable
class Priority(Protocol):
    """Orders the open list (smaller first). `needs_h`: whether the search must compute h."""

    needs_h: bool

    def __call__(self, g: float, h: float, depth: int, op: Operator | None, facts: frozenset) -> float: ...


class StepCost(Protocol):
    """The cost of applying `op` in `facts` (seconds), in place of its nominal duration."""

    def __call__(self, facts: frozenset, op: Operator) -> float: ...


@dataclass(frozen=True)
class UniformCost:
    needs_h: bool = False

    def __call__(self, g, h, depth, op, facts) -> float:
        return g


@dataclass(frozen=True)
class Greedy:
    needs_h: bool = True

    def __call__(self, g, h, depth, op, facts) -> float:
        return h


@dataclass(frozen=True)
class WeightedAStar:
    weight: float = 2.0
    needs_h: bool = True

    def __call__(self, g, h, depth, op, facts) -> float:
        return g + self.weight * h


def refines_method(priority: Priority | None) -> bool:
    """Whether `priority` refines the search method's own order (it has `over(base)`: the search
    builds the method's priority and hands it over) rather than replacing it. Such a priority keeps
    the goal agenda and the preferred-operator open list of the method."""
    return priority is not None and callable(getattr(priority, "over", None))


@dataclass(frozen=True)
class ToolPreference:
    """The method's order less a bonus for a successor reached by an action on a likely tool.

    `likelihoods`: (tool, p) pairs (a tool scorer's, planners.guidance); each is normalised by the
    largest, so the bonus is `bonus` seconds for an action naming the most likely tool and
    proportionally less for the others (the largest of its arguments counts; an action naming no
    scored tool gets none). Used alone it orders by `base` (g + 3h); passed to `search` it refines
    whatever the method is (`over`): weighted A* at any weight, the agenda's greedy stages, so the
    agenda and preferred operators stay. Like them, it changes the order only, never what is found:
    the search stays complete.
    """

    likelihoods: tuple[tuple[str, float], ...]
    bonus: float = 4.0
    base: Priority = WeightedAStar(3.0)
    label: str = "tools"

    def __post_init__(self):
        if not (self.bonus >= 0) or self.bonus == float("inf"):
            raise TampError(f"ToolPreference bonus must be a finite number of seconds >= 0, got {self.bonus!r}")
        top = max((p for _, p in self.likelihoods), default=0.0)
        object.__setattr__(self, "_norm", {t: p / top for t, p in self.likelihoods if top > 0 and p > 0})

    @property
    def needs_h(self) -> bool:
        return self.base.needs_h

    def over(self, base: Priority) -> ToolPreference:
        """This preference on top of `base` (the search method's own priority)."""
        return ToolPreference(self.likelihoods, self.bonus, base, self.label)

    def preference(self, op: Operator | None) -> float:
        """The normalised likelihood of the likeliest scored tool `op` names (0 when none)."""
        if op is None or not self._norm:
            return 0.0
        return max((self._norm.get(a, 0.0) for a in op.args), default=0.0)

    def __call__(self, g, h, depth, op, facts) -> float:
        return self.base(g, h, depth, op, facts) - self.bonus * self.preference(op)


@dataclass
class SearchResult:
    """A plan (or None), the states it passes, and the statistics."""

    plan: Plan | None
    stats: SearchStats
    final_state: State | None = None
    operators: list[Operator] = field(default_factory=list)

    @property
    def solved(self) -> bool:
        return self.plan is not None


@dataclass
class _Node:
    facts: frozenset
    g: float
    depth: int
    parent: _Node | None
    op: Operator | None
    h: float | None = None


def relevant_operators(task: RelaxedTask) -> list[int]:
    """Indices of operators that can contribute to the goal (backward relevance); operators
    excluded from the task (blocked everywhere) are not in it."""
    facts = [a for alts in task.goal_ids for a in alts]
    seen_f, seen_o = set(facts), set(task.excluded)
    while facts:
        f = facts.pop()
        ach = task.achievers.get(f)
        if ach is None:
            continue
        for k in ach.tolist():
            if k in seen_o:
                continue
            seen_o.add(k)
            for p in task.op_pre[k]:
                if p not in seen_f:
                    seen_f.add(p)
                    facts.append(p)
    return sorted(seen_o - task.excluded)


def required_parts(model: ActionModel) -> tuple[GoalPart, ...]:
    """Goal parts for the objects the model requires a plan to act on (ActionModel(require=...))."""
    return tuple(GoalPart(((USED, x),), False) for x in getattr(model, "required", ()))


def relaxed_task(model: ActionModel) -> RelaxedTask:
    """The delete-relaxed operators of a model, built once per model (operators whose geometry
    already failed are disabled)."""
    t = getattr(model, "_relaxed", None)
    if t is None:
        t = RelaxedTask(model.operators)
        dead = getattr(model, "dead", ())
        for k, op in enumerate(t.ops):
            if id(op) in dead:
                t.disable(k)
        model._relaxed = t
    return t


GEO_REPAIRS = 100    # relaxed plans re-extracted per evaluation after geometric facts fail


def _priority(method: str, weight: float) -> Priority:
    if method == "ucs":
        return UniformCost()
    if method == "gbfs":
        return Greedy()
    if method == "wastar":
        return WeightedAStar(weight)
    raise TampError(f"unknown search method '{method}'; valid: {', '.join(METHODS)}")


@dataclass(frozen=True)
class Agenda:
    """How a goal of several conditions is reached one condition more at a time.

    Each stage searches for the conditions taken so far (earlier ones kept) from the
    previous stage's end. `share`: a stage's time is 'half' of what is left, or
    'even' (what is left / (stages left + 1), so the final complete search keeps a
    share too). `order`: 'cost' (cheapest h_add first) or 'overlap' (conditions whose
    relaxed plans share the fewest operators with the others first). `stage_method`:
    the stages' search ('gbfs' or None: the caller's method); with `fallback`, a stage
    that this search cannot finish in its share (a budget, not an exhausted space) is
    searched again with the caller's method in a fresh share; `stage_nodes` caps that
    first try's expansions (deterministic: a greedy search that solves a stage does so
    quickly, one that wanders does not recover). `soft`: a failed stage is retried
    once from where it started with all conditions left as one stage before the
    agenda gives up. `cap`: a stage never runs longer than this many seconds.
    """

    share: str = "even"
    order: str = "cost"
    stage_method: str | None = None
    fallback: bool = True
    stage_nodes: int | None = 1000
    soft: bool = False
    cap: float | None = None


OLD_AGENDA = Agenda(share="half", fallback=False, stage_nodes=None)
DEFAULT_AGENDA = Agenda(stage_method="gbfs")


def search(state: State, goal: Goal, method: str = "wastar", *, heuristic: str = "hff", weight: float = 3.0,
           node_budget: int = 200_000, time_budget: float = 30.0, priority: Priority | None = None,
           objects: Iterable[str] | None = None, model: ActionModel | None = None,
           prune: bool = True, lazy: bool = True, agenda: bool | Agenda = True,
           cost_bound: float = float("inf"), step_cost: StepCost | None = None) -> SearchResult:
    """Best-first search from `state` to `goal`; never raises for 'no plan' (see stats.reason).

    `step_cost(facts, op)` replaces the operators' nominal costs in g (e.g. a move's cost from the
    base's travel distance); `cost_bound` prunes every node whose g reaches it (an anytime search's
    bound from its best plan so far), as LAMA does.

    With `agenda` (heuristic methods only; True: `DEFAULT_AGENDA`), a goal of several
    conditions is first tried one condition more at a time (see `Agenda`); if the
    agenda fails, one search for the whole goal runs with the budget left, so
    completeness is kept.
    """
    t0 = time.perf_counter()
    kw = dict(heuristic=heuristic, weight=weight, priority=priority, prune=prune, lazy=lazy,
              cost_bound=cost_bound, step_cost=step_cost)
    if model is None:
        model = model_for(state, objects=objects)
    elif objects is not None:
        raise TampError("pass either a model or an object subset, not both")
    parts = compile_goal(goal, model.reachable, model.cat) + required_parts(model)
    if not agenda or method == "ucs" or len(parts) < 2 or (priority is not None and not refines_method(priority)):
        return _search(state, goal, method, model=model, parts=parts, node_budget=node_budget,
                       time_budget=time_budget, t0=t0, **kw)
    policy = DEFAULT_AGENDA if agenda is True else agenda
    total = SearchStats(method=f"{method}+agenda")
    seq, cur = _run_agenda(state, goal, method, model, parts, policy, node_budget, time_budget, t0, total, kw)
    if seq is not None:
        plan = model.plan(seq, goal.text)
        total.depth, total.cost, total.reason = len(seq), plan.cost, "solved"
        total.operators = len(model.operators)
        total.time_s = round(time.perf_counter() - t0, 4)
        return SearchResult(plan, total, cur, seq)
    r = _search(state, goal, method, model=model, parts=parts, node_budget=max(node_budget - total.expanded, 1),
                time_budget=time_budget, t0=t0, **kw)
    _add_counts(r.stats, total)
    r.stats.stages = total.stages + [f"full: {r.stats.reason} ({r.stats.expanded - total.expanded} exp)"]
    return r


def _add_counts(into: SearchStats, other: SearchStats) -> None:
    for k in ("expanded", "generated", "evaluated", "geo_failed"):
        setattr(into, k, getattr(into, k) + getattr(other, k))


def _condition_order(state: State, model: ActionModel, parts, policy: Agenda) -> list[int]:
    """The agenda's order of the goal conditions (ties: the goal's own order)."""
    probe = relaxed_task(model).with_goal(parts)
    c, _ = probe.fact_costs(state.facts)
    cost = [min((c[a] for a in probe.goal_ids[i]), default=INF) for i in range(len(parts))]
    if policy.order == "cost":
        return sorted(range(len(parts)), key=lambda i: (cost[i], i))
    if policy.order == "overlap":
        plans = []
        for p in parts:
            t = relaxed_task(model).with_goal((p,))
            plans.append(t.relaxed_plan(state.facts)[2] if t.h_add(state.facts) < INF else set())
        shared = [sum(len(plans[i] & plans[j]) for j in range(len(parts)) if j != i) for i in range(len(parts))]
        return sorted(range(len(parts)), key=lambda i: (shared[i], cost[i], i))
    raise TampError(f"unknown agenda order '{policy.order}'; valid: cost, overlap")


def stage_share(policy: Agenda, left: float, stages_left: int) -> float:
    """Seconds one agenda stage may search, given the time left and the stages left (this one included)."""
    if policy.share not in ("half", "even"):
        raise TampError(f"unknown agenda share '{policy.share}'; valid: half, even")
    left = max(left, 0.0)
    share = left * 0.5 if policy.share == "half" else left / (stages_left + 1)
    return share if policy.cap is None else min(share, policy.cap)


def _run_agenda(state, goal, method, model, parts, policy: Agenda, node_budget, time_budget, t0, total, kw):
    """The agenda's stages; (operators, final state), or (None, None) when it gives up."""
    order = _condition_order(state, model, parts, policy)
    stage_method = policy.stage_method or method
    cur, seq, done_parts = state, [], []
    k = 0
    while k < len(order):
        stages_left = len(order) - k
        share = stage_share(policy, time_budget - (time.perf_counter() - t0), stages_left)
        trial = done_parts + [parts[order[k]]]
        methods = [stage_method] + ([method] if policy.fallback and stage_method != method else [])
        for j, m in enumerate(methods):
            if j:
                share = stage_share(policy, time_budget - (time.perf_counter() - t0), stages_left)
            ts = time.perf_counter()
            nodes = node_budget - total.expanded
            if j == 0 and len(methods) > 1 and policy.stage_nodes is not None:
                nodes = min(nodes, policy.stage_nodes)
            r = _search(cur, goal, m, model=model, parts=tuple(trial), node_budget=nodes,
                        time_budget=share, t0=ts, **kw)
            _add_counts(total, r.stats)
            total.stages.append(f"{len(trial)}/{len(parts)}{'' if m == method else ' ' + m}: {r.stats.reason} "
                                f"({r.stats.expanded} exp, {time.perf_counter() - ts:.2f} s)")
            if r.solved or r.stats.reason.startswith("exhausted"):
                break
        if r.solved:
            seq += r.operators
            cur, done_parts = r.final_state, trial
            k += 1
            continue
        if not policy.soft or stages_left == 1:
            return None, None
        # the condition could not be added alone: try every condition left as one stage
        ts = time.perf_counter()
        r = _search(cur, goal, stage_method, model=model, parts=parts, node_budget=node_budget - total.expanded,
                    time_budget=stage_share(policy, time_budget - (ts - t0), 1), t0=ts, **kw)
        _add_counts(total, r.stats)
        total.stages.append(f"rest: {r.stats.reason} ({r.stats.expanded} exp, {time.perf_counter() - ts:.2f} s)")
        if not r.solved:
            return None, None
        return seq + r.operators, r.final_state
    return seq, cur


def _search(state: State, goal: Goal, method: str, *, heuristic: str, weight: float, node_budget: int,
            time_budget: float, priority: Priority | None, model: ActionModel, parts, prune: bool, lazy: bool,
            t0: float, cost_bound: float = float("inf"), step_cost: StepCost | None = None) -> SearchResult:
    if heuristic not in HEURISTICS:
        raise TampError(f"unknown heuristic '{heuristic}'; valid: {', '.join(HEURISTICS)}")
    refines = refines_method(priority)
    prio = priority.over(_priority(method, weight)) if refines else (priority or _priority(method, weight))
    t_ground = time.perf_counter() - t0
    label = "" if priority is None else "+" + str(getattr(priority, "label", "custom"))
    stats = SearchStats(method=method + label, ground_time_s=round(t_ground, 4))
    task = relaxed_task(model).with_goal(parts)
    ops = model.operators
    if prune:   # irrelevant operators never lower h, so the heuristic keeps the full task
        ops = [task.ops[k] for k in relevant_operators(task)]
    allowed = set(map(id, ops))
    stats.operators = len(ops)
    hf = (HFF(task) if heuristic == "hff" else HAdd(task)) if prio.needs_h else None
    index = {id(o): k for k, o in enumerate(task.ops)}

    def done(reason: str, node: _Node | None) -> SearchResult:
        stats.time_s = round(time.perf_counter() - t0, 4)
        stats.reason = reason
        if node is None:
            return SearchResult(None, stats)
        node_g = node.g
        seq = []
        while node.op is not None:
            seq.append(node.op)
            node = node.parent
        seq.reverse()
        final = state
        for op in seq:
            final = model.apply(final, op)
        stats.depth = len(seq)
        stats.cost = round(node_g, 6)
        stats.time_s = round(time.perf_counter() - t0, 4)
        return SearchResult(model.plan(seq, goal.text), stats, final, seq)

    geo_ok = getattr(model, "geo_ok", None)

    def usable(op: Operator | None) -> bool:
        """Lazy geometry: ask an operator's geometric facts; a failed one leaves the relaxed task."""
        if op is None or geo_ok is None or not op.geo or geo_ok(op):
            return True
        k = index.get(id(op))
        if k is not None:
            task.disable(k)
        stats.geo_failed += 1
        return False

    def evaluate(n: _Node) -> float:
        if n.h is None:
            n.h = hf(n.facts) if hf is not None else 0.0
            stats.evaluated += 1
            # the relaxed plan may rest on geometric facts not asked yet: ask them, and
            # re-extract the plan without the operators that fail (h stays informed)
            for _ in range(GEO_REPAIRS if isinstance(hf, HFF) and geo_ok is not None else 0):
                if time.perf_counter() - t0 > time_budget:
                    break
                bad = [k for k in hf.plan if task.ops[k].geo and not usable(task.ops[k])]
                if not bad or n.h == INF:
                    break
                n.h = hf(n.facts)
        return n.h

    root = _Node(state.facts, 0.0, 0, None, None)
    if goal_holds(parts, root.facts):
        return done("solved", root)
    counter = itertools.count()
    # Two open lists (FD-style): every successor, and those reached by a preferred
    # (helpful) operator; the second is favoured for a while after each h improvement.
    open_all: list = []
    open_pref: list = []
    use_pref = prio.needs_h and isinstance(hf, HFF) and (priority is None or refines) and method != "ucs"
    best_g: dict[frozenset, float] = {root.facts: 0.0}
    closed: dict[frozenset, float] = {}
    h0 = evaluate(root) if prio.needs_h else 0.0
    if h0 == float("inf"):
        return done("exhausted: the goal is unreachable even ignoring deletes", None)
    heapq.heappush(open_all, (prio(0.0, h0, 0, None, root.facts), next(counter), root))
    ucs = method == "ucs" and (priority is None or refines)
    best_h, boost, turn = h0, 0, 0
    while open_all or open_pref:
        if stats.expanded >= node_budget:
            return done(f"node budget ({node_budget} expansions)", None)
        if time.perf_counter() - t0 > time_budget:
            return done(f"time budget ({time_budget:g} s)", None)
        turn += 1
        take_pref = open_pref and (boost > 0 or turn % 2 == 0 or not open_all)
        _, _, node = heapq.heappop(open_pref if take_pref else open_all)
        if boost > 0:
            boost -= 1
        if best_g.get(node.facts, float("inf")) < node.g - 1e-9 or closed.get(node.facts, float("inf")) <= node.g + 1e-9:
            continue
        if not usable(node.op):     # reached by an operator whose geometry fails: never was
            if best_g.get(node.facts) == node.g:
                del best_g[node.facts]
            continue
        closed[node.facts] = node.g
        if ucs and goal_holds(parts, node.facts):
            return done("solved", node)
        h = evaluate(node) if prio.needs_h else 0.0
        if h == float("inf"):
            continue
        if use_pref and h < best_h:
            best_h, boost = h, 1000
        preferred = hf.preferred if isinstance(hf, HFF) else set()
        stats.expanded += 1
        for op in model.applicable(node.facts):
            if id(op) not in allowed:
                continue
            facts = model.successor(node.facts, op)
            g = node.g + (op.cost if step_cost is None else step_cost(node.facts, op))
            if g >= best_g.get(facts, float("inf")) - 1e-9 or g >= cost_bound - 1e-9:
                continue
            best_g[facts] = g
            stats.generated += 1
            child = _Node(facts, g, node.depth + 1, node, op)
            if not ucs and goal_holds(parts, facts):
                if usable(op):
                    return done("solved", child)
                del best_g[facts]
                continue
            if prio.needs_h and not lazy:
                hc = evaluate(child)
                if hc == float("inf"):
                    continue
            else:
                hc = h
            key = prio(g, hc, child.depth, op, facts)
            entry = (key, next(counter), child)
            heapq.heappush(open_all, entry)
            if use_pref and index.get(id(op)) in preferred:
                heapq.heappush(open_pref, entry)
    return done("exhausted: no plan exists (every reachable state was expanded)", None)


def plan_symbolic(state: State, goal: Goal, **kw) -> SearchResult:
    """`search` with the defaults of `tamp plan --symbolic` (weighted A*, h_FF)."""
    return search(state, goal, **kw)


__all__ = ["METHODS", "HEURISTICS", "Agenda", "DEFAULT_AGENDA", "OLD_AGENDA", "stage_share", "Priority",
           "StepCost", "UniformCost", "Greedy", "WeightedAStar", "ToolPreference", "refines_method", "SearchResult", "search", "plan_symbolic", "relevant_operators"]
