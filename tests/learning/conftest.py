"""Shared inputs of the learning tests: a tiny hand-made data set of schema-1 records (no planner)."""

from __future__ import annotations

import pytest

from learning.dataset.records import SCHEMA, write_manifest

GOALS = {
    "milk_in_fridge": ("Put the milk carton inside the fridge", ["in(milk, fridge)", "not open(fridge)"]),
    "clean_dirt": ("Clean the dirt off the floor", ["not dirty(dirt)"]),
}
# (scene, goal) -> [(tools, execution time)]: the fastest first; home/3 has no stool
TABLE = {
    (1, "milk_in_fridge"): [(["stool"], 40.0), (["chair"], 48.0)],
    (2, "milk_in_fridge"): [(["stool"], 38.0), (["chair"], 60.0)],
    (3, "milk_in_fridge"): [(["chair"], 45.0)],
    (1, "clean_dirt"): [(["mop"], 20.0), (["sponge"], 24.0)],
    (2, "clean_dirt"): [(["mop"], 22.0), ([], 40.0)],
    (3, "clean_dirt"): [(["mop"], 21.0)],
}


def plan_record(scene: int, goal: str, tools: list[str], t: float, removed=(), source="table") -> dict:
    text, cons = GOALS[goal]
    cell = "+".join(tools) or "none"
    rid = f"home/{scene}/{goal}/{cell}/s0" + (f"/r{'+'.join(removed)}" if removed else "")
    return {"schema": SCHEMA, "kind": "plan", "id": rid, "domain": "home", "scene": scene,
            "scene_file": f"tamp/data/home/scenes/scene_{scene:02d}.yaml", "scene_digest": "",
            "removed": list(removed), "source": source, "origin": None,
            "goal": {"key": goal, "text": text, "constraints": cons}, "allowed": tools, "tools": tools,
            "plan": [], "execution_time": t, "seed": 0, "settings": {}, "stats": {}, "code_version": "test"}


def cell_record(scene: int, goal: str, tools: list[str], t: float) -> dict:
    cell = "+".join(tools) or "none"
    return {"schema": SCHEMA, "kind": "cell", "id": f"home/{scene}/{goal}/{cell}", "domain": "home",
            "scene": scene, "scene_digest": "", "goal": goal, "cell": cell, "allowed": tools,
            "status": "planned", "failure": None, "reason": "solved", "tools": tools, "execution_time": t,
            "plan_id": f"home/{scene}/{goal}/{cell}/s0", "planning_s": 0.0, "code_version": "test"}


def tiny_records() -> tuple[list[dict], list[dict]]:
    plans, cells = [], []
    for (scene, goal), rows in TABLE.items():
        for tools, t in rows:
            plans.append(plan_record(scene, goal, tools, t))
            cells.append(cell_record(scene, goal, tools, t))
    # one removal copy: the fastest milk plan of scene 1 without the book and the glue
    plans.append(plan_record(1, "milk_in_fridge", ["stool"], 40.0, removed=("book", "glue"), source="removal"))
    return plans, cells


@pytest.fixture
def tiny_data(tmp_path):
    """A journal-only home data set (the collector's unfinished state) under tmp_path/plans/home."""
    import json

    folder = tmp_path / "plans" / "home"
    write_manifest(folder, "home", complete=False)
    plans, cells = tiny_records()
    with open(folder / "journal.jsonl", "w") as f:
        for r in plans + cells:
            f.write(json.dumps(r) + "\n")
        for (scene, goal) in TABLE:
            f.write(json.dumps({"schema": SCHEMA, "kind": "pair", "id": f"home/{scene}/{goal}"}) + "\n")
    return tmp_path / "plans"
