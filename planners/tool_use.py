"""Which objects a plan uses as tools, and which tools can matter for a goal.

A tool is *used* by a plan when a step climbs, operates, applies, drives up or carries things
on/in it and it is not a goal object (tamp.actions.uses); a plain move to or near it, or picking
it up and setting it down, is no use. The *candidates* of
a (goal, scene) are the tools present that the symbolic model finds relevant to the goal: an
argument of an operator (other than a move) that backward relevance from the goal reaches.
A goal that names its instruments (`Goal.requires`) is planned with their substitutes kept out
(`instrument_exclusions`), and a plan that does not use them is no answer (`instrument_shortfall`).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass

from tamp.actions.uses import MOVE_SCHEMAS, step_uses  # noqa: F401  (re-exported)
from tamp.catalogue import Catalogue
from tamp.goals import Goal
from tamp.instruments import substitutes
from tamp.plan import Plan

def goal_objects(goal: Goal) -> frozenset[str]:
    """The objects a goal's constraints name (patterns such as ?wall and * left out)."""
    out: set[str] = set()
    for c in goal.constraints:
        out.update(a for a in c.args if not a.startswith("?") and a != "*")
    return frozenset(out)


def tool_names(cat: Catalogue) -> frozenset[str]:
    """The catalogue's tools (objects marked `tool: true`)."""
    return frozenset(n for n, o in cat.objects.items() if o.tool)


def keepable_tools(cat: Catalogue, objects: Iterable[str], goal: Goal) -> frozenset[str]:
    """The tools present that a plan may be told to use or leave alone: every tool of `objects` that
    is not a goal object (the box of 'cubes in the box' is never kept out)."""
    return (tool_names(cat) & set(objects)) - goal_objects(goal)


def tools_in_plan(plan: Plan, goal: Goal, cat: Catalogue) -> list[str]:
    """The tools a plan uses, in order of first use; [] means no tool."""
    tools, goal_objs = tool_names(cat), goal_objects(goal)
    out: list[str] = []
    for s in plan.steps:
        for a in step_uses(s.action, s.args):
            if a in tools and a not in goal_objs and a not in out:
                out.append(a)
    return out


def uses_object(plan: Plan, name: str) -> bool:
    """Whether some step of `plan` acts on `name` (a plain move to it is no use)."""
    return any(name in step_uses(s.action, s.args) for s in plan.steps)


def instrument_exclusions(goal: Goal, cat: Catalogue, present: Iterable[str]) -> frozenset[str]:
    """The objects a plan for `goal` must leave alone so that it uses the instruments the goal requires:
    every substitute present of each (glue for tape, the chair for the stool), other than the
    required ones and the goal's own objects."""
    if not goal.requires:
        return frozenset()
    keep = goal_objects(goal) | set(goal.requires)
    present = tuple(present)
    return frozenset().union(*(substitutes(cat, r, present, keep) for r in goal.requires))


def instrument_shortfall(goal: Goal, plan: Plan | None, reason: str, kept_out: Iterable[str] = (),
                         state=None) -> str | None:
    """Why a planner's answer does not honour the goal's required instruments, or None when it does.

    `plan` is the plan found (None: none was, for `reason`); `kept_out` the substitutes the planner
    kept out. A plan that does not use a required instrument is no answer to the goal, nor (given
    the initial `state`) one that uses it only in steps the goal does not need.
    """
    if not goal.requires:
        return None
    out = sorted(kept_out)
    asks = f"the goal asks for {', '.join(goal.requires)}" + (f" ({', '.join(out)} kept out)" if out else "")
    if plan is None:
        return f"{asks}; no plan with {' and '.join(goal.requires)}: {reason}"
    lack = [r for r in goal.requires if not uses_object(plan, r)]
    idle = pointless_uses(plan, goal, state, goal.requires) if state is not None and not lack else []
    if idle:
        return (f"{asks}; no plan with {' and '.join(idle)}: the plan found ({len(plan.steps)} steps) uses "
                f"{' and '.join(idle)} only in steps the goal does not need")
    if not lack:
        return None
    return (f"{asks}; no plan with {' and '.join(lack)}: the plan found ({len(plan.steps)} steps) reaches the goal "
            f"without {'them' if len(lack) > 1 else 'it'}")


