"""Scoring GenTest I-V: a model's top prediction on each labelled case, per type (macro) and pooled (micro).

A case folder written by `tamp gentest` holds `cases.jsonl` and the case scene files; `tamp gentest
--label` plans each case's tool table with the collector into `<folder>/labels/` (a data set of schema 1
whose `scene` numbers are the cases' numbers). A case is scored only when its pair is in that folder
with at least one planned cell and the scene file it was planned on is still the one on disk (the cells'
`scene_digest`); every other case is counted under why it is not scored (`unlabelled`: not planned yet;
`no_plan`: planned, but no cell found a plan, so there is no label; `stale`: the scene file changed
after labelling), never scored.

Accuracy is the acceptable rate (the top prediction is among the tools within 1.25x of the fastest plan,
`learning.dataset.labels.pair_labels`), strict is the fastest set, lenient the paper's (used by any plan
of the case). Macro: the mean of the per-type accuracies (types with cases); micro: every scored case
counted once, pooled.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path

from learning.dataset.labels import PairLabels, pair_labels
from learning.gentest import TYPES, GenCase, read_cases

METRICS = ("acceptable", "strict", "lenient")
LABELS_FOLDER = "labels"
REASONS = {"unlabelled": "not labelled yet (`tamp gentest --label`)",
           "no_plan": "labelled, but the planner found no plan for any cell (no label)",
           "stale": "the scene file changed after it was labelled (label it again)",
           "base_scene_trained": "its base scene was not held out in any fold that ran",
           "after_fold": "labelled, but the journalled fold holding out its base scene never predicted it"}


def case_folder(folder: str | Path, domain: str) -> Path:
    """`folder` itself when it holds `cases.jsonl`, else `folder/<domain>` (data/gentest ->
    data/gentest/home)."""
    folder = Path(folder)
    return folder if (folder / "cases.jsonl").exists() else folder / domain


def file_digest(path: str | Path) -> str:
    """The first 16 hex digits of the SHA-256 of a file's bytes (the collector's `scene_digest`)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


@dataclass
class LabelledCases:
    """A GenTest folder's cases, the labels of those that have them, and why the others have none."""

    folder: Path
    domain: str
    cases: list[GenCase]
    labels: dict[str, PairLabels] = field(default_factory=dict)     # case id -> labels
    status: dict[str, str] = field(default_factory=dict)            # case id -> "labelled" or a REASONS key

    @property
    def labelled(self) -> list[GenCase]:
        return [c for c in self.cases if self.status[c.id] == "labelled"]

    def not_labelled(self) -> dict[str, Counter]:
        """Reason -> cases per type, for the cases that cannot be scored."""
        out: dict[str, Counter] = {}
        for c in self.cases:
            s = self.status[c.id]
            if s != "labelled":
                out.setdefault(s, Counter())[c.type] += 1
        return out


def read_labelled(folder: str | Path, domain: str | None = None) -> LabelledCases:
    """The cases of a `tamp gentest` folder (with `domain`, `folder/<domain>` when `folder` holds no
    cases itself) with the labels that `--label` planned for them; a case folder without a `labels/`
    data set has every case unlabelled."""
    from learning.dataset import records
    from tamp.errors import TampError

    folder = case_folder(folder, domain) if domain else Path(folder)
    cases = read_cases(folder)
    domains = {c.domain for c in cases}
    if len(domains) > 1:
        raise TampError(f"{folder / 'cases.jsonl'} mixes domains ({', '.join(sorted(domains))}); one folder per domain")
    dom = domain or (next(iter(domains)) if domains else "")
    if domains and dom not in domains:
        raise TampError(f"{folder} holds {next(iter(domains))} GenTest cases, not {dom}")
    out = LabelledCases(folder, dom, cases)
    where = folder / LABELS_FOLDER
    ds = records.load(where, dom) if (where / records.MANIFEST).exists() else None
    if ds is None:
        out.status = {c.id: "unlabelled" for c in cases}
        return out
    labels = pair_labels(ds.cells, ds.plans)
    digests: dict[tuple[int, str], set[str]] = {}
    for cell in ds.cells:
        if cell.get("scene_digest"):
            digests.setdefault((int(cell["scene"]), cell["goal"]), set()).add(cell["scene_digest"])
    done = ds.done
    for c in cases:
        key = (c.number, c.goal)
        if records.pair_id(dom, c.number, c.goal) not in done:
            out.status[c.id] = "unlabelled"
        elif key not in labels:
            out.status[c.id] = "no_plan"
        elif (folder / c.file).exists() and digests.get(key) and file_digest(folder / c.file) not in digests[key]:
            out.status[c.id] = "stale"
        else:
            out.status[c.id] = "labelled"
            out.labels[c.id] = labels[key]
    return out


