"""Test accuracy by held-out scene (10 folds, mean +- std) and the ablation table, plot and JSON.

A fold trains on 9 scenes' data; the 10th scene's goals are split between validation (model selection,
early stopping) and test. Accuracy: the top prediction is acceptable for its (scene, goal); strict: it is
in the fastest set; lenient (the paper's): it was used by any collected plan of the pair.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from learning.data import Labels, PlanData, make_split
from learning.examples import Case, Encoder, build_examples
from learning.models import PAPER_NAMES, VARIANTS, variant

# TOOLNET.md section 4 (the paper's results, accuracy %): Test home / factory, GenTest types I-V, and
# GenTest pooled home / factory.
PAPER_TEST = {"ggcn": (61.53, 86.36), "metric": (72.30, 89.77), "attn": (83.07, 91.06), "l": (70.76, 89.77),
              "nt": (83.07, 95.12), "c": (88.88, 100.0), "toolnet": (88.88, 100.0)}
PAPER_GENTEST_TYPES = {"ggcn": (30.15, 20.07, 23.51, 35.79, 56.93), "metric": (66.67, 43.31, 54.34, 35.79, 70.53),
                       "attn": (66.67, 73.67, 61.28, 40.34, 93.56), "l": (66.67, 80.97, 75.0, 50.0, 97.34),
                       "nt": (66.67, 100.0, 75.0, 50.0, 97.34), "c": (71.43, 100.0, 100.0, 59.21, 100.0),
                       "toolnet": (100.0, 100.0, 100.0, 64.56, 100.0)}
PAPER_GENTEST = {"ggcn": (55.93, 23.08), "metric": (60.08, 46.04), "attn": (63.05, 67.75), "l": (67.21, 72.54),
                 "nt": (82.19, 72.54), "c": (91.09, 88.66), "toolnet": (100.0, 90.02)}
METRICS = ("acceptable", "strict", "lenient")


def accuracies(predictions: list[str], labels: list[Labels]) -> dict[str, float]:
    """Acceptable, strict and lenient accuracy (fractions) of top predictions against their labels."""
    if len(predictions) != len(labels):
        raise ValueError(f"{len(predictions)} predictions for {len(labels)} label sets")
    if not labels:
        return {m: 0.0 for m in METRICS}
    n = len(labels)
    return {"acceptable": sum(p in lab.acceptable for p, lab in zip(predictions, labels)) / n,
            "strict": sum(p in lab.fastest for p, lab in zip(predictions, labels)) / n,
            "lenient": sum(p in lab.lenient for p, lab in zip(predictions, labels)) / n}


@dataclass
class FoldResult:
    """One held-out scene: test accuracies, validation accuracy, epochs, sizes and time."""

    held_out: int
    test: dict[str, float]
    val_acc: float
    best_epoch: int
    n_train: int
    n_val: int
    n_test: int
    seconds: float


@dataclass
class VariantResult:
    """A variant's folds on one domain, with mean and standard deviation per metric."""

    domain: str
    variant: str
    folds: list[FoldResult] = field(default_factory=list)

    def mean(self, metric: str = "acceptable") -> float:
        return statistics.fmean(f.test[metric] for f in self.folds) if self.folds else float("nan")

    def std(self, metric: str = "acceptable") -> float:
        return statistics.pstdev(f.test[metric] for f in self.folds) if len(self.folds) > 1 else 0.0

    def to_dict(self) -> dict:
        return {"domain": self.domain, "variant": self.variant,
                "mean": {m: self.mean(m) for m in METRICS}, "std": {m: self.std(m) for m in METRICS},
                "folds": [asdict(f) for f in self.folds]}


class Prepared:
    """A data set's examples per embedding kind and weighting, built once and shared by every fold."""

    def __init__(self, ds: PlanData):
        from learning.embeddings import Embedder

        self.ds = ds
        self._enc: dict[str, Encoder] = {}
        self._ex: dict = {}
        self._Embedder = Embedder

    def get(self, var) -> tuple[Encoder, object]:
        if var.embedding not in self._enc:
            from tamp.catalogue import load_catalogue

            words = {n: o.words for n, o in load_catalogue(self.ds.domain).objects.items()}
            self._enc[var.embedding] = Encoder(self.ds.domain, self._Embedder(var.embedding, synonyms=words))
        key = (var.embedding, var.weighted)
        if key not in self._ex:
            self._ex[key] = build_examples(self.ds, self._enc[var.embedding], var.weighted)
        return self._enc[var.embedding], self._ex[key]


def run_fold(prep: Prepared, variant_name: str, held_out: int, tc, progress: Callable | None = None):
    """Train `variant_name` on every scene but `held_out`; (FoldResult, FitResult, Split)."""
    from learning.train import fit, model_config, predict_cases

    var = variant(variant_name)
    enc, ex = prep.get(var)
    split = make_split(held_out, {c.goal for c in ex.cases if c.scene == held_out and not c.removed}, tc.seed)
    train = [d for s, g, d in ex.train if split.part(s, g) == "train"]
    # evaluated on the held-out scene's own states, labelled by its tool table (not removal copies)
    val = [c for c in ex.cases if not c.removed and split.part(c.scene, c.goal) == "val"]
    test = [c for c in ex.cases if not c.removed and split.part(c.scene, c.goal) == "test"]
    names, texts = enc.vectors()
    res = fit(train, val, model_config(variant_name, enc.embedder.dim, len(enc.tools), tc), tc, names, texts,
              progress)
    acc = accuracies(predict_cases(res.model, test), [c.labels for c in test])
    return FoldResult(held_out, acc, res.best_val, res.best_epoch, len(train), len(val), len(test), res.seconds), res, split


