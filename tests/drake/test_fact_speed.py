"""The slow factory facts (issue H4): cramped grasps stay cheap and their answers stay geometric truths."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import grasps as gr
from drake_scenes import ik as ikm
from drake_scenes import reach
from drake_scenes.reach import DrakeOracle
from tamp.actions.statics import StaticFacts
from tamp.scenes import initial_state, load_scene
from tamp.state import IN, ON

pytestmark = pytest.mark.drake


@pytest.fixture()
def solves(monkeypatch):
    """Counts of the real IK solves: stage 1 (no collision constraint) and stage 2 (repairs)."""
    counts = {"stage1": 0, "stage2": 0}
    real = ikm.ArmIK._solve_once

    def counted(self, target, base, level_z, seed, with_distance, options):
        counts["stage2" if with_distance else "stage1"] += 1
        return real(self, target, base, level_z, seed, with_distance, options)

    monkeypatch.setattr(ikm.ArmIK, "_solve_once", counted)
    return counts


def _facts(domain: str, number: int) -> tuple[DrakeOracle, StaticFacts]:
    sc = load_scene(domain, number)
    orc = DrakeOracle(sc, cache=False)
    return orc, StaticFacts(initial_state(sc), orc)


def test_a_sheet_deep_in_a_toolbox_spends_only_the_repair_budget(solves):
    """factory/8: every posture that reaches the paper inside the 0.4 m deep toolbox touches its
    walls; repairing each of them took ~9 s a question. The answer stays 'no' with at most
    MAX_REPAIRS repairs (two solves each) per oracle question (the fact asks two: with the screw
    beside the paper and without it)."""
    orc, sf = _facts("factory", 8)
    assert not sf.holds(("g_reach_c", "paper", "toolbox", "upper_floor", "upper_floor", "hand"))
    questions = orc.misses
    assert 1 <= questions <= 2
    assert solves["stage2"] <= 2 * ikm.MAX_REPAIRS * questions
    # the budget did bind: far more stage-1 postures were tried than repairs
    assert solves["stage1"] > 4 * solves["stage2"]


def _check_solution(orc: DrakeOracle, state, obj: str, level: str, ans) -> None:
    """The answer's configuration is collision free and puts the tool frame in a grasp target."""
    sol = ans.solution
    world, ik = orc.ik_world(state)
    lvl = orc.level(state, level)
    ik.ignore(orc._ids(world, (obj,) + lvl.ignore))
    try:
        assert not ik.colliding(sol.q9, sol.level_z)
    finally:
        ik.ignore(())
    (target,) = [t for t in gr.grasp_targets(orc.catalogue[obj], state.poses[obj]) if t.label == sol.target]
    ik.plant.SetPositions(ik.plant_context, ik.full_q(sol.q9, sol.level_z))
    p = ik.robot.tool_frame.CalcPoseInWorld(ik.plant_context).translation()
    assert np.all(p >= np.array(target.lower) - 2e-3) and np.all(p <= np.array(target.upper) + 2e-3)


def test_a_repaired_grasp_in_a_crate_is_still_found_and_real(monkeypatch):
    """factory/7: things in crate_green on the floor are grasped only after a repair (stage 2);
    budgeting the repairs keeps that 'yes', and its configuration is real."""
    orc, sf = _facts("factory", 7)
    seen = []
    real = DrakeOracle.grasp

    def recorded(self, state, obj, level=None, tool=None):
        ans = real(self, state, obj, level, tool)
        seen.append((state, obj, level, ans))
        return ans

    monkeypatch.setattr(DrakeOracle, "grasp", recorded)
    assert sf.holds(("g_reach_c", "coal", "crate_green", "floor", "floor", "hand"))
    state, obj, level, ans = seen[-1]
    assert ans.ok and ans.solution is not None
    _check_solution(orc, state, obj, level, ans)


@pytest.mark.parametrize("atom", [
    ("g_reach_c", "nail", "toolbox", "table", "floor", "hand"),
    ("g_reach_on", "tape", "table", "floor", "hand"),
    ("g_place_c", "glue", "toolbox", "lift", "floor"),
])
def test_the_fact_iteration_cap_keeps_the_answers(atom, monkeypatch):
    """factory/10 facts (yes and no) answer the same with SNOPT capped at FACT_ITERATIONS as
    with the refiners' 60 major iterations."""
    answers = []
    for cap in (ikm.MAX_MAJOR_ITERATIONS, reach.FACT_ITERATIONS):
        monkeypatch.setattr(reach, "FACT_ITERATIONS", cap)
        answers.append(_facts("factory", 10)[1].holds(atom))
    assert answers[0] == answers[1]


def test_a_scene_pose_follows_its_moved_support():
    """factory/10: the nail is at home in the toolbox on the long shelf; asked about the toolbox
    set on the floor, the nail is in the toolbox there (not floating on the shelf)."""
    from tamp.geometry_oracle import MetricFactTable

    sc = load_scene("factory", 10)
    st = initial_state(sc)
    sf = StaticFacts(st, MetricFactTable(sc.catalogue))
    assert st.holds(IN, "nail", "toolbox")
    home = sf.put(sf.put(st, "toolbox", ON, "long_shelf"), "nail", IN, "toolbox")
    assert home.poses["nail"] == st.poses["nail"]   # the toolbox where the scene put it
    moved = sf.put(sf.put(st, "toolbox", ON, "floor"), "nail", IN, "toolbox")
    box = moved.poses["toolbox"]
    assert moved.footprint("toolbox").contains(moved.footprint("nail"))
    assert moved.poses["nail"].z < st.poses["nail"].z and moved.poses["nail"].z >= box.z
