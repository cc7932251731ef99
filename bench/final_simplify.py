"""Final simplification of accepted plans: re-planning every motion vs. shortcutting the paths in place.

Usage: .venv/bin/python bench/final_simplify.py [--pairs home:1:light_off,home:1:cubes_in_box,...] [--seed 0]

Per pair: plan with `plan_tamp(final_simplify=False)` (the plan as refined in search), then in
the same process (a) refine the same symbolic plan again with full simplification (the old
final stage: every motion planned again) and (b) `simplify_refined` (the paths shortcut in
place). Prints the wall time of each, the execution time of the plan before / after, and
whether each result passes the validator.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

DEFAULT_PAIRS = ("home:1:light_off,home:1:clean_dirt,home:1:cubes_in_box,home:1:fruits_in_cupboard,"
                 "factory:1:clean_water,factory:1:generator_on")


def main(argv: list[str] | None = None) -> int:
    from planners.motion_plan import RefinedPlan
    from planners.refine import RefinementCache, refine_plan
    from planners.simplify_plan import simplify_refined
    from planners.tamp_search import plan_tamp
    from planners.validate import symbolic_states, validate_plan
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", default=DEFAULT_PAIRS, help="domain:scene:goal_id, comma separated")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=60.0)
    args = ap.parse_args(argv)
    print(f"{'pair':<34} {'as refined s':>12} {'replan: wall s':>14} {'exec s':>7} {'ok':>3} "
          f"{'in place: wall s':>16} {'exec s':>7} {'ok':>3}  ratio wall")
    ratios = []
    for item in args.pairs.split(","):
        domain, number, gid = item.split(":")
        scene = load_scene(domain, int(number))
        goal = goal_from_key(domain, gid, initial_state(scene))
        cache = RefinementCache()
        res = plan_tamp(scene, goal, seed=args.seed, time_limit=args.time_limit, final_simplify=False, cache=cache)
        if res.refined is None:
            print(f"{item:<34} not planned: {res.reason}")
            continue
        ref = res.refined
        syms = symbolic_states(scene, ref.plan)[1:]
        t = time.perf_counter()
        old = refine_plan(scene, ref.plan, goal, seed=args.seed, time_limit=args.time_limit, cache=cache,
                          simplify=True, validate=False)
        old_s = time.perf_counter() - t
        old_ok = isinstance(old, RefinedPlan) and validate_plan(scene, old, goal, syms).ok
        old_d = old.duration if isinstance(old, RefinedPlan) else float("nan")
        t = time.perf_counter()
        new, _ = simplify_refined(scene, ref, args.seed)
        new_s = time.perf_counter() - t
        new_ok = validate_plan(scene, new, goal, syms).ok
        ratios.append(old_s / max(new_s, 1e-9))
        print(f"{item:<34} {ref.duration:>12.2f} {old_s:>14.2f} {old_d:>7.2f} {'yes' if old_ok else 'NO':>3} "
              f"{new_s:>16.2f} {new.duration:>7.2f} {'yes' if new_ok else 'NO':>3}  {ratios[-1]:.1f}x")
    if ratios:
        ratios.sort()
        print(f"median wall-time ratio (re-plan / in place): {ratios[len(ratios) // 2]:.1f}x over {len(ratios)} pairs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
