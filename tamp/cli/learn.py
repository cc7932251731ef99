"""`tamp train`, `tamp eval` and `tamp predict`: ToolNet on the collected plans (learning/).

torch, PyG and the embedding packages are imported inside the commands, so `import tamp` and
`tamp --help` never load them.
"""

from __future__ import annotations

from pathlib import Path

import typer

from tamp.cli.app import app
from tamp.errors import TampError

VARIANT_HELP = "ggcn | metric | attn | l | nt | c | toolnet (cumulative, as in the paper)"


def _check_variant(name: str) -> None:
    from learning.models import VARIANTS

    if name not in VARIANTS:
        raise TampError(f"unknown --variant '{name}'; valid: {', '.join(VARIANTS)}")


def _dataset(data: Path, domain: str):
    from learning.data import load_dataset

    ds = load_dataset(data, domain)
    if not ds.plans:
        raise TampError(f"the {domain} data set at {ds.source} holds no plans yet")
    return ds


def _describe(con, ds) -> None:
    state = "complete" if ds.complete else f"collection unfinished ({ds.pairs} pairs so far)"
    con.print(f"{ds.domain}: {len(ds.plans)} plans, {len(ds.cells)} tool-table cells from {ds.source}, "
              f"{state} (digest {ds.digest})")


def _train_config(seed: int, epochs: int | None, threads: int | None):
    from learning import _torch
    from learning.train import TrainConfig

    _torch.set_threads(threads)
    if epochs is not None and epochs < 1:
        raise TampError(f"--epochs must be at least 1, got {epochs}")
    tc = TrainConfig(seed=seed)
    return TrainConfig(**{**tc.to_dict(), "epochs": epochs}) if epochs else tc


