"""The guided planner on real geometry (planners.guidance.plan_guided): a wrong prediction costs time,
never a plan; a guided plan validates like any other; the same seed gives the same plan."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from planners.guidance import NO_TOOL, RelaxedScorer, plan_guided
from planners.tool_use import tools_in_plan
from planners.validate import symbolic_states, validate_plan
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene

pytestmark = [pytest.mark.drake, pytest.mark.slow]


class Wrong:
    """Ranks the useless cleaning tools first, the climbables last, and "no tool" nowhere."""

    name = "wrong"

    def score(self, query):
        useless = {"mop": 1.0, "sponge": 0.9, "vacuum": 0.3}
        return {t: useless.get(t, 0.0) for t in query.candidates} | {NO_TOOL: 0.0}


def _problem(key: str):
    sc = load_scene("home", 1)
    return sc, goal_from_key("home", key, initial_state(sc))


def test_a_wrong_prediction_still_gets_a_validated_plan_from_the_full_problem():
    sc, g = _problem("milk_in_fridge")
    # a generous limit (wall time): 120 s ran out in the full problem's refinement beside three
    # other CPU-bound processes on a slow machine (2026-12-25)
    r = plan_guided(sc, g, Wrong(), time_limit=300.0, seed=0)
    assert r.solved, r.result.reason
    # the wrong sets first, widening in likelihood order, then the full problem found it
    assert [a.allowed for a in r.schedule[:2]] == [("mop", "sponge"), ("mop", "sponge", "vacuum")]
    assert r.schedule[-1].full and r.attempts[-1].full and r.attempts[-1].solved
    assert not any(a.solved for a in r.attempts[:-1]) and len(r.attempts) == len(r.schedule)
    s = r.stats
    assert s.guide == "wrong" and s.guide_full and s.guide_attempt == len(r.schedule)
    assert s.guide_attempts == len(r.attempts) and s.guide_likelihoods[0] == ["mop", 1.0]
    assert s.total_s >= sum(a.wall_s for a in r.attempts) - 1e-6
    tools = tools_in_plan(r.result.plan, g, sc.catalogue)
    assert set(tools) & {"stool", "chair"} and not set(tools) & {"mop", "sponge", "vacuum"}
    rep = validate_plan(sc, r.result.refined, g, symbolic_states(sc, r.result.plan)[1:])
    assert rep.ok, str(rep)


def test_the_same_seed_gives_the_same_guided_plan():
    sc, g = _problem("light_off")
    a = plan_guided(sc, g, RelaxedScorer(), time_limit=60.0, seed=3)
    b = plan_guided(sc, g, RelaxedScorer(), time_limit=60.0, seed=3)
    assert a.solved and b.solved
    assert a.likelihoods == b.likelihoods and [x.allowed for x in a.attempts] == [x.allowed for x in b.attempts]
    assert [(s.action, s.args) for s in a.result.plan.steps] == [(s.action, s.args) for s in b.result.plan.steps]
    assert a.result.refined.duration == pytest.approx(b.result.refined.duration, abs=1e-9)
    assert a.stats.guide == "relaxed" and a.stats.guide_attempt == 1 and a.stats.guide_allowed == []
    rep = validate_plan(sc, a.result.refined, g, symbolic_states(sc, a.result.plan)[1:])
    assert rep.ok, str(rep)


class MopFirst:
    """Ranks the mop first and the vacuum second: for the dirt on home/1's floor the vacuum's plan is
    the faster one (the tool table's fastest), so a first set of the mop alone keeps it out."""

    name = "mop_first"

    def score(self, query):
        return {t: {"mop": 1.0, "vacuum": 0.3}.get(t, 0.0) for t in query.candidates} | {NO_TOOL: 0.0}


def test_anytime_widens_after_the_first_plan_and_returns_the_best_of_every_attempt():
    sc, g = _problem("clean_dirt")
    r = plan_guided(sc, g, MopFirst(), time_limit=60.0, seed=0, anytime=True)
    assert r.solved, r.result.reason
    assert r.attempts[0].allowed == ["mop"] and r.attempts[0].solved
    ran = [a for a in r.attempts if not a.skipped]
    assert len(ran) >= 2, [a.reason for a in r.attempts]       # a plan in hand did not end the run
    s = r.stats
    times = [t for t, _ in s.accepted]
    assert times == sorted(times) and len(s.accepted) >= 2
    assert r.result.refined.duration == pytest.approx(min(d for _, d in s.accepted), abs=1e-3)
    assert s.first_duration == pytest.approx(s.accepted[0][1], abs=1e-3) and s.first_s <= times[0] + 1e-3
    assert r.attempts[s.guide_attempt - 1].solved and r.succeeded == s.guide_attempt
    rep = validate_plan(sc, r.result.refined, g, symbolic_states(sc, r.result.plan)[1:])
    assert rep.ok, str(rep)
