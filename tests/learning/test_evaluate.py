"""learning.evaluate: accuracy functions on hand-made label tables, fold statistics, the ablation files."""

from __future__ import annotations

import json

import pytest

from learning.data import NO_TOOL
from learning.dataset.labels import PairLabels
from learning.evaluate import (PAPER_TEST, FoldResult, VariantResult, ablation_table, accuracies,
                               goal_record, misses_markdown, write_ablation)


def lab(fastest, acceptable, lenient):
    return PairLabels(1, "g", 10.0, frozenset(fastest), frozenset(acceptable), frozenset(lenient))


def test_accuracy_strict_and_lenient_on_a_hand_made_table():
    labels = [lab({"stool"}, {"stool", "chair"}, {"stool", "chair", "box"}),
              lab({NO_TOOL}, {NO_TOOL}, {NO_TOOL, "mop"}),
              lab({"mop"}, {"mop", "sponge"}, {"mop", "sponge"}),
              lab({"tray"}, {"tray"}, {"tray", "box"})]
    preds = ["chair", "mop", "mop", "box"]
    acc = accuracies(preds, labels)
    assert acc == {"acceptable": 0.5, "strict": 0.25, "lenient": 1.0}
    assert accuracies([], []) == {"acceptable": 0.0, "strict": 0.0, "lenient": 0.0}
    with pytest.raises(ValueError, match="2 predictions for 1 label sets"):
        accuracies(["a", "b"], labels[:1])


def fold(s, a, st=None):
    return FoldResult(s, {"acceptable": a, "strict": st if st is not None else a, "lenient": 1.0}, 1.0, 3, 10, 2, 2, 0.1)


def test_mean_and_std_over_held_out_scenes():
    r = VariantResult("home", "ggcn", [fold(1, 1.0, 0.5), fold(2, 0.5, 0.5)])
    assert r.mean() == 0.75 and r.std() == pytest.approx(0.25) and r.mean("strict") == 0.5
    assert VariantResult("home", "l", [fold(1, 0.5)]).std() == 0.0
    d = r.to_dict()
    assert d["mean"]["acceptable"] == 0.75 and len(d["folds"]) == 2


def test_the_ablation_table_puts_the_paper_beside_ours(tmp_path):
    results = {"home": {"ggcn": VariantResult("home", "ggcn", [fold(1, 1.0), fold(2, 0.5)])},
               "factory": {}}
    md = ablation_table(results)
    rows = md.strip().splitlines()
    assert len(rows) == 2 + 7
    assert rows[2].startswith("| GGCN | 61.53 | 75.0 ± 25.0 (2 folds) | 75.0 | 100.0 | 55.93 | 86.36 | not run")
    assert rows[-1].startswith("| +W (ToolNet) | 88.88 | not run")
    paths = write_ablation(results, tmp_path / "abl", {"seed": 0})
    assert [p.name for p in paths] == ["ablation.md", "ablation.json", "ablation.png"]
    js = json.loads(paths[1].read_text())
    assert js["paper"]["test"]["toolnet"] == list(PAPER_TEST["toolnet"])
    assert js["results"]["home"]["ggcn"]["mean"]["acceptable"] == 0.75
    assert paths[2].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_eval_rotates_the_held_out_scene(tiny_data, tmp_path):
    from typer.testing import CliRunner

    from tamp.cli.main import app

    r = CliRunner().invoke(app, ["eval", "-d", "home", "--data", str(tiny_data), "-v", "l", "--folds", "1,3",
                                 "--epochs", "2", "-o", str(tmp_path / "cv")])
    assert r.exit_code == 0, r.output
    assert "home l: acceptable" in r.stdout and "over 2 held-out scene(s)" in r.stdout
    # each fold keeps its test goals' top predictions beside their labels
    js = json.loads((tmp_path / "cv" / "ablation.json").read_text())
    for f in js["results"]["home"]["l"]["folds"]:
        assert len(f["test_cases"]) == f["n_test"] > 0
        assert all(c["acceptable"] and {"goal", "prediction", "fastest"} <= set(c) for c in f["test_cases"])
    misses = sum(c["prediction"] not in c["acceptable"] for f in js["results"]["home"]["l"]["folds"]
                 for c in f["test_cases"])
    assert ("home l Test misses" in r.stdout) == (misses > 0)
    # with --out, one variant's folds are written as the table (the other variants "not run")
    md = (tmp_path / "cv" / "ablation.md").read_text()
    assert "| +L |" in md and "not run" in md and "variants: ['l']" in md
    r = CliRunner().invoke(app, ["eval", "-d", "home", "--data", str(tiny_data), "--folds", "1,x"])
    assert r.exit_code == 2 and "--folds takes scene numbers" in r.stderr