def _carrier(cat: Catalogue, name: str) -> bool:
    """A movable surface or container that is not climbed: things ride on or in it."""
    o = cat[name]
    return o.has("movable") and (o.has("surface") or o.has("container")) and not o.has("climbable")


def _moved_objects(goal: Goal) -> int:
    """How many objects the goal puts somewhere (in / on constraints, a class counting each member)."""
    return sum(1 for c in goal.constraints if c.predicate in ("in", "on") and not c.negated)


@dataclass(frozen=True)
class ToolAnalysis:
    """What the relaxed task says about a (goal, scene)'s tools: which ones a relaxed plan uses when
    each is the only tool allowed (`useful`), whether no tool at all has a relaxed plan
    (`none_reachable`), and the carriers worth a cell of their own (`carriers`)."""

    useful: tuple[str, ...]
    none_reachable: bool
    carriers: tuple[str, ...]
    pairs: tuple[tuple[str, ...], ...] = ()   # tool sets of two or more

    @property
    def candidates(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(self.useful + self.carriers + tuple(t for p in self.pairs for t in p)))

    def cells(self) -> list[tuple[str, ...]]:
        """The tool sets to plan with: no tool, each candidate alone, then the pairs."""
        # a carrier alone is worth a cell only where the goal is reachable without any tool
        singles = self.useful + (self.carriers if self.none_reachable else ())
        out = [()] + [(t,) for t in dict.fromkeys(singles)]
        return out + [p for p in self.pairs if p not in out]


def analyse_tools(model, state, goal: Goal, max_repairs: int = 50) -> ToolAnalysis:
    """The tools that can matter for `goal` by the symbolic model, the geometry deciding.

    For each tool present, the delete-relaxed task with every other tool taken out is solved; when
    its relaxed plan uses the tool, the tool is useful. The relaxed plan's geometric facts are asked
    of the model's oracle (Drake in collection) and failed operators are taken out until the plan
    stands, so a stool is useful for the milk on the fridge only where the arm cannot reach it from
    the floor. Delete relaxation cannot see the hand's capacity, so for a goal that puts two or more
    objects somewhere every carrier present (tray, box, trolley, ...) is a candidate as well.
    """
    import numpy as np

    from planners.heuristics import compile_goal
    from planners.task_search import relaxed_task

    cat = model.cat
    parts = compile_goal(goal, model.reachable, cat)
    full = relaxed_task(model).with_goal(parts)
    tools, goal_objs = tool_names(cat), goal_objects(goal)
    present = [n for n in cat.objects if n in set(state.objects) and n in tools and n not in goal_objs]
    uses = [frozenset(a for a in step_uses(o.name, o.args) if a in tools) for o in full.ops]
    # goal objects stay allowed in every cell (the box of 'cubes in the box' is no tool there)
    named = [frozenset(a for a in o.args if a in tools and a not in goal_objs) for o in full.ops]

    def relaxed_uses(allowed: frozenset) -> tuple[bool, frozenset]:
        view = _masked(full, np.array([bool(n - allowed) for n in named]))
        chosen = standing_relaxed_plan(view, model, state.facts, max_repairs)
        if chosen is None:
            return False, frozenset()
        return True, frozenset().union(*(uses[k] for k in chosen))

    none_ok, _ = relaxed_uses(frozenset())
    useful = []
    for t in present:
        ok, used = relaxed_uses(frozenset({t}))
        if ok and t in used:
            useful.append(t)
    carriers = tuple(t for t in present if _carrier(cat, t)) if _moved_objects(goal) >= 2 else ()
    sets = _minimal_sets(relaxed_uses, frozenset(present)) if not none_ok else []
    pairs: list[tuple[str, ...]] = [m for m in sets if len(m) > 1]
    # a carrier rides along with each smallest tool set that makes the goal reachable
    pairs += [tuple(dict.fromkeys(m + (c,))) for m in sets for c in carriers if c not in m]
    return ToolAnalysis(tuple(useful), none_ok, carriers, tuple(pairs))


