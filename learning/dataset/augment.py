"""Augmentation of collected plans, checked on geometry (docs/dataset_schema.md, sources `removal`
and `replay`).

Object removal: up to 5 objects that a plan never names (and that are not goal objects, fixed
furniture, or supports of something left) are taken out of its scene, 5 copies per plan. This needs
no new motion check: the collision world of the reduced scene is a subset of the one the plan was
validated in, so no motion can collide there that did not collide before, and a step's symbolic
conditions name only its own arguments, so the plan stays applicable and reaches the same goal
(tests/learning/test_augment.py replays a sample on the reduced scene's geometry to show it).

Cross-scene replay: a plan of scene i is applied in scene j symbolically first (a cheap filter),
then refined and validated there with no new search; it is kept only if it validates.
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass
from typing import Any

from learning.dataset.records import CODE_VERSION, SCHEMA

REMOVAL_COPIES = 5
MAX_REMOVED = 5


def removable(scene, plan_steps: list[list[str]], goal_objs) -> list[str]:
    """Objects of `scene` the plan never names that can be taken out: movable, not a goal object,
    nothing resting on or in them."""
    named = {a for step in plan_steps for a in step[1:]}
    cat = scene.catalogue
    supports = {sup for (_, sup, _) in scene.supports.values()}
    return sorted(n for n in scene.poses
                  if n not in named and n not in goal_objs and n in cat and not cat[n].fixed and n not in supports)


def removal_copies(plan: dict[str, Any], scene, goal_objs, seed: int = 0, copies: int = REMOVAL_COPIES,
                   max_removed: int = MAX_REMOVED) -> list[dict[str, Any]]:
    """Up to `copies` records of `plan` with distinct sets of 1..`max_removed` untouched objects removed
    (fewer when the scene has fewer distinct sets); chosen with `seed` and the plan's id."""
    cand = removable(scene, plan["plan"], goal_objs)
    if not cand:
        return []
    rng = random.Random(f"{seed}/{plan['id']}")
    seen: set[tuple[str, ...]] = set()
    out = []
    for _ in range(copies * 4):          # a few draws more than copies: small candidate sets repeat
        if len(out) == copies:
            break
        k = rng.randint(1, min(max_removed, len(cand)))
        gone = tuple(sorted(rng.sample(cand, k)))
        if gone in seen:
            continue
        seen.add(gone)
        out.append(dict(plan, id=f"{plan['id']}/rm{len(out)}", source="removal", origin=plan["id"],
                        removed=list(gone)))
    return out


def removal_unit(plan: dict[str, Any], seed: int = 0) -> list[dict[str, Any]]:
    """The removal copies of one plan record, closed by their `attempt` record (method `removal`)."""
    from planners.tool_use import goal_objects
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    sc = load_scene(plan["domain"], plan["scene"])
    goal = goal_from_key(plan["domain"], plan["goal"]["key"], initial_state(sc))
    out = removal_copies(plan, sc, goal_objects(goal), seed)
    out.append({"schema": SCHEMA, "kind": "attempt", "id": f"{plan['id']}/removal", "method": "removal",
                "domain": plan["domain"], "scene": plan["scene"], "origin": plan["id"], "kept": bool(out),
                "reason": f"{len(out)} copies", "plans": len(out), "wall_s": 0.0, "code_version": CODE_VERSION})
    return out


@dataclass(frozen=True)
class Replay:
    """One replay attempt: the plan `origin` (a plan record) in shipped scene `target`."""

    origin: dict[str, Any]
    target: int
    method = "replay"

    @property
    def id(self) -> str:
        return f"{self.origin['id']}@{self.target}"

    @property
    def scene(self) -> int:
        return self.target


def replay_jobs(plans: list[dict[str, Any]], scenes: list[int], n: int, seed: int = 0,
                done: set[str] = frozenset()) -> list[Replay]:
    """`n` attempts (fewer if there are fewer), drawn with `seed` from every (table plan, other
    scene); attempts already in `done` count towards `n` and are not repeated."""
    table = sorted((p for p in plans if p.get("source") == "table" and not p.get("removed")),
                   key=lambda p: p["id"])
    every = [Replay(p, j) for p in table for j in scenes if j != p["scene"]]
    random.Random(seed).shuffle(every)
    chosen = every[:n]
    return [r for r in chosen if r.id not in done]


def replay(job: Replay, seed: int = 0, time_limit: float = 45.0) -> list[dict[str, Any]]:
    """The records of one attempt: the replayed plan if it validates in the target scene, and the closing `attempt` record with the outcome. Never raises."""
    t0 = time.perf_counter()
    o = job.origin
    base = {"schema": SCHEMA, "domain": o["domain"], "scene": job.target, "code_version": CODE_VERSION}
    try:
        out, reason = _replay(job, seed, time_limit, base)
    except Exception as e:  # noqa: BLE001 - one attempt's crash is a recorded outcome
        out, reason = [], f"error: {type(e).__name__}: {e}"
    kept = any(r["kind"] == "plan" and r["source"] == "replay" for r in out)
    out.append(dict(base, kind="attempt", id=job.id, method=job.method, origin=o["id"], kept=kept, reason=reason,
                    plans=sum(r["kind"] == "plan" for r in out), wall_s=round(time.perf_counter() - t0, 3)))
    return out


