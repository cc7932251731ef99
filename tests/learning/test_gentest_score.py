"""learning.gentest_score and `tamp eval --gentest`: labelled GenTest cases scored per type and pooled.

The case folders are real `tamp gentest` output (scene files of home scene 1); their labels are
hand-made schema-1 cell records in `labels/`, as `tamp gentest --label` writes them, so nothing here
plans.
"""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from learning.dataset.records import SCHEMA, write_manifest
from learning.evaluate import FoldResult, VariantResult, ablation_table, gentest_ablation_table, write_ablation
from learning.gentest import generate
from learning.gentest_score import (CaseScore, GenTestScores, file_digest, read_labelled, scores_table)
from tamp.cli.main import app

runner = CliRunner()


def row(typ: str, prediction: str, acceptable: set[str], fastest: set[str] | None = None, i: int = 0) -> CaseScore:
    return CaseScore(f"home/{typ}/{i}", typ, 1, "g", prediction, tuple(sorted(acceptable)),
                     tuple(sorted(fastest or acceptable)), tuple(sorted(acceptable)))


def test_macro_is_the_mean_of_types_and_micro_pools_the_cases():
    rows = [row("I", "stool", {"stool"}, i=1), row("I", "chair", {"stool", "chair"}, {"stool"}, i=2),
            row("I", "box", {"tray"}, i=3), row("II", "mop", {"mop"}), row("IV", "headphones", {"stool"}, i=4),
            row("IV", "no_tool", {"stool"}, i=5)]
    s = GenTestScores(rows, {"unlabelled": {"III": 2}})
    assert s.per_type() == {"I": pytest.approx(2 / 3), "II": 1.0, "III": None, "IV": 0.0, "V": None}
    assert s.macro() == pytest.approx((2 / 3 + 1 + 0) / 3)      # types without cases do not count
    assert s.micro() == pytest.approx(3 / 6)
    assert s.per_type("strict")["I"] == pytest.approx(1 / 3) and s.micro("strict") == pytest.approx(2 / 6)
    assert GenTestScores().macro() is None and GenTestScores().micro() is None
    table = scores_table(s).splitlines()
    assert table[2] == "| I | 3 | 66.7 | 33.3 | 66.7 | - |"
    assert table[4] == "| III | 0 | - | - | - | 2 unlabelled |"
    assert table[-2].startswith("| macro (mean of types) | 6 | 55.6 |")
    assert table[-1] == "| pooled (micro) | 6 | 50.0 | 33.3 | 50.0 | 2 |"
    pooled = GenTestScores([row("V", "guava", {"guava"})], {"unlabelled": {"III": 1, "V": 1}})
    pooled.add(s)
    assert pooled.count() == 7 and pooled.not_scored == {"unlabelled": {"III": 3, "V": 1}}
    d = s.to_dict()
    assert d["micro"]["acceptable"] == 0.5 and d["count_per_type"]["I"] == 3 and len(d["rows"]) == 6


def _cell(case, cell: str, tools: list[str], t: float | None, digest: str, status: str = "planned") -> dict:
    return {"schema": SCHEMA, "kind": "cell", "id": f"home/{case.number}/{case.goal}/{cell}", "domain": "home",
            "scene": case.number, "scene_digest": digest, "goal": case.goal, "cell": cell, "allowed": tools,
            "status": status, "failure": None if status == "planned" else "motion", "reason": "solved",
            "tools": tools, "execution_time": t, "plan_id": None, "planning_s": 0.0, "code_version": "test"}


def _pair(case) -> dict:
    return {"schema": SCHEMA, "kind": "pair", "id": f"home/{case.number}/{case.goal}", "domain": "home",
            "scene": case.number, "goal": case.goal, "cells": 1}


