"""The validator on climbing (issue 20): a robot raised beside a climbable, or with its chassis
inside one, is rejected; one standing on the chair's top, every wheel on it, passes; and a plan that
fetches the chair, climbs it for the milk on the fridge and climbs down validates."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import robot_model as rm
from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.paths import Path
from planners.refine import initial_geo, refine_plan
from planners.validate import ValidationSync, _may_touch, _support_error
from tamp.plan import Plan, Step
from tamp.scenes import load_scene
from tamp.state import Pose

pytestmark = pytest.mark.drake

CHAIR = Pose(3.0, 3.0, 0.0, 0.5)     # in the open, turned


@pytest.fixture(scope="module")
def home1():
    scene = load_scene("home", 1)
    return scene, initial_geo(scene).with_poses({"chair": CHAIR})


def _seg(x, y, yaw, z, kind="arm", end=None):
    q = np.r_[x, y, yaw, rm.Q_TUCKED]
    q1 = q if end is None else np.r_[end, rm.Q_TUCKED]
    return SimpleNamespace(kind=kind, level_z=z, ignored=(), path=Path(np.array([q, q1])))


def test_a_robot_raised_beside_the_chair_stands_on_nothing(home1):
    scene, geo = home1
    # the old climb: at the chair's height anywhere beside it
    err = _support_error(scene, _seg(CHAIR.x + 1.3, CHAIR.y, 0.0, 0.45), geo)
    assert err is not None and "over nothing" in err


def test_on_the_chairs_top_every_wheel_must_rest_on_it(home1):
    scene, geo = home1
    assert _support_error(scene, _seg(CHAIR.x, CHAIR.y, CHAIR.yaw, 0.45), geo) is None
    # 5 cm to the side: the wheels' outer faces overhang the 0.7 m top by 3.5 cm
    side = np.array([-np.sin(CHAIR.yaw), np.cos(CHAIR.yaw)]) * 0.05
    err = _support_error(scene, _seg(CHAIR.x + side[0], CHAIR.y + side[1], CHAIR.yaw, 0.45), geo)
    assert err is not None and "3.5 cm off its top" in err
    # a quarter turn ends with the wheels on the square top again, but it turned up there
    turned = (CHAIR.x, CHAIR.y, CHAIR.yaw + np.pi / 2)
    err = _support_error(scene, _seg(CHAIR.x, CHAIR.y, CHAIR.yaw, 0.45, "base", end=turned), geo)
    assert err is not None and "cannot drive or turn up there" in err
    # rising beside it, or driving onto it, is the climb itself
    assert _support_error(scene, _seg(CHAIR.x + 0.95, CHAIR.y + 0.5, CHAIR.yaw, 0.27, "climb"), geo) is None


def test_the_chair_the_robot_stands_on_is_checked_not_ignored(home1):
    scene, geo = home1
    on_chair = geo.with_level("chair", 0.45, ("chair",))
    seg = SimpleNamespace(kind="arm", level_z=0.45, ignored=("chair",), path=Path(np.zeros((2, 9))))
    assert "chair" not in _may_touch(scene, seg, on_chair)
    # the chassis 35 cm inside the chair (the old climb let this through, the chair ignored)
    sync = ValidationSync(scene)
    q = np.r_[CHAIR.x, CHAIR.y, CHAIR.yaw, rm.Q_TUCKED]
    sync.sync(on_chair, None, ("chair",))
    assert sync.free(q, 0.1)
    sync.sync(on_chair.with_level("chair", 0.45, ()), None)
    assert not sync.free(q, 0.1)
    assert sync.free(q, 0.45)          # on its top: the wheels clear it by their lift


@pytest.mark.slow
def test_fetching_the_chair_and_climbing_it_for_the_milk_validates():
    scene = load_scene("home", 1)
    S = lambda a, *args: Step(a, tuple(args), 3.0)  # noqa: E731
    plan = Plan((S("move_to_object", "chair", "floor"), S("pick_up", "chair", "floor"),
                 S("move_to", "fridge", "floor"), S("drop_climbable", "chair", "fridge", "floor"),
                 S("climb_up", "chair", "fridge", "floor"), S("pick_from", "milk", "fridge", "chair"),
                 S("climb_down", "chair", "floor")), "home", scene.name, "")
    out = refine_plan(scene, plan, None, time_limit=120.0, oracle=DrakeOracle(scene, cache=False))
    assert isinstance(out, RefinedPlan), out
    up = out.steps[4]
    chair = up.after.poses["chair"]
    assert up.after.level == "chair" and np.allclose(up.after.base[:2], (chair.x, chair.y))
    assert out.steps[5].after.grasp is not None and out.steps[5].after.grasp.name == "milk"
    assert out.final.level == "floor" and out.final.level_z == 0.0
