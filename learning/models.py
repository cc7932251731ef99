"""ToolNet and its cumulative ablations (paper, section IV): GGCN, +Metric, +Attn, +L, +NT, +C, +W.

Every variant runs the same relational gated graph network: h0 = tanh(W [e_v; states; properties; goal bit]),
then per layer k steps of per-relation messages (`RelationalConv`, RGCNConv's rule: a linear map per relation, mean over a
relation's neighbours, summed over relations, recomputed from the current states each step) and a GRU
update. The variants differ in what reads the node states:

- ggcn: sum pooling; sigma(MLP [h_scene; e_goal]) over the domain's tools + "no tool".
- metric: + an MLP on [e_v; metric features] per node, fused late: z_v = [h_v; m_v].
- attn: + goal-conditioned attention pooling over the real nodes of each graph (segment softmax).
- l: + each candidate node scored from [z_t; e_t; h_scene; e_goal] (the nearer of two trays can win);
     no tool scored by the same head from zero node vectors.
- nt: + a separate no-tool probability p_nt: p_t' = (1 - p_nt) p_t, p_nt' = p_nt.
- c: + MiniLM instead of GloVe vectors (a data choice: same network).
- toolnet (+W): + plans weighted 1.0 if fastest for their (goal, scene), else 0.5 (a loss choice).

Outputs are log-likelihoods for the candidate nodes present (masked by `cand`) and for no tool.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn
from torch.nn import functional as F

from learning import _torch  # noqa: F401  (PyG shim before torch_geometric)
from learning.graph import N_METRIC, N_PROPS, N_STATES, RELATIONS
from torch_geometric.nn import MessagePassing, global_add_pool
from torch_geometric.utils import scatter, softmax

VARIANTS = ("ggcn", "metric", "attn", "l", "nt", "c", "toolnet")
PAPER_NAMES = {"ggcn": "GGCN", "metric": "+Metric", "attn": "+Attn", "l": "+L", "nt": "+NT", "c": "+C",
               "toolnet": "+W (ToolNet)"}


@dataclass(frozen=True)
class Variant:
    """What a variant switches on (cumulative, as in the paper)."""

    name: str
    metric: bool
    attn: bool
    local: bool
    no_tool: bool
    embedding: str   # "glove" | "minilm"
    weighted: bool


def variant(name: str) -> Variant:
    """The flags of a variant named on the CLI (ggcn, metric, attn, l, nt, c, toolnet)."""
    if name not in VARIANTS:
        raise ValueError(f"unknown variant '{name}'; valid: {', '.join(VARIANTS)}")
    k = VARIANTS.index(name)
    return Variant(name, metric=k >= 1, attn=k >= 2, local=k >= 3, no_tool=k >= 4,
                   embedding="minilm" if k >= 5 else "glove", weighted=k >= 6)


@dataclass(frozen=True)
class ModelConfig:
    """Sizes of a ToolNet network; `n_tools` is the domain's tool list, `emb_dim` the word vectors'."""

    variant: str
    emb_dim: int
    n_tools: int
    hidden: int = 64
    layers: int = 1
    steps: int = 2
    dropout: float = 0.1

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class Scores:
    """Per-candidate and no-tool log-likelihoods of a batch, with the graph each candidate belongs to."""

    logp: torch.Tensor        # [C] log p of each candidate node (batch node order)
    log1mp: torch.Tensor      # [C] log (1 - p)
    cand_batch: torch.Tensor  # [C] graph index of each candidate
    cand_index: torch.Tensor  # [C] node index (in the batch) of each candidate
    nt_logp: torch.Tensor     # [B]
    nt_log1mp: torch.Tensor   # [B]


def log1mexp(x: torch.Tensor) -> torch.Tensor:
    """log(1 - exp(x)) for x < 0, stable at both ends (Maechler 2012)."""
    x = x.clamp(max=-1e-7)
    return torch.where(x > -0.6931, torch.log(-torch.expm1(x)), torch.log1p(-torch.exp(x)))


class RelationalConv(MessagePassing):
    """RGCNConv's rule without its per-relation loop: a linear map per relation, the mean over each
    relation's neighbours, summed over relations (PyG's RGCNConv(aggr="mean", root_weight=False, bias=False)
    gives the same numbers; tests check it). All relations' maps are one matmul, and PyG's mean
    aggregation runs once over (node, relation) slots: 1.5x faster than the loop on this CPU."""

    def __init__(self, channels: int, num_relations: int):
        super().__init__(aggr="mean")
        self.channels, self.num_relations = channels, num_relations
        self.weight = nn.Parameter(torch.empty(num_relations, channels, channels))
        nn.init.xavier_uniform_(self.weight)

    def forward(self, x: torch.Tensor, edge_index: torch.Tensor, edge_type: torch.Tensor) -> torch.Tensor:
        N, R, H = x.shape[0], self.num_relations, self.channels
        xw = (x @ self.weight.permute(1, 0, 2).reshape(H, R * H)).reshape(N * R, H)   # row n*R + r: W_r x_n
        slots = torch.stack([edge_index[0] * R + edge_type, edge_index[1] * R + edge_type])
        return self.propagate(slots, x=xw, size=(N * R, N * R)).view(N, R, H).sum(1)


def _mlp(d_in: int, d_hidden: int, d_out: int, dropout: float) -> nn.Sequential:
    return nn.Sequential(nn.Linear(d_in, d_hidden), nn.PReLU(), nn.Dropout(dropout), nn.Linear(d_hidden, d_out))


class ToolNet(nn.Module):
    """A ToolNet variant over batched scene graphs; word vectors are frozen buffers (names, goal texts)."""

    def __init__(self, cfg: ModelConfig, name_vectors: torch.Tensor, text_vectors: torch.Tensor):
        super().__init__()
        self.cfg, self.v = cfg, variant(cfg.variant)
        H, D = cfg.hidden, cfg.emb_dim
        self.register_buffer("name_vectors", name_vectors.float().clone())
        self.register_buffer("text_vectors", text_vectors.float().clone())
        self.inp = nn.Linear(D + N_STATES + N_PROPS + 1, H)
        self.convs = nn.ModuleList(RelationalConv(H, len(RELATIONS)) for _ in range(cfg.layers))
        self.grus = nn.ModuleList(nn.GRUCell(H, H) for _ in range(cfg.layers))
        Z = H
        if self.v.metric:
            self.metric_mlp = nn.Sequential(nn.Linear(D + N_METRIC, H), nn.PReLU(), nn.Linear(H, H), nn.Tanh())
            Z = 2 * H
        if self.v.attn:
            self.attn = nn.Sequential(nn.Linear(Z + D, H), nn.Tanh(), nn.Linear(H, 1))
        self.drop = nn.Dropout(cfg.dropout)
        if self.v.local:
            self.tool_head = _mlp(Z + D + Z + D, H, 1, cfg.dropout)
        else:
            self.head = _mlp(Z + D, H, cfg.n_tools + 1, cfg.dropout)
        if self.v.no_tool:
            self.nt_head = _mlp(Z + D, H, 1, cfg.dropout)

    def extend_vocabulary(self, names: torch.Tensor | None = None, texts: torch.Tensor | None = None) -> None:
        """Append vectors of new names / goal texts (rows after the stored ones), for prediction."""
        if names is not None and len(names):
            self.name_vectors = torch.cat([self.name_vectors, names.float()])
        if texts is not None and len(texts):
            self.text_vectors = torch.cat([self.text_vectors, texts.float()])

    def forward(self, b) -> Scores:
        """Scores of a `torch_geometric.data.Batch` of graphs made by `learning.graph.to_data`."""
        batch, B = b.batch, int(b.num_graphs)
        e = self.name_vectors[b.name_id]                                   # [N, D]
        h = torch.tanh(self.inp(torch.cat([e, b.states, b.props, b.goal[:, None]], dim=1)))
        for conv, gru in zip(self.convs, self.grus):
            for _ in range(self.cfg.steps):                                # messages from the current h
                h = gru(conv(h, b.edge_index, b.edge_type), h)
        z = h
        if self.v.metric:
            z = torch.cat([h, self.metric_mlp(torch.cat([e, b.metric], dim=1))], dim=1)
        z = self.drop(z)
        e_goal = self.text_vectors[b.text_id]                              # [B, D]
        if self.v.attn:
            # goal objects' mean embedding (zero when the goal names none of the nodes)
            g = b.goal[:, None]
            e_gobj = scatter(e * g, batch, 0, dim_size=B, reduce="sum") / scatter(g, batch, 0, dim_size=B,
                                                                                  reduce="sum").clamp(min=1.0)
            alpha = softmax(self.attn(torch.cat([z, e_gobj[batch]], dim=1)).squeeze(1), batch, num_nodes=B)
            scene = global_add_pool(alpha[:, None] * z, batch, size=B)
        else:
            scene = global_add_pool(z, batch, size=B)
        ctx = torch.cat([scene, e_goal], dim=1)                            # [B, Z + D]
        # candidates: the tools present; a fixed-list head cannot score a tool outside its list (a new
        # object of a scene file), so for those variants such a node is no candidate
        cand = (b.cand if self.v.local else b.cand & (b.tool_id >= 0)).nonzero().squeeze(1)
        cb = batch[cand]
        if self.v.local:
            a_t = self.tool_head(torch.cat([z[cand], e[cand], ctx[cb]], dim=1)).squeeze(1)
            a_nt = self.tool_head(torch.cat([torch.zeros(B, z.shape[1] + e.shape[1], device=z.device), ctx],
                                            dim=1)).squeeze(1)
        else:
            logits = self.head(ctx)                                        # [B, T + 1]
            a_t = logits[cb, b.tool_id[cand]]
            a_nt = logits[:, -1]
        if self.v.no_tool:
            a_sep = self.nt_head(ctx).squeeze(1)
            keep = F.logsigmoid(-a_sep)                                    # log (1 - p_nt)
            logp = keep[cb] + F.logsigmoid(a_t)
            return Scores(logp, log1mexp(logp), cb, cand, F.logsigmoid(a_sep), F.logsigmoid(-a_sep))
        return Scores(F.logsigmoid(a_t), F.logsigmoid(-a_t), cb, cand, F.logsigmoid(a_nt), F.logsigmoid(-a_nt))


def bce_loss(s: Scores, b) -> torch.Tensor:
    """BCE over each graph's outputs (its candidates and no tool, soft targets), averaged per graph, then
    a weighted mean over the batch by each graph's weight (its plans' count, or +W's 1.0 / 0.5 sums)."""
    B = int(b.num_graphs)
    y = b.y[s.cand_index]
    per = -(y * s.logp + (1 - y) * s.log1mp)
    per_nt = -(b.y_nt * s.nt_logp + (1 - b.y_nt) * s.nt_log1mp)
    total = scatter(per, s.cand_batch, 0, dim_size=B, reduce="sum") + per_nt
    count = scatter(torch.ones_like(per), s.cand_batch, 0, dim_size=B, reduce="sum") + 1
    return ((total / count) * b.weight).sum() / b.weight.sum()


def top_choices(s: Scores, num_graphs: int) -> list[int]:
    """Per graph the batch node index of the most likely candidate, or -1 for no tool (ties: no tool,
    then the first node, so the choice is deterministic)."""
    best = [(float(lp), -1) for lp in s.nt_logp.detach().tolist()]
    for lp, g, n in zip(s.logp.detach().tolist(), s.cand_batch.tolist(), s.cand_index.tolist()):
        if lp > best[g][0]:
            best[g] = (lp, n)
    return [n for _, n in best]


__all__ = ["RelationalConv", "VARIANTS", "PAPER_NAMES", "Variant", "variant", "ModelConfig", "Scores", "ToolNet", "bce_loss",
           "top_choices", "log1mexp"]