def test_an_interrupted_cross_validation_resumes_from_its_journal(tiny_data, tmp_path):
    import json

    from typer.testing import CliRunner

    from tamp.cli.main import app

    def run(folds: str, epochs: str = "2"):
        r = CliRunner().invoke(app, ["eval", "-d", "home", "--data", str(tiny_data), "-v", "l", "--folds", folds,
                                     "--epochs", epochs, "-o", str(tmp_path / "cv")])
        assert r.exit_code == 0, r.output
        return r.stdout, json.loads((tmp_path / "cv" / "ablation.json").read_text())

    out, first = run("1,3")
    journal = tmp_path / "cv" / "folds.jsonl"
    assert len(journal.read_text().splitlines()) == 2 and "read back" not in out
    # a write cut short leaves a torn last line: it is dropped, its fold trained again
    journal.write_text(journal.read_text() + '{"format": "toolnet-folds-2", "key": {"dom')
    out, again = run("1,3")
    assert "2 of 2 fold(s) read back" in out
    assert again["results"]["home"]["l"]["folds"] == first["results"]["home"]["l"]["folds"]
    assert again["meta"]["folds_read_back"] == 2
    # more folds: the finished ones are read back, only the new one trains
    out, wider = run("1,2,3")
    assert "2 of 3 fold(s) read back" in out and len(journal.read_text().splitlines()) == 3
    assert [f["held_out"] for f in wider["results"]["home"]["l"]["folds"]] == [1, 2, 3]
    # other training settings never reuse a fold
    out, _ = run("1,3", epochs="1")
    assert "read back" not in out and len(journal.read_text().splitlines()) == 5
    # --journal-only: the table of what the journal holds, nothing trained (scene 4 never ran)
    r = CliRunner().invoke(app, ["eval", "-d", "home", "--data", str(tiny_data), "-v", "l", "--folds", "1,2,3,4",
                                 "--epochs", "2", "-o", str(tmp_path / "cv"), "--journal-only"])
    assert r.exit_code == 0, r.output
    assert len(journal.read_text().splitlines()) == 5
    table = json.loads((tmp_path / "cv" / "ablation.json").read_text())
    assert [f["held_out"] for f in table["results"]["home"]["l"]["folds"]] == [1, 2, 3]
    assert "(3 folds)" in (tmp_path / "cv" / "ablation.md").read_text()
    r = CliRunner().invoke(app, ["eval", "-d", "home", "--data", str(tiny_data), "-o", str(tmp_path / "none"),
                                 "--journal-only"])
    assert r.exit_code == 2 and "no journal" not in r.stderr and "there is none" in r.stderr


def test_a_fold_read_back_scores_gentest_by_its_kept_predictions_against_todays_labels(tmp_path):
    """The journal keeps a fold's GenTest predictions, of its scene's unlabelled cases too: read back,
    they are scored against the labels as they are now (a case labelled since the fold is scored by
    the prediction made then), and only a case the fold never predicted is counted as not scored."""
    from learning.fold_journal import FoldJournal
    from learning.gentest import GenCase
    from learning.gentest_score import LoadedCase
    from learning.train import TrainConfig

    def case(i, typ, acceptable):
        c = GenCase(f"home/{typ}/{i}", typ, "home", 3, i, "g", "a change", f"scenes/case_{i}.yaml")
        return LoadedCase(c, None if acceptable is None else lab(acceptable, acceptable, acceptable), None, None, None)

    fold = FoldResult(3, {"acceptable": 1.0, "strict": 1.0, "lenient": 1.0}, 1.0, 3, 10, 2, 2, 0.1)
    key = FoldJournal.key("home", "l", 3, TrainConfig(), "abc")
    # at training time 1001 and 1002 were labelled, 1003 not yet: all three predicted
    FoldJournal(tmp_path).put(key, fold, {"home/I/1001": "stool", "home/II/1002": "stool", "home/V/1003": "tray"})
    # since then: 1002 relabelled (stool acceptable now), 1003 labelled, 1004 added and labelled
    now = [case(1001, "I", {"stool"}), case(1002, "II", {"stool"}), case(1003, "V", {"tray"}),
           case(1004, "IV", {"chair"}), case(1005, "IV", None)]
    back, scores = FoldJournal(tmp_path).get(key, now)
    assert back == fold and scores.micro() == 1.0 and scores.count() == 3
    assert scores.not_scored == {"after_fold": {"IV": 1}}
    assert FoldJournal(tmp_path).get(FoldJournal.key("home", "l", 3, TrainConfig(epochs=1), "abc"), now) is None


