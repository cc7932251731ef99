"""The base's stance on a ramp (tamp.stance): both axles' wheels rest on the support under them."""

from __future__ import annotations

import math

import pytest

from tamp.scenes import initial_state, load_scene
from tamp.stance import WHEELS, RampSurface, ramp_stance, ramp_surface

# a ramp 2.3 m long rising 1.0 m along +x from (0, 0), an upper level at 1.0 m from 1.22 m on
SURF = RampSurface("ramp", 0.0, 0.0, 0.0, 2.3, 2.3, 1.0, 0.0, "upper", 1.0, 1.22)
R = WHEELS.radius + WHEELS.lift
SLOPE = math.atan2(1.0, 2.3)


def _centres(x: float, yaw: float = 0.0):
    """(s, z) of the front and rear wheel centres at the stance at (x, 0, yaw)."""
    st = ramp_stance(SURF, x, 0.0, yaw)
    sign = 1.0 if math.cos(yaw) > 0 else -1.0
    c, s = math.cos(st.pitch), math.sin(st.pitch)
    out = []
    for ax in (WHEELS.axle_x, -WHEELS.axle_x):
        out.append((x + sign * (ax * c - WHEELS.centre_z * s), st.z + ax * s + WHEELS.centre_z * c))
    return st, out


def _to_slope(p) -> float:
    """Distance of (s, z) above the slope's line z = h (s + l/2) / l."""
    return (p[1] - (p[0] + 1.15) * math.tan(SLOPE)) * math.cos(SLOPE)


def test_on_the_floor_and_the_level_the_base_is_flat():
    st = ramp_stance(SURF, -2.5, 0.0, 0.0)
    assert (st.z, st.pitch) == pytest.approx((0.0, 0.0), abs=1e-9)
    st = ramp_stance(SURF, 2.5, 0.0, 0.0)
    assert st.z == pytest.approx(1.0) and st.pitch == pytest.approx(0.0, abs=1e-9)


def test_on_the_slope_both_axles_rest_on_it():
    st, (front, rear) = _centres(0.0)
    assert st.pitch == pytest.approx(SLOPE)
    assert _to_slope(front) == pytest.approx(R) and _to_slope(rear) == pytest.approx(R)


def test_at_the_foot_the_rear_axle_rests_on_the_floor_and_the_front_on_the_slope():
    st, (front, rear) = _centres(-1.2)
    assert 0.0 < st.pitch < SLOPE
    assert rear[1] == pytest.approx(R)                 # on the floor
    assert _to_slope(front) == pytest.approx(R)        # on the slope


def test_at_the_crest_the_front_axle_rests_on_the_level_and_the_rear_on_the_slope():
    st, (front, rear) = _centres(1.15)
    assert 0.0 < st.pitch < SLOPE
    assert front[1] == pytest.approx(1.0 + R)          # on the level's top
    assert _to_slope(rear) == pytest.approx(R)


def test_facing_down_the_ramp_the_nose_points_down_at_the_same_height():
    up, down = ramp_stance(SURF, 0.0, 0.0, 0.0), ramp_stance(SURF, 0.0, 0.0, math.pi)
    assert down.pitch == pytest.approx(-up.pitch) and down.z == pytest.approx(up.z)
    st, (front, rear) = _centres(-1.2, math.pi)         # the foot, driving down: nose on the floor
    assert st.pitch < 0.0 and front[1] == pytest.approx(R)


def test_no_wheel_sinks_into_the_profile_anywhere_along_the_ramp():
    for k in range(-300, 301):
        x = k / 100.0
        _, centres = _centres(x)
        for s, z in centres:
            # the profile's point under the wheel is never nearer than its radius (sampled)
            near = min(math.hypot(s - p, z - SURF.height_at(p)) for p in [s + d / 200.0 for d in range(-40, 41)])
            assert near >= R - 1e-6, (x, s, z)


def test_a_base_across_or_beside_the_ramp_has_no_stance():
    with pytest.raises(ValueError, match="not along ramp"):
        ramp_stance(SURF, 0.0, 0.0, 0.3)
    with pytest.raises(ValueError, match="overhangs"):
        ramp_stance(SURF, 0.0, 1.0, 0.0)


def test_ramp_surface_finds_the_upper_level_against_the_ramps_high_end():
    scene = load_scene("factory", 7)
    st = initial_state(scene)
    surf = ramp_surface(scene.catalogue, st.poses, "ramp")
    up = scene.poses["upper_floor"]
    assert surf.upper == "upper_floor" and surf.upper_z == pytest.approx(1.0)
    # the level's side (x = 10.25 - 1.75) lies upper_s along the ramp from its centre
    assert surf.x + surf.upper_s * math.cos(surf.yaw) == pytest.approx(up.x - 1.75)
    with pytest.raises(ValueError, match="not a ramp"):
        ramp_surface(scene.catalogue, st.poses, "upper_floor")


# ---- standing on a climbable's top (tamp.stance.top_bases) ------------------------------------

def test_the_chair_ladder_and_step_platform_hold_the_base_and_the_old_stool_does_not():
    from tamp.stance import holds_base
    home = load_scene("home", 1).catalogue
    factory = load_scene("factory", 1).catalogue
    assert holds_base(home["chair"].size)          # 0.7 x 0.7 m: 1.5 cm to spare across
    assert holds_base(factory["ladder"].size)      # 0.7 x 0.9 m
    assert holds_base(home["stool"].size) and holds_base(factory["stool"].size)   # grown to 0.72 m
    assert not holds_base((0.27, 0.27, 0.4))       # DOMAIN_FACTS' stool: the wheels touch 0.67 m apart


def test_a_base_off_the_centre_of_a_top_has_a_wheel_off_it_by_the_distance_it_overhangs():
    from tamp.stance import contacts_outside
    size = (0.7, 0.7)
    assert contacts_outside(0.0, 0.0, 0.0, size, (0.0, 0.0, 0.0)) == 0.0
    # 5 cm to the left: the left wheels' outer faces (0.335 m out) reach 0.385 m, 3.5 cm past the edge
    assert contacts_outside(0.0, 0.0, 0.0, size, (0.0, 0.05, 0.0)) == pytest.approx(0.035)
    # turned a quarter on a 0.7 x 0.9 m top: the wheels then span its 0.7 m side along the heading
    assert contacts_outside(0.0, 0.0, 0.0, (0.7, 0.9), (0.0, 0.0, math.pi / 2)) == 0.0
    # the top's own yaw turns its outline: a 45-degree turn puts every wheel's outer corner off it
    assert contacts_outside(0.0, 0.0, math.pi / 4, size, (0.0, 0.0, 0.0)) > 0.05


def test_a_climbable_has_one_base_on_its_top_heading_along_its_x_axis():
    from tamp.stance import top_bases
    from tamp.state import Pose
    assert top_bases((0.7, 0.7, 0.45), Pose(2.0, 3.0, 0.0, 0.4)) == [(2.0, 3.0, 0.4)]
    assert top_bases((0.27, 0.27, 0.4), Pose(2.0, 3.0, 0.0, 0.4)) == []
