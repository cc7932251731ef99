"""TEST FIXTURES, not training data: schema-1 record files made from symbolic plans (no Drake).

`symbolic_dataset` plans (scene, goal) pairs with `planners.task_search.plan_symbolic` on the shipped
scenes (the metric stand-in's facts), takes each plan's nominal cost as its execution time, and replans
with each used tool taken out to get alternatives, as the collector's tool table does with Drake. The
files follow docs/dataset_schema.md so that the tests and the speed benchmark exercise the same reader
and trainer that the real data set (`tamp collect`) will feed.
"""

from __future__ import annotations

import gzip
import json
import os
import random
from pathlib import Path

from learning.dataset.records import FORMAT, SCHEMA


def symbolic_dataset(domain: str, scenes: list[int], goals: list[str] | None = None, alternatives: int = 1,
                     removals: int = 1, seed: int = 0, node_budget: int = 20_000, time_budget: float = 10.0):
    """(plans, cells) records for `scenes` x `goals` (all canonical goals by default)."""
    from planners.task_search import plan_symbolic
    from planners.tool_use import tools_in_plan
    from tamp.goal_parser import goal_from_key
    from tamp.goals import canonical_goals
    from tamp.scenes import initial_state, load_scene, without_objects

    rng = random.Random(seed)
    keys = goals or list(canonical_goals(domain))
    plans, cells = [], []
    for sn in scenes:
        sc = load_scene(domain, sn)
        for key in keys:
            tried: list[tuple[list[str], object]] = []
            removed: list[str] = []
            for attempt in range(1 + alternatives):
                try:
                    st = initial_state(without_objects(sc, removed))
                    goal = goal_from_key(domain, key, st)
                except Exception:  # noqa: BLE001 - a tool that carries something cannot be taken out
                    break
                res = plan_symbolic(st, goal, node_budget=node_budget, time_budget=time_budget)
                if not res.solved:
                    break
                tools = sorted(tools_in_plan(res.plan, goal, st.catalogue))
                tried.append((tools, res.plan))
                rid = f"{domain}/{sn}/{key}/{'+'.join(tools) or 'none'}/s{attempt}"
                allowed = [t for t in st.catalogue.tools if t in st.poses and t not in removed]
                rec = {"schema": SCHEMA, "kind": "plan", "id": rid, "domain": domain, "scene": sn,
                       "scene_file": sc.path, "scene_digest": "", "removed": [],
                       "source": "table" if attempt == 0 else "diverse", "origin": None,
                       "goal": {"key": key, "text": goal.text, "constraints": [str(c) for c in goal.constraints]},
                       "allowed": allowed, "tools": tools,
                       "plan": [[s.action, *s.args] for s in res.plan.steps],
                       "execution_time": float(res.plan.cost), "seed": seed, "settings": {"symbolic": True},
                       "stats": {}, "code_version": "fixture-symbolic"}
                plans.append(rec)
                cells.append({"schema": SCHEMA, "kind": "cell", "id": rid.rsplit("/", 1)[0], "domain": domain,
                              "scene": sn, "scene_digest": "", "goal": key, "cell": "+".join(tools) or "none",
                              "allowed": allowed, "status": "planned", "failure": None, "reason": "solved",
                              "tools": tools, "execution_time": float(res.plan.cost), "plan_id": rid,
                              "planning_s": 0.0, "code_version": "fixture-symbolic"})
                for _ in range(removals if attempt == 0 else 0):
                    # object-removal augmentation: untouched movable objects that carry nothing
                    touched = {a for s in res.plan.steps for a in s.args} | set(goal.objects)
                    free = sorted(n for n in st.poses if not st.catalogue[n].fixed and n not in touched
                                  and not st.supported_by(n))
                    if not free:
                        break
                    gone = sorted(rng.sample(free, min(2, len(free))))
                    plans.append(dict(rec, id=f"{rid}/r{'+'.join(gone)}", removed=gone, source="removal", origin=rid))
                if not tools:
                    break
                removed = sorted(set(removed) | set(tools))
    return plans, cells


def write_dataset(folder: str | Path, domain: str, plans: list[dict], cells: list[dict]) -> Path:
    """Write `plans` and `cells` as data/plans/<domain>/ files of schema 1."""
    out = Path(folder) / domain
    out.mkdir(parents=True, exist_ok=True)
    for name, rows in (("plans.jsonl.gz", plans), ("table.jsonl.gz", cells)):
        tmp = out / (name + ".tmp")
        with gzip.GzipFile(tmp, "wb", mtime=0) as f:   # mtime 0: the same records, the same bytes
            for r in rows:
                f.write((json.dumps(r, sort_keys=True) + "\n").encode())
        os.replace(tmp, out / name)
    (out / "manifest.json").write_text(json.dumps({
        "format": FORMAT, "schema": SCHEMA, "domain": domain, "code_version": "fixture-symbolic", "seed": 0,
        "complete": True, "counts": {"plans": len(plans), "cells": len(cells)}}, indent=1))
    return out


__all__ = ["symbolic_dataset", "write_dataset"]
