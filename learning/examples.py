"""Plan records -> graph tensors with targets (training) and evaluation cases with their labels.

Records of the same initial state (scene, removed objects) and goal share one graph: their targets are
merged into the weighted mean of their multi-hot tool vectors with the summed weight, which gives the
same loss and gradient as one term per plan (BCE is linear in the target) at a fraction of the work.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np
import torch

from learning.data import Labels, PlanData, fastest_ids, goal_key, labels_by_pair, own_labels, restrict
from learning.embeddings import Embedder
from learning.graph import ROBOT, SceneGraph, scene_graph, to_data

FAST_WEIGHT, SLOW_WEIGHT = 1.0, 0.5   # +W: the paper's code


@dataclass
class Vocabulary:
    """Row order of the name and goal-text vectors a model holds (new entries are appended)."""

    names: list[str] = field(default_factory=list)
    texts: list[str] = field(default_factory=list)

    def name_id(self, name: str) -> int:
        if name not in self._nid:
            self._nid[name] = len(self.names)
            self.names.append(name)
        return self._nid[name]

    def text_id(self, text: str) -> int:
        if text not in self._tid:
            self._tid[text] = len(self.texts)
            self.texts.append(text)
        return self._tid[text]

    def __post_init__(self):
        self._nid = {n: i for i, n in enumerate(self.names)}
        self._tid = {t: i for i, t in enumerate(self.texts)}


@dataclass
class Case:
    """One (state, goal) to predict for: its graph tensors, node names and labels."""

    scene: int
    removed: tuple[str, ...]
    goal: str
    names: tuple[str, ...]
    data: object
    labels: Labels | None = None


class Encoder:
    """Builds states, goals and graphs of one domain (cached) and their tensors over a vocabulary."""

    def __init__(self, domain: str, embedder: Embedder, vocab: Vocabulary | None = None):
        from tamp.catalogue import load_catalogue

        self.domain, self.embedder = domain, embedder
        self.catalogue = load_catalogue(domain)
        self.tools = list(self.catalogue.tools)           # the head's fixed list (non-+L variants)
        self.tool_index = {t: i for i, t in enumerate(self.tools)}
        if vocab is None:
            vocab = Vocabulary(sorted([ROBOT, *self.catalogue.objects]))
        self.vocab = vocab
        self._states: dict = {}
        self._graphs: dict = {}

    def state(self, scene: int, removed: tuple[str, ...] = ()):
        """(Scene, initial State) of a shipped scene with `removed` taken out."""
        key = (scene, tuple(removed))
        if key not in self._states:
            from tamp.scenes import initial_state, load_scene, without_objects

            sc = without_objects(load_scene(self.domain, scene), removed)
            self._states[key] = (sc, initial_state(sc))
        return self._states[key]

    def goal(self, state, goal: str | dict):
        """The Goal of a record's goal (key, or text/constraints when no key) in `state`."""
        from tamp.goal_parser import goal_from_key, parse_goal
        from tamp.goals import ground_goal

        if isinstance(goal, dict):
            if goal.get("key"):
                return goal_from_key(self.domain, goal["key"], state)
            return ground_goal(list(goal["constraints"]), state, text=goal.get("text", ""))
        return parse_goal(goal, state)

    def graph(self, scene: int, removed: tuple[str, ...], goal) -> tuple[SceneGraph, str]:
        """The graph of a state for a goal, and the goal's text."""
        key = (scene, tuple(removed), json_key(goal))
        if key not in self._graphs:
            sc, st = self.state(scene, removed)
            g = self.goal(st, goal)
            self._graphs[key] = (scene_graph(st, g.objects, sc.robot_start), g.text)
        return self._graphs[key]

    def data(self, g: SceneGraph, text: str, y: dict[str, float] | None = None, y_nt: float = 0.0, weight: float = 1.0):
        """Tensors of a graph; `y`: soft target per tool name; `y_nt`: soft no-tool target."""
        d = to_data(g, [self.vocab.name_id(n) for n in g.names], self.vocab.text_id(text),
                    [self.tool_index.get(n, -1) if t else -1 for n, t in zip(g.names, g.tool)], (), weight)
        if y is not None:
            d.y = torch.tensor([float(y.get(n, 0.0)) if t else 0.0 for n, t in zip(g.names, g.tool)])
            d.y_nt = torch.tensor([float(y_nt)])
        return d

    def vectors(self) -> tuple[torch.Tensor, torch.Tensor]:
        """The vocabulary's name and text vectors (computed once each by the embedder)."""
        names = self.embedder.names(self.vocab.names)
        texts = self.embedder.texts(self.vocab.texts) if self.vocab.texts else np.zeros((0, self.embedder.dim), np.float32)
        return torch.from_numpy(np.ascontiguousarray(names)), torch.from_numpy(np.ascontiguousarray(texts))


def json_key(goal) -> str:
    import json

    return json.dumps(goal, sort_keys=True) if isinstance(goal, dict) else str(goal)


@dataclass
class Examples:
    """Training tensors and evaluation cases of a data set, indexed by (scene, goal key)."""

    train: list = field(default_factory=list)    # (scene, goal key, Data)
    cases: list[Case] = field(default_factory=list)


def build_examples(ds: PlanData, enc: Encoder, weighted: bool) -> Examples:
    """Merge records per (scene, removed, goal) into one target-bearing graph each, and one Case each
    with the (scene, goal)'s labels restricted to the tools present in that state."""
    fast = fastest_ids(ds) if weighted else set()
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for r in ds.plans:
        groups[(int(r["scene"]), tuple(r.get("removed") or ()), goal_key(r))].append(r)
    table = labels_by_pair(ds)
    out = Examples()
    for (scene, removed, gk) in sorted(groups):
        recs = groups[(scene, removed, gk)]
        g, text = enc.graph(scene, removed, recs[0]["goal"])
        weights = [(FAST_WEIGHT if r["id"] in fast else SLOW_WEIGHT) if weighted else 1.0 for r in recs]
        total = sum(weights)
        y: dict[str, float] = defaultdict(float)
        y_nt = 0.0
        for r, w in zip(recs, weights):
            for t in r["tools"]:
                y[t] += w / total
            if not r["tools"]:
                y_nt += w / total
        d = enc.data(g, text, y, y_nt, total)
        out.train.append((scene, gk, d))
        lab = table.get((scene, gk)) if not removed else None
        lab = restrict(lab, g.candidates) if lab else None
        if lab is None or not lab.acceptable:
            lab = own_labels(scene, gk, recs)
        out.cases.append(Case(scene, removed, gk, g.names, d, lab))
    return out


__all__ = ["Vocabulary", "Case", "Encoder", "Examples", "build_examples", "FAST_WEIGHT", "SLOW_WEIGHT"]
