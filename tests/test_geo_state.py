"""GeoState's tilted rests (a sheet stuck flat on a wall): kept with the pose, in the keys and the JSON."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planners.geo_state import GeoState, Grasp
from tamp.state import Pose

Q = (1.0, 2.0, 0.0, 0.0, -1.5, 2.4, -0.9, -1.57, 0.0)
EYE = tuple(np.eye(4).reshape(-1))


def _on_wall() -> tuple:
    """A transform with the object's z axis along -x (flat on a wall facing -x) at (6.99, 1, 1.1)."""
    X = np.eye(4)
    X[:3, :3] = [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
    X[:3, 3] = (6.99, 1.0, 1.1)
    return tuple(X.reshape(-1))


def _stuck() -> GeoState:
    held = GeoState(Q, poses={"cube": Pose(1.0, 1.0, 0.0, 0.0)}, grasp=Grasp("paper", EYE))
    return held.released({"paper": Pose(6.99, 1.0, 1.1, 0.0)}, {"paper": _on_wall()})


def test_a_released_sheet_keeps_its_tilted_transform():
    geo = _stuck()
    assert np.allclose(geo.tilt("paper"), np.reshape(_on_wall(), (4, 4)))
    assert geo.tilt("cube") is None
    assert geo.rest_key("paper") == (Pose(6.99, 1.0, 1.1, 0.0), _on_wall())
    assert geo.rest_key("cube") == (Pose(1.0, 1.0, 0.0, 0.0), None)


def test_the_tilt_is_part_of_the_environment_key():
    geo = _stuck()
    upright = GeoState(Q, poses=dict(geo.poses))
    assert geo.env_key() != upright.env_key()
    assert geo.key() != upright.key()


def test_picking_or_moving_the_sheet_drops_its_tilt():
    geo = _stuck()
    assert geo.picked(Grasp("paper", EYE)).tilted == ()
    moved = geo.with_poses({"paper": Pose(3.0, 3.0, 0.0, 0.0)})
    assert moved.tilted == () and moved.tilt("paper") is None
    assert geo.with_poses({"cube": Pose(2.0, 1.0, 0.0, 0.0)}).tilt("paper") is not None


def test_json_round_trip_and_old_files_without_tilted_load():
    geo = _stuck()
    d = geo.to_dict()
    assert d["tilted"] == [["paper", list(_on_wall())]]
    assert GeoState.from_dict(d) == geo
    old = {k: v for k, v in d.items() if k != "tilted"}
    assert GeoState.from_dict(old).tilted == ()


def test_a_tilt_needs_a_resting_pose_and_16_numbers():
    with pytest.raises(ValueError, match="no resting pose"):
        GeoState(Q, poses={}, tilted={"paper": _on_wall()})
    with pytest.raises(ValueError, match="16 numbers"):
        GeoState(Q, poses={"paper": Pose(0.0, 0.0, 0.0, math.pi)}, tilted={"paper": (1.0, 0.0)})