def _replay(job: Replay, seed: int, time_limit: float, base: dict[str, Any]) -> tuple[list[dict[str, Any]], str]:
    from drake_scenes.reach import DrakeOracle
    from planners.refine import refine_plan
    from planners.tamp_search import scene_digest
    from planners.tool_use import tools_in_plan
    from planners.validate import symbolic_states
    from tamp.actions.library import BY_NAME
    from tamp.errors import TampError
    from tamp.goal_parser import goal_from_key
    from tamp.plan import Plan, Step
    from tamp.scenes import initial_state, load_scene

    o = job.origin
    sc = load_scene(o["domain"], job.target)
    state = initial_state(sc)
    missing = sorted({a for s in o["plan"] for a in s[1:]} - set(state.objects) - _places(state))
    if missing:
        return [], f"symbolic: {', '.join(missing)} not in scene {job.target}"
    goal = goal_from_key(o["domain"], o["goal"]["key"], state)
    steps = tuple(Step(s[0], tuple(s[1:]), BY_NAME[s[0]].duration, BY_NAME[s[0]].verb) for s in o["plan"])
    plan = Plan(steps, sc.domain, sc.name, goal.text)
    try:
        states = symbolic_states(sc, plan)
    except TampError as e:
        return [], f"symbolic: {e}"
    if not goal.satisfied(states[-1]):
        return [], "symbolic: the plan does not reach the goal in this scene"
    from planners.motion_plan import RefinedPlan

    t0 = time.perf_counter()
    ref = refine_plan(sc, plan, goal, seed=seed, time_limit=time_limit, oracle=DrakeOracle(sc))
    if not isinstance(ref, RefinedPlan):       # a RefinementFailure: validation failures included
        return [], f"refinement: {ref.reason}"
    rec = dict(base, kind="plan", id=f"{o['id']}@{job.target}", scene_file=str(sc.path), scene_digest=scene_digest(sc),
               removed=[], source="replay", origin=o["id"], goal=o["goal"], allowed=o["allowed"],
               tools=tools_in_plan(plan, goal, sc.catalogue), plan=o["plan"],
               execution_time=round(ref.duration, 3), seed=seed, settings={"time_limit": time_limit},
               stats={"refine_s": round(time.perf_counter() - t0, 3)})
    return [rec], "validated"


@dataclass(frozen=True)
class Diverse:
    """One diversity attempt: the cell of table plan `origin` planned again with another seed and
    the plain search (first plan, flat move costs)."""

    origin: dict[str, Any]
    seed: int
    method = "diverse"

    @property
    def id(self) -> str:
        return f"{self.origin['id']}/div{self.seed}"

    @property
    def scene(self) -> int:
        return self.origin["scene"]


def diverse_jobs(plans: list[dict[str, Any]], n: int, seed: int = 0, done: set[str] = frozenset()) -> list[Diverse]:
    """`n` table plans drawn with `seed` (fewer if there are fewer), each to be planned with seed + 1."""
    table = sorted((p for p in plans if p.get("source") == "table" and not p.get("removed")), key=lambda p: p["id"])
    random.Random(f"diverse/{seed}").shuffle(table)
    return [d for d in (Diverse(p, seed + 1) for p in table[:n]) if d.id not in done]


def diverse(job: Diverse, time_limit: float = 45.0) -> list[dict[str, Any]]:
    """The records of one attempt: the new plan if it differs from its origin in tools or in
    execution time (by more than 1 %), and the closing `attempt` record. Never raises."""
    t0 = time.perf_counter()
    o = job.origin
    base = {"schema": SCHEMA, "domain": o["domain"], "scene": o["scene"], "code_version": CODE_VERSION}
    try:
        out, reason = _diverse(job, time_limit, base)
    except Exception as e:  # noqa: BLE001 - one attempt's crash is a recorded outcome
        out, reason = [], f"error: {type(e).__name__}: {e}"
    out.append(dict(base, kind="attempt", id=job.id, method=job.method, origin=o["id"], kept=bool(out),
                    reason=reason, plans=len(out), wall_s=round(time.perf_counter() - t0, 3)))
    return out


def _diverse(job: Diverse, time_limit: float, base: dict[str, Any]) -> tuple[list[dict[str, Any]], str]:
    from planners.tamp_search import plan_tamp
    from planners.tool_use import keepable_tools, tools_in_plan
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    o = job.origin
    sc = load_scene(o["domain"], o["scene"])
    state = initial_state(sc)
    goal = goal_from_key(o["domain"], o["goal"]["key"], state)
    present = keepable_tools(sc.catalogue, state.objects, goal)
    t0 = time.perf_counter()
    res = plan_tamp(sc, goal, seed=job.seed, time_limit=time_limit, exclude=sorted(present - set(o["allowed"])),
                    require=o["allowed"])
    if not res.solved:
        return [], f"no plan: {res.reason}"
    tools = tools_in_plan(res.plan, goal, sc.catalogue)
    t = round(res.refined.duration, 3)
    if tools == o["tools"] and abs(t - o["execution_time"]) <= 0.01 * o["execution_time"]:
        return [], f"the same tools and execution time ({t:.1f} s)"
    rec = dict(base, kind="plan", id=job.id, scene_file=o["scene_file"], scene_digest=o["scene_digest"], removed=[],
               source="diverse", origin=o["id"], goal=o["goal"], allowed=o["allowed"], tools=tools,
               plan=[[s.action, *s.args] for s in res.plan.steps], execution_time=t, seed=job.seed,
               settings={"time_limit": time_limit, "anytime": False, "travel_costs": False},
               stats=dict(res.stats.to_dict(), wall_s=round(time.perf_counter() - t0, 3)))
    return [rec], f"kept: {t:.1f} s vs {o['execution_time']:.1f} s"


def _places(state) -> set[str]:
    """Names a step may take that are not objects of the scene (levels, the robot's start)."""
    return {a for f in state.facts for a in f[1:]} - set(state.objects)


__all__ = ["REMOVAL_COPIES", "MAX_REMOVED", "removable", "removal_copies", "removal_unit", "Replay", "replay_jobs", "replay", "Diverse",
           "diverse_jobs", "diverse"]
