"""Tool semantics emerge from the actions and the geometric facts (hand-built states)."""

from __future__ import annotations

import pytest

from planners.task_search import search
from tamp.actions import SCHEMAS, ActionModel
from tamp.errors import TampError
from tamp.geometry_oracle import GeometricOracle, MetricFactTable
from tamp.goals import canonical_goals, ground_goal
from tamp.scenes import initial_state, load_scene
from tamp.state import IN, ON, State


@pytest.fixture(scope="module")
def home1() -> State:
    return initial_state(load_scene("home", 1))


def without(state: State, *names: str) -> State:
    """The state with some objects taken out of the scene."""
    gone = [f for f in state.facts if any(n in f[1:] for n in names)]
    return State(state.facts - frozenset(gone), state.domain, state.scene,
                 tuple(o for o in state.objects if o not in names),
                 {k: v for k, v in state.poses.items() if k not in names}, state.catalogue)


def moved(state: State, obj: str, rel: str, support: str) -> State:
    """The state with `obj` put on/in `support` (at its placement spot)."""
    from tamp.geometry_oracle import placement_pose
    old = [f for f in state.facts if f[0] in (ON, IN) and f[1] == obj]
    s = state.replace(add=[(rel, obj, support)], remove=old)
    return s.replace(poses={obj: placement_pose(s, obj, rel, support)})


def test_stand_in_is_a_geometric_oracle(home1):
    assert isinstance(MetricFactTable(home1.catalogue), GeometricOracle)


def test_schemas_are_unique_and_have_durations():
    names = [s.name for s in SCHEMAS]
    assert len(names) == len(set(names))
    assert all(s.duration > 0 for s in SCHEMAS)
    verbs = {s.verb for s in SCHEMAS}
    for v in ("move to", "pick", "drop", "place on", "place inside", "push", "climb up", "climb down", "open",
              "close", "switch on", "switch off", "clean", "apply", "stick", "drill", "drive", "weld", "paint",
              "cut", "fuel", "3-D print", "lift up", "lift down", "place ramp", "drive up", "drive down"):
        assert v in verbs, v


def test_milk_on_fridge_top_needs_a_climb(home1):
    orc = MetricFactTable(home1.catalogue)
    assert home1.holds(ON, "milk", "fridge")
    assert not orc.can_grasp(home1, "milk", "floor", None)
    assert orc.can_grasp(home1, "milk", "stool", None)
    st = without(home1, "stick")     # (the stick could knock it down instead)
    r = search(st, ground_goal(["in(milk, fridge)", "not open(fridge)"], st))
    assert r.solved
    verbs = [s.verb for s in r.plan.steps]
    assert "climb up" in verbs and verbs.index("climb up") < verbs.index("place inside")
    assert r.final_state.holds(IN, "milk", "fridge")


def test_milk_within_reach_needs_no_climb(home1):
    st = moved(home1, "milk", ON, "table_big")
    r = search(st, ground_goal(["in(milk, fridge)", "not open(fridge)"], st))
    assert r.solved and "climb up" not in [s.verb for s in r.plan.steps]


def test_no_cleaning_agent_no_plan(home1):
    st = without(home1, "mop", "sponge", "vacuum")
    r = search(st, ground_goal(["not dirty(dirt)"], st))
    assert not r.solved and r.stats.reason.startswith("exhausted")
    assert search(home1, ground_goal(["not dirty(dirt)"], home1)).solved


@pytest.mark.slow
def test_tray_carries_three_fruits_in_fewer_trips(home1):
    # fruits and a tray on the small table; the fruits must end on the big table
    st = moved(home1, "tray", ON, "table_small")
    goal = ["on(apple, table_big)", "on(orange, table_big)", "on(banana, table_big)"]
    fruits = ["apple", "orange", "banana"]
    # a small world (the object filter keeps only these and the furniture): optimal plans by UCS
    with_tray = search(st, ground_goal(goal, st), "ucs", objects=fruits + ["tray"], time_budget=300)
    no_tray = search(st, ground_goal(goal, st), "ucs", objects=fruits, time_budget=300)
    assert with_tray.solved and no_tray.solved
    moves = lambda r: sum(s.verb == "move to" for s in r.plan.steps)  # noqa: E731
    assert with_tray.plan.cost < no_tray.plan.cost
    assert moves(with_tray) < moves(no_tray)
    assert any(s.action.startswith("pick_from_carrier") for s in with_tray.plan.steps)