@pytest.fixture
def case_folder(tmp_path):
    """Five GenTest cases of home scene 1 (one per type): the first two labelled, the third planned
    without any plan, the fourth labelled on a scene file that changed since, the fifth unlabelled."""
    from tamp.catalogue import load_catalogue
    from tamp.scenes import load_scene_file

    folder = tmp_path / "gentest" / "home"
    cases, _ = generate("home", folder, per_type=1, scenes=[1])
    assert [c.type for c in cases] == ["I", "II", "III", "IV", "V"]
    tools = load_catalogue("home").tools
    recs = []
    for k, c in enumerate(cases[:4]):
        sc = load_scene_file(folder / c.file)
        present = [t for t in tools if t in sc.poses]
        digest = file_digest(folder / c.file) if k != 3 else "0" * 16
        if k == 2:
            recs.append(_cell(c, "none", [], None, digest, status="failed"))
        else:
            recs += [_cell(c, present[0], [present[0]], 30.0, digest), _cell(c, "none", [], 60.0, digest)]
        recs.append(_pair(c))
    labels = folder / "labels"
    write_manifest(labels, "home", complete=False)
    (labels / "journal.jsonl").write_text("".join(json.dumps(r) + "\n" for r in recs))
    return folder, cases


def test_labelled_cases_are_read_and_the_others_counted(case_folder):
    folder, cases = case_folder
    lc = read_labelled(folder.parent, "home")            # data/gentest -> data/gentest/home
    assert [lc.status[c.id] for c in cases] == ["labelled", "labelled", "no_plan", "stale", "unlabelled"]
    assert [c.id for c in lc.labelled] == [cases[0].id, cases[1].id]
    assert lc.not_labelled() == {"no_plan": {"III": 1}, "stale": {"IV": 1}, "unlabelled": {"V": 1}}
    lab = lc.labels[cases[0].id]
    assert len(lab.acceptable) == 1 and "no_tool" in lab.lenient        # 60 s > 1.25 x 30 s
    bare = folder.parent / "bare"
    generate("home", bare, per_type=1, scenes=[1])
    assert set(read_labelled(bare).status.values()) == {"unlabelled"}


@pytest.fixture
def checkpoint(tiny_data, tmp_path):
    ck = tmp_path / "l.pt"
    r = runner.invoke(app, ["train", "-d", "home", "--data", str(tiny_data), "-v", "l", "--epochs", "2", "-o", str(ck)])
    assert r.exit_code == 0, r.output
    return ck


def test_eval_gentest_scores_the_labelled_cases_with_a_checkpoint(case_folder, checkpoint, tmp_path):
    from learning import checkpoint as ckm
    from learning.gentest_score import load_cases
    from learning.predict import Predictor

    folder, cases = case_folder
    out = tmp_path / "g.json"
    r = runner.invoke(app, ["eval", "--gentest", "-c", str(checkpoint), "--cases", str(folder), "--json", str(out)])
    assert r.exit_code == 0, r.output
    text = " ".join(r.stdout.split())
    assert "5 GenTest cases, 2 labelled" in text and "2 cases scored, 0 of them made from its held-out scene" in text
    assert "1 case(s) not scored, not labelled yet (`tamp gentest --label`): type V 1" in text
    assert "1 case(s) not scored, labelled, but the planner found no plan for any cell (no label): type III 1" in text
    table = r.stdout.splitlines()
    assert "| III | 0 | - | - | - | 1 no_plan |" in table and any(x.startswith("| pooled (micro) | 2 |") for x in table)
    js = json.loads(out.read_text())
    rows = js["scores"]["rows"]
    assert [x["id"] for x in rows] == [cases[0].id, cases[1].id] and js["variant"] == "l"
    # the scores are the predictor's own top choices, against the hand-made labels
    p = Predictor(ckm.load(checkpoint))
    lc = read_labelled(folder)
    for x, c in zip(rows, load_cases(lc)):
        assert x["prediction"] == p.predict_state(c.scene, c.state, c.goal).best
    hits = [x["prediction"] in x["acceptable"] for x in rows]
    assert js["scores"]["micro"]["acceptable"] == sum(hits) / 2
    assert js["scores"]["not_scored"] == {"no_plan": {"III": 1}, "stale": {"IV": 1}, "unlabelled": {"V": 1}}


