"""Motion refinement of a symbolic plan: every step becomes OMPL motions checked against Drake.

Each step is refined by the skill of its schema (planners.refine.skills: one module per
action family, one registry from schema name to skill). The skills run over the helpers the
Refiner composes, each with one job and given the StepContext (context.py: worlds, seeds,
deadline, memos) and the helpers it uses: motions (arm, drive, straight, hold), tip (held
things), placing, pull, manip (pick, place, press, operate, push), move (drives to the next
manipulation), tools (boards, fasteners, fuel), ramp (the ramp, things set aside), level
(doors, climbing, lifts, ramps), printer; common holds the constants, worlds the collision
worlds.

- move: base SE(2) path (arm tucked when the hand is empty, else the carry posture
  it has) to the base pose of the next manipulation at that place (look-ahead to
  the oracle's IK solution), or a free pose on a ring around the place; a
  BaseRoadmap is grown for a world state that is queried again, and a drive that
  one short search misses follows a route driven before (planners.routes).
- pick / place / press / operate (clean, apply, cut, weld, paint, fetch): the base
  at the oracle's IK solution (a short drive if it is elsewhere), arm to a
  pre-pose (the tool frame backed off along its axis: IK seeded from the solution),
  R^6 straight line then RRTConnect (whole body as a fallback), a straight approach
  and retreat checked on the real geometry, the grasp attached to the gripper
  (with what rests on the object), then the arm back to its travel posture.
  A held tool (clean, apply, cut, weld, paint) works with its far end: whole-body IK for the
  tool tip just above the target, from the grasp actually used (grasps.tool_tip_targets).
  Places re-solve IK from the real held grasp on more bases; picks / presses whose oracle
  base the inflated world rejects are re-solved on more bases; an arm motion whose start or
  goal only the real geometry admits is planned on the real geometry (re-checked at 1 cm).
- push_to / push_to_object: the gripper takes the object by its rim, the base drives with it
  held (colliding), and it is set down on the floor beside the target.
- open / close: the door swings with the robot clear of it; climb / lift / ramp:
  the base height changes (the climbable or platform ignored under the robot).

After each step the GeoState is updated. Refinements are cached by (step, the
geometric state before it, the look-ahead it depended on, seed). Failures are
`RefinementFailure`s naming the step, the reason and the fact to block (a typed
planners.blocked.Blocked).
"""

from __future__ import annotations

import time
from typing import Sequence

from drake_scenes.reach import DrakeOracle
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState
from planners.motion_plan import RefinedPlan, RefinedStep, RefinementFailure
from planners.refine.common import RefinementCache, RefineStats
from planners.refine.context import StepContext
from planners.refine.climb import DROPS, Climbing, climb_span, climb_spot_list, drop_lookahead
from planners.refine.level import Levels
from planners.refine.manip import Manip
from planners.refine.motions import Motions
from planners.refine.move import Moves
from planners.refine.placing import Placing
from planners.refine.printer import Printer
from planners.refine.pull import Pull
from planners.refine.tip import Held
from planners.refine.ramp import Ramps
from planners.refine.tools import Tools
from planners.refine.worlds import initial_geo
from planners.refine.skills import StepInput, family, skill_for, skill_of
from planners.validate import symbolic_states, validate_plan
from tamp.goals import Goal
from tamp.plan import Plan, Step
from tamp.scenes import Scene
from tamp.state import State

__all__ = ["Refiner", "refine_plan"]


class Refiner:
    """Refines the steps of one plan in one scene: each step by its schema's skill
    (planners.refine.skills), over helpers composed here, each with one job and its
    collaborators passed in (no cycles; all state in one StepContext):

        StepContext <- Motions <- Held <- Placing
                           ^        ^        ^
                           +------ Pull      |
                           +----------- Manip (Motions, Held, Placing, Pull)
                                     ^
                    Moves, Tools, Ramps (Motions, Held, Manip)
        Levels (Motions), Climbing (Motions, Levels' rise), Printer (StepContext)

    A skill's `run` receives this Refiner and calls the helper it needs (`ref.manip`, ...)."""

    def __init__(self, scene: Scene, oracle: DrakeOracle, seed: int, deadline: float, simplify: bool,
                 cache: RefinementCache | None):
        cx = self.cx = StepContext.create(scene, oracle, seed, deadline, simplify, cache)
        self.motions = Motions(cx)
        self.held = Held(cx, self.motions)
        self.placing = Placing(cx, self.held)
        self.pulls = Pull(cx, self.motions)
        self.manip = Manip(cx, self.motions, self.held, self.placing, self.pulls)
        self.moves = Moves(cx, self.motions, self.held, self.manip)
        self.tools = Tools(cx, self.motions, self.held, self.manip)
        self.ramps = Ramps(cx, self.motions, self.held, self.manip)
        self.levels = Levels(cx, self.motions)
        self.climbing = Climbing(cx, self.motions, self.levels.rise)
        self.printer = Printer(cx)

    @property
    def scene(self) -> Scene:
        return self.cx.scene

    @property
    def oracle(self) -> DrakeOracle:
        return self.cx.oracle

    @property
    def stats(self) -> RefineStats:
        return self.cx.stats

    def refine_step(self, i: int, steps: Sequence[Step], syms: Sequence[State], geo: GeoState) -> tuple[list, GeoState]:
        """The motions of step i from geometric state `geo`, and the state after them."""
        self.cx.steps, self.cx.syms, self.cx.index = tuple(steps), tuple(syms), i
        return skill_of(steps[i]).refine(self, StepInput(i, steps, syms, geo))


