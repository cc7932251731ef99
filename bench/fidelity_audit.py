"""Physical fidelity audit: per kind, the deepest penetration that the plan's checks let through.

Usage: .venv/bin/python bench/fidelity_audit.py [--pairs home:1:milk_in_fridge,...] [--save-plans DIR]
       [--plans DIR] [--out FILE.md]

The validator lets a segment touch what it names as ignored (the object an approach grasps, the
climbable or ramp the robot stands on), carries a held object without checking it against the
gripper, and never moves scene geometry against scene geometry (a door's swing, a pulled object's
path). This replays each plan (planned here, or read back from --plans) on the real geometry and
measures, with Drake's penetration queries, how deep each kind goes:

- gripper / arm+base vs the held object (sampled at a tenth of every path edge),
- gripper / arm+base vs a grasp target or other ignored object,
- robot vs any climbable while the robot is raised or climbing, and how far the wheel farthest off
  the top of the climbable it stands on rests outside it (the wheels must rest on the top); robot
  vs the ramp (wheels apart), and the largest gap between a wheel and the surface under it while
  on the ramp (a drive on the ramp's surface, Segment.surface, at the stance the validator
  recomputes); robot vs the lift,
- a door's leaf against everything in its swing (robot included, the door's own cabinet not),
- a pulled object's path (slid level off its support, then straight down to where it lands), and
  how far short of the support's edge the stick's drag ends (the object must be dragged off it).

A measurement, not a check: it prints the table (and writes it to --out) whatever it finds.
"""

from __future__ import annotations

import argparse
import collections
import gzip
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from bench.grasp_contact import DEFAULT_PAIRS, GRIPPER_PARTS  # noqa: E402

# one pair each that climbs, drives the ramp, opens the room's door and pulls with the stick
# beyond grasp_contact's (home:1:milk_in_fridge climbs already)
EXTRA_PAIRS = "home:1:bottles_in_dumpster,factory:1:generator_on,home:9:stick_paper"
WHEEL_SURFACE = ("floor",)          # besides the ramp and the upper levels, what a wheel may roll on

KINDS = ("gripper vs held object", "arm/base vs held object", "gripper vs grasp target",
         "arm/base vs other ignored", "robot vs climbable", "wheel off the climbable's top", "wheels vs ramp", "chassis/arm vs ramp",
         "wheel gap over ramp", "robot vs lift", "door sweep vs objects", "pulled object path",
         "pull drag short of the edge")


class Worst:
    """The deepest value seen per kind, with where it was seen."""

    def __init__(self):
        self.depth: dict = collections.defaultdict(float)
        self.where: dict = {}
        self.samples: dict = collections.Counter()

    def add(self, kind: str, depth: float, where: str) -> None:
        self.samples[kind] += 1
        if depth > self.depth[kind]:
            self.depth[kind], self.where[kind] = depth, where

    def table(self) -> str:
        rows = ["| kind | deepest (cm) | where |", "|---|---|---|"]
        for k in KINDS:
            if self.samples[k]:
                rows.append(f"| {k} | {self.depth[k] * 100:.1f} | {self.where.get(k, '-')} |")
            else:
                rows.append(f"| {k} | - | not exercised |")
        return "\n".join(rows)


def _classes(world, ctx):
    insp = world.query_object(ctx).inspector()
    return {g: insp.GetName(g).split("::")[-1] for g in world.robot_geometry_ids}