def test_a_fold_is_keyed_by_the_thread_count_it_trained_at():
    """One seed gives one fold only at one thread count: a fold trained at 2 threads is not read back
    for a run at 1 (the default, whose key is the one journals had before threads were keyed)."""
    import torch

    from learning.fold_journal import FoldJournal
    from learning.train import TrainConfig

    before = torch.get_num_threads()
    try:
        torch.set_num_threads(1)
        one = FoldJournal.key("home", "toolnet", 3, TrainConfig(), "abc")
        torch.set_num_threads(2)
        two = FoldJournal.key("home", "toolnet", 3, TrainConfig(), "abc")
    finally:
        torch.set_num_threads(before)
    assert "threads" not in one and two == {**one, "threads": 2}


def test_a_minilm_fold_of_the_batched_vectors_is_not_read_back(tmp_path):
    """+C and +W folds journalled before MiniLM vectors were encoded one phrase at a time trained on
    vectors that depended on their batch: their key lacks the vectors' version, so they train again;
    a GloVe variant's folds keep their key."""
    from learning import phrase_cache
    from learning.fold_journal import FoldJournal
    from learning.train import TrainConfig

    new = FoldJournal.key("home", "toolnet", 3, TrainConfig(), "abc")
    assert new["vectors"] == phrase_cache.VERSION >= 2
    old = {k: v for k, v in new.items() if k != "vectors"}
    FoldJournal(tmp_path).put(old, FoldResult(3, {"acceptable": 1.0, "strict": 1.0, "lenient": 1.0}, 1.0, 3, 10, 2, 2, 0.1), {})
    assert FoldJournal(tmp_path).get(new, []) is None and FoldJournal(tmp_path).get(old, []) is not None
    assert "vectors" not in FoldJournal.key("home", "nt", 3, TrainConfig(), "abc")


def test_a_folds_test_misses_name_the_goal_the_prediction_and_the_acceptable_tools(tmp_path):
    """What a user reads to see what ToolNet gets wrong: each missed test goal with its held-out scene,
    the top prediction and the acceptable tools; kept through the fold journal; a fold journalled
    before the goals were kept says so instead of an empty (and false) list."""
    from learning.fold_journal import FoldJournal
    from learning.train import TrainConfig

    cases = [goal_record("milk_in_fridge", "chair", lab({"stool"}, {"stool"}, {"stool", "chair"})),
             goal_record("light_off", NO_TOOL, lab({NO_TOOL}, {NO_TOOL}, {NO_TOOL}))]
    f = FoldResult(4, {"acceptable": 0.5, "strict": 0.5, "lenient": 1.0}, 1.0, 3, 10, 2, 2, 0.1, cases)
    assert f.misses() == [{"goal": "milk_in_fridge", "prediction": "chair", "acceptable": ["stool"],
                           "fastest": ["stool"], "scene": 4}]
    r = VariantResult("home", "toolnet", [f])
    assert "- home +W (ToolNet): 4/milk_in_fridge: chair (acceptable: stool)" in misses_markdown({"home": {"toolnet": r}})
    key = FoldJournal.key("home", "toolnet", 4, TrainConfig(), "abc")
    FoldJournal(tmp_path).put(key, f, {})
    back, _ = FoldJournal(tmp_path).get(key, [])
    assert back == f and back.misses() == f.misses()
    old = fold(5, 1.0)           # journalled before: n_test 2, no per-goal record
    assert VariantResult("home", "toolnet", [f, old]).misses() is None
    assert "no per-goal record" in misses_markdown({"home": {"toolnet": VariantResult("home", "toolnet", [old])}})
    md = write_ablation({"home": {"toolnet": r}}, tmp_path / "abl", {})[0].read_text()
    assert "## Test misses" in md and "4/milk_in_fridge: chair" in md