@dataclass(frozen=True)
class CaseScore:
    """One scored case: the model's top prediction against the case's labels."""

    id: str
    type: str
    base_scene: int
    goal: str
    prediction: str
    acceptable: tuple[str, ...]
    fastest: tuple[str, ...]
    lenient: tuple[str, ...]

    def hit(self, metric: str) -> bool:
        """Whether the prediction is right under `metric` (acceptable, strict or lenient)."""
        return self.prediction in {"acceptable": self.acceptable, "strict": self.fastest,
                                   "lenient": self.lenient}[metric]


def case_score(case: GenCase, prediction: str, labels: PairLabels) -> CaseScore:
    """A case's prediction with its labels, as a row of the scores."""
    return CaseScore(case.id, case.type, case.base_scene, case.goal, prediction, tuple(sorted(labels.acceptable)),
                     tuple(sorted(labels.fastest)), tuple(sorted(labels.lenient)))


@dataclass
class GenTestScores:
    """Scored cases and the cases not scored (reason -> count per type), with per-type, macro and
    micro accuracies."""

    rows: list[CaseScore] = field(default_factory=list)
    not_scored: dict[str, dict[str, int]] = field(default_factory=dict)

    def count(self, typ: str | None = None) -> int:
        return sum(1 for r in self.rows if typ is None or r.type == typ)

    def per_type(self, metric: str = "acceptable") -> dict[str, float | None]:
        """Accuracy (fraction) of each type I-V; None for a type without scored cases."""
        out: dict[str, float | None] = {}
        for t in TYPES:
            rows = [r for r in self.rows if r.type == t]
            out[t] = sum(r.hit(metric) for r in rows) / len(rows) if rows else None
        return out

    def macro(self, metric: str = "acceptable") -> float | None:
        """The unweighted mean of the per-type accuracies over the types that have scored cases."""
        vals = [v for v in self.per_type(metric).values() if v is not None]
        return sum(vals) / len(vals) if vals else None

    def micro(self, metric: str = "acceptable") -> float | None:
        """Every scored case counted once, pooled over types."""
        return sum(r.hit(metric) for r in self.rows) / len(self.rows) if self.rows else None

    def unscored(self) -> int:
        return sum(sum(c.values()) for c in self.not_scored.values())

    def to_dict(self) -> dict:
        return {"cases": self.count(), "per_type": {m: self.per_type(m) for m in METRICS},
                "count_per_type": {t: self.count(t) for t in TYPES},
                "macro": {m: self.macro(m) for m in METRICS}, "micro": {m: self.micro(m) for m in METRICS},
                "not_scored": self.not_scored, "rows": [asdict(r) for r in self.rows]}

    def add(self, other: GenTestScores) -> None:
        """Pool another set's rows and unscored counts into this one (folds of a cross-validation)."""
        self.rows += other.rows
        for reason, per in other.not_scored.items():
            mine = self.not_scored.setdefault(reason, {})
            for t, n in per.items():
                mine[t] = mine.get(t, 0) + n


@dataclass
class LoadedCase:
    """A case with its scene, initial state and goal built from its scene file, and its labels (None:
    not labelled yet; cross-validation still predicts it, so a label planned later is scored)."""

    case: GenCase
    labels: PairLabels | None
    scene: object
    state: object
    goal: object


def load_cases(lc: LabelledCases, unlabelled: bool = False) -> list[LoadedCase]:
    """Scene, state and goal of every labelled case (new objects included), and with `unlabelled`
    of every case not labelled yet too (labels None); a case file that no longer loads is a TampError
    naming it."""
    from tamp.errors import TampError
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene_file

    out = []
    for c in lc.cases:
        if lc.status[c.id] != "labelled" and not (unlabelled and lc.status[c.id] == "unlabelled"):
            continue
        try:
            sc = load_scene_file(lc.folder / c.file)
            st = initial_state(sc)
            goal = goal_from_key(c.domain, c.goal, st)
        except TampError as e:
            raise TampError(f"GenTest case {c.id} ({lc.folder / c.file}) no longer loads: {e}") from None
        out.append(LoadedCase(c, lc.labels.get(c.id), sc, st, goal))
    return out


