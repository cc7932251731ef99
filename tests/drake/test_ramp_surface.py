"""Driving up a ramp on its surface (issue 20): the base's height and pitch follow the slope, every
wheel within 1 cm of the support under it, nothing inside the ramp; the old model (pieces at one
height each, the ramp ignored) puts a wheel into the slope and the validator rejects it."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import robot_model as rm
from drake_scenes.reach import DrakeOracle
from drake_scenes.world import build_world
from planners import validate
from planners.geo_drake import rest_transform
from planners.motion_plan import RefinedPlan, RefinedStep, Segment
from planners.paths import Path
from planners.refine import Refiner, initial_geo
from planners.surface import samples, stance_at, surface_of
from planners.validate import validate_plan
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene
from tamp.stance import Stance

pytestmark = pytest.mark.drake

TOL = 0.01


@pytest.fixture(scope="module")
def drive():
    """factory/7 (its ramp already stands against the upper level): drive_up refined, as a one-step plan."""
    scene = load_scene("factory", 7)
    oracle = DrakeOracle(scene, cache=False)
    state = initial_state(scene)
    sym_after = state.replace(remove=[("robot_on", "floor")], add=[("robot_on", "upper_floor")])
    step = Step("drive_up", ("ramp", "floor", "upper_floor"), 5.0)
    ref = Refiner(scene, oracle, 0, time.perf_counter() + 60.0, False, None)
    geo0 = initial_geo(scene)
    segs, after = ref.levels.ramp_drive(step, state, sym_after, geo0, up=True)
    plan = Plan((step,), "factory", scene.name, "drive up")
    refined = RefinedPlan(plan, (RefinedStep(step, tuple(segs), after),), geo0)
    return scene, refined, sym_after


def _wheel_distances(scene, geo, seg, stance) -> list[float]:
    """Signed distances (m) from each wheel to the nearest of the ramp, the floor and the upper
    level, at 1 cm steps along `seg`, the base at `stance(q)`."""
    w = build_world(scene)
    ctx = w.new_context()
    w.set_object_pose("ramp", rest_transform(geo, "ramp"), ctx)
    insp = w.query_object(ctx).inspector()
    wheels = [g for g in w.robot_geometry_ids if "wheel" in insp.GetName(g)]
    support = [g for n in ("ramp", "floor", "upper_floor") for g in w.geometry_ids[n]]
    out = []
    for _, q in samples(seg.path.waypoints):
        st = stance(q)
        w.set_robot(q, st.z, ctx, pitch=st.pitch)
        qo = w.query_object(ctx)
        out += [min(qo.ComputeSignedDistancePairClosestPoints(g, h).distance for h in support) for g in wheels]
    return out


def _surface_seg(refined) -> Segment:
    (seg,) = [s for s in refined.steps[0].segments if s.surface]
    return seg


def test_the_planned_drive_follows_the_surface_and_passes_the_validator(drive):
    scene, refined, sym_after = drive
    seg = _surface_seg(refined)
    assert seg.surface == "ramp" and "ramp" not in seg.ignored
    w = seg.path.waypoints
    assert w[0][2] == w[-1][2]                  # straight up, never turning on the ramp
    geo = refined.steps[0].after
    surf = surface_of(scene, geo, "ramp")
    pitches = [stance_at(surf, q).pitch for _, q in samples(seg.path.waypoints)]
    assert max(pitches) == pytest.approx(math.atan2(1.0, 2.3), abs=1e-6)   # up the slope, nose up
    d = _wheel_distances(scene, geo, seg, lambda q: stance_at(surf, q))
    assert min(d) >= 0.0 and max(d) <= TOL                                   # on it, never in it
    rep = validate_plan(scene, refined, None, [sym_after])
    assert rep.ok, str(rep)


def _old_model(scene, refined) -> RefinedPlan:
    """The drive as it was planned before: 12 pieces, each at the height of the highest support
    under the base's front along it, the ramp ignored."""
    rs = refined.steps[0]
    seg = _surface_seg(refined)
    surf = surface_of(scene, rs.after, "ramp")
    a, b = seg.path.waypoints
    half = 0.5 * rm.BASE_FOOTPRINT[0]

    def height(q) -> float:
        s, _ = surf.along(q[0], q[1])
        return surf.height_at(min(s + half, surf.upper_s - 1e-6))

    pieces = []
    for k in range(12):
        qa, qb = a + k / 12 * (b - a), a + (k + 1) / 12 * (b - a)
        z = max(height(qa), height(qb))
        pieces.append(Segment("climb", Path(np.array([qa, qb])), 0.3, z, None, ("ramp",), "straight", (0.0, 0.3)))
    segs = [s for s in rs.segments if not s.surface] + pieces
    return dataclasses.replace(refined, steps=(dataclasses.replace(rs, segments=tuple(segs)),))


def test_the_old_constant_height_pieces_put_a_wheel_into_the_slope_and_are_rejected(drive):
    scene, refined, sym_after = drive
    old = _old_model(scene, refined)
    geo = old.steps[0].after
    pieces = [s for s in old.steps[0].segments if s.kind == "climb"]
    # the premise: some piece has a wheel more than 1 cm inside the ramp
    worst = min(min(_wheel_distances(scene, geo, p, lambda q, z=p.level_z: Stance(z, 0.0))) for p in pieces)
    assert worst < -TOL
    rep = validate_plan(scene, old, None, [sym_after])
    assert not rep.ok
    assert any("climb segment" in f and "collides on the real geometry" in f for f in rep.failures), str(rep)


def test_a_stance_off_the_surface_is_caught_by_the_wheel_check(drive, monkeypatch):
    """The validator measures the wheels' gaps with Drake, not with the stance's arithmetic: a
    stance 3 cm too high (no collision at all; the wheels 3.5 cm up with their lift) still fails."""
    scene, refined, sym_after = drive
    real = validate.stance_at
    monkeypatch.setattr(validate, "stance_at", lambda surf, q: Stance(real(surf, q).z + 0.03, real(surf, q).pitch))
    rep = validate_plan(scene, refined, None, [sym_after])
    assert any("above its support by 3.5 cm" in f for f in rep.failures), str(rep)


def test_a_surface_segment_round_trips_and_old_segments_load_without_one(drive):
    _, refined, _ = drive
    seg = _surface_seg(refined)
    assert Segment.from_dict(seg.to_dict()).to_dict() == seg.to_dict()
    d = seg.to_dict()
    del d["surface"]
    assert Segment.from_dict(d).surface is None
    again = RefinedPlan.from_json(refined.to_json())
    assert _surface_seg(again).surface == "ramp"


def test_the_anchored_worlds_have_no_pitch_joint_and_the_real_one_has():
    """IK and the planner's level-ground checker run on worlds without the pitch joint (their
    programs as before the ramp's surface was followed); the validator's world pitches the base."""
    from drake_scenes.collision import FastChecker
    from drake_scenes.world import build_world
    from tamp.scenes import load_scene

    scene = load_scene("factory", 1)
    real = build_world(scene)
    assert real.robot.pitch_joint is not None
    ctx = real.new_context()
    real.set_robot(np.r_[0.0, 0.0, 0.0, np.zeros(6)], 0.3, ctx, pitch=0.2)
    fast = FastChecker(scene)
    assert fast.world.robot.pitch_joint is None
    with pytest.raises(ValueError, match="without the pitch joint"):
        fast.world.set_robot(np.zeros(9), 0.0, pitch=0.1)
