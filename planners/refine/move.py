"""Move refiners: drive to the base of the next manipulation, else to a free pose near the place."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from drake_scenes import robot_model as rm
from planners.blocked import Kind, StepFailure
from planners.geo_state import GeoState
from planners.motion import PlanStats
from planners.paths import EdgeChecker
from planners.refine.common import posed
from planners.refine.context import StepContext
from planners.refine.manip import Manip
from planners.refine.motions import Motions
from planners.refine.skills import skill_of
from planners.refine.tip import Held
from tamp.plan import Step
from tamp.state import State

# m backed straight off a drive's goal, for a base that the goal's pocket shares with the
# way in (_reaches_pocket); the robot's own length is ~0.6 m
SEAL_BACKOFFS = (0.2, 0.35, 0.5)


class Moves:
    """move_* steps: the base drives to the base of the manipulation the move leads to (as Manip
    will solve it), else to a free pose by the place; a goal that open doors seal off is named.
    Depends on the StepContext, the Motions, Held and Manip."""

    def __init__(self, cx: StepContext, motions: Motions, held: Held, manip: Manip):
        self.cx, self.motions, self.held, self.manip = cx, motions, held, manip

    def move(self, i: int, steps: Sequence[Step], syms: Sequence[State], geo: GeoState) -> tuple[list, GeoState]:
        """Drive to the base of the next manipulation here, else to a free pose near the place."""
        step = steps[i]
        place = step.args[0]
        sealed = None     # a try's failure whose goal open doors seal off
        for attempt in range(3):
            target, sol = self._move_target(i, steps, syms, geo)
            if sealed is not None and sol is not None and self._same_pocket(sealed, target):
                # the sealed goal drives straight there: the same doors seal it off (each such
                # failed drive took 9-14 s of RRTConnect, routes and docked lines on home/4)
                self.cx.memos.unreachable.setdefault(geo.env_key(), []).append(tuple(sol.base))
                continue
            try:
                return self._move_to(geo, place, target, sol)
            except StepFailure as f:
                if sealed is None and f.kind is Kind.NO_PATH:
                    g = self._with_sealing_doors(f)
                    sealed = g if g is not f else None
                if sol is None or f.kind is not Kind.NO_PATH or attempt == 2:
                    raise (sealed or f) from None
                # a base in a pocket the robot cannot drive into: the next manipulation from another
                self.cx.memos.unreachable.setdefault(geo.env_key(), []).append(tuple(sol.base))
        if sealed is not None:
            raise sealed
        raise AssertionError("unreachable")

    def _same_pocket(self, sealed: StepFailure, target: np.ndarray) -> bool:
        """Whether `target` lies a straight drive from the goal of the sealed-off drive `sealed`."""
        geo, goal = sealed.drive
        ec = self._drive_checker(geo)
        q = np.r_[np.asarray(target, dtype=float)[:3], geo.arm]
        return ec.state(q) and ec.edge(np.r_[np.asarray(goal, dtype=float)[:3], geo.arm], q)

    def _drive_checker(self, geo: GeoState) -> EdgeChecker:
        """Straight drives of the robot as it is in `geo` on the planner's world (2 cm steps)."""
        return EdgeChecker(self.cx.valid(geo, geo.grasp), 0.02, self.cx.fast.fc.reach_radius(geo.q, geo.level_z))

    def _move_target(self, i: int, steps: Sequence[Step], syms: Sequence[State], geo: GeoState):
        """The base a move drives to (that of the manipulation it leads to, if any) and that IK solution."""
        step = steps[i]
        place = step.args[0]
        target = sol = None
        doors = []
        for j in range(i + 1, len(steps)):
            sk = skill_of(steps[j])
            if sk.family in ("pick", "place", "press", "operate", "push"):
                # a push starts as a pick of what it pushes, from the floor it stands on
                nxt = Step("pick_up", (steps[j].args[0], steps[j].args[2]), 0.0) if sk.family == "push" else steps[j]
                sol = self._lookahead_solution(nxt, syms[j], geo, doors)
                target = None if sol is None else np.array(sol.base)
                break
            if sk.family == "door":
                doors.append(sk.args(steps[j]).target)
            if sk.transparent:
                continue
            break
        if target is None:
            also = tuple(geo.with_joint(d, "open", not geo.joints.get((d, "open"), False)) for d in doors
                         if (d, "open") in geo.joints)
            target = np.array(self.motions.free_base(geo, place, also=also))
        return target, sol

    def _move_to(self, geo: GeoState, place: str, target: np.ndarray, sol) -> tuple[list, GeoState]:
        segs = []
        if sol is not None and geo.grasp is not None:
            # a wide held object may have to come in low, in its pre-place posture
            arm = self.held.carry_arm(geo, sol)
            if arm is not None:
                segs, geo = self.held.to_carry(geo, arm, target)
        try:
            s, geo = self.motions.drive(geo, target, place)
        except StepFailure as f:
            f.drive = (geo, target)     # for _with_sealing_doors (which open doors seal the goal off)
            raise
        return segs + s, geo

    def _with_sealing_doors(self, f: StepFailure) -> StepFailure:
        """`f`, a drive's 'no path', naming the open doors that alone seal its goal off (blocked
        ('no_path', place, 'sealed', door...)): the search then keys the block on those doors."""
        geo, target = f.drive or (None, None)
        if geo is None or f.kind is not Kind.NO_PATH:
            return f
        doors = self._sealing_doors(geo, target)
        if not doors:
            return f
        out = StepFailure(f"{f.reason}; the open door of {', '.join(doors)} seals it off (with it shut a path "
                          "is found)", f.blocked.sealed_by(doors))
        out.drive = f.drive
        return out

    def _sealing_doors(self, geo: GeoState, target: np.ndarray) -> tuple[str, ...]:
        """The open doors that alone seal the drive's goal off: with each shut, _reaches_pocket (home/4:
        the fridge's door, with the box and the couch beside it)."""
        if geo.grasp is None:   # drive() tucks an empty hand first
            geo = geo.with_q(np.r_[geo.base, rm.Q_TUCKED])
        out = []
        for (name, key), value in sorted(geo.joints.items()):
            if key != "open" or not value:
                continue
            shut = geo.with_joint(name, "open", False)
            try:
                if self._reaches_pocket(geo, shut, np.asarray(target, dtype=float)[:3]):
                    out.append(name)
            except StepFailure:     # out of time: what was found so far
                break
        return tuple(out)

    def _reaches_pocket(self, geo: GeoState, shut: GeoState, goal: np.ndarray) -> bool:
        """Whether, the door shut, one RRTConnect run reaches a base backed straight off `goal` that
        drives straight to it with the door open (`geo`)."""
        # not the goal itself: a place's pre-pose reaches into the fridge, where the shut door is
        arm = geo.arm
        fwd = np.array([math.cos(goal[2]), math.sin(goal[2]), 0.0])
        ec = self._drive_checker(geo)
        q_goal = np.r_[goal, arm]
        backs = []
        for d in SEAL_BACKOFFS:
            b = goal - d * fwd
            if self.cx.bounds.contains_base(b) and ec.state(np.r_[b, arm]) and ec.edge(q_goal, np.r_[b, arm]):
                backs.append(b)
        if not backs:
            return False
        valid = self.cx.valid(shut, shut.grasp)
        backs = [b for b in backs if valid(np.r_[b, arm])]
        if not backs or not valid(shut.q):
            return False
        reach = self.cx.fast.fc.reach_radius(shut.q, shut.level_z)
        return self.motions.short_base_run(shut, backs[0], valid, PlanStats("base"), reach) is not None

    def _lookahead_solution(self, step: Step, sym: State, geo: GeoState, doors: Sequence[str]):
        """The IK solution the next manipulation starts from (as `manipulate` will solve it, after
        the doors in between swing), or None when its base is not one the robot can drive to and
        stand at."""
        after = geo
        for d in doors:
            if (d, "open") in after.joints:
                after = after.with_joint(d, "open", not after.joints[(d, "open")])
        try:
            _, sol = self.manip.manip_solution(step, sym, after)
        except StepFailure:
            return None
        if sol is None or abs(sol.level_z - geo.level_z) > 1e-6:
            return None
        tip = skill_of(step).works_with_tip(geo.grasp is not None)
        # the robot must fit there with the doors as they are now and as they will be (a held
        # tool's tip solution is checked with its own posture by _solve_tip)
        if not tip and not all(self.held.fits(g, sol, ()) for g in ((geo,) if after is geo else (geo, after))):
            return None
        if tip and self.held.carry_arm(geo, sol, posed(sym, geo)) is None:
            return None   # the held tool fits there neither as carried nor raised above its spot
        return sol

