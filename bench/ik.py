"""IK benchmark: success rate and median time of grasp and place poses over every object of every scene.

A target counts as reachable when either the fast settings (the oracle's defaults) or a
thorough run (more base poses, more iterations) solves it; the success rate is the fast
settings' share of those. Times are whole-body solves (base ring + fixed-base IK).

    .venv/bin/python bench/ik.py [--domain home] [--scenes 1,2] [--thorough-bases 24]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

from drake_scenes import grasps as gr
from drake_scenes.ik import ArmIK
from drake_scenes.reach import DrakeOracle
from tamp.catalogue import DOMAINS
from tamp.scenes import initial_state, list_scenes, load_scene


def _targets(kind: str, obj, pose):
    return gr.grasp_targets(obj, pose) if kind == "grasp" else gr.place_targets(obj, pose)


def run(domains, scenes_arg, thorough_bases: int) -> int:
    rows = {"grasp": [], "place": []}  # (fast_ok, thorough_ok, seconds)
    for domain in domains:
        for n in (scenes_arg or list_scenes(domain)):
            scene = load_scene(domain, n)
            state = initial_state(scene)
            oracle = DrakeOracle(scene, cache=False)
            world, ik = oracle._ik(state)
            thorough = ArmIK(world.diagram, world.plant, world.scene_graph, world.robot, max_iterations=200)
            lvl = oracle.level(state, "floor")
            allowed = oracle._allowed(lvl)
            for name in scene.objects:
                obj = scene.catalogue[name]
                if not obj.has("movable") or obj.fixed:
                    continue
                ignore = oracle._ids(world, (name,) + tuple(state.carried_with(name)))
                for kind in rows:
                    targets = _targets(kind, obj, state.poses[name])
                    t0 = time.perf_counter()
                    sol = ik.reach(targets, lvl.z, seed=0, ignore=ignore, allowed=allowed, max_bases=oracle.max_bases)
                    dt = time.perf_counter() - t0
                    ok_thorough = sol is not None or thorough.reach(
                        targets, lvl.z, seed=1, ignore=ignore, allowed=allowed, max_bases=thorough_bases) is not None
                    rows[kind].append((sol is not None, ok_thorough, dt))
            done = {k: len(v) for k, v in rows.items()}
            print(f"{scene.name}: {done['grasp']} objects so far", file=sys.stderr, flush=True)
    print(f"{'kind':6} {'targets':>7} {'reachable':>9} {'found':>6} {'success':>8} {'median ms':>10} {'median ms (found)':>18}")
    for kind, r in rows.items():
        reach = [x for x in r if x[1]]
        found = [x for x in r if x[0]]
        rate = len(found) / len(reach) if reach else float("nan")
        med = statistics.median(x[2] for x in r) * 1e3 if r else float("nan")
        med_ok = statistics.median(x[2] for x in found) * 1e3 if found else float("nan")
        print(f"{kind:6} {len(r):7d} {len(reach):9d} {len(found):6d} {rate:8.1%} {med:10.1f} {med_ok:18.1f}")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", choices=DOMAINS, action="append", help="default: both")
    ap.add_argument("--scenes", type=lambda s: [int(v) for v in s.split(",")], default=None,
                    help="comma-separated scene numbers (default: all)")
    ap.add_argument("--thorough-bases", type=int, default=24)
    a = ap.parse_args()
    return run(a.domain or list(DOMAINS), a.scenes, a.thorough_bases)


if __name__ == "__main__":
    sys.exit(main())
