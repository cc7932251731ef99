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
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from learning.data import Labels, PlanData, make_split
from learning.gentest import TYPES
from learning.gentest_score import GenTestScores, LoadedCase, not_scored_lines, scored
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
SCENES = 10    # scenes of each domain: a full cross-validation has this many folds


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
    """One held-out scene: test accuracies, validation accuracy, epochs, sizes and time, and each test
    goal's top prediction beside its labels (`test_cases`: empty for folds journalled before they
    were kept)."""

    held_out: int
    test: dict[str, float]
    val_acc: float
    best_epoch: int
    n_train: int
    n_val: int
    n_test: int
    seconds: float
    test_cases: list[dict] = field(default_factory=list)

    def misses(self) -> list[dict]:
        """The test goals whose top prediction is not acceptable, each with its scene."""
        return [dict(c, scene=self.held_out) for c in self.test_cases if c["prediction"] not in c["acceptable"]]


def goal_record(goal: str, prediction: str, labels: Labels) -> dict:
    """One test goal's record in a FoldResult: the top prediction and the labels it is scored by."""
    return {"goal": goal, "prediction": prediction, "acceptable": sorted(labels.acceptable),
            "fastest": sorted(labels.fastest)}


@dataclass
class VariantResult:
    """A variant's folds on one domain, with mean and standard deviation per metric."""

    domain: str
    variant: str
    folds: list[FoldResult] = field(default_factory=list)
    gentest: GenTestScores | None = None     # GenTest cases scored by the fold holding out their base scene

    def misses(self) -> list[dict] | None:
        """Every fold's test goals whose top prediction is not acceptable; None when a fold has no
        per-goal record (journalled before they were kept), since the list would be short of them."""
        if any(f.n_test and not f.test_cases for f in self.folds):
            return None
        return [m for f in self.folds for m in f.misses()]

    def mean(self, metric: str = "acceptable") -> float:
        return statistics.fmean(f.test[metric] for f in self.folds) if self.folds else float("nan")

    def std(self, metric: str = "acceptable") -> float:
        return statistics.pstdev(f.test[metric] for f in self.folds) if len(self.folds) > 1 else 0.0

    def to_dict(self) -> dict:
        return {"domain": self.domain, "variant": self.variant,
                "mean": {m: self.mean(m) for m in METRICS}, "std": {m: self.std(m) for m in METRICS},
                "folds": [asdict(f) for f in self.folds],
                "gentest": self.gentest.to_dict() if self.gentest is not None else None}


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
    preds = predict_cases(res.model, test)
    acc = accuracies(preds, [c.labels for c in test])
    cases = [goal_record(c.goal, p, c.labels) for c, p in zip(test, preds)]
    return FoldResult(held_out, acc, res.best_val, res.best_epoch, len(train), len(val), len(test), res.seconds,
                      cases), res, split


def cross_validate(prep: Prepared, variant_name: str, tc, folds: list[int] | None = None,
                   progress: Callable | None = None, gentest: list[LoadedCase] | None = None,
                   not_labelled: dict[str, dict[str, int]] | None = None,
                   on_fold: Callable | None = None, journal=None, trained_only: bool = False) -> VariantResult:
    """The variant over held-out scenes `folds` (default every scene of the data set). With `gentest`
    (GenTest cases), each labelled case is scored by the fold that holds out its base scene, so no
    model sees a case's scene in training; cases whose base scene no fold holds out are counted as not
    scored, beside `not_labelled` (reason -> count per type). A fold predicts its scene's unlabelled
    cases too, and the journal keeps those predictions: a case labelled later is scored on read-back.
    `on_fold(checkpoint)` receives each trained fold as a learning.checkpoint.Checkpoint (to keep it:
    `tamp eval --fold-checkpoints`). With `journal` (a learning.fold_journal.FoldJournal), a fold
    finished by an earlier run under the same settings is read back instead of trained, and each newly
    trained fold is appended to it; `trained_only`: only the journal's folds, none trained (a table
    of a run stopped part-way)."""
    scenes = sorted({int(p["scene"]) for p in prep.ds.plans})
    out = VariantResult(prep.ds.domain, variant_name)
    if gentest is not None:
        out.gentest = GenTestScores(not_scored={k: dict(v) for k, v in (not_labelled or {}).items()})
    held: set[int] = set()
    for s in folds or scenes:
        mine = [c for c in gentest or () if c.case.base_scene == s]
        key = journal.key(prep.ds.domain, variant_name, s, tc, prep.ds.digest) if journal else None
        done = journal.get(key, mine) if journal else None
        if done is None and trained_only:
            continue
        held.add(s)
        if done is not None:
            fold, scores = done
        else:
            fold, res, split = run_fold(prep, variant_name, s, tc, progress)
            if on_fold is not None:
                from learning.train import fold_checkpoint

                on_fold(fold_checkpoint(prep, variant_name, tc, fold, res, split))
            said = predict_fold(prep, variant_name, tc, fold, res, split, mine) if mine else {}
            scores = scored(said, mine) if mine else None
            if journal:
                journal.put(key, fold, said)
        out.folds.append(fold)
        if scores is not None:
            out.gentest.add(scores)
    if gentest is not None:
        left = [c.case.type for c in gentest if c.labels is not None and c.case.base_scene not in held]
        if left:
            out.gentest.add(GenTestScores(not_scored={"base_scene_trained": dict(Counter(left))}))
    return out


