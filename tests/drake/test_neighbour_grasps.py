"""Grasps that depend on the neighbours: the optimistic grasp fact, and blocking a failed grasp
where the same objects rest on its support (home/1: the blue bottle stands behind the red and
grey ones on the big table)."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.blocked import Blocked, Kind
from planners.blocking import Blocker, grasp_context
from planners.tamp_search import plan_tamp
from planners.validate import symbolic_states, validate_plan
from tamp.actions import ActionModel
from tamp.actions.statics import StaticFacts
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene
from tamp.state import ON, Pose

pytestmark = pytest.mark.drake

BLUE = ("g_reach_on", "bottle_blue", "table_big", "floor", "hand")


@pytest.fixture(scope="module")
def home1():
    scene = load_scene("home", 1)
    return scene, initial_state(scene)


class CountingOracle:
    """The Drake oracle, counting the grasp questions put to it (every answer is Drake's)."""

    def __init__(self, inner: DrakeOracle):
        self.inner, self.grasps = inner, []

    def can_grasp(self, state, obj, level, tool):
        self.grasps.append((obj, len(state.poses)))
        return self.inner.can_grasp(state, obj, level, tool)

    def __getattr__(self, name):
        return getattr(self.inner, name)


def test_a_grasp_refused_beside_the_neighbours_holds_once_they_are_gone(home1):
    scene, state = home1
    oracle = DrakeOracle(scene, cache=False)
    assert state.holds(ON, "bottle_blue", "table_big")
    assert not oracle.can_grasp(state, "bottle_blue", "floor", None)     # red and grey in the way
    facts = StaticFacts(state, oracle)
    near = facts.neighbours(state, "bottle_blue", "table_big")
    assert {"bottle_red", "bottle_grey"} <= set(near)
    assert "bottle_blue" not in near and "table_big" not in near
    assert all(oracle.can_hold(n) for n in near)
    empty = facts.without(state, near)
    assert not set(near) & set(empty.poses) and not any(set(near) & set(f[1:]) for f in empty.facts)
    assert oracle.can_grasp(empty, "bottle_blue", "floor", None)
    assert facts.holds(BLUE)
    # each answer is cached under the state it was solved in, so the refusal stays a refusal
    key = lambda st: oracle._key(st, "grasp", "bottle_blue", oracle.level(st, "floor"), None)  # noqa: E731
    assert key(state) != key(empty)
    assert oracle._answers[key(state)]["ok"] is False and oracle._answers[key(empty)]["ok"] is True


def test_the_second_question_is_asked_only_when_the_first_says_no(home1):
    scene, state = home1
    counting = CountingOracle(DrakeOracle(scene))
    facts = StaticFacts(state, counting)
    assert facts.holds(("g_reach_on", "bottle_red", "table_big", "floor", "hand"))
    assert counting.grasps == [("bottle_red", len(state.poses))]
    counting.grasps.clear()
    assert facts.holds(BLUE)
    assert len(counting.grasps) == 2 and counting.grasps[1][1] < len(state.poses)


def test_a_grasp_that_does_not_hold_even_alone_stays_false(home1):
    scene, state = home1
    # the milk on the fridge top is out of reach from the floor whatever stands beside it
    facts = StaticFacts(state, DrakeOracle(scene))
    assert not facts.holds(("g_reach_on", "milk", "fridge", "floor", "hand"))


def test_a_failed_grasp_is_blocked_where_the_same_objects_rest_on_its_support(home1):
    _, state = home1
    m = ActionModel(state)
    at_table = [("move_to", ("table_big", "floor"))]
    s1 = m.replay(state, at_table).facts
    pick = m.find("pick_from", ("bottle_blue", "table_big", "floor"))
    assert pick in m.applicable(s1)
    b = Blocker()
    where = b.block(pick, s1, Blocked(Kind.CANNOT_GRASP, obj="bottle_blue", level="floor"))
    assert "same objects rest on its support" in where
    view = b.view(m)
    assert pick not in view.applicable(s1)
    # another state with the same bottles on the table (the fridge opened meanwhile): blocked
    assert ("open", "fridge") not in s1
    s1b = s1 | {("open", "fridge")}
    assert grasp_context(s1b, "bottle_blue") == grasp_context(s1, "bottle_blue")
    assert pick not in view.applicable(s1b)
    # once the red bottle stands on the small table, the blue one may be grasped again
    s2 = m.replay(state, at_table + [("pick_from", ("bottle_red", "table_big", "floor")),
                                     ("move_to", ("table_small", "floor")),
                                     ("place_on", ("bottle_red", "table_small", "floor"))] + at_table).facts
    assert grasp_context(s2, "bottle_blue") != grasp_context(s1, "bottle_blue")
    assert pick in b.view(m).applicable(s2)
    # failures in other contexts never ban the grasp everywhere
    b.block(pick, s2, Blocked(Kind.CANNOT_GRASP, obj="bottle_blue", level="floor"))
    assert (pick.name, pick.args) not in b.banned and pick not in b.view(m).applicable(s2)
    # on the floor everything else rests too: a failed grasp there is blocked state by state
    s3 = m.replay(state, [("move_to_object", ("cube_red", "floor"))]).facts
    up = m.find("pick_up", ("cube_red", "floor"))
    assert b.block(up, s3, Blocked(Kind.CANNOT_GRASP, obj="cube_red", level="floor")) == "in that state"


@pytest.mark.slow
def test_home1_bottles_plan_and_validate(home1):
    scene, state = home1
    goal = goal_from_key("home", "bottles_in_dumpster", state)
    # Planned in 26-41 s on the shared 2-core machine; on a loaded machine a drive through the
    # doorway can miss its 2 s OMPL cap (refine.common.PER_MOTION_LIMIT), that move is then
    # blocked while holding that bottle, and the search needs longer to recover: a generous limit.
    r = plan_tamp(scene, goal, seed=0, time_limit=240)
    assert r.solved, r.reason
    picks = [s.args[0] for s in r.plan.steps if s.action.startswith("pick")]
    assert set(picks) >= {"bottle_blue", "bottle_red", "bottle_grey"}
    rep = validate_plan(scene, r.refined, goal, symbolic_states(scene, r.plan)[1:])
    assert rep.ok, str(rep)


def test_a_floor_pick_no_base_reaches_is_banned_at_its_first_failure(tmp_path):
    """factory/2: a ladder out of reach from the floor even alone (stood behind the north wall) has
    its failed pick banned everywhere at once; where the scene stands it (held by a side rail,
    reachable once alone), and the stool, a failure stays a per-state one, and so does the
    unreachable ladder's after an earlier step moved it."""
    from planners.motion_plan import RefinementFailure
    from planners.tamp_search import _never_from_floor
    from tamp.plan import Step

    scene = load_scene("factory", 2)
    state = initial_state(scene)
    base = ActionModel(state, DrakeOracle(scene, cache=tmp_path), lazy_geometry=True)
    ops = {(o.name, o.args): o for o in base.operators}

    def failed(obj: str) -> RefinementFailure:
        return RefinementFailure(0, Step("pick_up", (obj, "floor"), 2.0), f"IK found no grasp for {obj}",
                                 Blocked(Kind.CANNOT_GRASP, obj=obj, level="floor"))

    ladder, stool = ops[("pick_up", ("ladder", "floor"))], ops[("pick_up", ("stool", "floor"))]
    walled = state.replace(poses={"ladder": Pose(6.0, 10.7, 0.0, 0.0)})   # past the wall at y 10.0-10.1
    assert _never_from_floor(base, walled, [ladder], 0, failed("ladder"))
    assert not _never_from_floor(base, state, [ladder], 0, failed("ladder"))
    assert not _never_from_floor(base, state, [stool], 0, failed("stool"))
    pushed = next(o for o in base.operators if o.args[:1] == ("ladder",) and any(
        f[0] == ON and f[1] == "ladder" for f in o.add))
    assert not _never_from_floor(base, walled, [pushed, ladder], 1, failed("ladder"))
    motion = RefinementFailure(0, Step("pick_up", ("ladder", "floor"), 2.0), "no arm path", Blocked(Kind.NO_ARM_PATH))
    assert not _never_from_floor(base, state, [ladder], 0, motion)
