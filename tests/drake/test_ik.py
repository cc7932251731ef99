"""ArmIK: solutions meet their targets (checked by forward kinematics), wrap, and are cached on disk."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import grasps as gr
from drake_scenes.ik import ArmIK, wrap_angles
from drake_scenes.reach import DrakeOracle
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def oracle():
    scene = load_scene("home", 1)
    return DrakeOracle(scene, cache=False), initial_state(scene)


def test_wrap_angles():
    q = wrap_angles(np.array([0.0, math.pi + 0.1, -3 * math.pi, 7.0]))
    assert np.all(q >= -math.pi) and np.all(q < math.pi)
    assert q[1] == pytest.approx(-math.pi + 0.1)


def test_grasp_solution_meets_its_target(oracle):
    o, state = oracle
    world, ik = o._ik(state)
    ans = o.grasp(state, "cube_red", "floor", None)
    assert ans.ok
    sol = ans.solution
    target = next(t for t in gr.grasp_targets(state.catalogue["cube_red"], state.poses["cube_red"])
                  if t.label == sol.target)
    assert all(-math.pi <= v < math.pi for v in sol.arm_q)
    world.set_robot(sol.q9, sol.level_z, ik.context)
    X = world.robot.tool_frame.CalcPoseInWorld(world.plant_context(ik.context))
    p = X.translation()
    assert np.all(p >= np.array(target.lower) - 1e-4) and np.all(p <= np.array(target.upper) + 1e-4)
    assert X.rotation().matrix()[:, 2] @ np.array([0, 0, -1.0]) > math.cos(gr.ANGLE_TOL) - 1e-4


def test_unreachable_target_gives_none(oracle):
    o, state = oracle
    _, ik = o._ik(state)
    high = gr._box_target("high", (3.0, 5.0, 2.3), (0.01, 0.01, 0.01))
    assert ik.reach([high], 0.0, seed=0, max_bases=2) is None


def test_same_seed_same_answer(oracle):
    o, state = oracle
    a = o.grasp(state, "apple", "floor", None).solution
    b = DrakeOracle(o.scene, cache=False).grasp(state, "apple", "floor", None).solution
    assert a == b


def test_answers_are_cached_on_disk(tmp_path, monkeypatch):
    monkeypatch.setenv("TOOLNET_CACHE", str(tmp_path))
    scene = load_scene("home", 1)
    state = initial_state(scene)
    first = DrakeOracle(scene)
    ans = first.grasp(state, "banana", "floor", None)
    assert first.misses == 1 and first.cache_path.exists() and first.cache_path.parent == tmp_path
    second = DrakeOracle(scene)
    again = second.grasp(state, "banana", "floor", None)
    assert second.hits == 1 and second.misses == 0
    assert again == ans


def test_out_of_reach_never_rejects_a_reachable_target():
    """The reach bound that skips IK: no posture's tool point is ever called out of reach from its
    base, and a point well beyond the arm (2 m over the shoulder) is."""
    import math

    from drake_scenes.grasps import ToolTarget
    from drake_scenes.ik import ARM_REACH, out_of_reach
    from drake_scenes.world import build_world
    from tamp.scenes import load_scene

    world = build_world(load_scene("home", 1))
    ctx = world.new_context()
    rng = np.random.default_rng(5)
    for _ in range(2000):
        base = (rng.uniform(1, 5), rng.uniform(1, 5), rng.uniform(-math.pi, math.pi))
        z = rng.uniform(0.0, 1.0)
        world.set_robot(np.r_[base, rng.uniform(-math.pi, math.pi, 6)], z, ctx)
        p = world.tool_pose(ctx).translation()
        assert not out_of_reach(ToolTarget("p", tuple(p - 1e-4), tuple(p + 1e-4)), base, z)
    far = ToolTarget("high", (2.3, 3.0, 2.5), (2.35, 3.05, 2.6))
    assert out_of_reach(far, (2.0, 3.0, 0.0), 0.0)
    assert not out_of_reach(far, (2.0, 3.0, 0.0), 1.5)          # from a raised level it is near
    assert 1.0 < ARM_REACH < 1.1


def test_fixed_base_ik_does_not_depend_on_how_many_turns_the_base_has_made(oracle):
    """A refined plan's base yaw is unwrapped along its drives (home/1 bottles_in_dumpster reached
    the grey bottle's base at 0.12 + 4 pi rad after a dozen drives): fixed-base IK at that base
    answers as at the same heading within +-pi, beyond the base joint's +-4 pi limit too."""
    o, state = oracle
    world, ik = o._ik(state)
    sol = o.grasp(state, "cube_red", "floor", None).solution
    assert sol is not None
    target = next(t for t in gr.grasp_targets(state.catalogue["cube_red"], state.poses["cube_red"])
                  if t.label == sol.target)
    ik.ignore(o._ids(world, ("cube_red",)))
    try:
        for turns in (0, 1, 2, 3, -3):
            base = (sol.base[0], sol.base[1], sol.base[2] + 2 * math.pi * turns)
            again = ik.solve_fixed_base(target, base, sol.level_z, seeds=[np.asarray(sol.arm_q)])
            assert again is not None, f"no IK at the same base turned {turns} times"
            assert again.base == pytest.approx(base)
            world.set_robot(np.r_[sol.base, again.arm_q], sol.level_z, ik.context)
            p = world.tool_pose(ik.context).translation()
            assert np.all(p >= np.array(target.lower) - 1e-4) and np.all(p <= np.array(target.upper) + 1e-4)
    finally:
        ik.ignore(())
