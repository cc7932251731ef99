"""Training time of the full ToolNet ablation on one split, and prediction time per scene.

    .venv/bin/python bench/train_speed.py [--data data/plans] [--domains home,factory]
        [--variants ggcn,...,toolnet] [--held-out 10] [--epochs N] [--threads 1] [--predictions 50]
        [--json out.json]

For each domain it trains every variant once on the fold that holds `--held-out` out (default the last
scene with data), with the training settings of `tamp train` (early stopping included), and prints
each variant's training seconds, epochs and test accuracy, and the total. It then loads the trained
ToolNet (the last variant) as `tamp predict` does and times `Predictor.predict_state` on every shipped
scene of the domain with one goal each (after one warm-up call per scene): the median and the 95th
percentile in milliseconds. Targets (issue 17): the full ablation (7 variants x 2 domains) within
30 minutes on this 2-core CPU; a prediction within 10 ms once the model is loaded.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

TARGETS = {"ablation_s": 30 * 60.0, "predict_ms": 10.0}


def time_training(ds, variants: list[str], tc, held_out: int | None) -> tuple[list[dict], object]:
    """Train each variant on one fold; per variant its seconds, epochs and test accuracies, and the
    checkpoint of the last one."""
    from learning.checkpoint import Checkpoint, weights_of
    from learning.evaluate import Prepared, run_fold

    scenes = sorted({int(p["scene"]) for p in ds.plans})
    held = scenes[-1] if held_out is None else held_out
    prep = Prepared(ds)
    rows, last = [], None
    for v in variants:
        t0 = time.perf_counter()
        fold, res, split = run_fold(prep, v, held, tc)
        rows.append({"variant": v, "seconds": round(time.perf_counter() - t0, 3), "fit_s": round(fold.seconds, 3),
                     "epochs": len(res.history), "best_epoch": fold.best_epoch, "test": fold.test,
                     "n_train": fold.n_train})
        enc, _ = prep.get(res.model.v)
        last = Checkpoint(domain=ds.domain, variant=v, config=res.model.cfg.to_dict(),
                          state_dict=weights_of(res.model), embedding=enc.embedder.table.to_state(),
                          vocab_names=list(enc.vocab.names), vocab_texts=list(enc.vocab.texts),
                          tools=list(enc.tools), data_digest=ds.digest,
                          train={**tc.to_dict(), "held_out": held, "val_goals": list(split.val_goals),
                                 "test_goals": list(split.test_goals)})
    return rows, last


def time_prediction(ck, repeats: int, scenes: list[int] | None = None) -> dict:
    """Milliseconds per `predict_state` call over the domain's shipped scenes (one goal each)."""
    from learning.predict import Predictor
    from tamp.goal_parser import goal_from_key
    from tamp.goals import canonical_goals
    from tamp.scenes import initial_state, list_scenes, load_scene

    pred = Predictor(ck)
    keys = list(canonical_goals(ck.domain))
    inputs = []
    for k, n in enumerate(scenes or list_scenes(ck.domain)):
        sc = load_scene(ck.domain, n)
        st = initial_state(sc)
        inputs.append((sc, st, goal_from_key(ck.domain, keys[k % len(keys)], st)))
    for sc, st, g in inputs:                  # warm-up: vocabulary, caches
        pred.predict_state(sc, st, g)
    times = []
    for _ in range(repeats):
        for sc, st, g in inputs:
            t0 = time.perf_counter()
            pred.predict_state(sc, st, g)
            times.append(1000 * (time.perf_counter() - t0))
    times.sort()
    return {"calls": len(times), "median_ms": round(statistics.median(times), 3),
            "p95_ms": round(times[min(len(times) - 1, int(0.95 * len(times)))], 3)}


def main(argv: list[str] | None = None) -> dict:
    from learning import _torch
    from learning.data import load_dataset
    from learning.models import VARIANTS
    from learning.train import TrainConfig

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="data/plans")
    ap.add_argument("--domains", default="home,factory")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--held-out", type=int, default=None)
    ap.add_argument("--epochs", type=int, default=None)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--predictions", type=int, default=20, help="timed passes over the scenes")
    ap.add_argument("--scenes", default=None, help="scenes timed for prediction (default all)")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    threads = _torch.set_threads(a.threads)
    tc = TrainConfig()
    if a.epochs:
        tc = TrainConfig(**{**tc.to_dict(), "epochs": a.epochs})
    variants = [v for v in a.variants.split(",") if v]
    bad = [v for v in variants if v not in VARIANTS]
    if bad:
        ap.error(f"unknown variant {bad[0]}; valid: {', '.join(VARIANTS)}")
    scenes = [int(s) for s in a.scenes.split(",")] if a.scenes else None
    out: dict = {"threads": threads, "train": tc.to_dict(), "domains": {}}
    total = 0.0
    for d in a.domains.split(","):
        ds = load_dataset(a.data, d)
        rows, ck = time_training(ds, variants, tc, a.held_out)
        pred = time_prediction(ck, a.predictions, scenes)
        secs = sum(r["seconds"] for r in rows)
        total += secs
        out["domains"][d] = {"data": ds.source, "digest": ds.digest, "plans": len(ds.plans), "variants": rows,
                             "train_s": round(secs, 2), "predict": pred, "predict_variant": ck.variant}
        print(f"{d}: {len(ds.plans)} plans ({ds.source}, digest {ds.digest}), held-out scene "
              f"{ck.train['held_out']}, {threads} thread(s)")
        for r in rows:
            print(f"  {r['variant']:<8} {r['seconds']:8.1f} s  {r['epochs']:3d} epochs (best {r['best_epoch']:3d})  "
                  f"test acceptable {100 * r['test']['acceptable']:5.1f} %  strict {100 * r['test']['strict']:5.1f} %")
        print(f"  training {secs:.1f} s; prediction ({ck.variant}) median {pred['median_ms']:.2f} ms, "
              f"p95 {pred['p95_ms']:.2f} ms per scene over {pred['calls']} calls")
    out["ablation_s"] = round(total, 2)
    print(f"ablation ({len(variants)} variant(s) x {len(out['domains'])} domain(s), one split): {total:.1f} s "
          f"(target <= {TARGETS['ablation_s']:.0f} s for 7 x 2)")
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