def _progress_bar(out, label: str):
    """A rich progress bar over epochs and the callback that advances it."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("{task.fields[info]}"), console=out, transient=False)
    task = bar.add_task(label, total=None, info="")

    def step(epoch: int, total: int, loss: float, val: float) -> None:
        bar.update(task, completed=epoch, total=total, info=f"loss {loss:.4f}  val acc {100 * val:.1f} %")
    return bar, step


def _folds(folds: str | None) -> list[int] | None:
    if folds is None or folds == "all":
        return None
    try:
        return [int(x) for x in folds.split(",") if x.strip()]
    except ValueError:
        raise TampError(f"--folds takes scene numbers such as 1,2,3 or 'all', got '{folds}'") from None


@app.command()
def train(
    domain: str = typer.Option(..., "--domain", "-d", help="home or factory"),
    variant: str = typer.Option("toolnet", "--variant", "-v", help=VARIANT_HELP),
    data: Path = typer.Option(Path("data/plans"), "--data", help="the collected data set (tamp collect)"),
    out: Path = typer.Option(None, "--out", "-o", help="checkpoint file (default: the shipped learning/checkpoints/<domain>.pt)"),
    seed: int = typer.Option(0, "--seed", help="seed of the weights, the batch order and the split"),
    epochs: int = typer.Option(None, "--epochs", help="most epochs (early stopping on validation)"),
    val_scene: int = typer.Option(None, "--val-scene", help="scene held out for validation and test (default: the last)"),
    threads: int = typer.Option(None, "--threads", help="torch threads (default TOOLNET_THREADS or 1)"),
) -> None:
    """Train a ToolNet variant on the collected plans and write its checkpoint atomically."""
    from tamp.catalogue import load_catalogue

    load_catalogue(domain)
    _check_variant(variant)
    from learning.checkpoint import default_path, save
    from learning.train import train_checkpoint
    from tamp.cli.console import console

    tc = _train_config(seed, epochs, threads)
    ds = _dataset(data, domain)
    con = console()
    _describe(con, ds)
    bar, step = _progress_bar(con, f"train {variant}")
    with bar:
        ck, fold = train_checkpoint(ds, variant, tc, val_scene, step)
    path = save(ck, out or default_path(domain))
    t = fold.test
    con.print(f"best epoch {fold.best_epoch} (val acc {100 * fold.val_acc:.1f} % on {fold.n_val} cases); held-out "
              f"scene {fold.held_out} test on {fold.n_test} cases: acceptable {100 * t['acceptable']:.1f} %, strict "
              f"{100 * t['strict']:.1f} %, lenient {100 * t['lenient']:.1f} %; {fold.seconds:.1f} s")
    con.print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")


@app.command(name="eval")
def evaluate(
    domain: str = typer.Option(None, "--domain", "-d", help="home or factory (with --ablation: default both)"),
    checkpoint: Path = typer.Option(None, "--checkpoint", "-c", help="evaluate this checkpoint on its held-out test goals"),
    ablation: bool = typer.Option(False, "--ablation", help="every variant, held-out scene folds, table + plot"),
    variant: str = typer.Option("toolnet", "--variant", "-v", help=VARIANT_HELP),
    data: Path = typer.Option(Path("data/plans"), "--data", help="the collected data set"),
    folds: str = typer.Option(None, "--folds", help="held-out scenes, e.g. 1,2,3 (default all 10)"),
    out: Path = typer.Option(None, "--out", "-o", help="folder for ablation.md/json/png and the journal of finished "
                             "folds, folds.jsonl, that a rerun resumes from (default out/ablation with --ablation; a "
                             "cross-validation of one variant writes them only when given)"),
    seed: int = typer.Option(0, "--seed", help="seed"),
    epochs: int = typer.Option(None, "--epochs", help="most epochs per fold"),
    threads: int = typer.Option(None, "--threads", help="torch threads (default TOOLNET_THREADS or 1)"),
    gentest: bool = typer.Option(False, "--gentest", help="score the checkpoint (default: the shipped one) on the "
                                 "labelled GenTest I-V cases"),
    cases: Path = typer.Option(None, "--cases", help="GenTest case folder (default data/gentest/<domain>); "
                               "the folds and the ablation score its labelled cases too"),
    json_out: Path = typer.Option(None, "--json", help="with --gentest: the scores' JSON file "
                                  "(default out/gentest/<domain>-<variant>.json)"),
    fold_checkpoints: Path = typer.Option(None, "--fold-checkpoints", help="a folder: the folds write their checkpoints "
                                          "there; with --gentest, each case is scored by the one holding out its base scene"),
    journal_only: bool = typer.Option(False, "--journal-only", help="train nothing: the table of the folds the --out "
                                      "folder's journal holds (a run stopped part-way)"),
) -> None:
    """Test accuracy by held-out scene (mean +- std over folds), a checkpoint's test, GenTest I-V, or the
    ablation (with GenTest columns where labelled cases exist)."""
    from tamp.catalogue import load_catalogue
    from tamp.cli.console import console

    con = console()
    if gentest:
        if ablation:
            raise TampError("give either --gentest or --ablation, not both (the ablation scores the labelled "
                            "GenTest cases itself)")
        if domain is not None:
            load_catalogue(domain)
        if fold_checkpoints is not None:
            if checkpoint is not None or domain is None:
                raise TampError("--gentest --fold-checkpoints scores the folds of --domain D (and --variant), "
                                "not a --checkpoint")
            _eval_gentest_folds(con, domain, variant, fold_checkpoints, cases, json_out)
        else:
            _eval_gentest(con, domain, checkpoint, cases, json_out)
        return
    if checkpoint is not None:
        if ablation:
            raise TampError("give either --checkpoint or --ablation, not both")
        from learning import checkpoint as ckm
        from learning.evaluate import evaluate_checkpoint

        ck = ckm.load(checkpoint, domain)
        ds = _dataset(data, ck.domain)
        acc, n = evaluate_checkpoint(ck, ds)
        held = ck.train["held_out"]
        if ds.digest != ck.data_digest:
            con.print(f"note: the data ({ds.digest}) differ from the training data ({ck.data_digest})")
        con.print(f"{checkpoint}: {ck.variant} on {ck.domain}, held-out scene {held}, {n} test cases: "
                  f"acceptable {100 * acc['acceptable']:.1f} %, strict {100 * acc['strict']:.1f} %, "
                  f"lenient {100 * acc['lenient']:.1f} %")
        return
    from learning.evaluate import MISSES_NOT_KEPT, Prepared, cross_validate, miss_text, write_ablation
    from learning.gentest import TYPES
    from learning.models import VARIANTS

    domains = [domain] if domain else (["home", "factory"] if ablation else [])
    if not domains:
        raise TampError("give --domain (home or factory), --checkpoint, or --ablation")
    for d in domains:
        load_catalogue(d)
    _check_variant(variant)
    tc = _train_config(seed, epochs, threads)
    scene_list = _folds(folds)
    variants = list(VARIANTS) if ablation else [variant]
    results: dict = {}
    import time

    from learning.fold_journal import FoldJournal

    folder = out or (Path("out/ablation") if ablation else None)
    # each finished fold is journalled beside the table, so an interrupted run resumes there
    journal = FoldJournal(folder, fold_checkpoints) if folder is not None else None
    if journal_only and (journal is None or not journal.path.exists()):
        raise TampError(f"--journal-only reads the journal of finished folds, and there is none at "
                        f"{(folder or Path('out/ablation')) / 'folds.jsonl'} (give the --out of the run)")

    t0 = time.perf_counter()
    digests: dict[str, str] = {}
    for d in domains:
        ds = _dataset(data, d)
        _describe(con, ds)
        digests[d] = ds.digest
        prep = Prepared(ds)
        gen, not_labelled = _fold_gentest(con, cases, d, unlabelled=not journal_only)
        results[d] = {}
        for v in variants:
            bar, step = _progress_bar(con, f"{d} {v}")
            before = journal.reused if journal else 0
            with bar:
                r = cross_validate(prep, v, tc, scene_list, step, gen, not_labelled,
                                   _fold_saver(fold_checkpoints, d, v) if fold_checkpoints else None, journal,
                                   trained_only=journal_only)
            if journal_only and not r.folds:
                con.print(f"{d} {v}: no finished fold in {journal.path}")
                continue
            if journal and journal.reused > before:
                con.print(f"{d} {v}: {journal.reused - before} of {len(r.folds)} fold(s) read back from {journal.path} "
                          "(finished by an earlier run with the same settings)")
            results[d][v] = r
            con.print(f"{d} {v}: acceptable {100 * r.mean():.1f} ± {100 * r.std():.1f} %, strict "
                      f"{100 * r.mean('strict'):.1f} %, lenient {100 * r.mean('lenient'):.1f} % over "
                      f"{len(r.folds)} held-out scene(s)")
            ms = r.misses()
            if ms:
                con.print(f"{d} {v} Test misses ({len(ms)}): " + "; ".join(map(miss_text, ms)))
            elif ms is None:
                con.print(f"{d} {v} Test misses: {MISSES_NOT_KEPT}")
            if r.gentest is not None:
                g = r.gentest
                con.print(f"{d} {v} GenTest: " + (f"macro {100 * g.macro():.1f} %, micro {100 * g.micro():.1f} %, "
                          f"strict micro {100 * g.micro('strict'):.1f} % on {g.count()} cases (" +
                          ", ".join(f"{t} {g.count(t)}" for t in TYPES) + ")" if g.rows else
                          "no case of a held-out base scene"))
    if ablation or out is not None:
        meta = {"variants": variants, "folds": scene_list or "all", "seed": seed, "train": tc.to_dict(), "data": str(data),
                "seconds": round(time.perf_counter() - t0, 1),
                "train_seconds": round(sum(f.seconds for r in results.values() for x in r.values() for f in x.folds), 1),
                "folds_read_back": journal.reused if journal else 0,
                "digests": digests}
        for p in write_ablation(results, folder, meta):
            con.print(f"wrote {p}")


def _fold_gentest(con, cases: Path | None, domain: str, unlabelled: bool = True):
    """The GenTest cases that cross-validation scores (each labelled one by the fold holding out its
    base scene; with `unlabelled` the others too, which the folds predict for the journal, so a label
    planned later is scored without training again) and the unscored counts, or (None, None) where
    none is labelled (said; an explicit --cases folder that does not exist is an error)."""
    from learning.gentest_score import case_folder, load_cases, not_scored_lines, read_labelled

    folder = case_folder(cases or Path("data/gentest"), domain)
    if cases is None and not (folder / "cases.jsonl").exists():
        con.print(f"GenTest: no cases at {folder} (tamp gentest -d {domain}): left out")
        return None, None
    lc = read_labelled(folder, domain)
    if not lc.labelled:
        con.print(f"GenTest: none of the {len(lc.cases)} cases at {folder} is labelled "
                  f"(tamp gentest -d {domain} --out {folder} --label): left out")
        return None, None
    con.print(f"GenTest: {len(lc.labelled)} of {len(lc.cases)} cases at {folder} labelled")
    for line in not_scored_lines(lc.not_labelled()):
        con.print(f"  {line}")
    return load_cases(lc, unlabelled), {k: dict(v) for k, v in lc.not_labelled().items()}


def _fold_saver(folder: Path, domain: str, variant: str):
    """on_fold for cross_validate: each fold's checkpoint written under `folder`."""
    from learning.checkpoint import save
    from learning.gentest_score import fold_checkpoint_path

    def keep(ck) -> None:
        save(ck, fold_checkpoint_path(folder, domain, variant, int(ck.train["held_out"])))

    return keep