def test_things_on_a_carrier_move_with_it(home1):
    st = moved(moved(home1, "tray", ON, "table_small"), "apple", ON, "tray")
    m = ActionModel(st)
    s = m.replay(st, [("move_to", ("table_small", "floor")), ("pick_from", ("tray", "table_small", "floor")),
                      ("move_to", ("table_big", "floor")), ("place_on", ("tray", "table_big", "floor"))])
    assert s.holds(ON, "apple", "tray") and s.holds(ON, "tray", "table_big")
    assert abs(s.poses["apple"].x - s.poses["tray"].x) < 0.3   # the apple's pose came along
    assert abs(s.poses["tray"].x - st.poses["table_big"].x) < 1.0


def test_inapplicable_step_is_named(home1):
    m = ActionModel(home1)
    with pytest.raises(TampError, match="step 1"):
        m.replay(home1, [("close", ("fridge", "floor"))])
    with pytest.raises(TampError, match="unknown action"):
        m.find("teleport", ("milk",))


def test_high_shelf_coal_needs_a_raise():
    st = initial_state(load_scene("factory", 1))
    orc = MetricFactTable(st.catalogue)
    assert st.holds(ON, "coal", "long_shelf")
    assert not orc.can_grasp(st, "coal", "floor", None)


# ---------------------------------------------------------------------- lazy geometric facts


class CountingOracle(MetricFactTable):
    """The stand-in, counting the geometric questions it is asked."""

    def __init__(self, cat):
        super().__init__(cat)
        self.asked = 0

    def can_grasp(self, *a):
        self.asked += 1
        return super().can_grasp(*a)

    def can_place(self, *a):
        self.asked += 1
        return super().can_place(*a)

    def can_press(self, *a):
        self.asked += 1
        return super().can_press(*a)


@pytest.mark.parametrize("key", ["milk_in_fridge", "stick_paper", "bottles_in_dumpster"])
def test_lazy_geometry_finds_the_eager_plan_asking_a_few_questions(home1, key):
    eager_orc, lazy_orc = CountingOracle(home1.catalogue), CountingOracle(home1.catalogue)
    eager = ActionModel(home1, eager_orc)
    lazy = ActionModel(home1, lazy_orc, lazy_geometry=True)
    g = ground_goal(canonical_goals("home")[key], home1)
    re_, rl = search(home1, g, model=eager), search(home1, g, model=lazy)
    assert re_.solved and rl.solved
    assert rl.plan.cost == pytest.approx(re_.plan.cost)
    assert lazy.replay(home1, rl.plan.steps).facts == rl.final_state.facts
    assert lazy_orc.asked < eager_orc.asked / 20       # thousands eager, a handful lazily


def test_lazy_geometry_climbs_for_the_milk_and_says_no_plan_without_a_climbable(home1):
    m = ActionModel(home1, lazy_geometry=True)
    r = search(home1, ground_goal(["in(milk, fridge)", "not open(fridge)"], home1), model=m)
    assert r.solved and "climb up" in [s.verb for s in r.plan.steps]
    assert r.stats.geo_failed >= 1           # picking the milk from the floor was asked and failed
    st = without(home1, "stool", "chair", "stick")
    m2 = ActionModel(st, lazy_geometry=True)
    r2 = search(st, ground_goal(["in(milk, fridge)"], st), model=m2)
    assert not r2.solved and r2.stats.reason.startswith("exhausted")


def test_an_operator_whose_geometry_fails_is_refused_on_replay(home1):
    m = ActionModel(home1, lazy_geometry=True)
    pick = m.find("pick_from", ("milk", "fridge", "floor"))
    assert pick.geo and not m.geo_ok(pick)
    with pytest.raises(TampError, match="geometric condition fails"):
        m.replay(home1, [("move_to", ("fridge", "floor")), ("pick_from", ("milk", "fridge", "floor"))])
