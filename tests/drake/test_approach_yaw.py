"""A drive that ends a full turn away from the target's yaw (an unwrapped path) must not make the
straight approach spin the base a turn with the arm out: factory/10 fix_board's pick of the nail
from the stool failed so ('the approach motion collides'), on whichever side the stool stood."""

from __future__ import annotations

import math
import time

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.refine import Refiner, initial_geo, symbolic_states
from tamp.plan import Step
from tamp.scenes import load_scene

from _plans import as_plan  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake

PRESS = (("move_to", ("light_switch", "floor")), ("switch_off", ("light_switch", "floor")))


def test_approach_keeps_the_base_still_after_an_unwrapped_drive():
    scene = load_scene("home", 1)
    plan = as_plan(scene, [Step(a, args, 1.0) for a, args in PRESS])
    syms = symbolic_states(scene, plan)
    ref = Refiner(scene, DrakeOracle(scene), 0, time.perf_counter() + 60, False, None)

    real_drive = ref.motions.drive

    def drive(geo, base, place, ignored=()):
        # the same pose, its yaw written a turn lower (as an RRT path unwrapped across +-pi ends)
        segs, g = real_drive(geo, base, place, ignored)
        return segs, g.with_q([g.q9[0], g.q9[1], g.q9[2] - 2 * math.pi, *g.q9[3:]])

    ref.motions.drive = drive
    segs, _ = ref.refine_step(1, plan.steps, syms, initial_geo(scene))
    straight = [s for s in segs if s.kind in ("approach", "retreat")]
    assert straight
    for s in straight:
        yaws = s.path.waypoints[:, 2]
        assert abs(yaws[-1] - yaws[0]) < 0.1, (s.kind, yaws)
