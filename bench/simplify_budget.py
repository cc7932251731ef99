"""Final simplification budget: planning seconds spent against execution seconds saved.

Usage: .venv/bin/python bench/simplify_budget.py [--pairs home:2:milk_in_fridge,...] [--budgets 120:30,40:10]

Per pair: plan with `plan_tamp(final_simplify=False)` (the plan as shortened in search), then in
the same process run `simplify_refined` on that same plan once per budget (shortcut tries per
segment : patience) and print its wall time, the execution seconds it saved, and whether the
result validates. The totals line compares the budgets over all pairs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

DEFAULT_PAIRS = ("factory:4:clean_water,home:9:clean_dirt,home:5:weight_on_paper,factory:3:clean_oil,"
                 "home:2:milk_in_fridge,home:1:fruits_in_cupboard")


def main(argv: list[str] | None = None) -> int:
    import logging

    import pydrake.common  # noqa: F401  (its logger hook carries the level to Drake's C++ log)

    logging.getLogger("drake").setLevel(logging.WARNING)
    from planners.simplify_plan import simplify_refined
    from planners.tamp_search import plan_tamp
    from planners.validate import symbolic_states, validate_plan
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", default=DEFAULT_PAIRS, help="domain:scene:goal_id, comma separated")
    ap.add_argument("--budgets", default="120:30,60:20,40:10,20:10", help="iterations:patience, comma separated")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=60.0)
    a = ap.parse_args(argv)
    try:
        budgets = [tuple(int(v) for v in b.split(":")) for b in a.budgets.split(",")]
        pairs = [(d, int(n), g) for d, n, g in (p.split(":") for p in a.pairs.split(","))]
    except ValueError:
        ap.error("--budgets wants iterations:patience pairs and --pairs domain:scene:goal_id triples, e.g. "
                 "--budgets 120:30,40:10 --pairs home:2:milk_in_fridge")
    totals = {b: [0.0, 0.0] for b in budgets}
    for d, n, g in pairs:
        sc = load_scene(d, n)
        goal = goal_from_key(d, g, initial_state(sc))
        res = plan_tamp(sc, goal, seed=a.seed, time_limit=a.time_limit, final_simplify=False)
        if not res.solved:
            print(f"{d}/{n} {g}: not planned ({res.reason})", flush=True)
            continue
        ref = res.refined
        syms = symbolic_states(sc, ref.plan)[1:]
        line = f"{d}/{n} {g} ({len(ref.steps)} steps, {ref.duration:.1f} s execution):"
        for it, pat in budgets:
            t = time.perf_counter()
            fin, _ = simplify_refined(sc, ref, a.seed, iterations=it, patience=pat)
            dt = time.perf_counter() - t
            ok = validate_plan(sc, fin, goal, syms).ok
            totals[(it, pat)][0] += dt
            totals[(it, pat)][1] += ref.duration - fin.duration
            line += f"  {it}:{pat} {dt:.2f} s, saves {ref.duration - fin.duration:.1f} s{'' if ok else ' INVALID'}"
        print(line, flush=True)
    print("totals: " + ", ".join(f"{it}:{pat} spends {s:.2f} s, saves {v:.1f} s"
                                 for (it, pat), (s, v) in totals.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
