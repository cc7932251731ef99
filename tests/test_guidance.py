"""Tool guidance as pure logic (planners.guidance): the schedule, the time split, the scorer interface,
the scorers that need no learning, and ToolPreference in the symbolic search. No motion planning here:
the guided planner itself is tested end to end in tests/drake/test_guided_plan.py (slow)."""

from __future__ import annotations

import pytest

from planners.guidance import (
    NO_TOOL,
    Attempt,
    PloiScorer,
    RandomScorer,
    RelaxedScorer,
    Schedule,
    TimeSplit,
    ToolQuery,
    ToolScorer,
    checked_scores,
    guide_candidates,
    ranked,
    tool_schedule,
)
from planners.task_search import ToolPreference, WeightedAStar, refines_method, search
from tamp.errors import TampError
from tamp.goal_parser import goal_from_key, parse_goal
from tamp.scenes import initial_state, load_scene

TOOLS = ["stool", "chair", "tray", "box", "mop"]


def sets(attempts):
    return [(a.allowed, a.full) for a in attempts]


def test_the_schedule_widens_in_likelihood_order_and_ends_with_the_full_problem():
    p = {"stool": 0.9, "chair": 0.4, "tray": 0.2, "box": 0.05, "mop": 0.0, NO_TOOL: 0.1}
    att = tool_schedule(p, TOOLS, Schedule(gamma=0.5, epsilon=0.02, max_attempts=10))
    # normalised: stool 1, chair .44, tray .22, box .056, mop floored at .02
    assert sets(att) == [(("stool",), False), (("stool", "chair"), False), (("stool", "chair", "tray"), False),
                         (("stool", "chair", "tray", "box"), False), (("stool", "chair", "tray", "box", "mop"), True)]
    assert [a.threshold for a in att] == [0.5, 0.25, 0.125, 0.03125, None]
    for a, b in zip(att, att[1:]):       # each set contains the one before
        assert set(a.allowed) < set(b.allowed) and b.allowed[:len(a.allowed)] == a.allowed
    assert att[-1].full and att[-1].describe() == "full problem (every tool)"
    assert not any(a.full for a in att[:-1])


def test_no_tool_first_only_when_it_wins_and_ties_go_by_name():
    att = tool_schedule({"stool": 0.3, "chair": 0.3, NO_TOOL: 0.8}, ["stool", "chair"], Schedule())
    assert sets(att) == [((), False), (("chair", "stool"), True)]
    assert att[0].describe() == "no tool"
    att = tool_schedule({"stool": 0.8, NO_TOOL: 0.8}, ["stool", "chair"], Schedule())     # a tie: tools first
    assert sets(att)[0] == (("stool",), False)


def test_max_attempts_cuts_the_schedule_to_the_full_problem():
    p = {t: 1.0 / (2 ** k) for k, t in enumerate(TOOLS)}       # 1, .5, .25, .125, .0625
    att = tool_schedule({**p, NO_TOOL: 2.0}, TOOLS, Schedule(max_attempts=3))
    assert sets(att) == [((), False), (("stool", "chair"), False), (tuple(TOOLS), True)]
    assert sets(tool_schedule(p, TOOLS, Schedule(max_attempts=1))) == [(tuple(TOOLS), True)]


def test_degenerate_scores_plan_the_full_problem_directly():
    assert sets(tool_schedule({}, TOOLS, Schedule())) == [(tuple(sorted(TOOLS)), True)]
    assert sets(tool_schedule({"stool": 1.0}, [], Schedule())) == [((), True)]
    # one tool far ahead of the rest: it alone, then everything (the rest sit on the floor)
    att = tool_schedule({"stool": 1.0, "chair": 0.001}, ["stool", "chair"], Schedule())
    assert sets(att) == [(("stool",), False), (("stool", "chair"), True)]


def test_bad_schedule_and_split_settings_are_named():
    with pytest.raises(TampError, match="gamma"):
        Schedule(gamma=1.0)
    with pytest.raises(TampError, match="epsilon"):
        Schedule(epsilon=0)
    with pytest.raises(TampError, match="max_attempts"):
        Schedule(max_attempts=0)
    with pytest.raises(TampError, match="full_share"):
        TimeSplit(full_share=1.5)