def predict(predictor, cases: list[LoadedCase]) -> dict[str, str]:
    """Case id -> the top prediction of `predictor` (learning.predict.Predictor), labelled or not."""
    return {lc.case.id: predictor.predict_state(lc.scene, lc.state, lc.goal).best for lc in cases}


def scored(said: dict[str, str], cases: list[LoadedCase]) -> GenTestScores:
    """The labelled `cases` scored by the predictions `said` (case id -> tool); a labelled case
    without a prediction (one the fold that made them never saw) is counted as not scored."""
    mine = [c for c in cases if c.labels is not None]
    late = Counter(c.case.type for c in mine if c.case.id not in said)
    return GenTestScores([case_score(c.case, said[c.case.id], c.labels) for c in mine if c.case.id in said],
                         {"after_fold": dict(late)} if late else {})


def score(predictor, cases: list[LoadedCase], not_scored: dict[str, dict[str, int]] | None = None) -> GenTestScores:
    """The top prediction of `predictor` (learning.predict.Predictor) on each labelled case, scored."""
    out = scored(predict(predictor, [c for c in cases if c.labels is not None]), cases)
    out.add(GenTestScores(not_scored={k: dict(v) for k, v in (not_scored or {}).items()}))
    return out


def fold_checkpoint_path(folder: str | Path, domain: str, variant: str, held_out: int) -> Path:
    """Where `tamp eval --fold-checkpoints FOLDER` keeps the fold of `variant` holding out `held_out`."""
    return Path(folder) / f"{domain}-{variant}-heldout{held_out}.pt"


def score_by_folds(checkpoints: dict[int, object], cases: list[LoadedCase],
                   not_scored: dict[str, dict[str, int]] | None = None) -> GenTestScores:
    """Each case scored by the checkpoint (held-out scene -> learning.checkpoint.Checkpoint) that held
    its base scene out of training, as cross-validation scores it; a case whose base scene no
    checkpoint held out is counted as not scored."""
    from collections import Counter

    from learning.predict import Predictor

    out = GenTestScores(not_scored={k: dict(v) for k, v in (not_scored or {}).items()})
    for held, ck in sorted(checkpoints.items()):
        mine = [c for c in cases if c.case.base_scene == held]
        if mine:
            out.add(score(Predictor(ck), mine))
    left = Counter(c.case.type for c in cases if c.case.base_scene not in checkpoints)
    if left:
        out.add(GenTestScores(not_scored={"base_scene_trained": dict(left)}))
    return out


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}"


def scores_table(s: GenTestScores) -> str:
    """Markdown: per type I-V its cases, acceptable, strict and lenient accuracy (%) and the cases not
    scored; then the macro (mean of types) and pooled (micro) rows."""
    rows = ["| type | cases | acceptable | strict | lenient | not scored |", "|---|---|---|---|---|---|"]
    per = {m: s.per_type(m) for m in METRICS}
    for t in TYPES:
        skipped = ", ".join(f"{per_t[t]} {reason}" for reason, per_t in sorted(s.not_scored.items()) if per_t.get(t))
        rows.append(f"| {t} | {s.count(t)} | " + " | ".join(_pct(per[m][t]) for m in METRICS) + f" | {skipped or '-'} |")
    rows.append(f"| macro (mean of types) | {s.count()} | " + " | ".join(_pct(s.macro(m)) for m in METRICS) + " | |")
    rows.append(f"| pooled (micro) | {s.count()} | " + " | ".join(_pct(s.micro(m)) for m in METRICS)
                + f" | {s.unscored() or '-'} |")
    return "\n".join(rows) + "\n"


def not_scored_lines(not_scored: dict[str, dict[str, int]]) -> list[str]:
    """One line per reason: how many cases (per type) are not scored and why."""
    out = []
    for reason, per in sorted(not_scored.items()):
        n = sum(per.values())
        if n:
            kinds = ", ".join(f"{t} {per[t]}" for t in TYPES if per.get(t))
            out.append(f"{n} case(s) not scored, {REASONS.get(reason, reason)}: type {kinds}")
    return out


def write_json(path: str | Path, payload: dict) -> Path:
    """Write `payload` as indented JSON to `path` atomically."""
    from tamp.files import atomic_write

    return atomic_write(path, json.dumps(payload, indent=1, sort_keys=True) + "\n")


__all__ = ["METRICS", "REASONS", "case_folder", "file_digest", "LabelledCases", "read_labelled", "CaseScore", "fold_checkpoint_path", "score_by_folds",
           "case_score", "GenTestScores", "LoadedCase", "load_cases", "score", "scores_table", "not_scored_lines",
           "write_json"]
