"""PDDL export: the lifted pair parses and validates our plans; peers solve the grounded pair."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

from planners.task_search import search
from tamp.actions import model_for
from tamp.goals import canonical_goals, ground_goal
from tamp.pddl import domain_text, grounded_strips, parse_plan_lines, problem_text, write_pddl
from tamp.scenes import initial_state, load_scene

HAS_UP = importlib.util.find_spec("unified_planning") is not None
HAS_FD = importlib.util.find_spec("up_fast_downward") is not None
HAS_PP = importlib.util.find_spec("pyperplan") is not None


@pytest.fixture(scope="module")
def setup():
    st = initial_state(load_scene("home", 1))
    g = ground_goal(canonical_goals("home")["light_off"], st)
    return st, model_for(st), g


def test_export_has_actions_facts_and_goal(setup, tmp_path):
    st, m, g = setup
    d, p = write_pddl(m, g, tmp_path)
    dom, prob = d.read_text(), p.read_text()
    assert "(:action switch_off" in dom and "(:action move_to" in dom and "(increase (total-cost)" in dom
    assert "(switched_on light_switch)" in prob and "(:goal (and (not (switched_on light_switch))))" in prob
    assert "(g_press light_switch floor hand)" in prob      # a geometric fact, grounded
    assert prob.count("(") == prob.count(")") and dom.count("(") == dom.count(")")


def test_parse_plan_lines():
    assert parse_plan_lines(["(move_to fridge floor)", "; cost = 3", "0: (open fridge floor) [2]"]) == \
        [("move_to", ("fridge", "floor")), ("open", ("fridge", "floor"))]


def test_grounded_strips_is_plain_strips(setup):
    st, m, g = setup
    gx = grounded_strips(m, g)
    assert ":strips)" in gx.domain and "forall" not in gx.domain and "not (f" in gx.domain
    assert all(k.startswith(("a", "goal")) for k in gx.actions)


@pytest.mark.skipif(not HAS_UP, reason="unified-planning not installed")
def test_validator_accepts_our_plan_and_rejects_a_broken_one(setup, tmp_path):
    from tamp.pddl import validate_plan
    st, m, g = setup
    r = search(st, g)
    steps = [(s.action, s.args) for s in r.plan.steps]
    assert validate_plan(m, g, steps, tmp_path / "a").valid
    assert not validate_plan(m, g, steps[:-1], tmp_path / "b").valid
    assert not validate_plan(m, g, list(reversed(steps)), tmp_path / "c").valid


@pytest.mark.slow
@pytest.mark.skipif(not HAS_PP, reason="pyperplan not installed")
def test_pyperplan_solves_the_grounded_export(setup, tmp_path):
    st, m, g = setup
    gx = grounded_strips(m, g)
    (tmp_path / "d.pddl").write_text(gx.domain)
    (tmp_path / "p.pddl").write_text(gx.problem)
    subprocess.run([sys.executable, "-m", "pyperplan", "-H", "hff", "-s", "gbf", "d.pddl", "p.pddl"],
                   cwd=tmp_path, check=True, capture_output=True, timeout=600)
    names = [ln.strip("() \n").split()[0] for ln in (tmp_path / "p.pddl.soln").read_text().splitlines() if ln.strip()]
    ops = [gx.actions[n] for n in names if gx.actions[n] is not None]
    final = st
    for op in ops:
        final = m.apply(final, op)
    assert g.satisfied(final)


@pytest.mark.slow
@pytest.mark.skipif(not HAS_FD, reason="up-fast-downward not installed")
def test_fast_downward_lama_solves_the_grounded_export(setup, tmp_path):
    import os

    import up_fast_downward
    st, m, g = setup
    gx = grounded_strips(m, g, costs=True)
    (tmp_path / "d.pddl").write_text(gx.domain)
    (tmp_path / "p.pddl").write_text(gx.problem)
    fd = os.path.join(os.path.dirname(up_fast_downward.__file__), "downward", "fast-downward.py")
    subprocess.run([sys.executable, fd, "--alias", "lama-first", "d.pddl", "p.pddl"], cwd=tmp_path,
                   capture_output=True, timeout=900)
    names = [a for a, _ in parse_plan_lines((tmp_path / "sas_plan").read_text().splitlines())]
    final = st
    for op in [gx.actions[n] for n in names if gx.actions[n] is not None]:
        final = m.apply(final, op)
    assert g.satisfied(final)
    assert domain_text(m) and problem_text(m, g)