def test_the_time_split_keeps_the_full_problems_share_and_passes_unused_time_on():
    ts = TimeSplit(full_share=0.5)
    # 60 s available, three reduced attempts: 10 s each at most, 30 s always kept for the full problem
    assert ts.budget(60.0, 60.0, 3) == pytest.approx(10.0)
    # the first failed at once (59 s left): the other two share 29 s
    assert ts.budget(59.0, 60.0, 2) == pytest.approx(14.5)
    # the reserve is never lent out
    assert ts.budget(30.0, 60.0, 1) == 0.0 and ts.budget(10.0, 60.0, 1) == 0.0
    assert TimeSplit(full_share=0.0).budget(60.0, 60.0, 1) == pytest.approx(60.0)
    # what a refinement under way may run on into: the later reduced attempts' time, not the reserve
    assert ts.pool(60.0, 60.0) - ts.budget(60.0, 60.0, 3) == pytest.approx(20.0)
    assert ts.pool(40.0, 60.0) == pytest.approx(10.0) and ts.pool(20.0, 60.0) == 0.0


class Fixed:
    """A trivial scorer (no torch): fixed likelihoods."""

    name = "fixed"

    def __init__(self, p):
        self.p = p

    def score(self, query):
        return self.p


@pytest.fixture(scope="module")
def milk():
    sc = load_scene("home", 1)
    st = initial_state(sc)
    return sc, st, goal_from_key("home", "milk_in_fridge", st)


def test_a_trivial_scorer_fits_the_interface_and_bad_likelihoods_are_named(milk):
    sc, st, g = milk
    assert isinstance(Fixed({}), ToolScorer) and isinstance(RandomScorer(), ToolScorer)
    q = ToolQuery(sc, st, g, ("stool", "chair"))
    assert checked_scores(Fixed({"stool": 0.7, "apple": 3, NO_TOOL: 0.1}), q) == {"stool": 0.7, NO_TOOL: 0.1}
    for bad in (-0.1, float("nan"), float("inf"), "high"):
        with pytest.raises(TampError, match="scorer 'fixed' gave stool the likelihood"):
            checked_scores(Fixed({"stool": bad}), q)
    with pytest.raises(TampError, match="not a mapping"):
        checked_scores(Fixed([0.5]), q)
    assert ranked({"b": 0.5, "a": 0.5, "c": 0.9}) == [("c", 0.9), ("a", 0.5), ("b", 0.5)]


def test_no_tool_is_learnings_name():
    from learning.dataset.labels import NO_TOOL as LEARNING_NO_TOOL

    assert NO_TOOL == LEARNING_NO_TOOL


def test_candidates_leave_out_goal_objects_instruments_required_and_excluded(milk):
    sc, st, g = milk
    c = guide_candidates(sc, st, g)
    assert "stool" in c and "chair" in c and "milk" not in c and "fridge" not in c
    assert "stool" not in guide_candidates(sc, st, g, require=["stool"])
    assert "chair" not in guide_candidates(sc, st, g, exclude=["chair"])
    tape = parse_goal("tape the paper to the wall", st)
    ct = guide_candidates(sc, st, tape)
    assert "tape" not in ct and "glue" not in ct          # the instrument, and the substitute it keeps out


def test_the_random_scorer_is_seeded_per_problem(milk):
    sc, st, g = milk
    q = ToolQuery(sc, st, g, guide_candidates(sc, st, g))
    a, b, c = RandomScorer(0).score(q), RandomScorer(0).score(q), RandomScorer(1).score(q)
    assert a == b and a != c and set(a) == set(q.candidates) | {NO_TOOL}
    assert sorted(a.values(), reverse=True) == pytest.approx([3.0 ** -k for k in range(len(a))])
    att = tool_schedule(a, q.candidates)          # top-1, top-2, top-3 (or no tool first), then the full problem
    assert len(att) == 4 and att[-1].full
    if ranked(a)[0][0] != NO_TOOL:
        assert [len(x.allowed) for x in att[:-1]] == [1, 2, 3]