def _segment(world, ctx, robot, seg, mid, worst: Worst, tag: str) -> None:
    """The robot's penetrations into the segment's held and ignored objects along its path; on a
    ramp, also each wheel's gap to the surface under it."""
    import numpy as np
    from pydrake.math import RigidTransform

    from planners.geo_state import as_matrix, opening_of
    from planners.surface import moves_base, samples, stance_at, surface_of
    from planners.validate import rest_transform
    from tamp.stance import Stance

    cat = world.scene.catalogue
    held = set(seg.grasp.names) if seg.grasp else set()
    for n in mid.poses:
        if n in world.bodies and world.is_movable(n) and n not in held:
            world.set_object_pose(n, rest_transform(mid, n), ctx)
    for (n, k), v in mid.joints.items():
        world.set_state(n, k, v, ctx)
    from planners.validate import riding
    ride = riding(world.scene, seg.kind, seg.level_z, mid)
    if ride:    # a ridden platform stands at the robot's height, as the validator checks it
        world.set_travel(*ride, ctx)
    ignored = {n for n in seg.ignored if n in world.geometry_ids and n not in held}
    # a drive on a ramp's surface (Segment.surface) checks the ramp like anything else: its
    # penetrations are measured as if it were ignored, the base at the surface's stance
    on = {seg.surface} if seg.surface and seg.surface in world.geometry_ids else set()
    # a lift is measured in every segment (boarding drives onto its platform, riding moves it)
    lifts = {n for n in world.geometry_ids if cat[n].has("liftable")} - held
    # a climbable is measured while the robot is raised or climbs (it stands on it or beside it)
    raised = seg.level_z > 0.01 or seg.kind == "climb"
    climbs = {n for n in world.geometry_ids if cat[n].has("climbable") and n in mid.poses} - held if raised else set()
    owner = {g: n for n in ignored | held | on | lifts | climbs for g in world.geometry_ids.get(n, ())}
    ramps = [n for n in ignored | on if cat[n].has("ramp")]
    surf = surface_of(world.scene, mid, seg.surface) if on else None
    surfaces = [g for n, ids in world.geometry_ids.items()
                if n in ramps or n in WHEEL_SURFACE or cat[n].has("level") for g in ids]
    wheels = [g for g, part in robot.items() if "wheel" in part]
    w = seg.path.waypoints
    qs = [w[0]] + [w[i] + t * (w[i + 1] - w[i]) for i in range(len(w) - 1) for t in np.linspace(0.1, 1.0, 10)]
    if surf is not None:    # one long straight drive over the foot and the crest: 2 cm steps
        qs = [q for _, q in samples(w, 0.02)]
    for q in qs:
        st = stance_at(surf, q) if surf is not None else Stance(seg.level_z, 0.0)
        world.set_robot(q, st.z, ctx, pitch=st.pitch, opening=opening_of(seg.grasp))
        if seg.grasp:
            X = world.gripper_pose(ctx) @ RigidTransform(as_matrix(seg.grasp.X_GO))
            world.set_object_pose(seg.grasp.name, X, ctx)
            for r, m in seg.grasp.riders:
                world.set_object_pose(r, X @ RigidTransform(as_matrix(m)), ctx)
        qo = world.query_object(ctx)
        for pen in qo.ComputePointPairPenetration():
            r, o = (pen.id_A, pen.id_B) if pen.id_A in robot else (pen.id_B, pen.id_A)
            if r not in robot or o not in owner:
                continue
            part, name = robot[r], owner[o]
            grip = any(k in part for k in GRIPPER_PARTS)
            if name in held:
                kind = "gripper vs held object" if grip else "arm/base vs held object"
            elif cat[name].has("climbable") and raised:
                kind = "robot vs climbable"
            elif cat[name].has("ramp"):
                kind = "wheels vs ramp" if "wheel" in part else "chassis/arm vs ramp"
            elif cat[name].has("liftable"):
                kind = "robot vs lift"
            else:
                kind = "gripper vs grasp target" if grip else "arm/base vs other ignored"
            worst.add(kind, float(pen.depth), f"{tag} {seg.kind}: {part} in {name}")
        if ramps and seg.kind == "climb":
            for g in wheels:
                gap = min(qo.ComputeSignedDistancePairClosestPoints(g, s).distance for s in surfaces)
                worst.add("wheel gap over ramp", max(0.0, float(gap)), f"{tag}: {robot[g]}")
    for kind in ("gripper vs held object", "arm/base vs held object") if held else ():
        worst.add(kind, 0.0, "")
    if lifts:
        worst.add("robot vs lift", 0.0, "")
    for kind in ("wheels vs ramp", "chassis/arm vs ramp") if ramps and moves_base(w) else ():
        worst.add(kind, 0.0, "")     # measured: a drive on (or through) a ramp, deepest 0 if nothing hit
    if climbs:
        worst.add("robot vs climbable", 0.0, "")
    stand = [n for n in (ignored | {mid.level}) if n in cat.objects and cat[n].has("climbable") and n in mid.poses]
    if stand and seg.level_z > 0.01 and seg.kind != "climb":
        worst.add("wheel off the climbable's top", _off_top(world, seg, mid, stand[0]),
                  f"{tag} {seg.kind}: on {stand[0]}")