def predict_fold(prep: Prepared, variant_name: str, tc, fold: FoldResult, res, split,
                 cases: list[LoadedCase]) -> dict[str, str]:
    """Case id -> the top prediction of one trained fold's model on each GenTest case, read through a
    checkpoint of it as `tamp predict` would (new objects' names embedded on the spot)."""
    from learning.gentest_score import predict
    from learning.predict import Predictor
    from learning.train import fold_checkpoint

    return predict(Predictor(fold_checkpoint(prep, variant_name, tc, fold, res, split)), cases)


def _pct(x: float) -> str:
    return "-" if x is None or math.isnan(x) else f"{100 * x:.1f}"


def _has_gentest(rs: dict[str, VariantResult]) -> bool:
    return any(r.gentest is not None for r in rs.values())


def _macro_micro(g: GenTestScores | None) -> str:
    if g is None or not g.rows:
        return "no case"
    return f"{_pct(g.macro())} / {_pct(g.micro())} (n={g.count()})"


def ablation_table(results: dict[str, dict[str, VariantResult]]) -> str:
    """Markdown: per variant and domain, the paper's Test accuracy beside ours (acceptable mean ± std
    over held-out scenes; strict; lenient), the paper's pooled GenTest, and, where GenTest cases were
    scored, ours (acceptable, macro over types / micro pooled)."""
    domains = list(results)
    gen = {d: _has_gentest(results[d]) for d in domains}
    head = "| model | " + " | ".join(f"paper Test {d} | ours {d} (acc. ± std) | strict {d} | lenient {d} | "
                                     f"paper GenTest {d}" + (f" | ours GenTest {d} (macro / micro)" if gen[d] else "")
                                     for d in domains) + " |"
    sep = "|---" * (1 + sum(6 if gen[d] else 5 for d in domains)) + "|"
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
                n = len(r.folds)
                part = "" if n == SCENES else f" ({n} fold{'s' if n > 1 else ''})"   # a run of some folds only
                cells += [paper, f"{_pct(r.mean())} ± {_pct(r.std())}{part}", _pct(r.mean("strict")), _pct(r.mean("lenient"))]
            cells.append(f"{PAPER_GENTEST[v][k]:.2f}")
            if gen[d]:
                cells.append(_macro_micro(r.gentest) if r is not None else "not run")
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def gentest_ablation_table(results: dict[str, dict[str, VariantResult]]) -> str:
    """Markdown: GenTest acceptable accuracy (%) per type I-V, the paper's (one figure per type, both
    domains together) beside ours per domain, then ours macro and micro; empty without GenTest."""
    domains = [d for d in results if _has_gentest(results[d])]
    if not domains:
        return ""
    head = "| model | " + " | ".join(f"paper {t} | " + " | ".join(f"ours {t} {d}" for d in domains) for t in TYPES) + \
        " | " + " | ".join(f"macro {d} | micro {d} | strict micro {d}" for d in domains) + " |"
    n = 1 + len(TYPES) * (1 + len(domains)) + 3 * len(domains)
    rows = [head, "|---" * n + "|"]
    for v in VARIANTS:
        cells = [PAPER_NAMES[v]]
        for i, t in enumerate(TYPES):
            cells.append(f"{PAPER_GENTEST_TYPES[v][i]:.2f}")
            for d in domains:
                g = results[d][v].gentest if v in results[d] else None
                cells.append(_pct(g.per_type()[t]) if g is not None else "-")
        for d in domains:
            g = results[d][v].gentest if v in results[d] else None
            cells += [_pct(g.macro()), _pct(g.micro()), _pct(g.micro("strict"))] if g is not None else ["-"] * 3
        rows.append("| " + " | ".join(cells) + " |")
    counts = []
    for d in domains:
        g = next(r.gentest for r in results[d].values() if r.gentest is not None)
        per = ", ".join(f"{t} {g.count(t)}" for t in TYPES)
        counts.append(f"- {d}: {g.count()} cases scored ({per}); " +
                      ("; ".join(not_scored_lines(g.not_scored)) or "none left out"))
    return "\n".join(rows) + "\n\n" + "\n".join(counts) + "\n"


