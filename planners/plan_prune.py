"""Greedy action elimination: steps of a proposed plan that the goal does not need are dropped before refinement.

The weighted, agenda-driven search may carry detours into its plans (an object picked up and
set down again, never used); every step costs a refinement and a validation. A step is dropped,
with the later steps it enabled, when the rest of the plan stays applicable in the same action
model (blocked groundings included) and still reaches the goal (Fink & Yang's greedy elimination).
"""

from __future__ import annotations

from typing import Sequence

from tamp.actions.uses import USED
from tamp.goals import Goal
from tamp.state import State


def _applicable(model, facts: frozenset, op) -> bool:
    """Whether the model (a BlockedModel view or an ActionModel) offers `op` in `facts`."""
    if not model.is_applicable(facts, op):
        return False        # (cheap test first: the model's full list is built only when it passes)
    return any(o is op for o in model.applicable(facts))


def eliminate(model, state: State, ops: Sequence, goal: Goal) -> list:
    """`ops` without the steps the goal does not need (greedy: each step once, first to last)."""
    ops = list(ops)
    # a step on an object the plan must use (ActionModel(require=...)) is never a detour
    need = {(USED, x) for x in getattr(model, "required", ())}
    prefix = [state.facts]
    for op in ops:
        prefix.append(model.successor(prefix[-1], op))
    i = 0
    while i < len(ops):
        facts, kept = prefix[i], ops[:i]
        for op in ops[i + 1:]:
            if _applicable(model, facts, op):
                kept.append(op)
                facts = model.successor(facts, op)
        if len(kept) < len(ops) and need <= facts and goal.satisfied(state.replace(remove=state.facts, add=facts)):
            ops = kept
            prefix = prefix[:i + 1]
            for op in ops[i:]:
                prefix.append(model.successor(prefix[-1], op))
        else:
            i += 1
    return ops


__all__ = ["eliminate"]
