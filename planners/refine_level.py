"""Door and level refiners: doors swing; climbing, lifts and ramps change the robot's level."""

from __future__ import annotations

import numpy as np

from planners.geo_state import GeoState
from planners.motion_plan import Segment
from planners.paths import Path
from planners.refine_common import CLIMB_SPEED, DOOR_SECONDS, StepFailure
from tamp.plan import Step
from tamp.state import State


class LevelMixin:
    """open / close and level changes (mixed into the Refiner)."""

    def door(self, step: Step, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        x = step.args[0]
        value = step.action == "open"
        if (x, "open") not in geo.joints:
            raise StepFailure(f"{x} has no door to {step.action}", ("unrefinable", step.action, x))
        new = geo.with_joint(x, "open", value)
        segs = []
        if not self._valid(new, new.grasp)(new.q):
            # the robot stands in the door's swing (it took something from inside): step aside
            # to a base clear of the door both ways first
            try:
                base = self._free_base(geo, x, also=(new,))
                segs, geo = self.drive(geo, base, x)
            except StepFailure:
                segs = []
            new = geo.with_joint(x, "open", value)
            if not self._valid(new, new.grasp)(new.q):
                raise StepFailure(f"the door of {x} hits the robot when it swings", ("door_blocked", x))
        return segs + [self._hold(new, DOOR_SECONDS)], new

    def level(self, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        name = step.action
        new_level = sym_after.robot_on()
        lvl = self.oracle.level(sym_after.replace(poses={**dict(sym_after.poses), **dict(geo.poses)}), new_level)
        cat = self.scene.catalogue
        carrier = [n for n in (new_level, sym.robot_on()) if n in cat and (cat[n].has("climbable") or cat[n].has("liftable"))]
        ramp = [a for a in step.args if a in cat and cat[a].has("ramp")]
        ignored = tuple(dict.fromkeys(carrier + ramp))
        segs = []
        if name.startswith("board"):
            lift = step.args[0]
            p = geo.poses.get(lift) or self.scene.poses[lift]
            s, geo = self.drive(geo, (p.x, p.y, geo.base[2]), lift, ignored=ignored)
            segs += s
        if name.startswith("lift_"):
            geo = geo.with_joint(step.args[0], "up", name == "lift_up")
        stand = tuple(n for n in ignored if n == new_level or n in ramp) if not name.startswith("lift_") else ignored
        new = geo.with_level(new_level, lvl.z, stand)
        if not self._valid(new, new.grasp, ignored)(new.q):
            raise StepFailure(f"the robot does not fit at level {new_level} (z={lvl.z:.2f})", ("cannot_stand", new_level))
        dz = abs(lvl.z - geo.level_z)
        seg = Segment("lift" if "lift" in name else "climb", Path(np.array([new.q, new.q])), dz / CLIMB_SPEED,
                      new.level_z, new.grasp, tuple(sorted(set(ignored))), "", (0.0, dz / CLIMB_SPEED))
        segs.append(seg)
        geo = new
        stuck = name == "climb_down" and not self._valid(geo, geo.grasp)(geo.q)
        if name.startswith("leave") or stuck:
            # off the lift / the climbable it stood on (the robot's base overlaps it): drive clear
            clear = self._free_base(geo, step.args[0], () if stuck else ignored)
            s, geo = self.drive(geo, clear, step.args[0], ignored=ignored)
            segs += s
            geo = geo.with_level(new_level, lvl.z, ())
        return segs, geo

