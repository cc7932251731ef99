"""learning.checkpoint and `tamp train | eval | predict` on the tiny data set: round trip, refusals."""

from __future__ import annotations

import json

import pytest
import torch
from typer.testing import CliRunner

from learning import checkpoint as ckm
from tamp.cli.main import app

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def trained(tiny_data, tmp_path):
    out = tmp_path / "home.pt"
    r = run("train", "-d", "home", "--data", tiny_data, "-v", "nt", "--epochs", "3", "-o", out)
    assert r.exit_code == 0, r.output
    assert "collection unfinished (6 pairs so far)" in r.stdout and f"wrote {out}" in r.stdout
    return out


def test_train_writes_a_checkpoint_that_round_trips(trained, tiny_data):
    ck = ckm.load(trained, "home")
    assert ck.variant == "nt" and ck.embedding["kind"] == "glove" and ck.code_version == ckm.CODE_VERSION
    assert "stool" in ck.vocab_names and ck.data_digest and ck.train["held_out"] == 3
    assert "name_vectors" not in ck.state_dict                     # the vectors live once, in the table
    again = ckm.save(ck, trained.with_name("copy.pt"))
    a, b = ckm.load(again).model(), ck.model()
    for k, v in a.state_dict().items():
        assert torch.equal(v, b.state_dict()[k])
    # the same seed gives the same weights
    r = run("train", "-d", "home", "--data", tiny_data, "-v", "nt", "--epochs", "3", "-o", trained.with_name("b.pt"))
    assert r.exit_code == 0
    other = ckm.load(trained.with_name("b.pt"))
    assert all(torch.equal(v, other.state_dict[k]) for k, v in ck.state_dict.items())


def test_a_corrupt_or_mismatched_checkpoint_is_refused_in_one_line(trained, tmp_path):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(trained.read_bytes()[:2000])
    with pytest.raises(ckm.CheckpointError, match="corrupt"):
        ckm.load(bad)
    r = run("predict", "-d", "home", "-s", 1, "-g", "put the milk in the fridge", "-c", bad)
    assert r.exit_code == 2 and r.stderr.startswith("error: checkpoint") and len(r.stderr.strip().splitlines()) == 1
    with pytest.raises(ckm.CheckpointError, match="a home model, not factory"):
        ckm.load(trained, "factory")
    ck = ckm.load(trained)
    ck.code_version = "toolnet-0"
    with pytest.raises(ckm.CheckpointError, match="code version 'toolnet-0'"):
        ckm.load(ckm.save(ck, tmp_path / "old.pt"))
    ck = ckm.load(trained)
    ck.state_dict = {k: v[:1] if v.dim() else v for k, v in ck.state_dict.items()}
    with pytest.raises(ckm.CheckpointError, match="does not match its recorded model"):
        ckm.load(ckm.save(ck, tmp_path / "cut.pt"))
    with pytest.raises(ckm.CheckpointError, match="not found"):
        ckm.load(tmp_path / "none.pt")


def test_predict_lists_likelihoods_most_likely_first(trained, tmp_path):
    out = tmp_path / "p.json"
    r = run("predict", "-d", "home", "-s", 3, "-g", "put the milk in the fridge", "-c", trained, "--json", out)
    assert r.exit_code == 0, r.output
    p = json.loads(out.read_text())
    ps = [x["p"] for x in p["likelihoods"]]
    assert ps == sorted(ps, reverse=True) and p["best"] == p["likelihoods"][0]["tool"]
    tools = {x["tool"] for x in p["likelihoods"]}
    assert "no_tool" in tools and "chair" in tools and "stool" not in tools      # home/3 has no stool
    assert p["new_embeddings"] == {"text:put the milk in the fridge": "glove mean of 6 word(s)"}
    assert "embedded now (glove mean of 6 word(s))" in r.stdout


def test_eval_of_a_checkpoint_and_bad_options(trained, tiny_data):
    r = run("eval", "-c", trained, "--data", tiny_data)
    assert r.exit_code == 0, r.output
    assert "held-out scene 3" in r.stdout and "acceptable" in r.stdout
    r = run("train", "-d", "home", "--data", tiny_data, "-v", "gcn")
    assert r.exit_code == 2 and "valid: ggcn, metric, attn, l, nt, c, toolnet" in r.stderr
    r = run("train", "-d", "home", "--data", tiny_data / "nowhere")
    assert r.exit_code == 2 and "no data set here" in r.stderr
