"""learning.graph: the scene graph of a known state (home/1, milk in the fridge) and its PyG batch."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from learning.graph import METRIC, RELATIONS, ROBOT, STATE_BITS, scene_graph
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene, without_objects


@pytest.fixture(scope="module")
def milk():
    sc = load_scene("home", 1)
    st = initial_state(sc)
    goal = goal_from_key("home", "milk_in_fridge", st)
    return sc, st, goal, scene_graph(st, goal.objects, sc.robot_start)


def feats(g, name):
    i = g.names.index(name)
    return ({b for b, v in zip(STATE_BITS, g.states[i]) if v}, dict(zip(METRIC, g.metric[i].tolist())),
            float(g.goal[i]), bool(g.tool[i]))


def test_one_node_per_object_present_and_the_robot(milk):
    sc, st, _, g = milk
    assert g.names[0] == ROBOT and len(g.names) == 1 + len(sc.poses) == 41
    assert len(set(g.names)) == len(g.names)
    assert g.states.shape == (41, len(STATE_BITS)) and g.metric.shape == (41, len(METRIC))
    assert g.candidates == [t for t in sc.catalogue.tools if t in sc.poses]


def test_edges_typed_directed_without_self_loops(milk):
    _, st, _, g = milk
    counts = Counter(RELATIONS[t] for t in g.edge_type)
    assert counts == {"close": 368, "on": 34, "under": 34, "near": 8}
    assert not (g.edge_index[0] == g.edge_index[1]).any()
    assert ("milk", "fridge") in g.edges("on") and ("fridge", "milk") in g.edges("under")
    assert ("robot", "floor") in g.edges("on")
    # close is symmetric; every on-edge has its inverse
    close = set(g.edges("close"))
    assert all((b, a) in close for a, b in close)
    assert {(b, a) for a, b in g.edges("on")} == set(g.edges("under"))


def test_features_of_the_milk_and_the_stool(milk):
    _, st, _, g = milk
    states, metric, goal, tool = feats(g, "milk")
    assert states == {"free", "outside", "different_height"}      # on top of the fridge, 1.6 m up
    assert goal == 1.0 and not tool
    assert metric["dist_goal"] == 0.0 and metric["size_h"] == pytest.approx(0.3)
    assert metric["z"] == pytest.approx(1.6 / 2.5)
    states, metric, goal, tool = feats(g, "stool")
    assert states == {"free", "outside"} and goal == 0.0 and tool
    assert metric["z"] == 0.0 and metric["size_h"] == pytest.approx(0.4)
    assert 0 < metric["dist_robot"] < 1 and 0 < metric["dist_goal"] < metric["dist_robot"]
    assert feats(g, "fridge")[0] == {"closed"} and feats(g, "fridge")[2] == 1.0
    assert feats(g, ROBOT)[0] == {"is_robot"}


def test_removed_objects_leave_the_graph(milk):
    sc, _, goal, g = milk
    st2 = initial_state(without_objects(sc, ["stool"]))
    g2 = scene_graph(st2, goal.objects, sc.robot_start)
    assert "stool" not in g2.names and len(g2.names) == len(g.names) - 1
    assert "stool" not in g2.candidates


def test_same_state_same_tensors_and_pyg_batch(milk):
    from learning import _torch  # noqa: F401
    from torch_geometric.data import Batch

    from learning.graph import to_data

    sc, st, goal, g = milk
    again = scene_graph(st, goal.objects, sc.robot_start)
    assert np.array_equal(g.edge_index, again.edge_index) and np.array_equal(g.metric, again.metric)
    ids = list(range(len(g.names)))
    d = to_data(g, ids, 0, [-1] * len(ids), used=["stool"])
    b = Batch.from_data_list([d, d])
    assert b.num_graphs == 2 and b.num_nodes == 82 and b.edge_index.shape[1] == 2 * g.edge_index.shape[1]
    assert int(b.edge_index.max()) == 81 and float(b.y.sum()) == 2.0 and b.y_nt.tolist() == [0.0, 0.0]


def test_catalogue_properties_are_node_features(milk):
    from learning.graph import PROPS

    _, _, _, g = milk
    stool = g.props[g.names.index("stool")]
    assert {p for p, v in zip(PROPS, stool) if v} == {"surface", "movable", "climbable"}
    assert not g.props[0].any()                  # the robot