def test_eval_gentest_refuses_a_folder_with_nothing_labelled(checkpoint, tmp_path):
    generate("home", tmp_path / "bare", per_type=1, scenes=[1])
    r = runner.invoke(app, ["eval", "--gentest", "-c", str(checkpoint), "--cases", str(tmp_path / "bare")])
    assert r.exit_code == 2 and "no labelled GenTest case in" in r.stderr
    assert "5 case(s) not scored, not labelled yet" in " ".join(r.stdout.split())
    r = runner.invoke(app, ["eval", "--gentest", "-c", str(checkpoint), "--cases", str(tmp_path / "none")])
    assert r.exit_code == 2 and "cases.jsonl not found" in r.stderr
    r = runner.invoke(app, ["eval", "--gentest", "--ablation"])
    assert r.exit_code == 2 and "either --gentest or --ablation" in r.stderr


def test_folds_score_the_cases_of_their_held_out_scene(case_folder, tiny_data):
    folder, _ = case_folder
    args = ["eval", "-d", "home", "--data", str(tiny_data), "-v", "l", "--epochs", "1", "--cases", str(folder)]
    r = runner.invoke(app, args + ["--folds", "1"])
    assert r.exit_code == 0, r.output
    text = " ".join(r.stdout.split())
    assert "GenTest: 2 of 5 cases at" in text
    assert "home l GenTest: macro" in text and "on 2 cases (I 1, II 1, III 0, IV 0, V 0)" in text
    r = runner.invoke(app, args + ["--folds", "3"])              # no case comes from scene 3
    assert r.exit_code == 0, r.output
    assert "home l GenTest: no case of a held-out base scene" in " ".join(r.stdout.split())


def test_the_ablation_gets_gentest_columns_only_with_cases(tmp_path):
    fold = FoldResult(1, {"acceptable": 1.0, "strict": 1.0, "lenient": 1.0}, 1.0, 1, 1, 1, 1, 0.1)
    g = GenTestScores([row("I", "stool", {"stool"}), row("II", "mop", {"tray"})], {"base_scene_trained": {"V": 3}})
    plain = {"home": {"ggcn": VariantResult("home", "ggcn", [fold])}}
    assert "GenTest home (macro" not in ablation_table(plain) and gentest_ablation_table(plain) == ""
    results = {"home": {"ggcn": VariantResult("home", "ggcn", [fold], g)}}
    rows = ablation_table(results).splitlines()
    assert rows[0].endswith("| paper GenTest home | ours GenTest home (macro / micro) |")
    assert rows[2] == "| GGCN | 61.53 | 100.0 ± 0.0 (1 fold) | 100.0 | 100.0 | 55.93 | 50.0 / 50.0 (n=2) |"
    per = gentest_ablation_table(results).splitlines()
    assert per[0].startswith("| model | paper I | ours I home | paper II | ours II home |")
    assert per[2].startswith("| GGCN | 30.15 | 100.0 | 20.07 | 0.0 | 23.51 | - |")
    assert "3 case(s) not scored, its base scene was not held out in any fold that ran: type V 3" in per[-1]
    paths = write_ablation(results, tmp_path / "abl", {"seed": 0})
    assert "## GenTest I-V" in paths[0].read_text()
    js = json.loads(paths[1].read_text())
    assert js["results"]["home"]["ggcn"]["gentest"]["micro"]["acceptable"] == 0.5
    assert paths[2].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fold_checkpoints_are_kept_and_score_each_case_by_the_fold_holding_out_its_base_scene(case_folder, tiny_data,
                                                                                              tmp_path):
    from learning import checkpoint as ckm
    from learning.gentest_score import load_cases
    from learning.predict import Predictor

    folder, cases = case_folder
    folds = tmp_path / "folds"
    r = runner.invoke(app, ["eval", "-d", "home", "--data", str(tiny_data), "-v", "l", "--folds", "1,3", "--epochs", "2",
                            "--fold-checkpoints", str(folds), "--cases", str(folder)])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in folds.iterdir()) == ["home-l-heldout1.pt", "home-l-heldout3.pt"]
    assert ckm.load(folds / "home-l-heldout3.pt").train["held_out"] == 3
    out = tmp_path / "g.json"
    r = runner.invoke(app, ["eval", "--gentest", "-d", "home", "-v", "l", "--fold-checkpoints", str(folds),
                            "--cases", str(folder), "--json", str(out)])
    assert r.exit_code == 0, r.output
    js = json.loads(out.read_text())
    assert js["held_out"] == [1, 3] and [x["id"] for x in js["scores"]["rows"]] == [cases[0].id, cases[1].id]
    p = Predictor(ckm.load(folds / "home-l-heldout1.pt"))       # every case here is made from scene 1
    for x, c in zip(js["scores"]["rows"], load_cases(read_labelled(folder))):
        assert x["prediction"] == p.predict_state(c.scene, c.state, c.goal).best
    # a folder without the variant's folds, or a checkpoint given beside it, is refused in one line
    r = runner.invoke(app, ["eval", "--gentest", "-d", "home", "-v", "toolnet", "--fold-checkpoints", str(folds),
                            "--cases", str(folder)])
    assert r.exit_code == 2 and "no home toolnet fold checkpoint there" in r.stderr
    r = runner.invoke(app, ["eval", "--gentest", "-d", "home", "-c", str(folds / "home-l-heldout1.pt"),
                            "--fold-checkpoints", str(folds)])
    assert r.exit_code == 2 and "not a --checkpoint" in r.stderr


