"""`tamp plan --guide` and `tamp bench`: bad guides, checkpoints and options are one error line, exit 2.
(A guided plan end to end: tests/learning/test_guide.py, slow.)"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from tamp.cli.main import app

runner = CliRunner()
PLAN = ["plan", "-d", "home", "-s", "1", "-g", "light_off"]


def one_error(r, message: str) -> None:
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], r.stderr
    assert "Traceback" not in r.output


@pytest.mark.parametrize("extra, message", [
    (["--guide", "toolnett"], "unknown --guide 'toolnett' (did you mean: toolnet"),
    (["--guide", "gnn"], "valid: none, toolnet, relaxed, ploi, random, oracle"),
    (["--guide", "toolnet", "--checkpoint", "/nonexistent/home.pt"],
     "--guide toolnet: checkpoint /nonexistent/home.pt not found (train one with `tamp train --domain home`"),
    (["--guide", "random", "--checkpoint", "x.pt"], "--checkpoint is ToolNet's; it does not go with --guide random"),
    (["--symbolic", "--guide", "relaxed"], "--guide and --checkpoint steer the combined planner"),
    (["--guide", "oracle", "--data", "/nonexistent/plans"], "no data set here"),
])
def test_bad_guides_are_one_line_exit_2(extra, message):
    one_error(runner.invoke(app, PLAN + extra), message)


def test_toolnet_asked_explicitly_without_a_shipped_checkpoint_is_named(monkeypatch, tmp_path):
    import learning.checkpoint as ckm

    monkeypatch.setattr(ckm, "default_path", lambda domain: tmp_path / f"{domain}.pt")
    one_error(runner.invoke(app, PLAN + ["--guide", "toolnet"]), f"checkpoint {tmp_path / 'home.pt'} not found")


@pytest.mark.parametrize("extra, message", [
    (["--planners", "none,gnn"], "unknown planner 'gnn' in --planners"),
    (["--planners", "none,none"], "--planners names none twice"),
    (["--planners", ""], "--planners is empty"),
    (["--time-limit", "0"], "--time-limit must be a positive number of seconds"),
    (["--scenes", "1,x"], "--scenes takes scene numbers"),
    (["--scenes", "99"], "no scene 99 in domain 'home'"),
    (["--goals", "milk_in_fridgee"], "unknown goal 'milk_in_fridgee'"),
])
def test_bad_bench_options_are_one_line_exit_2(extra, message, tmp_path):
    one_error(runner.invoke(app, ["bench", "-d", "home", "--out", str(tmp_path / "b")] + extra), message)