MISSES_NOT_KEPT = "not kept (a fold journalled before 2026-12-25 has no per-goal record)"


def miss_text(m: dict) -> str:
    """A test miss as `scene/goal: predicted (acceptable: ...)`."""
    return f"{m['scene']}/{m['goal']}: {m['prediction']} (acceptable: {', '.join(m['acceptable'])})"


def misses_markdown(results: dict[str, dict[str, VariantResult]]) -> str:
    """Per domain and variant, the Test goals whose top prediction is not acceptable."""
    lines = []
    for d, rs in results.items():
        for v, r in rs.items():
            ms = r.misses()
            said = MISSES_NOT_KEPT if ms is None else "; ".join(map(miss_text, ms)) or "none"
            lines.append(f"- {d} {PAPER_NAMES[v]}: {said}")
    return "\n".join(lines) + "\n"


def write_ablation(results: dict[str, dict[str, VariantResult]], out: str | Path, meta: dict) -> list[Path]:
    """ablation.md, ablation.json and ablation.png (bar plot, ours vs the paper) under `out`, atomically."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    gen = gentest_ablation_table(results)
    sections = ["# ToolNet ablation: Test accuracy (%), held-out scene\n\n" + ablation_table(results)]
    if gen:
        sections.append("## GenTest I-V: acceptable accuracy (%), each case scored by the fold holding out its "
                        "base scene\n\n" + gen)
    sections.append("## Test misses: held-out scene/goal, top prediction (its acceptable tools)\n\n"
                    + misses_markdown(results))
    md = "\n".join(sections) + "\n" + "".join(f"- {k}: {v}\n" for k, v in meta.items())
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


def _bars(ax, paper: list[float], ours: list[float], err: list[float] | None, ylabel: str, title: str) -> None:
    xs = range(len(VARIANTS))
    ax.bar([x - 0.2 for x in xs], paper, 0.4, label="paper", color="#bbbbbb")
    ax.bar([x + 0.2 for x in xs], ours, 0.4, yerr=err, label="ours (acceptable)", color="#3b75af", capsize=3)
    ax.set_xticks(list(xs), [PAPER_NAMES[v] for v in VARIANTS], rotation=30, ha="right")
    ax.set_ylim(0, 105)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(loc="lower right")


def _plot(results: dict[str, dict[str, VariantResult]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    domains = list(results)
    gen = any(_has_gentest(results[d]) for d in domains)
    fig, axes = plt.subplots(2 if gen else 1, len(domains), figsize=(6 * len(domains), 8 if gen else 4), squeeze=False)
    for j, d in enumerate(domains):
        k = 0 if d == "home" else 1
        ours = [100 * results[d][v].mean() if v in results[d] else 0.0 for v in VARIANTS]
        err = [100 * results[d][v].std() if v in results[d] else 0.0 for v in VARIANTS]
        _bars(axes[0][j], [PAPER_TEST[v][k] for v in VARIANTS], ours, err, "Test accuracy (%)", d)
        if gen:
            g = [results[d][v].gentest if v in results[d] else None for v in VARIANTS]
            micro = [100 * (x.micro() or 0.0) if x is not None else 0.0 for x in g]
            _bars(axes[1][j], [PAPER_GENTEST[v][k] for v in VARIANTS], micro, None,
                  "GenTest accuracy (%, pooled)", f"{d} GenTest")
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
           "cross_validate", "predict_fold", "ablation_table", "gentest_ablation_table", "write_ablation", "evaluate_cases", "evaluate_checkpoint"]
