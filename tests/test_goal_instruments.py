"""Goals that name their instrument (issue 21): the parser records the required tool, `tamp show` says so,
the planner keeps its substitutes out and rejects a plan that does not use it, and a required tool absent
from the scene is a bad goal (exit 2, one line)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from planners.task_search import search
from planners.tool_use import instrument_exclusions, instrument_shortfall, tools_in_plan, uses_object
from tamp.actions import ActionModel
from tamp.cli.main import app
from tamp.errors import GoalError, TampError
from tamp.goal_parser import parse_goal
from tamp.instruments import VERB_TOOLS, can_serve, substitutes, verb_tool
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene

runner = CliRunner()


@pytest.fixture(scope="module")
def states():
    return {(d, n): initial_state(load_scene(d, n)) for d, n in
            [("home", 1), ("home", 3), ("home", 7), ("factory", 1), ("factory", 9)]}


@pytest.mark.parametrize("domain, text, requires, constraints", [
    ("home", "tape the poster to the wall", ("tape",), ["stuck(paper, ?wall)"]),
    ("home", "the paper should be taped to the wall", ("tape",), ["stuck(paper, ?wall)"]),
    ("home", "stick the paper with glue", ("glue",), ["stuck(paper, ?wall)"]),
    ("home", "stick the paper to the wall using the tape", ("tape",), ["stuck(paper, ?wall)"]),
    ("home", "put the milk on the fridge with the stool", ("stool",), ["on(milk, fridge)"]),
    ("home", "put the fruits in the cupboard using the tray", ("tray",),
     ["in(apple, cupboard)", "in(orange, cupboard)", "in(banana, cupboard)"]),
    ("home", "clean the dirt with the mop", ("mop",), ["not dirty(dirt)"]),
    ("home", "vacuum the floor", ("vacuum",), ["not dirty(dirt)"]),
    ("factory", "screw the panel to the wall", ("screw",), ["fixed(board, ?wall)"]),
    ("factory", "nail the board to the wall", ("nail",), ["fixed(board, ?wall)"]),
    ("factory", "hammer the nail into the board", ("hammer",), ["driven(nail, board)"]),
    ("factory", "fuel the generator with the coal", ("coal",), ["fueled(generator)"]),
    # no instrument: the planner chooses
    ("home", "stick the paper to the wall", (), ["stuck(paper, ?wall)"]),
    ("home", "nail the poster to the wall", (), ["stuck(paper, ?wall)"]),       # no nail at home
    ("home", "clean the dirt with something", (), ["not dirty(dirt)"]),
    ("home", "put the mop and vacuum in the box", (), ["in(mop, box)", "in(vacuum, box)"]),
    ("home", "fill the box with the cubes", (), ["in(cube_red, box)", "in(cube_green, box)", "in(cube_grey, box)"]),
    ("home", "weigh the paper down with the book", (), ["on(book, paper)"]),    # the book is what goes on it
    ("factory", "screw the screw into the board", (), ["driven(screw, board)"]),  # the screw is the goal's object
])
def test_the_parser_records_the_instrument(states, domain, text, requires, constraints):
    g = parse_goal(text, states[(domain, 1)])
    assert g.requires == requires and [str(c) for c in g.constraints] == constraints, text


def test_an_instrument_goal_keeps_its_canonical_key(states):
    g = parse_goal("tape the poster to the wall", states[("home", 1)])
    assert g.key == "stick_paper" and g.requires == ("tape",)


def test_a_structured_goal_names_its_instrument(states):
    g = parse_goal('{"constraints": ["stuck(paper, ?wall)"], "requires": ["glue"]}', states[("home", 1)])
    assert g.requires == ("glue",) and g.key == "stick_paper"
    g = parse_goal('{"key": "stick_paper", "requires": "tape"}', states[("home", 1)])
    assert g.requires == ("tape",)
    with pytest.raises(GoalError, match="'requires' is a list of object names"):
        parse_goal('{"key": "stick_paper", "requires": [3]}', states[("home", 1)])


@pytest.mark.parametrize("where, text, message", [
    (("home", 7), "tape the poster to the wall",
     r"asks for tape \(the verb 'tape'\), which is absent from home/7; could serve instead: glue; tools present: .*glue"),
    (("home", 3), "put the milk on the fridge with the stool",
     r"asks for stool \(named after 'with'\), which is absent from home/3; could serve instead: chair"),
    (("factory", 9), "stick the paper using the glue", r"asks for glue .*absent from factory/9.*tape"),
    (("home", 1), "put the milk in the fridge with the apple", r"apple is no tool; tools present in home/1: .*stool"),
    (("factory", 1), "fix the board using a tool", r"names a class of several objects .*screwdriver, drill, welder"),
    (("home", 1), '{"key": "stick_paper", "requires": ["banana"]}', r"banana is no tool"),
])
def test_a_bad_instrument_is_named(states, where, text, message):
    with pytest.raises(GoalError, match=message):
        parse_goal(text, states[where])


def test_verb_tools_only_where_the_domain_has_the_object(states):
    home, factory = states[("home", 1)].catalogue, states[("factory", 1)].catalogue
    assert verb_tool(home, "tape") == "tape" and verb_tool(home, "nail") is None and verb_tool(home, "stick") is None
    assert verb_tool(factory, "screw") == "screw" and verb_tool(factory, "vacuum") is None
    for cat in (home, factory):
        assert all(can_serve(cat, o) for v, o in VERB_TOOLS.items() if o in cat.objects)


def test_substitutes_share_a_role(states):
    h, f = states[("home", 1)], states[("factory", 1)]
    assert substitutes(h.catalogue, "tape", h.objects) == {"glue"}
    assert substitutes(h.catalogue, "stool", h.objects) == {"chair"}
    assert substitutes(h.catalogue, "mop", h.objects) == {"sponge", "vacuum"}
    assert substitutes(h.catalogue, "tray", h.objects) == {"big_tray", "tray_2", "book", "box"}
    assert substitutes(f.catalogue, "screw", f.objects) == {"nail"}
    assert substitutes(f.catalogue, "hammer", f.objects) == {"brick", "screwdriver"}
    assert substitutes(f.catalogue, "coal", f.objects) == {"gasoline", "wood"}


def test_exclusions_and_the_check_of_a_plan(states):
    st = states[("home", 1)]
    g = parse_goal("tape the poster to the wall", st)
    assert instrument_exclusions(g, st.catalogue, st.objects) == {"glue"}
    with_tape = Plan((Step("pick", ("tape", "shelf", "floor"), 2.0), Step("apply", ("paper", "tape", "t", "floor"), 3.0)))
    near_tape = Plan((Step("move_to", ("tape", "floor"), 2.0),))
    assert uses_object(with_tape, "tape") and not uses_object(near_tape, "tape")
    assert instrument_shortfall(g, with_tape, "solved", {"glue"}) is None
    why = instrument_shortfall(g, near_tape, "solved", {"glue"})
    assert why == "the goal asks for tape (glue kept out); no plan with tape: the plan found (1 steps) reaches the goal without it"
    assert instrument_shortfall(g, None, "time limit (5 s) reached", {"glue"}).endswith(
        "no plan with tape: time limit (5 s) reached")
    free = parse_goal("stick the paper to the wall", st)
    assert instrument_exclusions(free, st.catalogue, st.objects) == frozenset()
    assert instrument_shortfall(free, near_tape, "solved") is None


@pytest.mark.parametrize("text, tool, other", [("tape the poster to the wall", "tape", "glue"),
                                               ("glue the poster to the wall", "glue", "tape")])
def test_the_symbolic_plan_uses_the_instrument(states, text, tool, other):
    """With the substitutes kept out the task search plans with the instrument (metric stand-in facts)."""
    st = states[("home", 1)]
    g = parse_goal(text, st)
    model = ActionModel(st, None, exclude=instrument_exclusions(g, st.catalogue, st.objects))
    res = search(st, g, "wastar", model=model, time_budget=30.0)
    used = tools_in_plan(res.plan, g, st.catalogue)
    assert res.solved and tool in used and other not in used


# ------------------------------------------------------------------------------- the command line

def test_show_says_what_the_goal_requires():
    r = runner.invoke(app, ["show", "-d", "home", "-s", "1", "-g", "tape the poster to the wall"])
    assert r.exit_code == 0, r.output
    assert "requires: tape (glue kept out)" in r.stdout
    r = runner.invoke(app, ["show", "-d", "home", "-s", "1", "-g", "stick the paper to the wall"])
    assert r.exit_code == 0 and "tools: the planner's choice" in r.stdout


@pytest.mark.parametrize("command", ["show", "plan"])
def test_an_absent_instrument_is_exit_2_with_one_line(command):
    r = runner.invoke(app, [command, "-d", "home", "-s", "7", "-g", "tape the poster to the wall"])
    lines = r.stderr.strip().splitlines()
    assert r.exit_code == 2 and len(lines) == 1, (r.exit_code, r.output)
    assert lines[0].startswith("error: the goal asks for tape") and "absent from home/7" in lines[0]
    assert "tools present: " in lines[0] and "glue" in lines[0] and not r.stdout.strip()


def test_a_required_instrument_used_only_beside_the_goal_is_no_plan():
    """One apple onto the couch needs no tray: the symbolic search's cheapest plan with the tray sets a
    bottle on it beside the goal, which is no use of it for the goal."""
    r = runner.invoke(app, ["plan", "--symbolic", "--fast-facts", "-d", "home", "-s", "1",
                            "-g", "put the apple on the couch using the tray"])
    lines = r.stderr.strip().splitlines()
    assert r.exit_code == 1 and len(lines) == 1, r.output
    assert "the goal asks for tray (big_tray, book, box, tray_2 kept out); no plan with tray" in lines[0]
    assert "only in steps the goal does not need" in lines[0]


def test_a_plan_that_does_not_use_the_instrument_is_no_plan():
    from planners.tool_use import instrument_shortfall
    from tamp.goal_parser import parse_goal
    from tamp.plan import Plan, Step
    from tamp.scenes import initial_state

    g = parse_goal("put the apple on the couch using the tray", initial_state(load_scene("home", 1)))
    plan = Plan((Step("pick_from", ("apple", "table_small", "floor"), 4.0),
                 Step("place_on", ("apple", "couch", "floor"), 4.0)))
    why = instrument_shortfall(g, plan, "solved", ["tray_2"])
    assert why.startswith("the goal asks for tray (tray_2 kept out); no plan with tray: the plan found (2 steps)")
    assert instrument_shortfall(g, None, "no symbolic plan: x").endswith("no plan with tray: no symbolic plan: x")


def test_the_plan_file_keeps_and_checks_what_the_goal_requires(tmp_path):
    from dataclasses import replace

    from planners.plan_file import load_plan_file, save_plan_file
    from test_plan_json import _result

    res = _result(load_scene("home", 1))
    path = save_plan_file(res, tmp_path / "plan.json")
    assert json.loads(path.read_text())["goal"]["requires"] == []
    assert load_plan_file(path).goal.requires == ()
    # the light-off plan uses no stool: a file claiming its goal required one is refused
    res = type(res)(res.refined, res.stats, res.reason, res.scene, replace(res.goal, requires=("stool",)), res.seed)
    path = save_plan_file(res, tmp_path / "stool.json")
    with pytest.raises(TampError, match="goal.requires stool but no step of the plan uses it"):
        load_plan_file(path)
