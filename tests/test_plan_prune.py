"""Greedy action elimination (planners.plan_prune): a detour the goal does not need is dropped."""

from __future__ import annotations

from planners.plan_prune import eliminate
from planners.task_search import search
from tamp.actions.model import model_for
from tamp.goals import canonical_goals, ground_goal
from tamp.scenes import initial_state, load_scene


def _replay(model, state, ops):
    facts = state.facts
    for op in ops:
        assert any(o is op for o in model.applicable(facts)), op
        facts = model.successor(facts, op)
    return state.replace(remove=state.facts, add=facts)


def test_a_stool_picked_up_and_set_down_unused_is_dropped():
    state = initial_state(load_scene("home", 1))
    model = model_for(state)
    goal = ground_goal(canonical_goals("home")["light_off"], state)
    # a detour first: to the stool, pick it up, set it down again by where it stood
    facts, detour = state.facts, []
    for name in ("move_to_object", "pick_up", "drop_climbable"):
        op = next(o for o in model.applicable(facts) if o.name == name and o.args[0] == "stool")
        detour.append(op)
        facts = model.successor(facts, op)
    res = search(state.replace(remove=state.facts, add=facts), goal, "wastar", model=model)
    assert res.solved
    ops = detour + list(res.operators)
    assert goal.satisfied(_replay(model, state, ops))
    short = eliminate(model, state, ops, goal)
    assert not any(o in detour for o in short)
    assert len(short) < len(ops)
    assert goal.satisfied(_replay(model, state, short))


def test_a_plan_without_detours_is_kept():
    state = initial_state(load_scene("home", 1))
    model = model_for(state)
    goal = ground_goal(canonical_goals("home")["light_off"], state)
    res = search(state, goal, "wastar", model=model)
    assert res.solved
    assert eliminate(model, state, list(res.operators), goal) == list(res.operators)