def _eval_gentest_folds(con, domain: str, variant: str, folder: Path, cases: Path | None, json_out: Path | None) -> None:
    """`tamp eval --gentest --fold-checkpoints F`: every labelled case scored by the fold checkpoint
    that held its base scene out of training."""
    from learning import checkpoint as ckm
    from learning.gentest_score import (case_folder, load_cases, not_scored_lines, read_labelled, score_by_folds,
                                        scores_table, write_json)

    _check_variant(variant)
    paths = sorted(folder.glob(f"{domain}-{variant}-heldout*.pt")) if folder.is_dir() else []
    if not paths:
        raise TampError(f"--fold-checkpoints {folder}: no {domain} {variant} fold checkpoint there (write them with "
                        f"`tamp eval -d {domain} -v {variant} --fold-checkpoints {folder}`)")
    cks = {}
    for p in paths:
        ck = ckm.load(p, domain)
        if ck.variant != variant:
            raise TampError(f"{p} holds a {ck.variant} model, not {variant}")
        cks[int(ck.train["held_out"])] = ck
    where = case_folder(cases or Path("data/gentest"), domain)
    lc = read_labelled(where, domain)
    unscored = lc.not_labelled()
    con.print(f"{where}: {len(lc.cases)} GenTest cases, {len(lc.labelled)} labelled; {len(cks)} fold checkpoint(s) "
              f"({domain} {variant}, held out: {', '.join(map(str, sorted(cks)))})")
    if not lc.labelled:
        raise TampError(f"no labelled GenTest case in {where} to score: label them with "
                        f"`tamp gentest -d {domain} --out {where} --label`")
    s = score_by_folds(cks, load_cases(lc), unscored)
    for line in not_scored_lines(s.not_scored):
        con.print(f"  {line}")
    con.print(scores_table(s), markup=False, soft_wrap=True)
    out = json_out or Path("out/gentest") / f"{domain}-{variant}-folds.json"
    write_json(out, {"fold_checkpoints": str(folder), "domain": domain, "variant": variant, "held_out": sorted(cks),
                     "data_digest": sorted({ck.data_digest for ck in cks.values()}), "cases": str(where),
                     "scores": s.to_dict()})
    con.print(f"wrote {out}")