def test_a_case_labelled_after_a_fold_trained_is_scored_by_the_prediction_the_fold_kept(case_folder, tiny_data,
                                                                                       tmp_path):
    """A fold predicts its scene's unlabelled cases too and the journal keeps the predictions: once
    the unlabelled case gets its label, the table scores it from the journal, nothing trained again."""
    folder, cases = case_folder
    out = tmp_path / "cv"
    args = ["eval", "-d", "home", "--data", str(tiny_data), "-v", "l", "--folds", "1", "--epochs", "2",
            "--cases", str(folder), "-o", str(out)]
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    rec = json.loads((out / "folds.jsonl").read_text().splitlines()[0])
    # the labelled and the unlabelled cases are predicted; the no-plan and stale ones are not
    assert sorted(rec["predictions"]) == sorted([cases[0].id, cases[1].id, cases[4].id])
    first = json.loads((out / "ablation.json").read_text())["results"]["home"]["l"]["gentest"]
    assert first["cases"] == 2 and first["not_scored"]["unlabelled"] == {"V": 1}
    # the fifth case is labelled since: the tool the fold said is its one acceptable tool
    said, c = rec["predictions"][cases[4].id], cases[4]
    digest = file_digest(folder / c.file)
    cell = _cell(c, "none", [], 30.0, digest) if said == "no_tool" else _cell(c, said, [said], 30.0, digest)
    cells = [cell, _pair(c)]
    with open(folder / "labels" / "journal.jsonl", "a") as f:
        f.write("".join(json.dumps(x) + "\n" for x in cells))
    r = runner.invoke(app, args[:-2] + ["-o", str(out), "--journal-only"])
    assert r.exit_code == 0, r.output
    again = json.loads((out / "ablation.json").read_text())["results"]["home"]["l"]["gentest"]
    assert again["cases"] == 3 and "unlabelled" not in again["not_scored"] and "after_fold" not in again["not_scored"]
    row = next(x for x in again["rows"] if x["id"] == cases[4].id)
    assert row["prediction"] == said and row["prediction"] in row["acceptable"]
    assert len((out / "folds.jsonl").read_text().splitlines()) == 1
