"""Wall places (stick the paper, hold a board against the wall): the fact asks the whole wall.

The static fact g_stick(paper, wall, level) is asked once, with the paper where the scene has
it; on factory/4 that is the upper level's worktable, and the stretch of every wall nearest it
is behind the upper level (or the cupboard) from the floor. With only that stretch tried, every
floor stick was false and the search could not find a first plan (factory/4, 6, 8 stick_paper).
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import MAX_WALL_SPOTS, WALL_END_MARGIN, WALL_SPOT_STEP, DrakeOracle, wall_offsets
from tamp.actions.statics import StaticFacts
from tamp.scenes import initial_state, load_scene
from tamp.state import ON, Pose

pytestmark = pytest.mark.drake


def test_wall_offsets_start_nearest_the_object_and_cover_the_wall():
    offs = wall_offsets(12.0, 5.4)
    assert offs[0] == pytest.approx(5.4)
    assert len(offs) == MAX_WALL_SPOTS
    half = 6.0 - WALL_END_MARGIN
    assert all(-half - 1e-9 <= a <= half + 1e-9 for a in offs)
    assert min(offs) == pytest.approx(-half)           # the far end of the wall is tried too
    dist = [abs(a - 5.4) for a in offs]
    assert dist == sorted(dist)                        # nearest the object first
    assert all(abs(a - b) >= 0.5 * WALL_SPOT_STEP for i, a in enumerate(offs) for b in offs[:i])


def test_wall_offsets_clamp_off_the_ends_and_skip_a_doorway():
    assert wall_offsets(12.0, 40.0)[0] == pytest.approx(6.0 - WALL_END_MARGIN)
    offs = wall_offsets(7.0, 2.4, opening=(2.5, 1.0))   # home's north wall and its door
    assert offs and all(abs(a - 2.5) >= 0.5 + WALL_END_MARGIN - 1e-9 for a in offs)
    assert offs[0] == pytest.approx(1.5)               # the doorway's nearer jamb side first
    assert wall_offsets(0.8, 3.0) == [pytest.approx(0.0)]


@pytest.fixture(scope="module")
def factory4():
    scene = load_scene("factory", 4)
    return DrakeOracle(scene, cache=False), initial_state(scene)


def test_paper_on_the_upper_worktable_sticks_to_the_north_wall_from_the_floor(factory4):
    oracle, state = factory4
    assert state.holds(ON, "paper", "worktable")
    # the stretch of wall_north nearest the worktable lies behind the upper level: another does not
    assert StaticFacts(state, oracle).holds(("g_stick", "paper", "wall_north", "floor"))


def test_a_held_papers_nearest_stretch_of_wall_is_tried_first(factory4):
    oracle, state = factory4
    held = state.replace(poses={"paper": Pose(3.0, 9.0, 1.0, 0.0)})   # the robot at x 3 by the wall
    ans = oracle.place(held, "paper", ON, "wall_north", "floor")
    assert ans.ok
    # the base stands in front of the point nearest the paper (x 3), not at another spot
    assert abs(ans.solution.base[0] - 3.0) < 1.0


def test_factory4_stick_paper_has_a_symbolic_plan_with_drakes_facts(factory4):
    """The search over Drake's facts (asked lazily) finds the plan the stand-in finds: the glue
    carried up the ramp, the paper brought down it and stuck from the floor (before: no plan in 240 s)."""
    from planners.task_search import search
    from tamp.actions import ActionModel
    from tamp.goal_parser import parse_goal

    oracle, state = factory4
    model = ActionModel(state, oracle, lazy_geometry=True)
    res = search(state, parse_goal("stick_paper", state), "wastar", model=model, node_budget=2000, time_budget=120)
    assert res.solved, res.stats.reason
    last = res.operators[-1]
    assert last.name == "stick" and last.args[0] == "paper" and last.args[2] == "floor"
    assert res.stats.expanded < 500