def _off_top(world, seg, mid, name: str) -> float:
    """How far (m) the wheel contact farthest off the top of the climbable the raised robot stands
    on lies outside it, over the segment's waypoints (0: every wheel rests on the top)."""
    from tamp.stance import contacts_outside

    p, size = mid.poses[name], world.scene.catalogue[name].size
    return max(contacts_outside(p.x, p.y, p.yaw, size, q[:3]) for q in seg.path.waypoints)


def _door(world, probe, rs, before, worst: Worst, tag: str) -> None:
    """A door's leaf through its swing, the robot where it stands for it."""
    from pydrake.math import RigidTransform

    from planners.geo_state import as_matrix
    from planners.validate import rest_transform

    x = rs.step.args[0]
    key = (x, "open")
    if key not in before.joints or key not in rs.after.joints:
        return
    last = rs.segments[-1]
    held = [(g.name, RigidTransform(as_matrix(g.X_GO))) for g in ([rs.after.grasp] if rs.after.grasp else [])]
    probe.load(last.path.waypoints[-1], last.level_z, {n: rest_transform(rs.after, n) for n in rs.after.poses},
               dict(before.joints), held)
    depths = probe.swing(x, before.joints[key], rs.after.joints[key])
    worst.add("door sweep vs objects", 0.0, "")
    for other, d in depths.items():
        worst.add("door sweep vs objects", d, f"{tag}: {x}'s door into {other}")


def _pull(world, rs, before, worst: Worst, tag: str) -> None:
    """The pulled object slid level off its support towards its landing spot, then straight down."""
    from planners.geo_drake import rest_transform
    from planners.pull_path import path_hits

    obj = rs.step.args[0]
    if obj not in before.poses or obj not in rs.after.poses:
        return
    last = rs.segments[-1]
    riders = [n for n in rs.after.poses if n != obj and n in before.poses and before.poses[n] != rs.after.poses[n]]
    # the validator's own check, every depth reported (tol 0): the robot where the pull leaves it
    depths = path_hits(world.scene, obj, rest_transform(before, obj), rest_transform(rs.after, obj), rs.after,
                       last.path.waypoints[-1], last.level_z, skip=riders, tol=0.0)
    worst.add("pulled object path", 0.0, "")
    for other, d in depths.items():
        worst.add("pulled object path", d, f"{tag}: {obj} into {other}")
    short = _drag_shortfall(world, rs, before, obj)
    if short is not None:
        worst.add("pull drag short of the edge", short, f"{tag}: {obj}")


def _drag_shortfall(world, rs, before, obj):
    """How far short of the support's edge (along the way to where the object lands) the tool's
    drag ends: from where the last approach put the stick's tip on the object, the farthest the
    tool gets along that way in the step's later arm and base motions; None without an approach."""
    import numpy as np

    from planners.refine.pull import edge_distance
    from tamp.footprint import Footprint

    support = rs.step.args[1]
    cat = world.scene.catalogue
    p0, p1 = before.poses[obj], rs.after.poses[obj]
    sp = before.poses.get(support) or world.scene.poses[support]
    d = np.array([p1.x - p0.x, p1.y - p0.y])
    if np.linalg.norm(d) < 1e-9:
        return None
    d /= np.linalg.norm(d)
    need = edge_distance(Footprint(sp.x, sp.y, cat[support].size[0], cat[support].size[1], sp.yaw), p0, d)
    ks = [i for i, seg in enumerate(rs.segments) if seg.kind == "approach"]
    if not ks:
        return None
    ctx = world.new_context()

    def tool_xy(seg):
        world.set_robot(seg.path.waypoints[-1], seg.level_z, ctx)
        return world.tool_pose(ctx).translation()[:2]
    on = tool_xy(rs.segments[ks[-1]])
    got = max([float(np.dot(tool_xy(seg) - on, d)) for seg in rs.segments[ks[-1] + 1:]
               if seg.kind in ("retreat", "base")] + [0.0])
    return max(0.0, need - got)


