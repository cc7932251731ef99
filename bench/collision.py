"""Collision-check throughput, measured in one run and reported as ratios.

For each scene given (default home/1 and factory/1), on random whole-body
configurations and on random base poses with the arm tucked:
  fast   FastChecker.free (inflated HasCollisions, self-collision memoised by arm q)
  sgcc   SceneGraphCollisionChecker.CheckConfigCollisionFree on the real geometry
  floor  SetPositions + geometry pose update on the fast world, no query
Also: build time of every scene's world. Targets: fast >= 10x sgcc, fast >= 0.08 floor,
build <= 1 s. Usage: python bench/collision.py [--n 3000] [--seed 0] [home/1 factory/3 ...]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from drake_scenes.collision import FastChecker, ValidationChecker
from drake_scenes.world import build_world, start_q9
from tamp.scenes import list_scenes, load_scene


def configs(scene, n: int, tucked: bool, rng: np.random.Generator) -> list[np.ndarray]:
    room = scene.catalogue.room["size"]
    out = []
    for _ in range(n):
        base = [rng.uniform(0.0, room[0]), rng.uniform(0.0, room[1]), rng.uniform(-np.pi, np.pi)]
        arm = start_q9(scene)[3:] if tucked else rng.uniform(-np.pi, np.pi, 6)
        out.append(np.concatenate([base, arm]))
    return out


def rate(fn, qs) -> float:
    t = time.perf_counter()
    for q in qs:
        fn(q)
    return len(qs) / (time.perf_counter() - t)


def bench_scene(scene, n: int, seed: int) -> None:
    fc, vc = FastChecker(scene), ValidationChecker(scene)
    w = fc.world
    port = w.scene_graph.get_query_output_port()
    sgc = w.scene_graph.GetMyContextFromRoot(fc.context)
    frame = port.Eval(sgc).inspector().GetFrameId(w.robot_geometry_ids[0])

    def floor(q):
        w.set_robot(q, 0.0, fc.context)
        port.Eval(sgc).GetPoseInWorld(frame)   # forces the full geometry pose update

    rng = np.random.default_rng(seed)
    for tucked in (False, True):
        qs = configs(scene, n, tucked, rng)
        best = {"fast": 0.0, "sgcc": 0.0, "floor": 0.0}
        for _ in range(3):  # interleaved repeats, best of three (the machine is shared)
            fc.forget_self_free()   # each repeat from a cold start, as a planning query begins
            best["fast"] = max(best["fast"], rate(fc.free, qs))
            best["sgcc"] = max(best["sgcc"], rate(vc.free, qs[: max(200, n // 5)]))
            best["floor"] = max(best["floor"], rate(floor, qs))
        agree = np.mean([fc.free(q) == vc.free(q) for q in qs[:500]])
        free = np.mean([fc.free(q) for q in qs])
        label = "arm tucked   " if tucked else "random 9-DOF "
        print(f"  {label} fast {best['fast']:8.0f}/s  sgcc {best['sgcc']:7.0f}/s  floor {best['floor']:8.0f}/s"
              f"  fast/sgcc {best['fast'] / best['sgcc']:5.1f}x  fast/floor {best['fast'] / best['floor']:.2f}"
              f"  (free {free:.0%}, fast==sgcc on {agree:.1%})")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="*", default=["home/1", "factory/1"])
    ap.add_argument("--n", type=int, default=3000, help="configurations per measurement")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    builds = []
    for d in ("home", "factory"):
        for k in list_scenes(d):
            s = load_scene(d, k)
            t = time.perf_counter()
            build_world(s)
            builds.append((time.perf_counter() - t, f"{d}/{k}"))
    print(f"world build: {len(builds)} scenes, median {np.median([b for b, _ in builds]):.3f} s, "
          f"max {max(builds)[0]:.3f} s ({max(builds)[1]})")
    for name in a.scenes:
        d, k = name.split("/")
        print(f"{name}:")
        bench_scene(load_scene(d, int(k)), a.n, a.seed)


if __name__ == "__main__":
    main()
