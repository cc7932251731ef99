"""How well the task search's travel costs (planners/move_costs.py) predict real drives.

Plans the given (domain/scene/goal) pairs, and for every move step of each validated plan takes
its executed duration (the sum of its motion segments) beside the straight distance between the
two places as `TravelCosts` sees them. Prints a least-squares fit `duration = a + b * distance`
against the constants in use (a = FIXED_S, b = DETOUR / BASE_SPEED) and the median relative error
of both.

    PYTHONPATH=$PWD python bench/move_cost_fit.py home/1/milk_in_fridge home/2/clean_dirt factory/1/generator_on
"""

from __future__ import annotations

import argparse
import math
import statistics

from planners.move_costs import BASE_SPEED, DETOUR, FIXED_S, TravelCosts


def drives(spec: str, time_limit: float = 60.0) -> list[tuple[float, float]]:
    """(straight distance m, executed seconds) of every move of the plan of one pair."""
    from planners.tamp_search import plan_tamp
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    domain, scene, goal = spec.split("/")
    sc = load_scene(domain, int(scene))
    st = initial_state(sc)
    res = plan_tamp(sc, goal_from_key(domain, goal, st), seed=0, time_limit=time_limit)
    if not res.solved:
        return []
    costs = TravelCosts.of(st, sc.robot_start)
    here, out = "start", []
    for rs in res.refined.steps:
        s = rs.step
        if s.verb == "move to" and s.args:
            a, b = costs.positions.get(here), costs.positions.get(s.args[0])
            if a is not None and b is not None:
                out.append((math.hypot(a[0] - b[0], a[1] - b[1]), rs.duration))
            here = s.args[0]
    return out


def fit(rows: list[tuple[float, float]]) -> tuple[float, float]:
    """Least-squares a, b of seconds = a + b * metres."""
    n = len(rows)
    mx = sum(d for d, _ in rows) / n
    my = sum(t for _, t in rows) / n
    var = sum((d - mx) ** 2 for d, _ in rows)
    b = sum((d - mx) * (t - my) for d, t in rows) / var if var > 0 else 0.0
    return my - b * mx, b


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pairs", nargs="+", help="domain/scene/goal_id")
    ap.add_argument("--time-limit", type=float, default=60.0)
    a = ap.parse_args(argv)
    rows = [r for p in a.pairs for r in drives(p, a.time_limit)]
    if len(rows) < 2:
        print(f"{len(rows)} drives: too few to fit")
        return {"drives": len(rows)}
    fa, fb = fit(rows)
    used_b = DETOUR / BASE_SPEED

    def err(a0: float, b0: float) -> float:
        return statistics.median(abs(a0 + b0 * d - t) / t for d, t in rows if t > 0)

    res = {"drives": len(rows), "fit_fixed_s": fa, "fit_s_per_m": fb, "used_fixed_s": FIXED_S, "used_s_per_m": used_b,
           "fit_median_rel_error": err(fa, fb), "used_median_rel_error": err(FIXED_S, used_b)}
    print(f"{len(rows)} drives: fit {fa:.2f} s + {fb:.2f} s/m (median error {100 * res['fit_median_rel_error']:.0f} %); "
          f"in use {FIXED_S:.2f} s + {used_b:.2f} s/m (median error {100 * res['used_median_rel_error']:.0f} %)")
    return res


if __name__ == "__main__":
    main()
