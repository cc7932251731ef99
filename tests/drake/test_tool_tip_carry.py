"""A held tool's tip pose at the assembly station's row of parts (refine.manip `_solve_tip`).

factory/6: the welder, taken from the table, fits none of the tuck postures, so the robot carries it
with the arm out. At every base by the assembly station that arm hits the station, so the tip IK
kept no solution and the weld failed; it now drives in with the welder raised above the part
(`_carry_arm`, as a held place's pre-place posture). factory/3: over the middle part, every welder
posture touched the planner's inflated copy of a neighbour (5 cm gaps, 2 cm inflation each side);
the tip posture is now checked on the real geometry, as its straight approach is.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import robot_model as rm
from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan
from planners.refine.motions import CARRY_TUCKS
from tamp.plan import Plan, Step
from tamp.scenes import load_scene

pytestmark = pytest.mark.drake


def _plan(scene, *specs: tuple) -> Plan:
    return Plan(tuple(Step(s[0], tuple(s[1:]), 0.0) for s in specs), scene.domain, scene.name, "")


def test_welder_carried_arm_out_welds_the_parts_factory_6():
    scene = load_scene("factory", 6)
    plan = _plan(scene, ("move_to", "table", "floor"), ("pick_from", "welder", "table", "floor"),
                 ("move_to", "assembly_station", "floor"),
                 ("weld", "part_1", "assembly_station", "floor", "welder"),
                 ("weld", "part_3", "assembly_station", "floor", "welder"))
    r = refine_plan(scene, plan, None, seed=0, time_limit=120, oracle=DrakeOracle(scene), simplify=False,
                    validate=True)
    # before: "IK cannot bring the tip of the held welder to part_1 from level floor"
    assert isinstance(r, RefinedPlan), str(r)
    carried = r.steps[1].after
    # the case this covers: the welder as held fits no travel posture, the arm stays out
    assert not any(np.allclose(carried.arm, a) for a in (rm.Q_TUCKED,) + CARRY_TUCKS)


def test_welder_reaches_the_middle_part_between_its_neighbours_factory_3():
    scene = load_scene("factory", 3)
    plan = _plan(scene, ("move_to", "long_shelf", "floor"), ("pick_from", "welder", "long_shelf", "floor"),
                 ("move_to", "assembly_station", "floor"),
                 ("weld", "part_2", "assembly_station", "floor", "welder"))
    r = refine_plan(scene, plan, None, seed=0, time_limit=120, oracle=DrakeOracle(scene), simplify=False,
                    validate=True)
    # before: "IK cannot bring the tip of the held welder to part_2 from level floor"
    assert isinstance(r, RefinedPlan), str(r)
