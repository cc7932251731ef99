"""A door's swing is checked against everything in its sweep (issue 20): the fridge's door of
home/1 swinging through a box standing in front of it fails its refinement (the search must
clear the sweep first) and is rejected by the validator; with the box out of the way it passes."""

from __future__ import annotations

import dataclasses
import time

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.blocked import Kind
from planners.door_sweep import swing_hits
from planners.motion_plan import RefinedPlan
from planners.refine import Refiner, StepFailure, initial_geo
from planners.validate import validate_plan
from tamp.plan import Step
from tamp.scenes import load_scene
from tamp.state import Pose

from _plans import refine_steps  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake

# in front of home/1's fridge (x 0.025..0.775, y 8.2..9.0, hinge at its front's south edge): the
# leaf's quarter circle passes through a box here, while the closed and the open leaf clear it
IN_SWEEP = Pose(1.18, 8.6, 0.0, 0.0)


@pytest.fixture(scope="module")
def home1():
    return load_scene("home", 1)


def _box_moved(geo, pose):
    return geo.with_poses({"box": pose})


def test_the_sweep_finds_the_box_only_mid_swing(home1):
    geo = _box_moved(initial_geo(home1), IN_SWEEP)
    opened = geo.with_joint("fridge", "open", True)
    hits = swing_hits(home1, "fridge", geo, opened, geo.q, 0.0)
    assert set(hits) == {"box"} and hits["box"] > 0.05
    assert swing_hits(home1, "fridge", opened, geo, geo.q, 0.0).keys() == {"box"}   # closing too
    assert not swing_hits(home1, "fridge", initial_geo(home1), initial_geo(home1).with_joint("fridge", "open", True),
                          geo.q, 0.0)


def test_opening_through_a_box_fails_its_refinement(home1):
    ref = Refiner(home1, DrakeOracle(home1, cache=False), 0, time.perf_counter() + 60.0, False, None)
    geo = _box_moved(initial_geo(home1), IN_SWEEP)
    with pytest.raises(StepFailure) as e:
        ref.levels.door(Step("open", ("fridge", "floor"), 1.0), geo, True)
    assert e.value.kind is Kind.DOOR_BLOCKED and e.value.blocked.others == ("box",)


@pytest.mark.slow
def test_the_validator_rejects_a_door_swinging_through_a_box(home1):
    r = refine_steps(home1, [("move_to", "fridge", "floor"), ("open", "fridge", "floor")])
    assert isinstance(r, RefinedPlan), str(r)
    assert validate_plan(home1, r, None).ok              # the corrected plan: the box where it stands

    def moved(g):
        return _box_moved(g, IN_SWEEP)
    bad = dataclasses.replace(r, initial=moved(r.initial),
                              steps=tuple(dataclasses.replace(s, after=moved(s.after)) for s in r.steps))
    rep = validate_plan(home1, bad, None)
    assert any("door of fridge swings" in f and "into box" in f for f in rep.failures), rep.failures


@pytest.mark.slow
def test_a_plan_that_pushes_the_box_out_of_the_sweep_first_passes(home1):
    scene = dataclasses.replace(home1, poses={**home1.poses, "box": IN_SWEEP})
    blocked = refine_steps(scene, [("move_to", "fridge", "floor"), ("open", "fridge", "floor")])
    assert not blocked and blocked.blocked.kind is Kind.DOOR_BLOCKED and blocked.blocked.others == ("box",)
    r = refine_steps(scene, [("move_to_object", "box", "floor"), ("push_to", "box", "shelf", "floor"),
                             ("move_to", "fridge", "floor"), ("open", "fridge", "floor")])
    assert isinstance(r, RefinedPlan), str(r)
    assert validate_plan(scene, r, None).ok


def test_drop_spots_keep_out_of_door_swings(home1):
    from planners.door_sweep import swing_footprint
    from tamp.footprint import Footprint
    fp = swing_footprint(home1, "fridge", home1.poses["fridge"])
    assert fp.overlaps(Footprint(IN_SWEEP.x, IN_SWEEP.y, 0.5, 0.5))
    assert not fp.overlaps(Footprint(2.0, 8.6, 0.5, 0.5))          # beyond the leaf's reach
