"""RRTConnect extension range on the motion queries that real plans ask: each range on the same queries.

    .venv/bin/python bench/rrt_range.py [--pairs home:1:cubes_in_box,home:3:fruits_in_cupboard]
        [--arm 0.2,0.5,6.2] [--base 0.5,1.0,2.0] [--seeds 2] [--time-limit 600]

Plans each pair with plan_tamp. Every arm and base RRTConnect query it asks is answered with
the range in force (so the plan is the usual one) and then asked again, on the same world
state, validity callable and time cap, once per listed range and seed offset. Prints per space
and range: queries solved and total wall time. A range of 0 stands for OMPL's own default
(0.2 x the space's extent: about 6.2 rad on the arm's +-2 pi box).
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

DEFAULT_PAIRS = ("home:1:cubes_in_box,home:3:fruits_in_cupboard,home:2:milk_in_fridge,"
                 "home:7:clean_dirt,factory:2:fix_board")


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise SystemExit(f"ranges must be comma-separated numbers (0 = OMPL's default), got {text!r}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", default=DEFAULT_PAIRS, help="domain:scene:goal_id, comma-separated")
    ap.add_argument("--arm", default="0,0.2,0.5,1.0", help="arm ranges (rad) to compare")
    ap.add_argument("--base", default="0.5,1.0,2.0", help="base ranges (m) to compare")
    ap.add_argument("--seeds", type=int, default=2, help="seed offsets per range")
    ap.add_argument("--time-limit", type=float, default=600.0,
                    help="plan_tamp's limit (large: the extra queries take time)")
    a = ap.parse_args()
    ranges = {"RealVector": _floats(a.arm), "SE2": _floats(a.base)}

    import pydrake.common  # noqa: F401
    logging.getLogger("drake").setLevel(logging.WARNING)
    import planners.motion as motion
    from planners.paths import EdgeChecker
    from planners.tamp_search import plan_tamp
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    solved: dict[tuple, int] = defaultdict(int)
    wall: dict[tuple, float] = defaultdict(float)
    asked: dict[str, int] = defaultdict(int)
    original = motion._rrt_connect

    def compare(sp, checker, start, goal, seed, time_limit, extend):
        result = original(sp, checker, start, goal, seed, time_limit, extend)
        space = next((k for k in ranges if type(sp.space).__name__.startswith(k)), None)
        if space is not None:
            asked[space] += 1
            for r in ranges[space]:
                for k in range(a.seeds):
                    ec = EdgeChecker(checker.is_valid, checker.resolution)
                    t = time.perf_counter()
                    ok = original(sp, ec, start, goal, seed + k, time_limit, r or None) is not None
                    wall[space, r] += time.perf_counter() - t
                    solved[space, r] += ok
        return result

    motion._rrt_connect = compare
    for spec in a.pairs.split(","):
        try:
            d, n, g = spec.split(":")
            sc = load_scene(d, int(n))
            goal = goal_from_key(d, g, initial_state(sc))
        except ValueError:
            raise SystemExit(f"a pair is domain:scene:goal_id, got {spec!r}")
        t = time.perf_counter()
        res = plan_tamp(sc, goal, seed=0, time_limit=a.time_limit)
        print(f"{spec}: {'planned' if res.solved else 'no plan'} in {time.perf_counter() - t:.1f} s "
              f"(comparisons included); queries so far: {dict(asked)}", flush=True)
    print(f"\n{'space':<10} {'range':>6} {'solved':>12} {'wall s':>8}  (each query x {a.seeds} seeds)")
    for space, rs in ranges.items():
        for r in rs:
            print(f"{space:<10} {('ompl' if r == 0 else f'{r:g}'):>6} "
                  f"{solved[space, r]:>5}/{asked[space] * a.seeds:<6} {wall[space, r]:>8.1f}")


if __name__ == "__main__":
    main()
