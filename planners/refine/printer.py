"""The print refiner: the 3-D printer makes an absent object, which then rests on the printer.

A print is no manipulation: the preceding move drove the robot to a free base by the printer
(`Motions.free_base`), the hand is empty (the schema asks it), and the robot waits out the
schema's duration while the object is made. The object, until then parked out of every world
(drake_scenes.world.parked_poses), appears at the action model's own spot on the printer
(`placement_pose`), so the symbolic pose, the oracle's answers about it and the geometry agree.
"""

from __future__ import annotations

from drake_scenes.world import is_parked
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState
from planners.refine.common import posed
from planners.refine.context import StepContext
from planners.refine.motions import hold
from tamp.actions.library import BY_NAME
from tamp.footprint import Footprint
from tamp.geometry_oracle import placement_pose
from tamp.plan import Step
from tamp.state import ON, State

PRINT_REACH = 2.0   # m: the base centre stands at most this far from the printer's footprint
PRINT_GAP = 0.01    # m: a printed object needs its footprint this clear of what already stands on the printer


class Printer:
    """print steps. Depends on the StepContext only."""

    def __init__(self, cx: StepContext):
        self.cx = cx

    def print_step(self, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """Hold still for the print's duration; the object then rests at its spot on the printer."""
        obj, printer = step.args[0], step.args[1]
        cat = self.cx.scene.catalogue
        if geo.grasp is not None:
            raise StepFailure(f"{step}: the hand holds {geo.grasp.name}", Blocked(Kind.NOT_EMPTY, obj=geo.grasp.name))
        now = geo.poses.get(obj)
        if now is not None and not is_parked(now.z):
            raise StepFailure(f"{step}: {obj} is already in the world", Blocked(Kind.NOT_ABSENT, obj=obj))
        pp = self.cx.scene.poses.get(printer)
        if pp is None:
            raise StepFailure(f"{step}: {printer} is not in scene {self.cx.scene.name}", Blocked(Kind.NO_PRINTER, obj=printer))
        po = cat[printer]
        base = Footprint(float(geo.q9[0]), float(geo.q9[1]), 1e-3, 1e-3)
        gap = Footprint(pp.x, pp.y, po.size[0], po.size[1], pp.yaw).gap(base)
        if gap > PRINT_REACH:
            raise StepFailure(f"{step}: the robot stands {gap:.2f} m from {printer} (at most {PRINT_REACH} m)",
                              Blocked(Kind.NOT_AT, obj=printer))
        # the action model's spot, from the state after the print (what stands on the printer now)
        st = posed(sym_after, geo)
        spot = placement_pose(st, obj, ON, printer)
        o = cat[obj]
        fp = Footprint(spot.x, spot.y, o.size[0] + PRINT_GAP, o.size[1] + PRINT_GAP, spot.yaw)
        taken = [n for n in st.supported_by(printer) if n != obj and n in geo.poses
                 and fp.overlaps(st.footprint(n))]
        if taken:
            raise StepFailure(f"{step}: {', '.join(taken)} stands where {obj} would be printed",
                              Blocked(Kind.PRINTER_OCCUPIED, obj=printer, others=tuple(taken)))
        after = geo.with_poses({obj: spot})
        # the robot must stay clear of what it printed (planning geometry; validation re-checks)
        self.cx.fast.sync(after, None)
        if not self.cx.fast.fc.free(after.q9, after.level_z):
            raise StepFailure(f"{step}: the printed {obj} would touch the robot", Blocked(Kind.TOUCHES_ROBOT, obj=obj))
        return [hold(geo, float(BY_NAME["print"].duration))], after