def _eval_gentest(con, domain: str | None, checkpoint: Path | None, cases: Path | None, json_out: Path | None) -> None:
    """`tamp eval --gentest`: a checkpoint's top prediction on every labelled GenTest case, per type
    I-V (macro) and pooled (micro), as a table and a JSON file; unlabelled cases counted, not scored."""
    from learning import checkpoint as ckm
    from learning.gentest_score import (case_folder, load_cases, not_scored_lines, read_labelled, score,
                                        scores_table, write_json)
    from learning.predict import Predictor

    if checkpoint is None and domain is None:
        raise TampError("--gentest needs --domain (the shipped checkpoint) or --checkpoint")
    path = checkpoint or ckm.default_path(domain)
    ck = ckm.load(path, domain)
    # reports name the shipped checkpoint relative to the package, not by this machine's path
    shown = checkpoint or Path("learning/checkpoints") / path.name
    folder = case_folder(cases or Path("data/gentest"), ck.domain)
    lc = read_labelled(folder, ck.domain)
    unscored = lc.not_labelled()
    con.print(f"{folder}: {len(lc.cases)} GenTest cases, {len(lc.labelled)} labelled")
    for line in not_scored_lines(unscored):
        con.print(f"  {line}")
    if not lc.labelled:
        raise TampError(f"no labelled GenTest case in {folder} to score: label them with "
                        f"`tamp gentest -d {ck.domain} --out {folder} --label`")
    s = score(Predictor(ck), load_cases(lc), unscored)
    held = ck.train.get("held_out")
    own = sum(r.base_scene == held for r in s.rows)
    con.print(f"{shown}: {ck.variant} on {ck.domain} (scene {held} held out in training): {s.count()} cases scored, "
              f"{own} of them made from its held-out scene")
    con.print(scores_table(s), markup=False, soft_wrap=True)
    out = json_out or Path("out/gentest") / f"{ck.domain}-{ck.variant}.json"
    write_json(out, {"checkpoint": str(shown), "domain": ck.domain, "variant": ck.variant, "held_out": held,
                     "data_digest": ck.data_digest, "cases": str(folder), "scores": s.to_dict()})
    con.print(f"wrote {out}")


