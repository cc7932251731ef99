"""Plan-collection throughput: validated plans per hour with 1 and 2 workers, in one run, and the
time of a whole collection per domain from its data folder.

The same pairs are collected twice into temporary folders, serially and on a 2-worker dask
LocalCluster, with the same settings; the script prints plans/hour for each, the ratio, and
whether the two runs gave the same records. With --data it also reads finished collections
(data/plans/<domain>) and prints their pairs, plans, summed pair wall time and, from the pairs'
wall times, the time the collection took with its workers.

    PYTHONPATH=$PWD python bench/collect_throughput.py --domain home --scenes 1,2 --goals light_off,clean_dirt
    PYTHONPATH=$PWD python bench/collect_throughput.py --data data/plans

Run it on an otherwise idle machine: two workers on two cores share them with anything else.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from learning.dataset import records
from learning.dataset.collect import jobs_for, run
from learning.dataset.table import CollectSettings


def _key(ds: records.DataSet) -> list:
    """What two runs with the same seeds must agree on (times of motions, not of planning)."""
    return sorted((c["id"], c["status"], tuple(c["tools"]), c["execution_time"]) for c in ds.cells)


def measure(domain: str, scenes: list[int] | None, goals: list[str] | None, settings: CollectSettings,
            workers: tuple[int, ...] = (1, 2)) -> dict:
    """Collect the same pairs once per worker count; plans per hour of each and their ratio."""
    jobs = jobs_for(domain, scenes, goals)
    out: dict = {"pairs": len(jobs), "runs": {}}
    keys = []
    for n in workers:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            ds = run(Path(tmp) / domain, jobs, settings, workers=n)
            wall = time.perf_counter() - t0
        table = sum(p["source"] in ("table", "diverse") for p in ds.plans)
        out["runs"][n] = {"wall_s": round(wall, 2), "plans": table, "plans_per_hour": round(table / wall * 3600, 1)}
        keys.append(_key(ds))
    if len(workers) >= 2:
        a, b = (out["runs"][workers[0]]["plans_per_hour"], out["runs"][workers[-1]]["plans_per_hour"])
        out["ratio"] = round(b / a, 3) if a else None
        out["same_records"] = all(k == keys[0] for k in keys)
    return out


def collection_time(folder: Path) -> list[dict]:
    """Per finished data folder: pairs, table plans, summed pair wall time, and the time it took."""
    from learning.dataset.summary import domain_folders

    rows = []
    for f in domain_folders(folder):
        ds = records.load(f)
        work = sum(p["wall_s"] for p in ds.pairs)
        table = sum(p["source"] in ("table", "diverse") for p in ds.plans)
        m = records.read_manifest(f) or {}
        rows.append({"domain": ds.domain, "pairs": len(ds.pairs), "table_plans": table,
                     "datapoints": len(ds.plans), "pair_wall_s": round(work, 1),
                     "workers": m.get("workers"), "elapsed_s": m.get("elapsed_s")})
    return rows


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", default="home")
    ap.add_argument("--scenes", default="1,2", help="scene numbers, e.g. 1,2")
    ap.add_argument("--goals", default="light_off,clean_dirt,weight_on_paper,milk_in_fridge")
    ap.add_argument("--time-limit", type=float, default=45.0)
    ap.add_argument("--first-plan", action="store_true", help="plan cells without the anytime search")
    ap.add_argument("--workers", default="1,2", help="worker counts to compare, e.g. 1,2")
    ap.add_argument("--data", type=Path, default=None, help="also report finished collections in this folder")
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    settings = CollectSettings(time_limit=a.time_limit, anytime=not a.first_plan)
    res = measure(a.domain, [int(s) for s in a.scenes.split(",")], a.goals.split(","), settings,
                  tuple(int(w) for w in a.workers.split(",")))
    for n, r in res["runs"].items():
        print(f"{a.domain}, {res['pairs']} pairs, {n} worker(s): {r['plans']} validated plans in {r['wall_s']:.1f} s "
              f"= {r['plans_per_hour']:.0f} plans/hour")
    if "ratio" in res:
        print(f"scaling: {res['ratio']:.2f}x plans/hour from {a.workers.split(',')[0]} to {a.workers.split(',')[-1]} "
              f"workers; the runs gave {'the same' if res['same_records'] else 'DIFFERENT'} records")
    if a.data is not None:
        res["collections"] = collection_time(a.data)
        for c in res["collections"]:
            took = f", took {c['elapsed_s'] / 3600:.2f} h with {c['workers']} workers" if c.get("elapsed_s") else ""
            print(f"{c['domain']}: {c['pairs']} pairs, {c['table_plans']} table plans, {c['datapoints']} datapoints; "
                  f"pairs' wall time {c['pair_wall_s'] / 3600:.2f} h summed{took}")
    if a.json:
        a.json.write_text(json.dumps(res, indent=1))
    return res


if __name__ == "__main__":
    main()
