"""A symbolic state with its metric poses as a typed, directed graph for ToolNet (paper, section III).

One node per object present (absent printable objects too: the 3-D printer can make them), plus the
robot. Node features: the object's name (an index into the embedding vocabulary), multi-hot states in
opposite pairs, its catalogue properties (multi-hot), normalised metric properties, the goal bit. Edges: the state's relations (on, inside,
near, held, attached) with an inverse type each, since messages must flow both ways (a tray learns that
fruits lie on it, the fruit that it lies on a tray), and the paper's "close" edges (centres < 3 m).
`scene_graph` is pure numpy; `to_data` makes the PyG `Data` that batches with `Batch.from_data_list`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from tamp.catalogue import PROPERTIES
from tamp.state import (ABSENT, CUT, DIRTY, DRILLED, DRIVEN, FIXED, FUELED, HOLDING, IN, NEAR, ON, OPEN,
                        PAINTED, ROBOT_AT, ROBOT_ON, STICKY, STUCK, SWITCHED_ON, UP, WELDED, Pose, State)

ROBOT = "robot"
# The mobile base with the arm tucked, roughly (l, w, h): the catalogue has no entry for the robot.
ROBOT_SIZE = (0.6, 0.5, 1.0)
CLOSE = 3.0            # metres between centres: the paper's "close" edge
DIFFERENT_HEIGHT = 1.0  # metres: the paper's "different height" state (z differs from the robot's)
WALL_HEIGHT = 2.5       # normalises heights

RELATIONS = ("on", "under", "in", "contains", "near", "holds", "held_by", "attached", "attached_by", "close")
REL = {r: i for i, r in enumerate(RELATIONS)}

STATE_BITS = (
    "open", "closed", "switched_on", "switched_off", "dirty", "clean", "up", "down",
    "grabbed", "free", "inside", "outside",
    "sticky", "stuck", "welded", "painted", "drilled", "driven", "fueled", "cut",
    "absent", "different_height", "is_robot",
)
# The catalogue's affordances (climbable, container, cleaner...), multi-hot: how a new object of a scene
# file tells the model what it is good for, besides its name and its geometry.
PROPS = tuple(sorted(PROPERTIES))
METRIC = ("size_l", "size_w", "size_h", "x", "y", "z", "sin_yaw", "cos_yaw", "dist_robot", "dist_goal")
N_STATES, N_PROPS, N_METRIC = len(STATE_BITS), len(PROPS), len(METRIC)


@dataclass(frozen=True)
class SceneGraph:
    """Nodes (names, states, metric features, goal bit, tool flag) and typed edges of one state."""

    names: tuple[str, ...]
    states: np.ndarray      # [N, N_STATES] float32, 0/1
    props: np.ndarray       # [N, N_PROPS] float32, 0/1: the object's catalogue properties
    metric: np.ndarray      # [N, N_METRIC] float32, normalised
    goal: np.ndarray        # [N] float32, 1 for the goal's objects
    tool: np.ndarray        # [N] bool: a candidate tool (catalogue `tool: true`) present in the state
    edge_index: np.ndarray  # [2, E] int64, source -> target
    edge_type: np.ndarray   # [E] int64, index into RELATIONS

    @property
    def candidates(self) -> list[str]:
        return [n for n, t in zip(self.names, self.tool) if t]

    def edges(self, relation: str) -> list[tuple[str, str]]:
        """The (source, target) names of one relation's edges, for tests and debugging."""
        sel = self.edge_type == REL[relation]
        return [(self.names[a], self.names[b]) for a, b in self.edge_index[:, sel].T]


