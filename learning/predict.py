"""Tool likelihoods for a scene and a goal from a trained checkpoint (`tamp predict`).

The checkpoint's stored vectors cover every catalogue name and every goal text it was trained on; a new
goal text or object name is embedded on the spot (GloVe ~0.5 s; MiniLM imports sentence-transformers,
~12 s, unless the phrase cache on disk has it from an earlier run) and reported as such.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import torch

from learning.checkpoint import Checkpoint
from learning.data import NO_TOOL


@dataclass
class Prediction:
    """Likelihoods, most likely first, and where the embeddings of the inputs came from."""

    domain: str
    scene: str
    goal: str
    goal_key: str
    likelihoods: list[tuple[str, float]]
    embedding: str
    sources: dict[str, str] = field(default_factory=dict)   # "name:x"/"text:y" -> source, for new ones
    variant: str = ""
    unscored: list[str] = field(default_factory=list)       # tools outside a fixed-list head's list

    @property
    def best(self) -> str:
        return self.likelihoods[0][0]

    def to_dict(self) -> dict:
        return {"domain": self.domain, "scene": self.scene, "goal": self.goal, "goal_key": self.goal_key,
                "variant": self.variant, "embedding": self.embedding, "best": self.best,
                "likelihoods": [{"tool": t, "p": round(p, 6)} for t, p in self.likelihoods],
                "new_embeddings": self.sources, "unscored": self.unscored}


class Predictor:
    """A loaded checkpoint ready to score states; keeps its model and embedding table warm."""

    def __init__(self, ck: Checkpoint):
        from learning import _torch
        from learning.embeddings import Embedder, EmbeddingTable
        from learning.examples import Encoder, Vocabulary

        _torch.set_threads()
        self.ck = ck
        self.model = ck.model()
        table = EmbeddingTable.from_state(ck.embedding)
        from tamp.catalogue import load_catalogue

        cat = load_catalogue(ck.domain)
        self.embedder = Embedder(table.kind, table, {n: o.words for n, o in cat.objects.items()})
        self.encoder = Encoder(ck.domain, self.embedder, Vocabulary(list(ck.vocab_names), list(ck.vocab_texts)))
        if self.encoder.tools != list(ck.tools):
            from learning.checkpoint import CheckpointError

            raise CheckpointError(f"the {ck.domain} catalogue's tools changed since this checkpoint was trained "
                                  f"({', '.join(ck.tools)}): train it again")

    def sync_vocabulary(self) -> None:
        """Give the model vectors for names / texts appended to the vocabulary since loading."""
        m, v = self.model, self.encoder.vocab
        new_n, new_t = v.names[m.name_vectors.shape[0]:], v.texts[m.text_vectors.shape[0]:]
        if new_n or new_t:
            m.extend_vocabulary(torch.from_numpy(self.embedder.names(new_n)) if new_n else None,
                                torch.from_numpy(self.embedder.texts(new_t)) if new_t else None)

    def predict_state(self, scene, state, goal) -> Prediction:
        """Likelihoods for a loaded scene, its state and a parsed Goal."""
        from torch_geometric.data import Batch

        from learning.graph import scene_graph

        before = len(self.embedder.computed)
        for n, o in state.catalogue.objects.items():      # a scene file's new objects bring their words
            self.embedder.synonyms.setdefault(n, o.words)
        g = scene_graph(state, goal.objects, scene.robot_start)
        d = self.encoder.data(g, goal.text)
        self.sync_vocabulary()
        with torch.no_grad():
            s = self.model(Batch.from_data_list([d]))
        out = [(g.names[int(n)], float(torch.exp(lp))) for n, lp in zip(s.cand_index, s.logp)]
        out.append((NO_TOOL, float(torch.exp(s.nt_logp[0]))))
        out.sort(key=lambda x: (-x[1], x[0]))
        new = {k: self.embedder.source(k) for k in self.embedder.computed[before:]}
        unscored = [] if self.model.v.local else \
            [n for n, t in zip(g.names, g.tool) if t and n not in self.encoder.tool_index]
        return Prediction(self.ck.domain, scene.name, goal.text, goal.key, out, self.embedder.kind, new,
                          self.ck.variant, unscored)


__all__ = ["Prediction", "Predictor"]
