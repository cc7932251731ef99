"""Full simplification of an accepted plan's paths in place (no motion is planned again).

Each free-space segment (base, arm, whole body) is shortcut against the inflated planning
geometry of the world it runs in (the one the validator replays it in: the state before
the step until the hand changes, the state after it from then on, with the segment's own
held object and ignored bodies). Endpoints never move, so every step still joins the next;
approach / retreat / climb / lift / hold segments are kept as planned (straight or
contact motions), and so are motions whose ends the inflated copy rejects (no margin to cut into). Durations follow the shorter paths; the result still has to pass the
validator like any plan.
"""

from __future__ import annotations

import dataclasses
import time

from planners.motion_plan import RefinedPlan, RefinedStep, Segment
from planners.paths import EdgeChecker, simplify
from planners.refine.common import SPEEDS
from planners.refine.worlds import fast_sync
from tamp.scenes import Scene

SIMPLIFIED_KINDS = ("base", "arm", "whole_body")
RESOLUTION = 0.02   # the edge check of in-search planning (the validator re-checks at 1 cm on the real geometry)
# shortcut budget per segment (bench/simplify_budget.py): the paths were already shortened in
# search, and 120 tries with a patience of 30 cost about 1.8 s on a 4-step plan to save 0.2-0.6 s
# of execution; 40 tries, patience 10, cost a quarter of that and keep about half the saving
ITERATIONS = 40
PATIENCE = 10


@dataclasses.dataclass(frozen=True)
class SimplifyReport:
    """What simplification did: segments shortened, seconds of execution saved, wall time."""

    segments: int = 0
    shortened: int = 0
    saved_s: float = 0.0
    seconds: float = 0.0
    complete: bool = True       # False: the deadline stopped it part way (the rest kept as planned)


def simplify_refined(scene: Scene, refined: RefinedPlan, seed: int = 0, deadline: float = float("inf"),
                     iterations: int = ITERATIONS, patience: int = PATIENCE) -> tuple[RefinedPlan, SimplifyReport]:
    """`refined` with its free-space segments shortcut in place (at most `iterations` shortcut tries
    per segment, stopping after `patience` tries without gain); stops (keeping the rest) at `deadline`."""
    t0 = time.perf_counter()
    sync = fast_sync(scene)
    fc = sync.fc
    before = refined.initial
    steps: list[RefinedStep] = []
    clock = 0.0
    segments = shortened = 0
    saved = 0.0
    complete = True
    for i, rs in enumerate(refined.steps):
        changed = False
        segs: list[Segment] = []
        for k, seg in enumerate(rs.segments):
            changed = changed or seg.grasp != before.grasp
            w = seg.path.waypoints
            if seg.kind not in SIMPLIFIED_KINDS or len(w) < 3 or seg.surface:   # (a ramp drive: one straight edge)
                segs.append(seg)
                continue
            if time.perf_counter() > deadline:
                complete = False
                segs.append(seg)
                continue
            segments += 1
            sync.sync(rs.after if changed else before, seg.grasp, seg.ignored)
            z = seg.level_z
            # a drive is stepped by how far it sweeps the robot, as it was planned (planners.refine.motions.Motions.drive)
            reach = fc.reach_radius(w[0], z) if seg.kind == "base" else None
            ec = EdgeChecker(lambda q, z=z: fc.free(q, z), RESOLUTION, reach)
            if not (ec.state(w[0]) and ec.state(w[-1])):
                # a motion whose ends only the real geometry admits (planned there: close to a
                # shelf board) has no margin to shortcut into; it is kept as planned
                segs.append(seg)
                continue
            path = simplify(seg.path, ec, seed=(seed * 7919 + 101 * i + k) % (2**31 - 2), iterations=iterations,
                            patience=patience)
            times = path.timestamps(*SPEEDS)
            if float(times[-1]) < seg.duration - 1e-9:
                shortened += 1
                saved += seg.duration - float(times[-1])
                seg = dataclasses.replace(seg, path=path, duration=float(times[-1]),
                                          times=tuple(float(t) for t in times))
            segs.append(seg)
        new = RefinedStep(rs.step, tuple(segs), rs.after, clock)
        clock += new.duration
        steps.append(new)
        before = rs.after
    out = RefinedPlan(refined.plan, tuple(steps), refined.initial, refined.seed, dict(refined.stats))
    return out, SimplifyReport(segments, shortened, saved, time.perf_counter() - t0, complete)


__all__ = ["SimplifyReport", "simplify_refined"]
