"""Helpers for refinement tests: symbolic plans found by a small breadth-first search over the action model."""

from __future__ import annotations

from collections import deque

from drake_scenes.reach import DrakeOracle
from tamp.actions import ActionModel
from tamp.goals import canonical_goals, ground_goal
from tamp.plan import Plan
from tamp.scenes import initial_state, load_scene


def bfs_plan(domain: str, number: int, goal_name: str, objects: list[str], depth: int = 8):
    """(scene, plan, goal): the shortest plan over `objects` (plus furniture) from the action model."""
    scene = load_scene(domain, number)
    state = initial_state(scene)
    model = ActionModel(state, DrakeOracle(scene), objects=objects)
    goal = ground_goal(canonical_goals(domain)[goal_name], state)
    todo, seen = deque([(state.facts, [])]), {state.facts}
    while todo:
        facts, ops = todo.popleft()
        if goal.satisfied(state.replace(remove=state.facts, add=facts)):
            return scene, model.plan(ops, goal_name), goal
        if len(ops) >= depth:
            continue
        for op in model.applicable(facts):
            nxt = model.successor(facts, op)
            if nxt not in seen:
                seen.add(nxt)
                todo.append((nxt, ops + [op]))
    raise AssertionError(f"no symbolic plan for {domain}/{number} {goal_name} over {objects}")


def as_plan(scene, steps) -> Plan:
    return Plan(tuple(steps), scene.domain, scene.name, "")


def refine_steps(scene, steps, time_limit: float = 150.0):
    """`steps` ((action, *args) tuples) refined in `scene` at seed 0 against the Drake oracle and
    validated, not simplified: the RefinedPlan, or the failure the refiner returns."""
    from planners.refine import refine_plan
    from tamp.plan import Step

    plan = as_plan(scene, [Step(s[0], tuple(s[1:]), 0.0) for s in steps])
    return refine_plan(scene, plan, None, seed=0, time_limit=time_limit, oracle=DrakeOracle(scene), simplify=False,
                       validate=True)


def drag_length(scene, pull, start, landed) -> float:
    """How far the held stick's tip moved along the pull (from `start` towards `landed`, poses of
    the pulled object) after it came onto the object, in the refined step `pull`."""
    import numpy as np

    from drake_scenes.world import build_world

    d = np.array([landed.x - start.x, landed.y - start.y])
    d /= np.linalg.norm(d)
    world = build_world(scene)
    ctx = world.new_context()

    def tip_xy(q, z):
        world.set_robot(q, z, ctx)
        return world.tool_pose(ctx).translation()[:2]
    k = max(i for i, seg in enumerate(pull.segments) if seg.kind == "approach")
    on = tip_xy(pull.segments[k].path.waypoints[-1], pull.segments[k].level_z)
    return max(float(np.dot(tip_xy(seg.path.waypoints[-1], seg.level_z) - on, d))
               for seg in pull.segments[k + 1:] if seg.kind in ("retreat", "base"))