def robot_pose(state: State, start: tuple[float, float, float] | None = None) -> Pose:
    """Where the robot is: next to the object it is at, else at the start (the scene's or catalogue's)."""
    at = state.robot_at()
    if at and at in state.poses:
        p = state.poses[at]
        base = Pose(p.x, p.y, 0.0)
    elif start is not None:
        base = Pose(float(start[0]), float(start[1]), 0.0, float(start[2]))
    else:
        rs = (state.catalogue.robot_start if state.catalogue else {}) or {}
        xy = rs.get("at", (0.0, 0.0))
        base = Pose(float(xy[0]), float(xy[1]), 0.0, math.radians(float(rs.get("yaw", 0.0))))
    on = state.robot_on()
    if on not in ("floor",) and on in state.poses and state.catalogue is not None:
        # standing on a stool, ladder, lift or the upper floor raises the robot to that top
        top = state.poses[on].z + state.catalogue[on].size[2]
        base = Pose(base.x, base.y, top, base.yaw)
    return base


def scene_graph(state: State, goal_objects: Iterable[str], start: tuple[float, float, float] | None = None) -> SceneGraph:
    """The graph of `state` for a goal naming `goal_objects`; `start`: the scene's robot start (x, y, yaw)."""
    cat = state.catalogue
    assert cat is not None, "a state from tamp.scenes.initial_state carries its catalogue"
    goal_set = set(goal_objects)
    names = [ROBOT] + [n for n in state.objects if n in state.poses or state.holds(ABSENT, n)]
    idx = {n: i for i, n in enumerate(names)}
    rp = robot_pose(state, start)
    printer = next((n for n in state.poses if cat[n].has("printer")), None)

    poses: list[Pose] = []
    sizes: list[tuple[float, float, float]] = []
    for n in names:
        if n == ROBOT:
            poses.append(rp)
            sizes.append(ROBOT_SIZE)
            continue
        if n in state.poses:
            poses.append(state.poses[n])
        else:  # absent, printable: it would appear on the printer
            pp = state.poses[printer] if printer else Pose(0.0, 0.0, 0.0)
            poses.append(Pose(pp.x, pp.y, pp.z + (cat[printer].size[2] if printer else 0.0)))
        sizes.append(tuple(cat[n].size))
    pos = np.array([[p.x, p.y, p.z + s[2] / 2] for p, s in zip(poses, sizes)], dtype=np.float64)  # centres

    room = cat.room.get("size", (10.0, 10.0))
    diag = math.hypot(room[0], room[1])
    held = state.held()
    inside = {f[1] for f in state.facts if f[0] == IN}
    attached = {f[1] for f in state.facts if f[0] in (STUCK, FIXED)}
    n_nodes = len(names)
    states = np.zeros((n_nodes, N_STATES), np.float32)
    bit = {b: i for i, b in enumerate(STATE_BITS)}
    for i, n in enumerate(names):
        s = states[i]
        if n == ROBOT:
            s[bit["is_robot"]] = 1
            continue
        o = cat[n]
        keys = dict(o.states)
        for key, on_bit, off_bit, pred in (("open", "open", "closed", OPEN), ("switched_on", "switched_on", "switched_off", SWITCHED_ON),
                                           ("dirty", "dirty", "clean", DIRTY), ("up", "up", "down", UP)):
            if key in keys:  # only objects that have the state get either bit of its pair
                s[bit[on_bit if state.holds(pred, n) else off_bit]] = 1
        if o.has("movable"):
            s[bit["grabbed" if held == n else "free"]] = 1
            s[bit["inside" if n in inside else "outside"]] = 1
        for pred, b in ((STICKY, "sticky"), (WELDED, "welded"), (PAINTED, "painted"), (DRILLED, "drilled"),
                        (FUELED, "fueled"), (CUT, "cut"), (ABSENT, "absent")):
            if state.holds(pred, n):
                s[bit[b]] = 1
        if n in attached:
            s[bit["stuck"]] = 1
        if any(f[0] == DRIVEN and f[1] == n for f in state.facts):
            s[bit["driven"]] = 1
        if abs(poses[i].z - rp.z) > DIFFERENT_HEIGHT:
            s[bit["different_height"]] = 1

    goal_idx = [idx[g] for g in goal_set if g in idx]
    d_robot = np.linalg.norm(pos - pos[0], axis=1) / diag
    if goal_idx:
        d_goal = np.min(np.linalg.norm(pos[:, None, :] - pos[None, goal_idx, :], axis=2), axis=1) / diag
    else:
        d_goal = np.ones(n_nodes)
    metric = np.zeros((n_nodes, N_METRIC), np.float32)
    for i, (p, s) in enumerate(zip(poses, sizes)):
        metric[i] = (s[0], s[1], s[2], p.x / room[0], p.y / room[1], p.z / WALL_HEIGHT,
                     math.sin(p.yaw), math.cos(p.yaw), d_robot[i], d_goal[i])
    goal = np.zeros(n_nodes, np.float32)
    goal[goal_idx] = 1.0
    props = np.zeros((n_nodes, N_PROPS), np.float32)
    pbit = {b: i for i, b in enumerate(PROPS)}
    for i, n in enumerate(names[1:], 1):
        for pr in cat[n].properties:
            props[i, pbit[pr]] = 1.0
    tool = np.array([n != ROBOT and cat[n].tool for n in names], dtype=bool)

    edges: set[tuple[int, int, int]] = set()

    def add(a: str, b: str, rel: str, inverse: str | None = None) -> None:
        if a in idx and b in idx and a != b:
            edges.add((idx[a], idx[b], REL[rel]))
            if inverse:
                edges.add((idx[b], idx[a], REL[inverse]))

    for f in state.facts:
        if f[0] == ON:
            add(f[1], f[2], "on", "under")
        elif f[0] == IN:
            add(f[1], f[2], "in", "contains")
        elif f[0] == NEAR:
            add(f[1], f[2], "near")
        elif f[0] == HOLDING:
            add(ROBOT, f[1], "holds", "held_by")
        elif f[0] in (STUCK, FIXED, DRIVEN):
            add(f[1], f[2], "attached", "attached_by")
        elif f[0] == ROBOT_ON:
            add(ROBOT, f[1], "on", "under")
        elif f[0] == ROBOT_AT:
            add(ROBOT, f[1], "near", "near")
    dist = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=2)
    for a, b in zip(*np.nonzero((dist < CLOSE) & ~np.eye(n_nodes, dtype=bool))):
        edges.add((int(a), int(b), REL["close"]))
    e = np.array(sorted(edges), dtype=np.int64).reshape(-1, 3)  # sorted: the same state, the same tensors
    return SceneGraph(tuple(names), states, props, metric, goal, tool, e[:, :2].T.copy(), e[:, 2].copy())


