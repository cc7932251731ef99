"""The goal-text parser: canonical texts, paraphrases, class expansion, structured goals, errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tamp.errors import GoalError, TampError
from tamp.goal_parser import goal_from_key, parse_goal
from tamp.goals import Constraint, canonical_goals, ground_goal
from tamp.scenes import initial_state, list_scenes, load_scene, load_scene_file, scene_path

# At least three paraphrases per canonical goal, none a copy of the canonical text.
PARAPHRASES = {
    "home": {
        "milk_in_fridge": ["store the carton of milk in the refrigerator",
                           "the milk should end up inside the fridge",
                           "could you please get the milk into the fridge?",
                           "Put the milk in the fridge and close it"],
        "fruits_in_cupboard": ["place the apple, the orange and the banana inside the cabinet",
                               "store each fruit in the closet",
                               "I'd like every fruit put away in the cupboard",
                               "move the fruits to the cupboard"],
        "clean_dirt": ["clean up the dirt", "get rid of the mess", "vacuum up the dust",
                       "wipe the dirt off"],
        "stick_paper": ["tape the poster onto a wall", "paste the sheet of paper on the wall",
                        "hang the paper on the wall", "attach the paper to the wall"],
        "cubes_in_box": ["place every cube inside the box, then slide the box next to the cabinet",
                         "put the red cube, the green cube and the grey cube in the box and push it near "
                         "the cupboard",
                         "move all blocks into the crate and shove the crate beside the closet"],
        "bottles_in_dumpster": ["throw away all the bottles", "dump every bottle into the bin",
                                "get the bottles into the trash can"],
        "weight_on_paper": ["keep the paper from blowing away", "place an object on top of the paper",
                            "hold down the paper", "stop the sheet of paper from flying off"],
        "light_off": ["turn off the lamp", "kill the lights", "make sure the light is switched off",
                      "lights off, please"],
    },
    "factory": {
        "crates_on_platform": ["move the crates onto the platform", "load every crate on top of the platform",
                               "the crates should all be on the platform"],
        "stick_paper": ["glue the poster on the wall", "tape the sheet of paper to a wall",
                        "put the paper up on the wall"],
        "fix_board": ["nail the board to the wall", "screw the panel onto a wall", "mount the board on the wall"],
        "generator_on": ["start the generator", "refuel the generator and switch it on",
                         "power up the generator", "fuel and start the generator"],
        "assemble_parts": ["weld all the parts and paint them", "put the parts together and spray paint them",
                           "weld and paint the pieces", "assemble every part, then paint every part"],
        "tools_on_worktable": ["put the tools on the workbench", "place all tools on the work table",
                               "bring every tool to the worktable"],
        "clean_water": ["mop up the water", "dry the puddle", "wipe the spilled water off the floor"],
        "clean_oil": ["mop the oil", "get rid of the oil spill", "clean up the spilled oil"],
    },
}


CANON = {d: canonical_goals(d) for d in ("home", "factory")}
# Paraphrases whose verb is a tool of the domain: they require it (tamp/instruments.py).
INSTRUMENT_VERBS = {"vacuum up the dust": "vacuum", "tape the poster onto a wall": "tape",
                    "glue the poster on the wall": "glue", "tape the sheet of paper to a wall": "tape",
                    "nail the board to the wall": "nail", "screw the panel onto a wall": "screw",
                    "mop up the water": "mop", "mop the oil": "mop"}


def _state(domain: str, n: int):
    return initial_state(load_scene(domain, n))


@pytest.fixture(scope="module")
def home1():
    return _state("home", 1)


def _cases():
    for d in ("home", "factory"):
        for n in list_scenes(d):
            for key in CANON[d]:
                yield d, n, key


def _canon_or_skip(st, d, key):
    try:
        return ground_goal(CANON[d][key], st)
    except GoalError as e:          # the goal's object is absent from this scene
        pytest.skip(str(e))


@pytest.mark.parametrize("domain,n,key", list(_cases()))
def test_canonical_text_and_paraphrases(domain, n, key):
    st = _state(domain, n)
    canon = _canon_or_skip(st, domain, key)
    for text in [CANON[domain][key].text] + PARAPHRASES[domain][key]:
        tool = INSTRUMENT_VERBS.get(text)
        if tool is not None and tool not in st.objects:     # "tape ..." where there is no tape: a bad goal
            with pytest.raises(GoalError, match=f"asks for {tool} .*absent from {domain}/{n}"):
                parse_goal(text, st)
            continue
        g = parse_goal(text, st)
        assert g.constraints == canon.constraints, text
        assert g.key == key, text
        assert g.text == text.strip()
        assert g.requires == ((tool,) if tool else ()), text


def test_every_goal_has_three_own_paraphrases():
    for d, goals in PARAPHRASES.items():
        assert set(goals) == set(CANON[d])
        for key, texts in goals.items():
            assert len(texts) >= 3
            assert CANON[d][key].text.lower() not in {t.lower() for t in texts}


def test_milk_in_fridge_equals_canonical_exactly(home1):
    g = parse_goal("put the milk in the fridge", home1)
    assert g.key == "milk_in_fridge"
    assert [str(c) for c in g.constraints] == ["in(milk, fridge)", "not open(fridge)"]
    assert not g.satisfied(home1) and [str(c) for c in g.unsatisfied(home1)] == ["in(milk, fridge)"]


def test_a_goal_that_is_no_canonical_keeps_its_own_constraints(home1):
    g = parse_goal("put the milk in the cupboard", home1)
    assert g.key == "" and [str(c) for c in g.constraints] == ["in(milk, cupboard)"]
    g = parse_goal("put the milk and the apple on the big table", home1)
    assert [str(c) for c in g.constraints] == ["on(milk, table_big)", "on(apple, table_big)"]
    g = parse_goal("don't leave the milk on the couch", home1)
    assert [str(c) for c in g.constraints] == ["not on(milk, couch)"]
    g = parse_goal("open the fridge", home1)
    assert [str(c) for c in g.constraints] == ["open(fridge)"]


@pytest.mark.parametrize("domain,n", [(d, n) for d in ("home", "factory") for n in list_scenes(d)])
def test_class_words_expand_to_the_scene_members(domain, n):
    st = _state(domain, n)
    cat = st.catalogue
    cases = {"home": [("put every fruit on the couch", "fruit", "on", "couch"),
                      ("push all cubes near the shelf", "cube", "near", "shelf")],
             "factory": [("move the tools into the toolbox", "tool", "in", "toolbox"),
                         ("put all parts on the table", "part", "on", "table")]}[domain]
    for text, cls, rel, where in cases:
        members = [m for m in cat.classes[cls] if m in st.objects]
        g = parse_goal(text, st)
        assert g.constraints == tuple(Constraint(rel, (m, where)) for m in members), text


def test_class_expansion_follows_the_scene_not_the_catalogue(tmp_path):
    """A scene without one fruit makes 'all fruits' name only the others."""
    text = scene_path("home", 1).read_text().replace("  banana: {on: table_small, at: [0.15, 0.2]}\n", "")
    text = text.replace("objects:\n", "absent: [banana]\nobjects:\n")
    f = tmp_path / "scene.yaml"
    f.write_text(text)
    st = initial_state(load_scene_file(f))
    g = parse_goal("put all the fruits inside the cupboard", st)
    assert [str(c) for c in g.constraints] == ["in(apple, cupboard)", "in(orange, cupboard)"]
    assert g.key == "fruits_in_cupboard"


def test_some_of_a_class_is_existential(home1):
    g = parse_goal("put a fruit in the box", home1)
    assert [str(c) for c in g.constraints] == ["in(?fruit, box)"]
    assert not g.satisfied(home1)
    assert g.satisfied(home1.replace(add=[("in", "banana", "box")], remove=[("on", "banana", "table_small")]))


def test_weight_goal_is_satisfied_by_any_object(home1):
    g = parse_goal("put something heavy on the paper", home1)
    assert g.key == "weight_on_paper"
    assert not g.satisfied(home1)
    assert g.satisfied(home1.replace(add=[("on", "book", "paper")], remove=[("on", "book", "shelf")]))


def test_other_frames(home1):
    st = _state("factory", 1)
    assert [str(c) for c in parse_goal("cut the wood", st).constraints] == ["cut(wood)"]
    assert [str(c) for c in parse_goal("drill a hole in the board", st).constraints] == ["drilled(board)"]
    assert [str(c) for c in parse_goal("raise the lift", st).constraints] == ["up(lift)"]
    assert [str(c) for c in parse_goal("put the gasoline in the generator", st).constraints] == [
        "fueled(generator)"]
    assert [str(c) for c in parse_goal("put the hammer into the tool box", st).constraints] == [
        "in(hammer, toolbox)"]
    assert [str(c) for c in parse_goal("place the screwdriver on the 3-D printer", st).constraints] == [
        "on(screwdriver, printer_3d)"]
    assert [str(c) for c in parse_goal("pick up the stick", home1).constraints] == ["holding(stick)"]
    g = parse_goal("take the milk off the shelf and put it in the fridge", home1)
    assert g.key == "milk_in_fridge"
    assert parse_goal("clean the floor", home1).key == "clean_dirt"      # the dirt lies on the floor in home/1
    assert [str(c) for c in parse_goal("put the mop and vacuum in the box", home1).constraints] == [
        "in(mop, box)", "in(vacuum, box)"]
    assert [str(c) for c in parse_goal("put the mop in the box and vacuum the floor", home1).constraints] == [
        "in(mop, box)", "not dirty(dirt)"]


# ---------------------------------------------------------------- structured goals
def test_structured_list_text(home1):
    for spec in ('["in(milk, fridge)", "not open(fridge)"]', "[in(milk, fridge), not open(fridge)]"):
        g = parse_goal(spec, home1)
        assert [str(c) for c in g.constraints] == ["in(milk, fridge)", "not open(fridge)"]
        assert g.key == "milk_in_fridge"
    g = parse_goal('["forall fruit: in(*, box)", "on(?, paper)"]', home1)
    assert [str(c) for c in g.constraints] == ["in(apple, box)", "in(orange, box)", "in(banana, box)",
                                               "on(?, paper)"]
    assert g.key == ""


def test_structured_goal_is_taken_as_written(home1):
    """A structured goal gets no canonical side constraints added."""
    g = parse_goal('["in(milk, fridge)"]', home1)
    assert [str(c) for c in g.constraints] == ["in(milk, fridge)"] and g.key == ""


def test_structured_yaml_and_json_files(home1, tmp_path):
    y = tmp_path / "goal.yaml"
    y.write_text("- forall fruit: in(*, cupboard)\n- not open(cupboard)\n")
    g = parse_goal(str(y), home1)
    assert [str(c) for c in g.constraints] == ["in(apple, cupboard)", "in(orange, cupboard)",
                                               "in(banana, cupboard)", "not open(cupboard)"]
    j = tmp_path / "goal.json"
    j.write_text(json.dumps({"text": "weigh the paper down", "constraints": ["on(?, paper)"]}))
    g = parse_goal(str(j), home1)
    assert g.text == "weigh the paper down" and g.key == "weight_on_paper"
    m = tmp_path / "map.yaml"
    m.write_text("constraints:\n  - stuck(paper, ?wall)\n")
    assert parse_goal(str(m), home1).key == "stick_paper"


def test_structured_errors(home1, tmp_path):
    with pytest.raises(GoalError, match="goal file not found: .*nope.yaml"):
        parse_goal(str(tmp_path / "nope.yaml"), home1)
    with pytest.raises(GoalError, match="unknown relation 'inn'.*did you mean: in"):
        parse_goal('["inn(milk, fridge)"]', home1)
    with pytest.raises(GoalError, match="unknown object 'mlik'.*did you mean: milk"):
        parse_goal('["in(mlik, fridge)"]', home1)
    bad = tmp_path / "bad.json"
    bad.write_text('{"goal": 3}')
    with pytest.raises(GoalError, match="needs 'constraints"):
        parse_goal(str(bad), home1)
    with pytest.raises(GoalError, match="no constraints"):
        parse_goal("[]", home1)


def test_goal_from_key(home1):
    g = goal_from_key("home", "light_off", home1)
    assert g.key == "light_off" and [str(c) for c in g.constraints] == ["not switched_on(light_switch)"]
    assert parse_goal("light_off", home1) == g
    with pytest.raises(GoalError, match="unknown goal id 'milk_in_frige'.*did you mean: milk_in_fridge"):
        goal_from_key("home", "milk_in_frige", home1)
    with pytest.raises(GoalError, match="factory goal but the scene is in domain 'home'"):
        goal_from_key("factory", "clean_oil", home1)
    with pytest.raises(TampError, match="unknown domain 'kitchen'"):
        goal_from_key("kitchen", "light_off", home1)


# ---------------------------------------------------------------- errors
def test_unknown_object_word_suggests_the_closest_name(home1):
    with pytest.raises(GoalError) as e:
        parse_goal("put the mlik in the fridge", home1)
    assert "unknown word 'mlik'" in str(e.value) and "did you mean: milk" in str(e.value)
    with pytest.raises(GoalError, match="unknown word 'refridgerator'.*refrigerator"):
        parse_goal("put the milk in the refridgerator", home1)


def test_word_of_the_other_domain_says_so(home1):
    with pytest.raises(GoalError, match="'generator' belongs to the factory domain"):
        parse_goal("turn on the generator", home1)


def test_unknown_verb(home1):
    with pytest.raises(GoalError, match="unknown verb 'levitate'"):
        parse_goal("levitate the milk onto the fridge", home1)
    with pytest.raises(GoalError, match="unknown verb 'plase'.*did you mean: place"):
        parse_goal("plase the milk in the fridge", home1)


def test_unknown_or_unsupported_relation(home1):
    with pytest.raises(GoalError, match="relation 'under'.*not supported.*in/into/inside"):
        parse_goal("put the milk under the fridge", home1)
    with pytest.raises(GoalError, match="unknown relation 'amid'"):
        parse_goal("put the milk amid the bottles", home1)


def test_absent_object_is_named(tmp_path):
    text = scene_path("home", 1).read_text().replace("  stick: {on: floor, at: [2.5, 2.4]}\n", "")
    text = text.replace("objects:\n", "absent: [stick]\nobjects:\n")
    f = tmp_path / "no_stick.yaml"
    f.write_text(text)
    st = initial_state(load_scene_file(f))
    with pytest.raises(GoalError, match="'stick' .*absent from this scene"):
        parse_goal("put the stick in the box", st)


def test_absent_object_in_shipped_scenes():
    """Every shipped scene that lacks a movable object rejects a goal naming it."""
    checked = 0
    for d in ("home", "factory"):
        for n in list_scenes(d):
            sc = load_scene(d, n)
            st = initial_state(sc)
            for name in sc.absent:
                if name in st.objects:          # printable objects stay nameable: the printer makes them
                    continue
                word = sc.catalogue[name].display_name
                with pytest.raises(GoalError, match="absent from this scene"):
                    parse_goal(f"put the {word} on the floor", st)
                checked += 1
    assert checked or not any(load_scene(d, n).absent for d in ("home", "factory") for n in list_scenes(d))


def test_empty_and_meaningless_goals(home1):
    for text in ("", "   ", None):
        with pytest.raises(GoalError, match="empty goal"):
            parse_goal(text, home1)
    with pytest.raises(GoalError, match="empty goal"):
        parse_goal("please, the", home1)
    with pytest.raises(GoalError, match="does not say where"):
        parse_goal("put the milk", home1)


def test_wrong_kind_of_object(home1):
    with pytest.raises(GoalError, match="'fridge' cannot be switched on or off.*light"):
        parse_goal("switch off the fridge", home1)
    with pytest.raises(GoalError, match="ambiguous.*big table, small table"):
        parse_goal("put the milk on the table", home1)
    with pytest.raises(GoalError, match="say 'on' or 'off'"):
        parse_goal("flip the switch", home1)
