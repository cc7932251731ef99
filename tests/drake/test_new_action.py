"""The bar for a new action: its schema, its skill and its geometric fact, declared in one place
(this file, through the registries' public APIs), and nothing else edited: the action model
grounds it (asking the new fact of the Drake oracle), and a plan naming it is refined into
motions and validated on the real geometry.

`tap(o, s, l)`: the fingertips touch a light thing on furniture and come back (a press of the
thing itself: the manipulation motions of the press family, the oracle's grasp as the pose).
Its fact `g_touch(obj, support, level)`: the oracle finds a grasp of obj where the scene has it.
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.blocked import Blocked, Kind
from planners.motion_plan import RefinedPlan
from planners.refine.skills import Roles, Skill, register_skill, skill_for, unregister_skill
from tamp.actions import ActionModel
from tamp.actions.facts import FACTS, GeometricFact, declare_fact, retract_fact
from tamp.actions.library import BY_NAME, EMPTY, register_schema, unregister_schema
from tamp.actions.schema import S
from tamp.scenes import initial_state, load_scene

from _plans import refine_steps  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake


def _touch(sf, obj: str, support: str, level: str) -> bool:
    return sf.oracle.can_grasp(sf.state, obj, level, None)


TAP = S("tap", "tap", "o s l", pre=[("robot_at", "?s"), ("robot_on", "?l"), ("on", "?o", "?s")],
        static=[("furniture", "?s"), ("light", "?o"), ("g_touch", "?o", "?s", "?l")],
        neg=[EMPTY, ("tapped", "?o")], add=[("tapped", "?o")], duration=1)
G_TOUCH = GeometricFact("g_touch", ("obj", "support", "level"), "the scene as it stands", _touch)


def _run(ref, s, a):
    return ref.manip.manipulate(s.index, s.step, s.sym, s.sym_after, s.geo)


@pytest.fixture
def tap_action():
    declare_fact(G_TOUCH)
    register_schema(TAP)
    skill = register_skill(Skill(
        "tap", "press", {"tap": Roles("o", "s")}, run=_run,
        ask=lambda cx, st, a, level: cx.oracle.grasp(st, a.target, level, None),
        blocks=lambda a, level: Blocked(Kind.CANNOT_REACH, obj=a.target, level=level)))
    yield skill
    unregister_skill(skill)
    unregister_schema("tap")
    retract_fact("g_touch")


def test_a_new_action_is_grounded_and_refined_end_to_end(tap_action):
    assert skill_for("tap") is tap_action and tap_action.facts() == {"g_touch"}
    scene = load_scene("home", 1)
    state = initial_state(scene)
    model = ActionModel(state, DrakeOracle(scene), objects=["apple"])
    at_table = model.successor(state.facts, next(op for op in model.applicable(state.facts)
                                                 if op.schema.name == "move_to" and op.args[0] == "table_small"))
    taps = [op for op in model.applicable(at_table) if op.schema.name == "tap"]
    assert [op.args for op in taps] == [("apple", "table_small", "floor")]
    assert model.statics.known(("g_touch", "apple", "table_small", "floor")) is True   # asked of the oracle

    out = refine_steps(scene, [("move_to", "table_small", "floor"), ("tap", "apple", "table_small", "floor")])
    assert isinstance(out, RefinedPlan), getattr(out, "reason", out)
    kinds = [s.kind for s in out.steps[1].segments]
    assert "approach" in kinds and "retreat" in kinds      # the fingertips went to the apple and back
    assert out.steps[1].after.poses["apple"] == out.steps[0].after.poses["apple"]   # nothing moved


def test_after_the_fixture_nothing_of_the_new_action_remains():
    assert "tap" not in BY_NAME and "g_touch" not in FACTS and skill_for("tap") is None