def test_the_relaxed_scorer_ranks_a_climbable_first_for_the_milk_on_the_fridge(milk):
    sc, st, g = milk       # the metric stand-in's facts (no oracle in the query): the fridge top is out of reach
    q = ToolQuery(sc, st, g, guide_candidates(sc, st, g))
    p = RelaxedScorer().score(q)
    top = [t for t, v in ranked(p) if v == ranked(p)[0][1]]
    assert set(top) & {"stool", "chair"} and p["mop"] == 0.0
    att = tool_schedule(p, q.candidates)
    assert att[-1].full and "mop" not in att[0].allowed


def test_ploi_scores_every_movable_object_by_the_relaxed_plan_not_only_tools(milk):
    sc, st, g = milk
    cands = guide_candidates(sc, st, g, objects=PloiScorer.objects)
    assert "apple" in cands and "stool" in cands and "milk" not in cands and "fridge" not in cands
    p = PloiScorer().score(ToolQuery(sc, st, g, cands))
    assert set(p) == set(cands) | {NO_TOOL} and p[NO_TOOL] == 0.0
    # the relaxed plan climbs something to reach the fridge top; the fruit on the table has no part in it
    assert max(p["stool"], p["chair"]) == 1.0 and p["apple"] < 1.0
    att = tool_schedule(p, cands)
    assert att[-1].full and "apple" not in att[0].allowed
    with pytest.raises(TampError, match="'tools' or 'all'"):
        guide_candidates(sc, st, g, objects="some")


# ------------------------------------------------------------------------------- ToolPreference


class _Op:
    def __init__(self, *args):
        self.args = args


def test_tool_preference_refines_the_methods_order_by_normalised_likelihood():
    pref = ToolPreference((("stool", 0.8), ("chair", 0.4), ("mop", 0.0)), bonus=4.0)
    assert refines_method(pref) and not refines_method(WeightedAStar(2.0)) and not refines_method(None)
    assert pref.needs_h
    assert pref(10.0, 2.0, 1, None, frozenset()) == 10.0 + 3.0 * 2.0
    assert pref(10.0, 2.0, 1, _Op("stool", "floor"), frozenset()) == pytest.approx(16.0 - 4.0)
    assert pref(10.0, 2.0, 1, _Op("chair"), frozenset()) == pytest.approx(16.0 - 2.0)
    assert pref(10.0, 2.0, 1, _Op("mop"), frozenset()) == pytest.approx(16.0)
    g = pref.over(WeightedAStar(1.0))
    assert g(10.0, 2.0, 1, _Op("stool"), frozenset()) == pytest.approx(12.0 - 4.0)
    with pytest.raises(TampError, match="bonus"):
        ToolPreference((), bonus=-1.0)


def test_tool_preference_in_the_search_keeps_the_agenda_and_finds_a_plan(milk):
    sc, st, g = milk
    pref = ToolPreference((("chair", 0.9), ("stool", 0.1)), bonus=40.0)
    r = search(st, g, priority=pref)
    assert r.solved and r.stats.method.startswith("wastar+agenda")
    assert any(s.startswith("1/") for s in r.stats.stages)       # the agenda ran
    plain = search(st, g)
    assert plain.solved
    # a strong preference for the chair steers the plan onto it
    used = {a for s in r.plan.steps for a in s.args}
    assert "chair" in used


def test_planners_never_import_torch_or_learning():
    """The scorer interface lives in planners; learning implements it (DESIGN.md's layering)."""
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys, planners.guidance, planners.task_search, planners.tamp_search; "
            "print(sorted(m for m in ('torch', 'learning', 'pydrake') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "[]", out.stderr
    root = Path(__file__).resolve().parents[1] / "planners"
    for f in root.rglob("*.py"):
        text = f.read_text()
        assert "import torch" not in text and "from learning" not in text and "import learning" not in text, f.name
