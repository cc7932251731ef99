"""ToolNet's training settings chosen on validation: a small grid, each setting over held-out folds.

    .venv/bin/python bench/hparam_sweep.py [--data data/plans] [--domains home,factory]
        [--variant toolnet] [--folds 3,6,9] [--grid default,lr=1e-3,lr=1e-2,hidden=128]
        [--epochs N] [--threads 1] [--json out.json] [--out table.md]

Each grid entry changes `learning.train.TrainConfig`'s defaults (`default` changes nothing;
`lr=1e-3+hidden=128` changes two). For every domain and entry it trains the variant on each fold
(every scene but the held-out one; the held-out scene's goals split between validation and test,
as `tamp eval` does) and records the mean VALIDATION accuracy (the early-stopping epoch's), which
is what chooses a setting, and beside it the mean test accuracy, which is reported and never used
to choose. It prints one table per domain, the chosen entry marked, and says whether the default
is the choice. Results are written after every (domain, entry) to --json, atomically, and a rerun
with the same file skips what it holds (a long sweep resumes after an interruption).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import fields
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

DEFAULT_GRID = "default,lr=1e-3,lr=1e-2,hidden=128"


def parse_entry(entry: str, base) -> object:
    """A TrainConfig from `base` with the changes of one grid entry ("default", "lr=1e-3",
    "lr=1e-3+hidden=128"); a ValueError naming the entry and the valid fields otherwise."""
    from dataclasses import replace

    if entry == "default":
        return base
    types = {f.name: f.type for f in fields(base)}
    changes = {}
    for part in entry.split("+"):
        key, eq, value = part.partition("=")
        if not eq or key not in types or key in ("seed",):
            valid = ", ".join(k for k in types if k != "seed")
            raise ValueError(f"grid entry '{entry}': '{part}' is not field=value with a field of {valid}")
        try:
            changes[key] = int(value) if types[key] in (int, "int") else float(value)
        except ValueError:
            raise ValueError(f"grid entry '{entry}': {key} must be a number, got '{value}'") from None
    return replace(base, **changes)


def sweep_entry(prep, variant: str, tc, folds: list[int], log=print) -> dict:
    """Mean validation and test accuracy of one setting over `folds`, with each fold's figures."""
    from learning.evaluate import run_fold

    rows = []
    for s in folds:
        t0 = time.perf_counter()
        fold, res, _ = run_fold(prep, variant, s, tc)
        rows.append({"held_out": s, "val": fold.val_acc, "test": fold.test["acceptable"],
                     "strict": fold.test["strict"], "best_epoch": fold.best_epoch, "n_val": fold.n_val,
                     "seconds": round(time.perf_counter() - t0, 2)})
        log(f"    fold {s}: validation {100 * fold.val_acc:5.1f} %  test {100 * fold.test['acceptable']:5.1f} %  "
            f"(best epoch {fold.best_epoch}, {rows[-1]['seconds']:.0f} s)")
    return {"val": statistics.fmean(r["val"] for r in rows), "test": statistics.fmean(r["test"] for r in rows),
            "strict": statistics.fmean(r["strict"] for r in rows), "folds": rows}


def chosen(results: dict) -> str:
    """The entry with the best mean validation accuracy (the first listed on a tie)."""
    return max(results, key=lambda e: (results[e]["val"], -list(results).index(e)))


def table(domain: str, results: dict) -> str:
    best = chosen(results)
    lines = [f"{domain}:", "", "| setting | mean validation | mean test (acceptable) | mean test (strict) | folds |",
             "|---|---|---|---|---|"]
    for e, r in results.items():
        mark = " (chosen)" if e == best else ""
        lines.append(f"| {e}{mark} | {100 * r['val']:.1f} % | {100 * r['test']:.1f} % | {100 * r['strict']:.1f} % "
                     f"| {','.join(str(f['held_out']) for f in r['folds'])} |")
    return "\n".join(lines)


def _write(path: str | None, text: str) -> None:
    """`text` written to `path` atomically (a temporary file renamed); nothing without a path."""
    if not path:
        return
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(p)


def main(argv: list[str] | None = None) -> dict:
    from learning import _torch
    from learning.data import load_dataset
    from learning.evaluate import Prepared
    from learning.models import VARIANTS
    from learning.train import TrainConfig

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="data/plans")
    ap.add_argument("--domains", default="home,factory")
    ap.add_argument("--variant", default="toolnet")
    ap.add_argument("--folds", default="3,6,9", help="held-out scenes (comma separated)")
    ap.add_argument("--grid", default=DEFAULT_GRID, help="comma-separated entries: default, field=value[+field=value]")
    ap.add_argument("--epochs", type=int, default=None, help="most epochs of every entry (default TrainConfig's)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--json", default=None, help="results, written after every entry; a rerun resumes from it")
    ap.add_argument("--out", default=None, help="the tables (markdown)")
    a = ap.parse_args(argv)
    if a.variant not in VARIANTS:
        ap.error(f"unknown variant {a.variant}; valid: {', '.join(VARIANTS)}")
    try:
        folds = [int(s) for s in a.folds.split(",") if s.strip()]
    except ValueError:
        ap.error(f"--folds must be comma-separated scene numbers, got '{a.folds}'")
    base = TrainConfig() if not a.epochs else TrainConfig(epochs=a.epochs)
    entries = [e.strip() for e in a.grid.split(",") if e.strip()]
    try:
        configs = {e: parse_entry(e, base) for e in entries}
    except ValueError as err:
        ap.error(str(err))
    threads = _torch.set_threads(a.threads)
    out: dict = {"variant": a.variant, "folds": folds, "base": base.to_dict(), "threads": threads, "domains": {}}
    if a.json and Path(a.json).exists():
        old = json.loads(Path(a.json).read_text())
        if old.get("variant") == a.variant and old.get("folds") == folds and old.get("base") == base.to_dict():
            out["domains"] = old.get("domains", {})
    texts = []
    for d in [x for x in a.domains.split(",") if x]:
        ds = load_dataset(a.data, d)
        prep = Prepared(ds)
        dom = out["domains"].setdefault(d, {"digest": ds.digest, "entries": {}})
        if dom.get("digest") != ds.digest:
            dom.update(digest=ds.digest, entries={})      # another data set: start over
        print(f"{d}: {len(ds.plans)} plans, variant {a.variant}, folds {a.folds}, {threads} thread(s)", flush=True)
        for e, tc in configs.items():
            if e in dom["entries"]:
                print(f"  {e}: from {a.json}", flush=True)
                continue
            print(f"  {e}:", flush=True)
            dom["entries"][e] = {**sweep_entry(prep, a.variant, tc, folds), "config": tc.to_dict()}
            _write(a.json, json.dumps(out, indent=1))
        results = {e: dom["entries"][e] for e in configs}
        dom["chosen"] = chosen(results)
        texts.append(table(d, results))
        print(texts[-1])
        print(f"  chosen on validation: {dom['chosen']}"
              + (" (the default)" if dom["chosen"] == "default" else " (not the default)"), flush=True)
    _write(a.json, json.dumps(out, indent=1))
    _write(a.out, f"variant {a.variant}, folds {a.folds}, base {base.to_dict()}\n\n" + "\n\n".join(texts) + "\n")
    return out


if __name__ == "__main__":
    main()
