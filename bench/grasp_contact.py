"""How deep the robot goes into what the validator lets it touch: the held object, and what a segment ignores.

Usage: .venv/bin/python bench/grasp_contact.py [--pairs home:1:milk_in_fridge,factory:1:crates_on_platform,...]

The validator carries a held object with the gripper without checking the two against each other,
and lets a segment touch what it names as ignored (the object an approach grasps, the climbable the
robot stands on). This plans each pair and replays its segments at a tenth of every path edge on
the real geometry, measuring with Drake's penetration queries how deep each robot part goes into
those objects. Printed per (object, held or ignored, gripper or body): the deepest penetration, and
each segment whose body parts go deeper than 1 cm, with its step. A measurement of the grasp model, not a check.
"""

from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

DEFAULT_PAIRS = ("home:1:milk_in_fridge,home:1:fruits_in_cupboard,home:1:stick_paper,factory:1:crates_on_platform,"
                 "factory:1:assemble_parts,factory:1:tools_on_worktable")
GRIPPER_PARTS = ("finger", "palm")


def _depths(world, ctx, robot: dict, seg, mid, out: dict, tag: str) -> None:
    """Deepest penetration of each robot part class into the segment's held and ignored objects
    (into `out`); the body parts deeper than 1 cm printed, one line for the segment."""
    import numpy as np
    from pydrake.math import RigidTransform

    from planners.geo_state import as_matrix, opening_of
    from planners.surface import seg_stance
    from planners.validate import rest_transform

    held = set(seg.grasp.names) if seg.grasp else set()
    ignored = [n for n in seg.ignored if n in world.geometry_ids and world.is_movable(n) and n not in held]
    for n in ignored:
        if n in mid.poses:
            world.set_object_pose(n, rest_transform(mid, n), ctx)
    ids = {g: n for n in ignored + ([seg.grasp.name] if seg.grasp else []) for g in world.geometry_ids[n]}
    body: dict = collections.defaultdict(float)
    w = seg.path.waypoints
    qs = [w[0]] + [w[i] + t * (w[i + 1] - w[i]) for i in range(len(w) - 1) for t in np.linspace(0.1, 1.0, 10)]
    for q in qs:
        st = seg_stance(world.scene, mid, seg, q)    # on a ramp's surface: its height and pitch there
        world.set_robot(q, st.z, ctx, pitch=st.pitch, opening=opening_of(seg.grasp))
        if seg.grasp:
            world.set_object_pose(seg.grasp.name, world.gripper_pose(ctx) @ RigidTransform(as_matrix(seg.grasp.X_GO)),
                                  ctx)
        for pen in world.query_object(ctx).ComputePointPairPenetration():
            r, o = (pen.id_A, pen.id_B) if pen.id_A in robot else (pen.id_B, pen.id_A)
            if r not in robot or o not in ids:
                continue
            part = robot[r]
            cls = "gripper" if any(k in part for k in GRIPPER_PARTS) else "body"
            key = (ids[o], "held" if seg.grasp and ids[o] == seg.grasp.name else "ignored", cls)
            out[key] = max(out[key], pen.depth)
            if cls == "body":
                body[(part, ids[o])] = max(body[(part, ids[o])], pen.depth)
    deep = [f"{part} {d * 100:.1f} cm into {o}" for (part, o), d in sorted(body.items()) if d > 0.01]
    if deep:
        print(f"  {tag} {seg.kind}: " + ", ".join(deep))


def main(argv: list[str] | None = None) -> int:
    from drake_scenes.world import build_world
    from planners.tamp_search import plan_tamp
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", default=DEFAULT_PAIRS, help="domain:scene:goal_id, comma separated")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=60.0)
    args = ap.parse_args(argv)
    out: dict = collections.defaultdict(float)
    for spec in args.pairs.split(","):
        domain, number, goal_id = spec.split(":")
        scene = load_scene(domain, int(number))
        res = plan_tamp(scene, goal_from_key(domain, goal_id, initial_state(scene)), seed=args.seed,
                        time_limit=args.time_limit)
        if not res.solved:
            print(f"{spec}: no plan ({res.reason})")
            continue
        world = build_world(scene)
        ctx = world.new_context()
        insp = world.query_object(ctx).inspector()
        robot = {g: insp.GetName(g).split("::")[-1] for g in world.robot_geometry_ids}
        before = res.refined.initial
        for i, rs in enumerate(res.refined.steps):
            changed = False
            for seg in rs.segments:
                # the world before the step until the hand changes, after it from then on (as the validator)
                changed = changed or seg.grasp != before.grasp
                _depths(world, ctx, robot, seg, rs.after if changed else before, out, f"{spec} step {i + 1} {rs.step}")
            before = rs.after
        print(f"{spec}: {len(res.refined.steps)} steps replayed", flush=True)
    print("deepest penetration (cm) by object, held / ignored, robot part:")
    for (obj, how, cls), depth in sorted(out.items()):
        print(f"  {obj:14s} {how:8s} {cls:8s} {depth * 100:6.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
