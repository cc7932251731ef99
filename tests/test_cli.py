"""The `tamp` command line: every command, error lines and exit codes, the installed script."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tamp.cli.main import app
from tamp.goals import canonical_goals
from tamp.scenes import list_scenes, load_scene, scene_path

runner = CliRunner()
TAMP = Path(sys.executable).parent / "tamp"


def run(*args: str):
    return runner.invoke(app, list(args))


def test_domains_lists_counts():
    r = run("domains")
    assert r.exit_code == 0, r.output
    for d in ("home", "factory"):
        line = next(l for l in r.stdout.splitlines() if f" {d} " in l)
        assert f" {len(list_scenes(d))} " in line and f" {len(canonical_goals(d))} " in line


@pytest.mark.parametrize("domain", ["home", "factory"])
def test_scenes_lists_every_shipped_scene(domain):
    r = run("scenes", "--domain", domain)
    assert r.exit_code == 0, r.output
    for n in list_scenes(domain):
        assert load_scene(domain, n).description.split()[1] in r.stdout


@pytest.mark.parametrize("domain", ["home", "factory"])
def test_goals_lists_ids_texts_constraints(domain):
    r = run("goals", "-d", domain)
    assert r.exit_code == 0, r.output
    for key, spec in canonical_goals(domain).items():
        assert key in r.stdout and spec.constraints[0] in r.stdout


def test_show_prints_objects_states_relations_and_goal():
    r = run("show", "--domain", "home", "--scene", "1", "--goal", "put the milk in the fridge")
    assert r.exit_code == 0, r.output
    out = r.stdout
    assert "home/1" in out
    milk = next(l for l in out.splitlines() if "│ milk " in l)
    assert "on fridge (top)" in milk and "1.60" in milk
    assert "light_switch" in out and "near" in out and "robot: at start" in out
    assert "in(milk, fridge)" in out and "not open(fridge)" in out and "canonical: milk_in_fridge" in out
    assert "1 of 2 constraints to achieve" in out


@pytest.mark.parametrize("domain,n", [(d, n) for d in ("home", "factory") for n in list_scenes(d)])
def test_show_every_scene(domain, n):
    r = run("show", "-d", domain, "-s", str(n))
    assert r.exit_code == 0, r.output
    assert f"{domain}/{n}" in r.stdout
    for name in load_scene(domain, n).absent:
        assert name in r.stdout


def test_show_scene_file_and_structured_goal(tmp_path):
    g = tmp_path / "goal.json"
    g.write_text('["not dirty(dirt)"]')
    r = run("show", "--scene-file", str(scene_path("home", 1)), "--goal", str(g))
    assert r.exit_code == 0, r.output
    assert "not dirty(dirt)" in r.stdout and "canonical: clean_dirt" in r.stdout


def test_demo_prints_what_show_prints():
    r = run("demo")
    assert r.exit_code == 0, r.output
    assert r.stdout == run("show", "--domain", "home", "--scene", "1", "--goal",
                           "put the milk in the fridge").stdout


@pytest.mark.parametrize("args,message", [
    (["show", "--domain", "kitchen", "--scene", "1"], "unknown domain 'kitchen'; valid domains: home, factory"),
    (["scenes", "--domain", "kitchen"], "unknown domain 'kitchen'"),
    (["goals", "--domain", "fctory"], "did you mean: factory"),
    (["show", "--domain", "home", "--scene", "99"], "no scene 99 in domain 'home'"),
    (["show", "--domain", "home", "--scene", "one"], "Invalid value for '--scene'"),
    (["show", "--domain", "home"], "give --domain and --scene"),
    (["show", "-d", "home", "-s", "1", "-g", "put the mlik in the fridge"], "did you mean: milk"),
    (["show", "-d", "home", "-s", "1", "-g", "put the milk under the fridge"], "relation 'under'"),
    (["show", "--scene-file", "/nonexistent/scene.yaml"], "scene file not found"),
    (["goals"], "Missing option '--domain'"),
    (["frobnicate"], "No such command 'frobnicate'"),
])
def test_user_errors_are_one_line_exit_2(args, message):
    r = run(*args)
    assert r.exit_code == 2, r.output
    assert r.stdout == ""                   # nothing printed before the error
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], r.stderr
    assert "Traceback" not in r.output


def test_bad_scene_file_is_a_user_error(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(scene_path("home", 1).read_text().replace("milk: {on: fridge", "milk: {on: sofa_xl"))
    r = run("show", "--scene-file", str(f))
    assert r.exit_code == 2 and r.stderr.startswith("error: ") and "'milk'" in r.stderr and "sofa_xl" in r.stderr


def test_help_lists_commands():
    r = run("--help")
    assert r.exit_code == 0
    for cmd in ("domains", "scenes", "goals", "show", "demo"):
        assert cmd in r.stdout


@pytest.mark.skipif(not TAMP.exists(), reason="console script not installed in this environment")
def test_installed_console_script():
    ok = subprocess.run([str(TAMP), "demo"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert "in(milk, fridge)" in ok.stdout
    bad = subprocess.run([str(TAMP), "show", "--domain", "kitchen", "--scene", "1"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert bad.stderr.strip() == "error: unknown domain 'kitchen'; valid domains: home, factory"
    assert "Traceback" not in bad.stderr + bad.stdout
    goal = subprocess.run([str(TAMP), "show", "-d", "home", "-s", "1", "-g", "levitate the milk"],
                          capture_output=True, text=True, timeout=120)
    assert goal.returncode == 2 and goal.stderr.startswith("error: unknown verb 'levitate'")
    assert "Traceback" not in goal.stderr


def test_cli_import_stays_light():
    """Importing the CLI (as `tamp --help` does) must not load pydrake or torch."""
    code = "import sys, tamp.cli.main; print(any(m in sys.modules for m in ('pydrake', 'torch')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "False", out.stderr


def test_symbolic_plan_in_fast_mode_says_which_facts_it_used():
    r = run("plan", "--symbolic", "--fast-facts", "-d", "home", "-s", "1", "-g", "switch off the light")
    assert r.exit_code == 0, r.stderr
    assert "switch off" in r.stdout and "metric stand-in" in r.stdout


def test_pddl_export_writes_domain_and_problem(tmp_path):
    r = run("pddl", "-d", "home", "-s", "1", "-g", "light_off", "--fast-facts", "--out", str(tmp_path))
    assert r.exit_code == 0, r.stderr
    domain, problem = (tmp_path / "domain.pddl").read_text(), (tmp_path / "problem.pddl").read_text()
    assert "(define (domain" in domain and ":action" in domain
    assert "light_switch" in problem and "(:goal" in problem
