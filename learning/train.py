"""Training a ToolNet variant: seeded batches, Adam, BCE, early stopping on validation accuracy.

Determinism: `torch.manual_seed`, deterministic kernels, one thread by default, and the batch order
drawn from a generator seeded by the run's seed, so the same seed and data give the same weights.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import torch

from learning import _torch
from learning.examples import Case
from learning.models import ModelConfig, ToolNet, bce_loss, top_choices
from torch_geometric.data import Batch


@dataclass(frozen=True)
class TrainConfig:
    """Optimisation settings. bench/hparam_sweep.py checks the defaults against other settings on
    validation folds (bench/reports/toolnet/hparam/: on factory and home no setting scored higher;
    with 4 validation goals a fold, most tie)."""

    epochs: int = 40
    batch_size: int = 16
    lr: float = 3e-3
    weight_decay: float = 1e-5
    hidden: int = 64
    layers: int = 1
    steps: int = 2
    dropout: float = 0.1
    patience: int = 10
    seed: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class FitResult:
    """A trained model (its best validation epoch's weights) and the training curve."""

    model: ToolNet
    best_epoch: int
    best_val: float
    history: list[dict] = field(default_factory=list)
    seconds: float = 0.0


def predict_cases(model: ToolNet, cases: list[Case], batch_size: int = 64) -> list[str]:
    """The top choice (a tool name, or NO_TOOL) of each case."""
    from learning.data import NO_TOOL

    model.eval()
    out: list[str] = []
    with torch.no_grad():
        for i in range(0, len(cases), batch_size):
            chunk = cases[i:i + batch_size]
            b = Batch.from_data_list([c.data for c in chunk])
            s = model(b)
            ptr = b.ptr.tolist()
            for g, node in enumerate(top_choices(s, len(chunk))):
                out.append(NO_TOOL if node < 0 else chunk[g].names[node - ptr[g]])
    return out


def accuracy_of(model: ToolNet, cases: list[Case]) -> float:
    """Share of cases whose top choice is acceptable (0 when there are none)."""
    if not cases:
        return 0.0
    preds = predict_cases(model, cases)
    return sum(p in c.labels.acceptable for p, c in zip(preds, cases)) / len(cases)


def fit(train: list, val: list[Case], cfg: ModelConfig, tc: TrainConfig, names: torch.Tensor,
        texts: torch.Tensor, progress: Callable[[int, int, float, float], None] | None = None) -> FitResult:
    """Train on `train` (graph tensors with targets); keep the epoch with the best validation accuracy
    (ties: the lower training loss), stop after `patience` epochs without improvement."""
    _torch.deterministic(tc.seed)
    t0 = time.perf_counter()
    model = ToolNet(cfg, names, texts)
    opt = torch.optim.Adam(model.parameters(), lr=tc.lr, weight_decay=tc.weight_decay)
    gen = torch.Generator().manual_seed(tc.seed)
    best = (-1.0, float("inf"))
    best_state, best_epoch, since = copy.deepcopy(model.state_dict()), 0, 0
    history = []
    for epoch in range(1, tc.epochs + 1):
        model.train()
        order = torch.randperm(len(train), generator=gen).tolist()
        total, n = 0.0, 0
        for i in range(0, len(order), tc.batch_size):
            b = Batch.from_data_list([train[j] for j in order[i:i + tc.batch_size]])
            loss = bce_loss(model(b), b)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * b.num_graphs
            n += b.num_graphs
        loss_mean = total / max(n, 1)
        val_acc = accuracy_of(model, val) if val else 0.0
        history.append({"epoch": epoch, "loss": loss_mean, "val_acc": val_acc})
        key = (val_acc, -loss_mean)
        if key > (best[0], -best[1]):
            best, best_state, best_epoch, since = (val_acc, loss_mean), copy.deepcopy(model.state_dict()), epoch, 0
        else:
            since += 1
        if progress:
            progress(epoch, tc.epochs, loss_mean, val_acc)
        if val and since >= tc.patience:
            break
    model.load_state_dict(best_state)
    model.eval()
    return FitResult(model, best_epoch, best[0], history, time.perf_counter() - t0)


def model_config(variant: str, emb_dim: int, n_tools: int, tc: TrainConfig) -> ModelConfig:
    return ModelConfig(variant=variant, emb_dim=emb_dim, n_tools=n_tools, hidden=tc.hidden, layers=tc.layers,
                       steps=tc.steps, dropout=tc.dropout)


def train_checkpoint(ds, variant_name: str, tc: TrainConfig, val_scene: int | None = None,
                     progress: Callable[[int, int, float, float], None] | None = None):
    """Train one variant on a data set as one fold (scene `val_scene`, default the last, held out and
    split between validation and test) and return (Checkpoint, FoldResult)."""
    from learning.evaluate import Prepared, run_fold

    scenes = sorted({int(p["scene"]) for p in ds.plans})
    held = scenes[-1] if val_scene is None else val_scene
    if held not in scenes:
        from tamp.errors import TampError

        raise TampError(f"--val-scene {held} has no data; scenes with data: {', '.join(map(str, scenes))}")
    prep = Prepared(ds)
    fold, res, split = run_fold(prep, variant_name, held, tc, progress)
    ck = fold_checkpoint(prep, variant_name, tc, fold, res, split)
    return ck, fold


def fold_checkpoint(prep, variant_name: str, tc: TrainConfig, fold, res: FitResult, split):
    """The Checkpoint of one trained fold (learning.evaluate.run_fold's results): its weights, the
    embedding table and vocabulary of the fold's encoder, the split and the fold's results."""
    from learning.checkpoint import Checkpoint, weights_of

    ds = prep.ds
    enc, _ = prep.get(res.model.v)
    return Checkpoint(domain=ds.domain, variant=variant_name, config=res.model.cfg.to_dict(),
                      state_dict=weights_of(res.model),
                      embedding=enc.embedder.table.to_state(), vocab_names=list(enc.vocab.names),
                      vocab_texts=list(enc.vocab.texts), tools=list(enc.tools), data_digest=ds.digest,
                      train={**tc.to_dict(), "threads": torch.get_num_threads(), "held_out": fold.held_out,
                             "val_goals": list(split.val_goals),
                             "test_goals": list(split.test_goals), "data": ds.source},
                      results={"test": fold.test, "val_acc": fold.val_acc, "best_epoch": fold.best_epoch,
                               "n_train": fold.n_train, "n_val": fold.n_val, "n_test": fold.n_test,
                               "seconds": round(fold.seconds, 2), "history": res.history})


__all__ = ["TrainConfig", "FitResult", "fit", "predict_cases", "accuracy_of", "model_config", "train_checkpoint", "fold_checkpoint"]
