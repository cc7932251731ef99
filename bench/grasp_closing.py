"""Which grasps a closing gripper can make: every grasp target of every movable catalogue object, closed on.

Usage: .venv/bin/python bench/grasp_closing.py [--domains home,factory] [--objects home:milk,...] [--out F.md]

For each target of drake_scenes.grasps (the object standing at the origin, unturned; spills left
out: they are mopped, not picked up), the tool is
put at the target's centre in an orientation its constraints allow (Drake's IK on a free-floating
gripper, no robot), and drake_scenes.closing closes the fingers from the open gripper on the
object's real (uninflated) collision parts. Printed per target: where each pad stops, the opening,
how far the gripped material's middle lies off the gripper's axis, how deep a finger starts inside
the object, and the verdict:

- "grips": both pads meet the object within 5 mm of each other, both fingers start outside it;
- "one pad": both start outside, one pad meets it first (a parallel grip would push it across);
- "nothing": no material between the fingers (a top handle below the fingertips, a target off it);
- "through": a finger starts inside the object (a grasp through solid geometry).

A measurement of the grasp model against a closing gripper, not a check: it prints whatever it finds.
"""

from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402


class FloatingTool:
    """A free-floating gripper body with the robot's tool frame, for IK on a grasp target alone."""

    def __init__(self) -> None:
        from pydrake.math import RigidTransform
        from pydrake.multibody.plant import MultibodyPlant
        from pydrake.multibody.tree import FixedOffsetFrame, SpatialInertia

        from drake_scenes import robot_model as rm

        self.plant = MultibodyPlant(0.0)
        self.body = self.plant.AddRigidBody("gripper", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
        self.tool = self.plant.AddFrame(FixedOffsetFrame("tool", self.body.body_frame(),
                                                         RigidTransform([0.0, 0.0, rm.TOOL_OFFSET])))
        self.plant.Finalize()
        self.context = self.plant.CreateDefaultContext()

    def gripper_pose(self, target):
        """The gripper body's pose with the tool frame on `target`'s centre (None: no orientation found)."""
        from pydrake.math import RigidTransform, RollPitchYaw
        from pydrake.multibody.inverse_kinematics import InverseKinematics
        from pydrake.solvers import Solve

        c = target.centre
        w = self.plant.world_frame()
        for rpy in ((np.pi, 0.0, 0.0), (np.pi, 0.0, np.pi / 2), (0.0, np.pi / 2, 0.0), (np.pi / 2, 0.0, 0.0),
                    (0.0, -np.pi / 2, 0.0), (-np.pi / 2, 0.0, 0.0), (0.0, np.pi / 2, np.pi / 2)):
            ik = InverseKinematics(self.plant, self.context)
            ik.AddPositionConstraint(self.tool, np.array(target.point_in_tool), w, c - 1e-4, c + 1e-4)
            for v_tool, v_world, lo, hi in target.align:
                ik.AddAngleBetweenVectorsConstraint(w, np.array(v_world), self.tool, np.array(v_tool), lo, hi)
            X0 = RigidTransform(RollPitchYaw(*rpy), c)
            q0 = np.r_[X0.rotation().ToQuaternion().wxyz(), c]
            res = Solve(ik.prog(), q0)
            if res.is_success():
                self.plant.SetPositions(self.context, res.GetSolution(ik.q()))
                return self.body.EvalPoseInWorld(self.context)
        return None


def verdict(closing) -> str:
    if not closing.clear:
        return "through"
    if max(closing.stops) <= 0.0:
        return "nothing"
    return "grips" if closing.both_touch else "one pad"


def survey(domains, objects=None):
    """Rows (domain, object, target label, Closing or None) for every movable object's grasp targets."""
    from drake_scenes.closing import close_on
    from drake_scenes.grasps import grasp_target_sets
    from drake_scenes.shapes import object_geometry
    from drake_scenes.world import pose_to_transform
    from tamp.catalogue import load_catalogue
    from tamp.state import Pose

    tool = FloatingTool()
    pose = Pose(0.0, 0.0, 0.0, 0.0)
    rows = []
    for domain in domains:
        cat = load_catalogue(domain)
        for name in sorted(cat.objects):
            obj = cat[name]
            # spills (patches) are mopped, never picked up
            if obj.fixed or obj.shape == "patch" or (objects and (domain, name) not in objects):
                continue
            parts = object_geometry(obj, 0.0).all_parts()
            X_WO = pose_to_transform(pose)
            for targets in grasp_target_sets(obj, pose):
                for t in targets:
                    X_WG = tool.gripper_pose(t)
                    rows.append((domain, name, t.label, None if X_WG is None else close_on(parts, X_WG.inverse() @ X_WO)))
    return rows


def table(rows) -> list[str]:
    out = ["| domain | object | target | verdict | opening (cm) | pad stops L / R (cm) | off axis (cm) "
           "| finger inside L / R (cm) |", "|---|---|---|---|---|---|---|---|"]
    for domain, name, label, c in rows:
        if c is None:
            out.append(f"| {domain} | {name} | {label} | no tool pose | | | | |")
            continue
        out.append(f"| {domain} | {name} | {label} | {verdict(c)} | {100 * c.opening:.1f} "
                   f"| {100 * c.stops[0]:.1f} / {100 * c.stops[1]:.1f} | {100 * c.offset:.1f} "
                   f"| {100 * c.through[0]:.1f} / {100 * c.through[1]:.1f} |")
    return out


def summary(rows) -> list[str]:
    """Per object: its targets' verdicts, the objects with no grip at all first."""
    by = collections.defaultdict(collections.Counter)
    for domain, name, _, c in rows:
        by[(domain, name)]["no tool pose" if c is None else verdict(c)] += 1
    none = sorted(k for k, v in by.items() if not v["grips"])
    lines = [f"{len(by)} objects, {len(rows)} grasp targets; verdicts: "
             + ", ".join(f"{k} {v}" for k, v in sorted(sum(by.values(), collections.Counter()).items()))]
    lines.append(f"objects no target of which grips ({len(none)}): "
                 + ", ".join(f"{d}:{n} ({', '.join(f'{k} {v}' for k, v in sorted(by[(d, n)].items()))})"
                             for d, n in none))
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domains", default="home,factory")
    ap.add_argument("--objects", default="", help="domain:object, comma separated (default: every movable one)")
    ap.add_argument("--out", type=Path, help="also write the table and summary here (Markdown)")
    a = ap.parse_args(argv)
    objects = {tuple(s.split(":", 1)) for s in a.objects.split(",") if s} or None
    domains = sorted({d for d, _ in objects}) if objects else [d for d in a.domains.split(",") if d]
    rows = survey(domains, objects)
    lines = table(rows) + [""] + summary(rows)
    print("\n".join(lines))
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