# ------------------------------------------------------------------------------- entry point


def _lookahead(steps: Sequence[Step], i: int) -> tuple:
    """The following steps a refinement of step i may depend on (a move: up to the next
    manipulation, over the steps its look-ahead passes, doors and climbing up; a climbable's
    drop, or a move to it: the steps taken from its top)."""
    if steps[i].action in DROPS:
        return drop_lookahead(steps, i)
    if family(steps[i].action) != "move":
        return ()
    out = []
    for j in range(i + 1, len(steps)):
        s = steps[j]
        out.append((s.action, s.args))
        sk = skill_for(s.action)
        if sk is None or not sk.transparent:
            out += drop_lookahead(steps, j)
            break
    return tuple(out)


def _climb_span(ref: Refiner, one, steps: Sequence[Step], syms: Sequence[State], i: int, end: int,
                geo: GeoState) -> list[tuple[list, GeoState]]:
    """Steps i..end (a climbable's drop to its climb down) refined for each spot the climbable may
    go (climb_spot_list), the first whose climb and steps from its top all refine; else the
    StepFailure of the spot whose refinement got furthest (`step_index`; `partial`, the (segments,
    state) of the steps before it)."""
    spots = climb_spot_list(ref.cx, steps, syms, i, geo)
    best = None
    for spot in spots or [None]:
        ref.cx.forced_spot = spot
        out, g, j = [], geo, i
        try:
            for j in range(i, end + 1):
                segs, g = one(j, g)
                out.append((segs, g))
            return out
        except StepFailure as f:
            if f.kind is Kind.TIMEOUT:
                best = (j, f, out)
                break
            if best is None or j > best[0]:
                best = (j, f, out)
        finally:
            ref.cx.forced_spot = None
    j, f, out = best
    f.step_index, f.partial = j, out
    raise f


def refine_plan(scene: Scene, plan: Plan, goal: Goal | None = None, seed: int = 0, time_limit: float = 30.0,
                cache: RefinementCache | None = None, oracle: DrakeOracle | None = None,
                simplify: bool = True, validate: bool = True, start: GeoState | None = None
                ) -> RefinedPlan | RefinementFailure:
    """Refine every step of `plan` into motions; validated on the real geometry when `validate`.

    Deterministic for a seed. `simplify`: full path simplification (the final plan);
    False gives the cheap in-search shortening. A plan that fails validation is
    returned as a RefinementFailure, never as a RefinedPlan.
    """
    if not (time_limit > 0):
        raise ValueError(f"time_limit must be a positive number of seconds, got {time_limit!r}")
    t0 = time.perf_counter()
    oracle = oracle or DrakeOracle(scene)
    syms = symbolic_states(scene, plan)
    ref = Refiner(scene, oracle, seed, t0 + time_limit, simplify, cache)
    geo = start or initial_geo(scene)
    initial = geo
    done: list[RefinedStep] = []
    clock = 0.0

    def one(i: int, geo: GeoState) -> tuple[list, GeoState]:
        """Step i refined from `geo` (or read from the cache); a StepFailure when it cannot be."""
        step = plan.steps[i]
        key = (step.action, step.args, geo.key(), _lookahead(plan.steps, i), seed, simplify, ref.cx.forced_spot)
        hit = cache.get(key) if cache is not None else None
        if hit is not None:
            ref.stats.cache_hits += 1
            return hit
        segs, after = ref.refine_step(i, plan.steps, syms, geo)
        if cache is not None:
            cache.put(key, (tuple(segs), after))
        return segs, after

    i = 0
    while i < len(plan.steps):
        end = climb_span(plan.steps, i)
        try:
            if end is None:
                refined = [one(i, geo)]
            else:
                refined = _climb_span(ref, one, plan.steps, syms, i, end, geo)
        except StepFailure as f:
            at = getattr(f, "step_index", i)
            for k, (segs, after) in enumerate(getattr(f, "partial", ())):
                done.append(RefinedStep(plan.steps[i + k], tuple(segs), after, clock))
                clock += done[-1].duration
            stats = ref.stats.as_dict()
            stats["refine_s"] = round(time.perf_counter() - t0, 4)
            return RefinementFailure(at, plan.steps[at], f.reason, f.blocked, tuple(done), stats)
        for segs, after in refined:
            rs = RefinedStep(plan.steps[i], tuple(segs), after, clock)
            clock += rs.duration
            done.append(rs)
            geo = after
            ref.stats.steps += 1
            i += 1
    stats = ref.stats.as_dict()
    stats["refine_s"] = round(time.perf_counter() - t0, 4)
    out = RefinedPlan(plan, tuple(done), initial, seed, stats)
    if validate:
        rep = validate_plan(scene, out, goal, syms[1:])
        stats["validation_s"] = round(rep.seconds, 4)
        if not rep.ok:
            last = len(plan.steps) - 1
            return RefinementFailure(max(last, 0), plan.steps[last] if plan.steps else Step("none", (), 0.0),
                                     "validation failed: " + "; ".join(rep.failures[:5]), Blocked(Kind.INVALID_PLAN), tuple(done),
                                     stats)
    return out
