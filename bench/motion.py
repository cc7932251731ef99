"""Median planning times of the motion layer on the exact 2-D test worlds (no Drake).

Usage: .venv/bin/python bench/motion.py [--runs N]
Prints, per problem, the median / max wall time, validity checks and path duration over
N seeds, and whether every path passed the dense (1 cm) re-check on the real geometry
(planning uses a 2 cm inflated footprint, as the Drake layer will).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from planners.motion import BaseRoadmap, PlanStats, plan_arm, plan_base, plan_whole_body
from planners.paths import validate_path
from planners.worlds2d import arm_world, doorway_world, whole_body_world

BASE_SPEED, YAW_RATE, JOINT_SPEED = 1.0, 2.0, math.pi  # drake_scenes.robot_model's limits


def _row(name: str, runs: list[tuple[PlanStats, object]], real) -> None:
    times = [s.time_s * 1e3 for s, _ in runs]
    checks = [s.checks for s, _ in runs]
    ok = [p for s, p in runs if p is not None]
    valid = sum(validate_path(p, real.is_valid, resolution=0.01) is None for p in ok)
    durs = [p.duration(BASE_SPEED, YAW_RATE, JOINT_SPEED) for p in ok]
    methods = sorted({s.method for s, _ in runs if s.method})
    print(f"{name:<34} {len(ok):>3}/{len(runs):<3} {statistics.median(times):>9.1f} {max(times):>9.1f} "
          f"{int(statistics.median(checks)):>8} {valid:>5}/{len(ok):<3} "
          f"{(statistics.median(durs) if durs else float('nan')):>7.2f}  {','.join(methods)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=15, help="seeds per problem")
    args = ap.parse_args()
    door = doorway_world()
    pad = door.inflated(0.02)
    arm = arm_world()
    arm_pad = arm.inflated(0.02)
    wb = whole_body_world()
    wb_pad = wb.inflated(0.02)
    s, g = [2.0, 1.0, math.pi / 2], [8.0, 5.0, math.pi / 2]
    qa0, qa1 = [-1.0, -1.0, 1.0, 0.0, 0.0, 0.0], [1.0, -1.0, 1.0, 0.0, 0.0, 0.0]
    q0 = np.array([2.0, 1.0, math.pi / 2, 0.0, -1.0, 1.0, 0.0, 0.0, 0.0])
    q1 = np.array([8.0, 5.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, 0.0])

    def runs(fn) -> list[tuple[PlanStats, object]]:
        out = []
        for seed in range(args.runs):
            st = PlanStats("")
            out.append((st, fn(seed, st)))
        return out

    print(f"{'problem':<34} {'ok':>7} {'median ms':>9} {'max ms':>9} {'checks':>8} {'valid@1cm':>9} {'dur s':>7}  method")
    _row("base: doorway (RRTConnect)", runs(lambda k, st: plan_base(s, g, pad.is_valid, pad.bounds, seed=k, stats=st)), door)
    _row("base: doorway, simplified", runs(lambda k, st: plan_base(
        s, g, pad.is_valid, pad.bounds, seed=k, simplify_path=True, stats=st)), door)
    t0 = time.perf_counter()
    roadmaps = [BaseRoadmap(pad.is_valid, pad.bounds, seed=k) for k in range(min(args.runs, 5))]
    grow_ms = (time.perf_counter() - t0) / len(roadmaps) * 1e3
    print(f"{'base: lazy PRM grow (300 nodes)':<34} {'':>7} {grow_ms:>9.1f}  (mean of {len(roadmaps)}, "
          f"{int(statistics.mean(r.grow_checks for r in roadmaps))} checks)")
    queries = [(s, g), ([8.5, 1.0, 0.0], [1.0, 5.0, math.pi]), ([1.0, 3.0, 0.0], [9.0, 3.0, 0.0])]
    _row("base: doorway, roadmap query", runs(lambda k, st: roadmaps[k % len(roadmaps)].query(
        *queries[k % len(queries)], stats=st)), door)
    _row("arm: joint-space slab", runs(lambda k, st: plan_arm([0.0, 0.0, 0.0], qa0, qa1, arm_pad.is_valid, seed=k, stats=st)), arm)
    _row("whole body: tuck through doorway", runs(lambda k, st: plan_whole_body(
        q0, q1, wb_pad.is_valid, wb.bounds, seed=k, time_limit=20.0, stats=st)), wb)
    closed = doorway_world(closed=True)
    _row("base: closed wall (impossible, 1 s)", runs(lambda k, st: plan_base(
        s, g, closed.is_valid, closed.bounds, seed=k, time_limit=1.0, stats=st))[:3], closed)


if __name__ == "__main__":
    main()
