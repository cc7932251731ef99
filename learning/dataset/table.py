"""One (goal, scene)'s tool table: the best validated plan per candidate tool set, or why there is none.

`collect_pair` runs in one process (a dask worker or the caller): it asks the relaxed task which
tool sets can matter (planners.tool_use.analyse_tools, Drake deciding the geometric facts), plans
each cell with `plan_tamp(exclude=...)` (the tools kept out stay in the world as obstacles), and
returns the pair's records (docs/dataset_schema.md), a failed cell included with its reason.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from learning.dataset.records import CODE_VERSION, SCHEMA, pair_id

MAX_CELLS = 8        # cells per pair: no tool, the single tools, then the smallest tool sets


@dataclass(frozen=True)
class CollectSettings:
    """How each cell is planned (the same for every pair of a run, recorded in each plan)."""

    time_limit: float = 45.0
    seed: int = 0
    max_cells: int = MAX_CELLS
    anytime: bool = True          # search on after the first plan for better ones (plan_tamp)
    travel_costs: bool = True     # moves cost by the base's travel distance in the search

    def to_dict(self) -> dict[str, Any]:
        return {"time_limit": self.time_limit, "seed": self.seed, "max_cells": self.max_cells,
                "anytime": self.anytime, "travel_costs": self.travel_costs}


def cell_name(tools: tuple[str, ...]) -> str:
    return "+".join(tools) if tools else "none"


def failure_kind(reason: str, failures: list[str]) -> str:
    """The cell's failure class from the planner's reason: no_symbolic_plan, time, motion or ik."""
    r = reason.lower()
    if r.startswith("no symbolic plan") or "unreachable" in r:
        return "no_symbolic_plan"
    if "time limit" in r:
        return "time"
    text = " ".join(failures).lower()
    if any(w in text for w in ("path", "collision", "collides", "motion", "invalid")):
        return "motion"
    return "ik"


def collect_pair(domain: str, scene: int, goal_key: str, settings: CollectSettings = CollectSettings(),
                 scene_file: str | None = None, removed: tuple[str, ...] = ()) -> list[dict[str, Any]]:
    """The records of one pair: a plan record per validated plan, a cell record per cell, and the
    closing `pair` record. `removed`: objects taken out of the scene first (tamp.scenes.without_objects;
    a modified scene such as a GenTest case). A crash is recorded as a failed cell, never raised."""
    t0 = time.perf_counter()
    pid = pair_id(domain, scene, goal_key)
    base = {"schema": SCHEMA, "domain": domain, "scene": scene, "code_version": CODE_VERSION}
    try:
        out = _collect(domain, scene, goal_key, settings, scene_file, base, pid, tuple(removed))
    except Exception as e:  # noqa: BLE001 - one pair's crash is a recorded failure; the run goes on
        out = [dict(base, kind="cell", id=f"{pid}/error", goal=goal_key, cell="error", allowed=[],
                    status="failed", failure="error", reason=f"{type(e).__name__}: {e}", tools=[],
                    execution_time=None, plan_id=None, planning_s=0.0)]
    cells = [r for r in out if r["kind"] == "cell"]
    out.append(dict(base, kind="pair", id=pid, goal=goal_key, cells=len(cells),
                    planned=sum(c["status"] == "planned" for c in cells),
                    plans=sum(r["kind"] == "plan" for r in out),
                    wall_s=round(time.perf_counter() - t0, 3), settings=settings.to_dict()))
    return out


def _collect(domain, scene, goal_key, settings, scene_file, base, pid, removed=()) -> list[dict[str, Any]]:
    import logging

    import pydrake.common  # noqa: F401  (its logger hook carries the level to Drake's C++ log)

    logging.getLogger("drake").setLevel(logging.WARNING)
    from drake_scenes.reach import DrakeOracle
    from planners.tamp_search import plan_tamp, scene_digest
    from planners.tool_use import analyse_tools, keepable_tools, tools_in_plan
    from tamp.actions import ActionModel
    from tamp.scenes import initial_state, load_scene, load_scene_file, without_objects

    sc = without_objects(load_scene_file(scene_file) if scene_file else load_scene(domain, scene), removed)
    state = initial_state(sc)
    goal = _goal(domain, goal_key, state)
    oracle = DrakeOracle(sc)
    model = ActionModel(state, oracle, lazy_geometry=True)
    analysis = analyse_tools(model, state, goal)
    # goal objects are never kept out (the box of 'cubes in the box', the tools of 'tools on the worktable')
    present = keepable_tools(sc.catalogue, state.objects, goal)
    digest = scene_digest(sc)
    gdict = {"key": goal.key, "text": goal.text, "constraints": [str(c) for c in goal.constraints]}
    out: list[dict[str, Any]] = []
    for cell in analysis.cells()[:settings.max_cells]:
        name = cell_name(cell)
        exclude = sorted(present - set(cell))
        tc = time.perf_counter()
        res = plan_tamp(sc, goal, seed=settings.seed, time_limit=settings.time_limit, oracle=oracle,
                        exclude=exclude, require=cell, anytime=settings.anytime, travel_costs=settings.travel_costs)
        row = dict(base, kind="cell", id=f"{pid}/{name}", scene_digest=digest, goal=goal_key, cell=name,
                   allowed=list(cell), planning_s=round(time.perf_counter() - tc, 3), reason=res.reason)
        if not res.solved:
            out.append(dict(row, status="failed", failure=failure_kind(res.reason, res.stats.failures),
                            tools=[], execution_time=None, plan_id=None))
            continue
        tools = tools_in_plan(res.plan, goal, sc.catalogue)
        plan_id = f"{pid}/{name}/s{settings.seed}"
        unused = [t for t in cell if t not in tools]
        out.append(dict(base, kind="plan", id=plan_id, scene_file=str(sc.path), scene_digest=digest,
                        removed=list(removed), source="table" if not unused else "diverse", origin=None, goal=gdict,
                        allowed=list(cell), tools=tools,
                        plan=[[s.action, *s.args] for s in res.plan.steps],
                        execution_time=round(res.refined.duration, 3), seed=settings.seed,
                        settings=settings.to_dict(), stats=res.stats.to_dict()))
        if unused:
            out.append(dict(row, status="failed", failure="unused", tools=tools,
                            reason=f"the plan found with {', '.join(cell)} allowed does not use "
                                   f"{', '.join(unused)}", execution_time=round(res.refined.duration, 3),
                            plan_id=plan_id))
        else:
            out.append(dict(row, status="planned", failure=None, tools=tools,
                            execution_time=round(res.refined.duration, 3), plan_id=plan_id))
    return out


def _goal(domain: str, goal: str, state):
    """A canonical goal id, or else a goal text (for a scene of one's own)."""
    from tamp.goal_parser import goal_from_key, parse_goal
    from tamp.goals import canonical_goals

    return goal_from_key(domain, goal, state) if goal in canonical_goals(domain) else parse_goal(goal, state)


__all__ = ["CollectSettings", "MAX_CELLS", "collect_pair", "cell_name", "failure_kind"]
