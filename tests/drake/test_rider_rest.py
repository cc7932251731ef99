"""A carrier set down turned from the oracle's spot: its riders rest where the hand really put them
(factory/10 fix_board: the toolbox put on the table a half turn round; the brick and the nail were
recorded on the side the oracle meant, 27.6 / 15.6 cm from where they were let go)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.math import RigidTransform, RollPitchYaw

from planners.geo_state import Grasp, to_matrix
from planners.refine.placing import rest_poses
from tamp.state import Pose

pytestmark = pytest.mark.drake


def test_riders_rest_where_the_turned_carrier_let_them_go():
    m = RigidTransform(np.array([0.14, 0.0, 0.02]))           # the brick 14 cm off the box's centre
    g = Grasp("toolbox", to_matrix(np.eye(4)), (("brick", to_matrix(m.GetAsMatrix4())),))
    spot = Pose(2.0, 1.0, 0.7, 0.0)
    X_WO = RigidTransform(RollPitchYaw(0.0, 0.0, math.pi), np.array([2.0, 1.0, 0.7]))   # set down turned
    rest = rest_poses(g, X_WO, spot, consumed=False)
    brick = (X_WO @ m).translation()
    assert rest["toolbox"] == spot
    assert math.hypot(rest["brick"].x - brick[0], rest["brick"].y - brick[1]) < 1e-6