def standing_relaxed_plan(task, model, facts, max_repairs: int = 50) -> set[int] | None:
    """The operators of `task`'s delete-relaxed plan from `facts` once its geometric facts stand:
    the ones `model`'s oracle rejects are disabled in `task` (a view of its own) and the plan is
    found again. None when there is no relaxed plan, or none stands within `max_repairs` rounds."""
    from planners.heuristics import INF

    for _ in range(max_repairs):
        h, _, chosen = task.relaxed_plan(facts)
        if h == INF:
            return None
        bad = [k for k in chosen if task.ops[k].geo and not model.geo_ok(task.ops[k])]
        if not bad:
            return chosen
        for k in bad:
            task.disable(k)
    return None


def _minimal_sets(relaxed_uses, present: frozenset, limit: int = 8) -> list[tuple[str, ...]]:
    """Smallest tool sets (no tool removable) with a relaxed plan, several of them: one from the
    relaxed plan over every tool, then one with each of its tools banned in turn (breadth first)."""
    out: list[tuple[str, ...]] = []
    queue, tried = [frozenset()], set()
    while queue and len(out) < limit:
        banned = queue.pop(0)
        if banned in tried:
            continue
        tried.add(banned)
        ok, used = relaxed_uses(present - banned)
        if not ok:
            continue
        keep = sorted(used & present)
        for t in list(keep):
            ok2, used2 = relaxed_uses(frozenset(keep) - {t})
            if ok2:
                keep = sorted(used2 & frozenset(keep))
        m = tuple(keep)
        if m and m not in out:
            out.append(m)
        queue += [banned | {t} for t in m]
    return out


def _masked(task, out):
    """A view of a relaxed task with the operators flagged in `out` left out (its own costs and memo)."""
    import numpy as np

    from planners.heuristics import INF

    view = object.__new__(type(task))
    view.__dict__.update(task.__dict__)
    view.cost = np.where(out, INF, task.cost)
    view._memo, view._memo_by_op = {}, defaultdict(list)
    view.memo_stats = {"hits": 0, "misses": 0}
    return view


def tool_candidates(model, state, goal: Goal) -> list[str]:
    """The candidate tools of a (goal, scene): `analyse_tools(...).candidates` as a list."""
    return list(analyse_tools(model, state, goal).candidates)


__all__ = ["MOVE_SCHEMAS", "goal_objects", "tool_names", "step_uses", "tools_in_plan", "keepable_tools", "pointless_uses", "tool_candidates", "analyse_tools",
           "ToolAnalysis", "uses_object", "instrument_exclusions", "instrument_shortfall"]


def pointless_uses(plan: Plan, goal: Goal, state, tools: Iterable[str]) -> list[str]:
    """The `tools` that `plan` uses only in steps the goal does not need: greedy elimination
    (planners.plan_prune) over the plain action model drops every step using them. A step whose
    grounding the plain model lacks keeps the plan as it is (its uses count as needed)."""
    from planners.plan_prune import eliminate
    from tamp.actions import model_for

    tools = [t for t in tools if uses_object(plan, t)]
    if not tools:
        return []
    model = model_for(state)
    ops = [model._by_name.get((s.action, tuple(s.args))) for s in plan.steps]
    if any(o is None for o in ops):
        return []
    short = model.plan(eliminate(model, state, ops, goal), goal.text)
    return [t for t in tools if not uses_object(short, t)]