def to_data(g: SceneGraph, name_ids: list[int], text_id: int, tool_ids: list[int],
            used: Iterable[str] = (), weight: float = 1.0):
    """The PyG `Data` of a graph: `name_id` rows of the name vocabulary, `tool_id` the candidate's index
    in the domain's tool list (-1: not a candidate), targets `y` (per node) and `y_nt` (no tool)."""
    import torch

    from learning import _torch  # noqa: F401  (PyG shim)
    from torch_geometric.data import Data

    used = set(used)
    y = torch.tensor([1.0 if (t and n in used) else 0.0 for n, t in zip(g.names, g.tool)])
    return Data(
        num_nodes=len(g.names),
        name_id=torch.tensor(name_ids, dtype=torch.long),
        states=torch.from_numpy(g.states), props=torch.from_numpy(g.props), metric=torch.from_numpy(g.metric),
        goal=torch.from_numpy(g.goal), cand=torch.from_numpy(g.tool),
        tool_id=torch.tensor(tool_ids, dtype=torch.long),
        edge_index=torch.from_numpy(g.edge_index), edge_type=torch.from_numpy(g.edge_type),
        text_id=torch.tensor([text_id], dtype=torch.long),
        y=y, y_nt=torch.tensor([0.0 if used else 1.0]), weight=torch.tensor([float(weight)]),
    )


__all__ = ["ROBOT", "RELATIONS", "STATE_BITS", "PROPS", "METRIC", "N_STATES", "N_PROPS", "N_METRIC", "SceneGraph",
           "scene_graph", "robot_pose", "to_data"]
