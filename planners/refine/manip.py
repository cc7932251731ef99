"""Manipulation refiners: pick, place, press, operate (held tools), fetch, push; their IK solutions
(placing.py: where a held thing goes; tip.py: a held tool's far end and the carry postures)."""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from drake_scenes.reach import ReachAnswer
from planners.blocked import Blocked, Kind, RETRY_KINDS, StepFailure
from planners.geo_state import GeoState, Grasp
from planners.refine.common import APPROACH, LIFT, LIFT_CONTACT, OPERATE_SECONDS, posed
from planners.refine.placing import MAX_DROP_SPOTS, drop_answers, rest_poses
from planners.refine.skills import blocked_by, skill_of
from planners.refine.context import StepContext
from planners.refine.motions import Motions, hold
from planners.refine.placing import Placing
from planners.refine.pull import Pull
from planners.refine.tip import Held
from tamp.plan import Step
from tamp.state import ON, State


MAX_BASE_RETRIES = 2  # other bases a pick / place tries when its approach or retreat fails




class Manip:
    """Pick / place / press / operate / push steps: the IK solution a manipulation starts from,
    and its motions from there (drive, pre-pose, approach, grasp or release, retreat).
    Depends on the StepContext, the Motions, Held, Placing and Pull."""

    def __init__(self, cx: StepContext, motions: Motions, held: Held, placing: Placing, pulls: Pull):
        self.cx, self.motions, self.held, self.placing, self.pulls = cx, motions, held, placing, pulls

    # ---- oracle ---------------------------------------------------------------------
    def solution(self, step: Step, sym: State, geo: GeoState) -> ReachAnswer:
        """The oracle's concrete answer (IK solution) for a manipulation step in state `sym` (the
        step's skill says which question it asks and what its failure blocks)."""
        t0 = time.perf_counter()
        try:
            return skill_of(step).answer(self.cx, posed(sym, geo), step, sym.robot_on())
        finally:
            self.cx.account("oracle_s", t0)






    def _refit(self, step: Step, sym: State, geo: GeoState, exclude: Sequence = ()):
        """Whole-body IK for a pick / press on more bases, keeping one the inflated world admits."""
        from drake_scenes import grasps as gr
        t0 = time.perf_counter()
        cat, obj = self.cx.scene.catalogue, step.args[0]
        sk = skill_of(step)
        picks = sk.family == "pick"
        st = posed(sym, geo)
        pose = st.poses[obj]
        if picks:
            # the pinches of a slab (a board by a wall) only where no centred grasp is found
            sets = gr.grasp_target_sets(cat[obj], pose)
        elif sk.args(step).tool is None:
            sets = [gr.press_targets(cat[obj], pose, gr.room_centre(cat))]
        else:
            return None
        world, ik = self.cx.oracle.ik_world(st)
        lvl = self.cx.oracle.level(st, sym.robot_on())
        ignore = [gid for n in (obj,) + tuple(st.carried_with(obj)) + lvl.ignore if n in world.geometry_ids
                  for gid in world.geometry_ids[n]]
        found = None
        # a pick's fingers must come onto the object from outside it, as the oracle's grasp does
        approach = APPROACH if picks else 0.0
        keep = [gid for n in lvl.ignore if n in world.geometry_ids for gid in world.geometry_ids[n]]
        for targets in sets:
            rng = np.random.default_rng(self.cx.seed + 1)
            centre = np.mean([t.centre for t in targets], axis=0)
            for sol in self.held.ring_solutions(geo, ik, targets, lvl, ignore, centre, 20,
                                            (0.45, 0.55, 0.65, 0.75, 0.85), exclude, rng, approach, keep):
                if self.held.fits(geo, sol, ()) and not (
                        picks and self.held.pick_clips_arm(geo, obj, sym, sol)):
                    found = sol
                    break
            if found is not None:
                break
        self.cx.account("ik_s", t0)
        return found

    # ---- the families -----------------------------------------------------------------
    def manip_solution(self, step: Step, sym: State, geo: GeoState,
                       answer: ReachAnswer | None = None, exclude: Sequence = ()) -> tuple[ReachAnswer, object]:
        """The oracle's answer and the IK solution a manipulation really starts from in `geo`
        (placed as actually held, refitted where the inflated world rejects the oracle's base);
        memoised so that the move before it drives to the very same base."""
        key = None
        exclude = tuple(exclude) + tuple(self.cx.memos.unreachable.get(geo.env_key(), ()))
        if answer is None:
            arm = tuple(np.round(geo.arm, 4)) if geo.grasp is not None else ()
            key = (step.action, step.args, geo.env_key(), arm, sym.robot_on(), tuple(exclude), self._ahead(step))
            hit = self.cx.memos.solutions.get(key)
            if hit is not None:
                return hit
        sk = skill_of(step)
        fam, a = sk.family, sk.args(step)
        tip = sk.works_with_tip(geo.grasp is not None)
        ans = self._first_answer(step, sym, geo, answer, exclude)
        sol = ans.solution
        if sk.wall and geo.grasp is not None:
            sol = self._flat_on_wall(sym, geo, a, sol, exclude)
        elif fam == "place" and ans.place_pose is not None and geo.grasp is not None:
            ans, sol = self._place_as_held(step, sym, geo, ans, exclude)
        clips = fam == "pick" and not tip and self.held.pick_clips_arm(geo, a.target, sym, sol)
        if fam in ("pick", "press") and not tip and (exclude or clips or not self.held.fits(geo, sol, ())):
            # the oracle's base is fine on the real geometry but not on the planner's inflated
            # copy, or its approach / retreat failed (exclude): another base
            sol = self._refit(step, sym, geo, exclude) or (None if exclude or clips else sol)
            if sol is None:
                raise StepFailure(f"IK found no other grasp base for {a.target} from level {sym.robot_on()}",
                                  blocked_by(step, sym))
        out = (ans, sol)
        if key is not None:
            self.cx.memos.solutions[key] = out
        return out

    def _ahead(self, step: Step) -> tuple:
        """What a step's solution depends on beyond it: a climbable's drop, the steps from its top."""
        from planners.refine.climb import DROPS, drop_index, drop_lookahead
        if step.action not in DROPS:
            return ()
        j = drop_index(self.cx, step.args[0], step.args[1])
        return () if j is None else drop_lookahead(self.cx.steps, j) + (self.cx.forced_spot,)

    def _first_answer(self, step: Step, sym: State, geo: GeoState, answer: ReachAnswer | None,
                      exclude: Sequence) -> ReachAnswer:
        """The answer a manipulation starts from: a held tool's tip IK, the `answer` given, else
        the oracle's (else, for a place, a free spot as the object is really held)."""
        sk = skill_of(step)
        a = sk.args(step)
        if sk.works_with_tip(geo.grasp is not None):
            # a held tool works with its far end (the mop's head on the spill, a stick picked up
            # crosswise on the switch), as it is really held
            if sk.pulls:
                # a posture whose pulled object slides to its spot through nothing first, else any
                # whose object lands free: its pull fails naming what stands in the path (the search
                # clears it), where an IK failure would ban the pull everywhere
                # (a retry after a drag that fell short stands elsewhere: `exclude` names its bases)
                clear = self.pulls.pull_lands(step, sym, geo, True, exclude)
                lands = self.pulls.pull_lands(step, sym, geo, False, exclude)
                tried = repr(tuple(tuple(round(v, 4) for v in b) for b in exclude)) if exclude else ""
                sol = (self.held.tip_ik(sym, geo, a.target, "pull", clear, "clear" + tried)
                       or self.held.tip_ik(sym, geo, a.target, "pull", lands, tried))
            else:
                sol = self.held.tip_ik(sym, geo, a.target, "press" if sk.family == "press" else "over")
            if sol is None:
                tool = geo.grasp.name
                raise StepFailure(f"IK cannot bring the tip of the held {tool} to {a.target} from level {sym.robot_on()}",
                                  blocked_by(step, sym))
            return ReachAnswer(True, sol)
        if answer is not None:
            return answer
        try:
            return self.solution(step, sym, geo)
        except StepFailure:
            # the oracle reaches no spot with its own grasp (the spots it tries are taken):
            # free spots on / in the support, as the object is really held
            ans = self.placing.held_place_answer(step, sym, geo, exclude)
            if ans is None:
                raise
            return ans

    def _flat_on_wall(self, sym: State, geo: GeoState, a, sol, exclude: Sequence):
        """The oracle presses the fingertips to the wall: the IK solution laying the held object
        itself flat on it, at the oracle's press point or others along the wall."""
        X = self.cx.tool_pose(np.r_[sol.base, sol.arm_q], sol.level_z)
        sol = None
        for point in self.placing.wall_points(a.support, X.translation()):
            sol = self.placing.wall_place_ik(sym, geo, a.support, point, exclude)
            if sol is not None or time.perf_counter() > self.cx.deadline:
                break
        if sol is None:
            raise StepFailure(f"IK cannot lay {a.target} flat on {a.support} as it is held",
                              Blocked(Kind.CANNOT_PLACE, obj=a.target, relation=ON, support=a.support,
                                      level=sym.robot_on()))
        return sol

    def _place_as_held(self, step: Step, sym: State, geo: GeoState, ans: ReachAnswer, exclude: Sequence):
        """(answer, IK solution) putting the object down as it is actually held (the oracle's IK
        may grasp differently): at the oracle's spot, else other free spots on / in the support,
        else (a drop) other floor spots."""
        sk = skill_of(step)
        a = sk.args(step)
        st = posed(sym, geo)
        drop = self.placing.bin_drop(a.target, a.support, ans.place_pose) if sk.bin_drop else 0.0
        sol = None
        on_support = sk.relation is not None
        if not on_support or not self.placing.spot_taken(st, geo, a.target, ans.place_pose, a.support):
            sol = self.placing.place_ik(sym, geo, ans.place_pose, exclude, drop)
        if sol is None and on_support and not self.cx.scene.catalogue[a.support].has("wall"):
            # the oracle's spot is taken (by the fruit placed before) or cannot be reached as
            # the object is really held: other free spots on / in the support, nearest first
            for k, spot in enumerate(self.placing.free_place_spots(st, geo, a.target, sk.relation, a.support,
                                                                   ans.place_pose)):
                if k >= MAX_DROP_SPOTS or time.perf_counter() > self.cx.deadline:
                    break
                sol = self.placing.place_ik(sym, geo, spot, exclude, drop)
                if sol is not None:
                    ans = ReachAnswer(True, ans.solution, spot)
                    break
        if sol is None and sk.floor_spot:
            # the floor has other spots: try a few more as the object is really held
            st = posed(sym, geo)
            for k, alt in enumerate(drop_answers(self.cx, st, a.target, a.support, sym.robot_on())):
                if k == 0:
                    continue   # the spot just tried
                if k > MAX_DROP_SPOTS or time.perf_counter() > self.cx.deadline:
                    break
                sol = self.placing.place_ik(sym, geo, alt.place_pose, exclude, drop)
                if sol is not None:
                    ans = alt
                    break
        if sol is None:
            raise StepFailure(f"IK cannot set {a.target} down at its spot as it is held",
                              Blocked(Kind.CANNOT_PLACE, obj=a.target, relation=sk.relation or ON,
                                      support=a.support, level=sym.robot_on()))
        return ans, sol

    def manipulate(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState,
                   answer: ReachAnswer | None = None) -> tuple[list, GeoState]:
        """A pick / place / press / operate from the base of its IK solution; a pick, place or
        pull whose approach, retreat, drag or arm motion fails there is retried from other bases."""
        exclude: list = []
        for attempt in range(MAX_BASE_RETRIES + 1):
            ans, sol = self.manip_solution(step, sym, geo, answer, tuple(exclude))
            try:
                return self._manipulate_at(step, sym, geo, ans, sol)
            except StepFailure as f:
                retry = f.kind in RETRY_KINDS
                sk = skill_of(step)
                if (not retry or attempt == MAX_BASE_RETRIES or (sk.family not in ("pick", "place") and not sk.pulls)
                        or answer is not None or time.perf_counter() > self.cx.deadline):
                    raise
                exclude.append(tuple(sol.base))
        raise AssertionError("unreachable")

    def _manipulate_at(self, step: Step, sym: State, geo: GeoState, ans: ReachAnswer, sol) -> tuple[list, GeoState]:
        """The motions of a manipulation from IK solution `sol`: drive there, the pre-pose and the
        approach, then grasp and lift, release and retreat, drag (a pull) or back off."""
        sk = skill_of(step)
        fam, a = sk.family, sk.args(step)
        tip = sk.works_with_tip(geo.grasp is not None)
        if abs(sol.level_z - geo.level_z) > 1e-6:
            raise StepFailure(f"the IK solution stands at z={sol.level_z:.2f}, the robot at z={geo.level_z:.2f}",
                        Blocked(Kind.LEVEL_MISMATCH, level=sym.robot_on()))
        segs, geo, q_sol = self._drive_to_solution(step, sym, geo, sol, tip)
        obj = a.target
        touch: tuple[str, ...] = (obj,)
        held = geo.grasp
        if held is not None and fam in ("press", "operate"):
            touch = touch + held.names
        back, up = self._back_and_up(step, geo, q_sol, tip)
        st_ik = posed(sym, geo)
        held_names = held.names if held else ()
        # a shorter back-off when the full one finds no IK
        offs = [frac * (up if fam == "place" or (tip and fam != "press") else back) for frac in (1.0, 0.5, 0.25)]
        if tip and sk.pulls:
            # at the top of its reach (a high top) the arm cannot lower the stick's tip onto the
            # object: it slides the tip onto it along the stick
            offs = offs[:1] + [self.pulls.pull_back(geo, q_sol, obj)]
        pre, real_pre = self._back_off(geo, st_ik, q_sol, offs, touch + held_names)
        if pre is None and real_pre is None and fam == "pick":
            # a pick's fingers start outside the object, as the oracle's approach check has them:
            # solved again counting it (ignored, a part's edge grasp backed off with a fingertip
            # still in the part's top, and no pre-grasp posture was free)
            pre, real_pre = self._back_off(geo, st_ik, q_sol, offs, held_names)
        if pre is None:
            # else no separate approach: the arm motion itself ends at the solution; arm_to plans
            # a motion to a pose only the real geometry admits on the real geometry
            pre = real_pre if real_pre is not None else q_sol
        s, geo = self.motions.arm_to(geo, pre[3:])
        segs += s
        if np.max(np.abs(pre - q_sol)) > 1e-9:
            s, geo = self.motions.straight(geo, q_sol, "approach", geo.grasp, touch)
            segs += s
        s, geo = self._at_target(step, sym, st_ik, geo, ans, q_sol, pre, back, up, touch, tip)
        segs += s
        s, geo = self.motions.travel_arm(geo, st_ik)
        self.clear_at_end(step, geo)
        return segs + s, geo

    def _drive_to_solution(self, step: Step, sym: State, geo: GeoState, sol, tip: bool):
        """(segments, state, q_sol): the carry posture changed if need be, and the drive to the
        solution's base (docked on the real geometry where the inflated world rejects it)."""
        a = skill_of(step).args(step)
        q_sol = np.r_[sol.base, sol.arm_q]
        q_sol[2] = geo.base[2] + math.remainder(q_sol[2] - geo.base[2], 2 * math.pi)
        segs = []
        cat = self.cx.scene.catalogue
        if geo.level in cat.objects and cat[geo.level].has("climbable"):
            # on a climbable's top the base stays where it is (it cannot drive or turn up there)
            if np.max(np.abs(np.r_[q_sol[:2] - geo.base[:2], math.remainder(q_sol[2] - geo.base[2], 2 * math.pi)])) > 1e-6:
                raise StepFailure(f"the IK solution for {step.action}({', '.join(step.args)}) stands elsewhere than on "
                                  f"the top of {geo.level}", blocked_by(step, sym))
            q_sol[:3] = geo.base
            return segs, geo, q_sol
        fits = tip or self.held.fits(geo, sol, ())
        if geo.grasp is not None:
            # a held tool's tip pose may need the tool raised to drive in (as Held.tip_ik found it)
            st_tip = posed(sym, geo) if tip else None
            arm = self.held.carry_arm(geo, sol, st_tip)
            if arm is not None:
                segs, geo = self.held.to_carry(geo, arm, q_sol[:3])
        if fits:
            s, geo = self.motions.drive(geo, q_sol[:3], a.target)
        else:
            # the planner's inflated world rejects the base the real geometry admits: dock on the real one
            docked = self.motions.dock_real(geo, q_sol[:3], a.target)
            if docked is None:
                raise StepFailure(f"the base pose IK found for {step.action}({', '.join(step.args)}) collides as the robot drives "
                                  "there (arm in its travel posture)", blocked_by(step, sym))
            s, geo = docked
            q_sol[:3] = geo.base
        segs += s
        # a drive may end a turn away from the target's yaw (an unwrapped path); the approach and
        # the back-off poses keep the base still, not spinning it a full turn with the arm out
        q_sol[2] = geo.base[2] + math.remainder(q_sol[2] - geo.base[2], 2 * math.pi)
        return segs, geo, q_sol

    def _back_and_up(self, step: Step, geo: GeoState, q_sol: np.ndarray, tip: bool):
        """(back, up): the tool's move off the target (along its axis; a held tool's along the
        tool; off a wall along its normal) and the lift (up; off a wall along its normal)."""
        sk = skill_of(step)
        held = geo.grasp
        X = self.cx.tool_pose(q_sol, geo.level_z)
        back = -APPROACH * X.rotation().matrix()[:, 2]
        if tip and sk.family == "press":
            # off the switch along the held tool's axis
            from drake_scenes import grasps as gr
            _, axis = gr.held_tip(self.cx.scene.catalogue[held.name].size, self.cx.held_in_tool(held))
            back = -APPROACH * (X.rotation().matrix() @ axis)
        up = np.array([0.0, 0.0, LIFT])
        if sk.wall:
            # onto the wall and off it again along its normal
            n = self.placing.wall_normal(sk.args(step).support)
            back, up = APPROACH * n, LIFT * n
        return back, up

    def _at_target(self, step: Step, sym: State, st_ik: State, geo: GeoState, ans: ReachAnswer,
                   q_sol: np.ndarray, pre: np.ndarray, back, up, touch, tip: bool) -> tuple[list, GeoState]:
        """At the solution: grasp and lift (a pick), release and retreat (a place), drag (a
        pull), or back off to the pre-pose (a press, an operate: held there a while)."""
        sk = skill_of(step)
        fam, a = sk.family, sk.args(step)
        obj = a.target
        segs: list = []
        if fam == "pick":
            grasp = self.held.grasp(geo, obj, sym)
            geo = geo.picked(grasp)
            s, geo = self._lift_off(geo, st_ik, q_sol, up, back, grasp, touch, obj)
            segs += s
        elif fam == "place":
            g = geo.grasp
            if g is None:
                raise StepFailure(f"{step} needs {obj} in the hand", Blocked(Kind.NOT_HOLDING, obj=obj))
            X_WO = self.cx.gripper_pose(geo.q, geo.level_z) @ RigidTransform(np.reshape(g.X_GO, (4, 4)))
            if sk.wall:
                # glued flat on the wall where the hand lets go: its geometry rests tilted there
                geo = geo.released(*self.placing.stuck_rest(g, X_WO, a.support))
            else:
                geo = geo.released(rest_poses(g, X_WO, ans.place_pose, consumed=False))
            back_q = self._retreat_pose(sym, st_ik, geo, q_sol, (back, up), g.names)
            if back_q is None:
                raise StepFailure(f"IK found no retreat pose after {step}", Blocked(Kind.NO_RETREAT, obj=obj))
            s, geo = self.motions.straight(geo, back_q, "retreat", None, g.names)
            segs += s
        elif sk.pulls and tip:
            # the stick's tip drags the object off its support: it now rests on the floor below
            s, geo = self.pulls.pull(step, sym, st_ik, geo, q_sol, touch)
            segs += s
        else:
            s, geo = self.motions.straight(geo, pre, "retreat", geo.grasp, touch)
            segs += s
            if fam == "operate":
                segs.append(hold(geo, OPERATE_SECONDS))
        return segs, geo

    def _retreat_pose(self, sym: State, st_ik: State, geo: GeoState, q_sol: np.ndarray, offsets,
                      names: Sequence[str]) -> np.ndarray | None:
        """The hand backed off what it let go (`names`) by the first of `offsets` IK reaches, solved
        again counting it where it rests when that pose touches something on the real geometry."""
        first = None
        st_rest = posed(sym, geo)
        self.cx.val.sync(geo, None)      # (offset IK leaves the real-geometry checker as it is)
        for off in offsets:
            q = self.motions.offset_config(st_ik, q_sol, geo.level_z, off, names)
            if q is None:
                continue
            if first is None:
                first = q
            if self.cx.val.free(q, geo.level_z):
                return q
            q = self.motions.offset_config(st_rest, q_sol, geo.level_z, off, ())
            if q is not None and self.cx.val.free(q, geo.level_z):
                return q
        return first

    def _back_off(self, geo: GeoState, st_ik: State, q_sol: np.ndarray, offsets, ignore: Sequence[str]):
        """(pre, real): the first tool move of `offsets` from q_sol whose posture the planner's world
        admits, and the first only the real geometry admits (a held box just above the floor)."""
        real = None
        for off in offsets:
            cand = self.motions.offset_config(st_ik, q_sol, geo.level_z, off, ignore)
            if cand is None:
                continue
            if self.cx.valid(geo, geo.grasp)(cand):
                return cand, real
            if real is None:
                self.cx.val.sync(geo, geo.grasp)
                if self.cx.val.free(cand, geo.level_z):
                    real = cand
        return None, real

    def clear_at_end(self, step: Step, geo: GeoState) -> None:
        """The robot must end a manipulation touching nothing on the real geometry (what the
        validator checks after every step): a retreat that ends inside what was just put down
        fails here, and `manipulate` tries another base, instead of the whole plan failing
        validation after it was refined."""
        self.cx.val.sync(geo, geo.grasp)
        if not self.cx.val.free(geo.q, geo.level_z):
            raise StepFailure(f"the robot still touches something at the end of {step} (real geometry)",
                              Blocked(Kind.NO_RETREAT, obj=step.args[0]))

    def _lift_off(self, geo: GeoState, st_ik: State, q_sol: np.ndarray, up: np.ndarray, back: np.ndarray,
                  grasp: Grasp, touch: Sequence[str], obj: str) -> tuple[list, GeoState]:
        """Lift a just-grasped object off its support: straight up, else (a tall carton under
        the next shelf board) a little up and then back out along the approach."""
        names = grasp.names + tuple(touch)
        failure = StepFailure(f"IK found no lift pose for {obj}", Blocked(Kind.NO_RETREAT, obj=obj))
        # out of a shelf compartment: horizontally towards the arm's mount (checked on the real
        # geometry; the planner's inflated copy seldom admits a carton between two boards)
        p = self.cx.tool_pose(q_sol, geo.level_z).translation()
        mount = np.array([q_sol[0] + rm.ARM_MOUNT_X * math.cos(q_sol[2]), q_sol[1] + rm.ARM_MOUNT_X * math.sin(q_sol[2]), p[2]])
        out = mount - p
        out = out / max(float(np.linalg.norm(out)), 1e-6)
        candidates = [(up,), (0.5 * up,), (0.3 * up, 0.3 * up + back)]
        candidates += [(0.3 * up, 0.3 * up + d * out) for d in (0.3, 0.2)]
        fallback = None
        for moves in candidates:
            start, out, ok = geo, [], True
            for k, off in enumerate(moves):
                q = self.motions.offset_config(st_ik, q_sol, geo.level_z, off, names)
                if q is None:
                    ok = False
                    break
                try:
                    s, start = self.motions.straight(start, q, "retreat", grasp, grasp.names,
                                             contact=LIFT_CONTACT if k == 0 else 0.0)
                except StepFailure as f:
                    failure, ok = f, False
                    break
                out += s
            if ok:
                # the drive that follows plans on the inflated copy: prefer an end it admits
                if self.cx.valid(start, grasp)(start.q):
                    return out, start
                if fallback is None:
                    fallback = (out, start)
        if fallback is not None:
            return fallback
        raise failure

    def push(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """Push `o` next to `y`: the gripper takes `o` by its rim, the base drives with it held
        (it collides on the way) and sets it down on the floor beside `y`."""
        o, y, f = step.args
        segs, geo = self.manipulate(i, Step("pick_up", (o, f), 0.0), sym, sym_after, geo)
        s, geo = self.manipulate(i, Step("drop", (o, y, f), 0.0), sym, sym_after, geo)
        return segs + s, geo

