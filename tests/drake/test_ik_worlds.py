"""The oracle's IK world of a state (one shared scene diagram, edited per state in the ArmIK's
contexts) holds the same geometry as a world built for that state from scratch."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.planning import RobotDiagramBuilder

from drake_scenes import robot_model as rm
from drake_scenes.ik import ArmIK
from drake_scenes.reach import DrakeOracle, _anchored_scene
from drake_scenes.world import finish, populate
from tamp.scenes import initial_state, load_scene
from tamp.state import OPEN, Pose


def _built(orc: DrakeOracle, state):
    """The state's world built from scratch: every present object anchored at its pose."""
    poses = {n: state.poses[n] for n in orc._present(state) if n in state.poses}
    states = {n: dict(v) for n, v in orc.scene.states.items()}
    for n, v in states.items():
        if "open" in v:
            v["open"] = state.holds(OPEN, n)
    b, parts = populate(RobotDiagramBuilder(time_step=0.0), _anchored_scene(orc.scene, poses, states), 0.0)
    w = finish(b, parts)
    return w, ArmIK(w.diagram, w.plant, w.scene_graph, w.robot)


def _near_tucked(rng, x, y):
    return np.r_[x + rng.uniform(-1.0, 1.0), y + rng.uniform(-1.0, 1.0), rng.uniform(-3, 3),
                 np.asarray(rm.Q_TUCKED) + rng.normal(0, 0.3, 6)]


@pytest.fixture(scope="module")
def home1():
    return load_scene("home", 1)


def test_a_moved_removed_and_opened_world_collides_as_one_built_for_the_state(home1):
    orc = DrakeOracle(home1, cache=False)
    s0 = initial_state(home1)
    chair, stool = s0.poses["chair"], s0.poses["stool"]
    poses = dict(s0.poses)
    poses["chair"] = Pose(chair.x + 1.5, chair.y - 1.2, chair.z, chair.yaw + 0.8)
    state = dataclasses.replace(s0, poses=poses).without_bodies("stool")
    state = state.replace(add={(OPEN, "fridge")}) if not state.holds(OPEN, "fridge") else state
    (wb, ikb), (we, ike) = _built(orc, state), orc._ik(state)
    assert not we.geometry_ids["stool"] and we.geometry_ids["chair"] != orc._ik(s0)[0].geometry_ids["chair"]
    rng = np.random.default_rng(4)
    seen = {True: 0, False: 0}
    for name, p in (("chair old", chair), ("chair new", poses["chair"]), ("stool", stool),
                    ("fridge", s0.poses["fridge"])):
        for _ in range(150):
            q = _near_tucked(rng, p.x, p.y)
            a = ikb.colliding(q, 0.0)
            assert a == ike.colliding(q, 0.0), (name, q)
            assert ikb.held_colliding(q, 0.0) == ike.held_colliding(q, 0.0), (name, q)
            seen[a] += 1
    assert seen[True] > 50 and seen[False] > 50          # both answers were exercised
    # the state before is untouched: its own world still has the chair where the scene has it
    _, ik0 = orc._ik(s0)
    q = np.r_[chair.x, chair.y, 0.0, rm.Q_TUCKED]
    assert ik0.colliding(q, 0.0) and not ike.colliding(q, 0.0)


def test_ignoring_a_moved_object_uses_its_new_geometry(home1):
    orc = DrakeOracle(home1, cache=False)
    s0 = initial_state(home1)
    c = s0.poses["chair"]
    poses = dict(s0.poses)
    poses["chair"] = Pose(c.x + 0.6, c.y, c.z, c.yaw)
    w, ik = orc._ik(dataclasses.replace(s0, poses=poses))
    q = np.r_[c.x + 0.6, c.y, 0.0, rm.Q_TUCKED]
    assert ik.colliding(q, 0.0)
    ik.ignore(orc._ids(w, ("chair",)))
    try:
        assert not ik.colliding(q, 0.0)
    finally:
        ik.ignore(())