@app.command()
def predict(
    domain: str = typer.Option(None, "--domain", "-d", help="home or factory"),
    scene: int = typer.Option(None, "--scene", "-s", help="scene number"),
    goal: str = typer.Option(None, "--goal", "-g", help="goal text, a goal id, or constraints"),
    scene_file: Path = typer.Option(None, "--scene-file", help="a scene YAML file instead of --scene"),
    checkpoint: Path = typer.Option(None, "--checkpoint", "-c", help="default: the shipped learning/checkpoints/<domain>.pt"),
    json_out: Path = typer.Option(None, "--json", help="write the likelihoods here"),
) -> None:
    """Tool likelihoods for a scene and a goal, most likely first."""
    from tamp.cli.scene_args import GOAL_HINT, resolve_goal, resolve_scene
    from tamp.scenes import initial_state

    if goal is None or not goal.strip():
        raise TampError(GOAL_HINT)
    sc = resolve_scene(domain, scene, scene_file)
    state = initial_state(sc)
    g = resolve_goal(goal, state)
    import json
    import os

    from learning import checkpoint as ckm
    from learning.predict import Predictor
    from tamp.cli.console import console

    ck = ckm.load(checkpoint or ckm.default_path(sc.domain), sc.domain)
    pred = Predictor(ck).predict_state(sc, state, g)
    con = console()
    con.print(f"{sc.name}: {g.text} ({ck.variant}, {ck.embedding['kind']} embeddings)")
    for tool, p in pred.likelihoods:
        con.print(f"  {tool:<14} {p:.3f}")
    for n in pred.unscored:
        con.print(f"  {n:<14} not scored: a {ck.variant} model scores only the {ck.domain} catalogue's tools "
                  "(+L and later variants score any candidate node)")
    for key, src in pred.sources.items():
        con.print(f"  new {key.split(':', 1)[0]} '{key.split(':', 1)[1]}': embedded now ({src})")
    if json_out is not None:
        json_out.parent.mkdir(parents=True, exist_ok=True)
        tmp = json_out.with_name(json_out.name + ".tmp")
        tmp.write_text(json.dumps(pred.to_dict(), indent=1))
        os.replace(tmp, json_out)
        con.print(f"wrote {json_out}")


@app.command()
def gentest(
    domain: str = typer.Option(..., "--domain", "-d", help="home or factory"),
    out: Path = typer.Option(None, "--out", "-o", help="case folder (default data/gentest/<domain>)"),
    per_type: int = typer.Option(100, "--per-type", min=1, help="cases per type (fewer where the domain allows fewer); "
                                 "a folder with cases keeps them and gets new ones up to this many"),
    seed: int = typer.Option(0, "--seed", help="seed of the case sampling"),
    data: Path = typer.Option(None, "--data", help="the collected data set: type II also removes each pair's fastest tool, "
                              "and a change must bear on a tool the pair's plans used"),
    label: bool = typer.Option(False, "--label", help="plan the cases' tool tables in Drake (resumable) instead of generating"),
    workers: int = typer.Option(1, "--workers", "-w", min=1, help="with --label: worker processes"),
    time_limit: float = typer.Option(45.0, "--time-limit", min=1.0, help="with --label: seconds per tool-table cell"),
) -> None:
    """GenTest I-V: write real scene files with objects moved, removed or replaced, or label them."""
    from tamp.catalogue import load_catalogue

    load_catalogue(domain)
    from collections import Counter

    from learning import gentest as gt
    from tamp.cli.console import console

    con = console()
    folder = out or Path("data/gentest") / domain
    if label:
        from learning.dataset.collect import check_resume, run
        from learning.dataset.table import CollectSettings
        from tamp.cli.collect import pair_progress

        cases = gt.read_cases(folder)
        jobs = gt.label_jobs(folder, cases)
        check_resume(folder / "labels", jobs, True)
        # no augmentation: removal copies would reload the case as a shipped scene, and GenTest plans
        # are labels, not training data
        with pair_progress(f"{domain} GenTest cases", len(jobs)) as (_, on_pair):
            ds = run(folder / "labels", jobs, CollectSettings(time_limit=time_limit), resume=True, workers=workers,
                     augmentation=False, on_pair=on_pair)
        con.print(f"{folder / 'labels'}: {len(ds.pairs)} of {len(jobs)} cases labelled, {len(ds.plans)} plans")
        return
    labels = None
    if data is not None:
        from learning.data import labels_by_pair, load_dataset

        labels = labels_by_pair(load_dataset(data, domain))
    before = len(gt.read_cases(folder)) if (folder / "cases.jsonl").exists() else 0
    cases, skipped = gt.generate(domain, folder, per_type, seed, labels)
    n = Counter(c.type for c in cases)
    con.print(f"{folder}: " + ", ".join(f"type {t} {n[t]}" for t in gt.TYPES) + f" cases ({len(cases)} scene files"
              + (f"; the {before} already there kept, {len(cases) - before} added" if before else "") + ")")
    if skipped:
        con.print("skipped (the file or its goal did not load): " + ", ".join(f"{k} {v}" for k, v in sorted(skipped.items())))
    con.print(f"label them with `tamp gentest -d {domain} --out {folder} --label` (a tool table per case, in Drake)")