def audit_plan(scene, refined, worst: Worst, spec: str) -> None:
    """Measure every kind over one refined plan (into `worst`)."""
    from drake_scenes.sweeps import SweepProbe
    from drake_scenes.world import build_world

    world = build_world(scene)
    ctx = world.new_context()
    probe = SweepProbe(world)
    robot = _classes(world, ctx)
    before = refined.initial
    for i, rs in enumerate(refined.steps):
        tag = f"{spec} step {i + 1} {rs.step}"
        changed = False
        for seg in rs.segments:
            # the world before the step until the hand changes, after it from then on (as the validator)
            changed = changed or seg.grasp != before.grasp
            _segment(world, ctx, robot, seg, rs.after if changed else before, worst, tag)
        if rs.step.action in ("open", "close"):
            _door(world, probe, rs, before, worst, tag)
        if rs.step.action == "pull_with":
            _pull(world, rs, before, worst, tag)
        before = rs.after


def _specs(args) -> list[str]:
    """The pairs of --pairs; "all" with --plans: every plan in that folder (bench/plan_all.py
    --save-plans names them <domain>_<scene>_<goal>.json.gz)."""
    if args.pairs != "all":
        return args.pairs.split(",")
    if not args.plans:
        raise SystemExit("error: --pairs all needs --plans DIR (the plans to replay)")
    names = sorted(p.name[:-len(".json.gz")] for p in Path(args.plans).glob("*.json.gz"))
    if not names:
        raise SystemExit(f"error: no <domain>_<scene>_<goal>.json.gz plan in {args.plans}")
    return [":".join(n.split("_", 2)) for n in names]


def _plans(args):
    """(spec, scene, RefinedPlan) per pair: read from --plans, else planned here (saved to --save-plans)."""
    from bench.plan_all import plan_file_name, save_plan
    from planners.motion_plan import RefinedPlan
    from tamp.scenes import initial_state, load_scene

    for spec in _specs(args):
        domain, number, goal_id = spec.split(":")
        scene = load_scene(domain, int(number))
        fname = plan_file_name(domain, int(number), goal_id)
        if args.plans:
            with gzip.open(Path(args.plans) / fname, "rt") as f:
                yield spec, scene, RefinedPlan.from_dict(json.load(f))
            continue
        from planners.tamp_search import plan_tamp
        from tamp.goal_parser import goal_from_key
        res = plan_tamp(scene, goal_from_key(domain, goal_id, initial_state(scene)), seed=args.seed,
                        time_limit=args.time_limit)
        if not res.solved:
            print(f"{spec}: no plan ({res.reason})", flush=True)
            continue
        if args.save_plans:
            save_plan(Path(args.save_plans), fname, res.refined)
        yield spec, scene, res.refined


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", default=DEFAULT_PAIRS + "," + EXTRA_PAIRS,
                    help="domain:scene:goal_id, comma separated; with --plans, 'all': every plan in that folder")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--plans", help="read the refined plans from this folder instead of planning")
    ap.add_argument("--save-plans", help="write each refined plan here (spec.json.gz)")
    ap.add_argument("--validate", action="store_true", help="also run the validator on each plan")
    ap.add_argument("--out", help="write the table (markdown) here")
    ap.add_argument("--note", default="", help="a line written under the header of --out")
    args = ap.parse_args(argv)
    worst = Worst()
    verdicts = []
    for spec, scene, refined in _plans(args):
        audit_plan(scene, refined, worst, spec)
        line = f"{spec}: {len(refined.steps)} steps replayed"
        if args.validate:
            from planners.validate import validate_plan
            rep = validate_plan(scene, refined, None)
            line += f"; validator: {rep}"
        verdicts.append(line)
        print(line, flush=True)
    table = worst.table()
    print("deepest penetration (gap for the wheels) per kind that the checks let through:")
    print(table)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(args.out).with_suffix(".tmp")
        head = f"pairs: {args.pairs}\nseed: {args.seed}\n{args.note}\n\n"
        tmp.write_text(head + "\n".join(verdicts) + "\n\n" + table + "\n")
        tmp.replace(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