def cross_validate(prep: Prepared, variant_name: str, tc, folds: list[int] | None = None,
                   progress: Callable | None = None) -> VariantResult:
    """The variant over held-out scenes `folds` (default every scene of the data set)."""
    scenes = sorted({int(p["scene"]) for p in prep.ds.plans})
    out = VariantResult(prep.ds.domain, variant_name)
    for s in folds or scenes:
        out.folds.append(run_fold(prep, variant_name, s, tc, progress)[0])
    return out


def _pct(x: float) -> str:
    return "-" if x is None or math.isnan(x) else f"{100 * x:.1f}"


def ablation_table(results: dict[str, dict[str, VariantResult]]) -> str:
    """Markdown: per variant and domain, the paper's Test accuracy beside ours (acceptable mean ± std
    over held-out scenes; strict; lenient), and the paper's pooled GenTest."""
    domains = list(results)
    head = "| model | " + " | ".join(f"paper Test {d} | ours {d} (acc. ± std) | strict {d} | lenient {d} | "
                                     f"paper GenTest {d}" for d in domains) + " |"
    sep = "|---" * (1 + 5 * len(domains)) + "|"
    rows = [head, sep]
    for v in VARIANTS:
        cells = [PAPER_NAMES[v]]
        for d in domains:
            r = results[d].get(v)
            k = 0 if d == "home" else 1
            paper = f"{PAPER_TEST[v][k]:.2f}"
            if r is None or not r.folds:
                cells += [paper, "not run", "-", "-"]
            else:
                cells += [paper, f"{_pct(r.mean())} ± {_pct(r.std())}", _pct(r.mean("strict")), _pct(r.mean("lenient"))]
            cells.append(f"{PAPER_GENTEST[v][k]:.2f}")
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def write_ablation(results: dict[str, dict[str, VariantResult]], out: str | Path, meta: dict) -> list[Path]:
    """ablation.md, ablation.json and ablation.png (bar plot, ours vs the paper) under `out`, atomically."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    md = "# ToolNet ablation: Test accuracy (%), held-out scene\n\n" + ablation_table(results) + "\n" + \
         "".join(f"- {k}: {v}\n" for k, v in meta.items())
    js = json.dumps({"meta": meta, "paper": {"test": PAPER_TEST, "gentest": PAPER_GENTEST,
                                             "gentest_types": PAPER_GENTEST_TYPES},
                     "results": {d: {v: r.to_dict() for v, r in rs.items()} for d, rs in results.items()}}, indent=1)
    paths = []
    for name, text in (("ablation.md", md), ("ablation.json", js)):
        tmp = out / (name + ".tmp")
        tmp.write_text(text)
        os.replace(tmp, out / name)
        paths.append(out / name)
    paths.append(_plot(results, out / "ablation.png"))
    return paths


def _plot(results: dict[str, dict[str, VariantResult]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    domains = list(results)
    fig, axes = plt.subplots(1, len(domains), figsize=(6 * len(domains), 4), squeeze=False)
    xs = range(len(VARIANTS))
    for ax, d in zip(axes[0], domains):
        ours = [100 * results[d][v].mean() if v in results[d] else 0.0 for v in VARIANTS]
        err = [100 * results[d][v].std() if v in results[d] else 0.0 for v in VARIANTS]
        paper = [PAPER_TEST[v][0 if d == "home" else 1] for v in VARIANTS]
        ax.bar([x - 0.2 for x in xs], paper, 0.4, label="paper", color="#bbbbbb")
        ax.bar([x + 0.2 for x in xs], ours, 0.4, yerr=err, label="ours (acceptable)", color="#3b75af", capsize=3)
        ax.set_xticks(list(xs), [PAPER_NAMES[v] for v in VARIANTS], rotation=30, ha="right")
        ax.set_ylim(0, 105)
        ax.set_ylabel("Test accuracy (%)")
        ax.set_title(d)
        ax.legend(loc="lower right")
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)
    return path


def evaluate_cases(model, cases: list[Case]) -> dict[str, float]:
    """Accuracies of a trained model on `cases`."""
    from learning.train import predict_cases

    return accuracies(predict_cases(model, cases), [c.labels for c in cases])


def evaluate_checkpoint(ck, ds: PlanData) -> tuple[dict[str, float], int]:
    """A checkpoint's accuracies on its own test goals of its held-out scene in `ds`, and their count."""
    from learning.examples import build_examples
    from learning.predict import Predictor

    p = Predictor(ck)
    ex = build_examples(ds, p.encoder, False)
    p.sync_vocabulary()
    held, goals = ck.train["held_out"], set(ck.train["test_goals"])
    test = [c for c in ex.cases if c.scene == held and c.goal in goals and not c.removed]
    return evaluate_cases(p.model, test), len(test)


__all__ = ["PAPER_TEST", "PAPER_GENTEST", "PAPER_GENTEST_TYPES", "METRICS", "accuracies", "FoldResult", "VariantResult", "Prepared", "run_fold",
           "cross_validate", "ablation_table", "write_ablation", "evaluate_cases", "evaluate_checkpoint"]
