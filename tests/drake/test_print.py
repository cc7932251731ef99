"""3-D printing an absent object: its parked body, the oracle's answers about it, the print refiner.

factory/3 lacks the screwdriver, factory/7 the screwdriver and the nail: both are printable,
so every Drake world holds their bodies parked far below the floor until a print step puts
them on the printer.
"""

from __future__ import annotations

import math

import pytest

pytest.importorskip("pydrake")

from drake_scenes.collision import FastChecker, fast_world, validation_checker
from drake_scenes.reach import DrakeOracle
from drake_scenes.relations import relations
from drake_scenes.world import build_world, is_parked, parked_poses, pose_to_transform, start_q9
from planners.blocked import Kind
from planners.refine import Refiner, family, initial_geo
from planners.blocked import StepFailure
from planners.refine.printer import PRINT_REACH
from planners.validate import geometric_state
from tamp.actions.library import BY_NAME
from tamp.geometry_oracle import placement_pose
from tamp.goal_parser import goal_from_key
from tamp.plan import Step
from tamp.scenes import initial_state, load_scene
from tamp.state import ABSENT, ON, State

pytestmark = pytest.mark.drake

PRINTER = "printer_3d"


def _printed(state, obj: str):
    """`state` after the print schema's effects (the object on the printer at the model's spot)."""
    st = state.replace(remove=[(ABSENT, obj)], add=[(ON, obj, PRINTER)])
    return st.replace(poses={obj: placement_pose(st, obj, ON, PRINTER)})


def _mentions(facts, names) -> list:
    return [f for f in facts if set(f[1:]) & set(names)]


# ---------------------------------------------------------------------- parked bodies


def test_every_world_holds_a_parked_body_for_each_printable_absent_object():
    sc = load_scene("factory", 7)
    parked = parked_poses(sc)
    assert set(parked) == {"screwdriver", "nail"}
    assert all(is_parked(p.z) for p in parked.values())
    assert len({(p.x, p.y) for p in parked.values()}) == 2   # not on top of each other
    for world in (build_world(sc), fast_world(sc), validation_checker(sc).world):
        for n, p in parked.items():
            assert n in world.bodies and world.geometry_ids[n], n
            t = world.object_pose(n).translation()
            assert math.dist(t, (p.x, p.y, p.z)) < 1e-9, (n, t)
    # a non-printable absent object still has no body (home/3 lacks the stool)
    home = load_scene("home", 3)
    assert "stool" in home.absent and not parked_poses(home)
    assert "stool" not in build_world(home).bodies


def test_a_parked_body_is_in_no_relation_and_no_collision():
    sc = load_scene("factory", 7)
    world = build_world(sc)
    ctx = world.new_context()
    facts = relations(world, ctx)
    assert not _mentions(facts, ("screwdriver", "nail"))
    assert "screwdriver" not in world.objects_in(ctx)
    # no part of either checker's world touches it: the robot at the start, the pairs in contact
    fc = FastChecker(sc)
    q = start_q9(sc)
    assert fc.free(q)
    assert not [p for p in fc.colliding_pairs(q) if "screwdriver" in str(p) or "nail" in str(p)]
    assert validation_checker(sc).free(q)
    # put where the printer makes it, the same body shows up on the printer
    st = _printed(initial_state(sc), "screwdriver")
    world.set_object_pose("screwdriver", pose_to_transform(st.poses["screwdriver"]), ctx)
    assert "screwdriver" in world.objects_in(ctx)
    assert (ON, "screwdriver", PRINTER) in relations(world, ctx)
    assert not _mentions(relations(world, ctx), ("nail",))


# ---------------------------------------------------------------------- the oracle


def test_the_oracle_says_no_for_an_unprinted_object_and_answers_for_a_printed_one(tmp_path):
    sc = load_scene("factory", 3)
    st = initial_state(sc)
    orc = DrakeOracle(sc, cache=tmp_path)
    assert st.holds(ABSENT, "screwdriver")
    assert not orc.grasp(st, "screwdriver", "upper_floor").ok
    printed = _printed(st, "screwdriver")
    ans = orc.grasp(printed, "screwdriver", "upper_floor")
    assert ans.ok and ans.solution is not None
    # its base stands by the printer, from where the gripper reaches the spot it was printed at
    p = printed.poses["screwdriver"]
    assert math.hypot(ans.solution.base[0] - p.x, ans.solution.base[1] - p.y) < 1.6
    # not from the floor below the upper level (geometry decides, not the symbol)
    assert not orc.grasp(printed, "screwdriver", "floor").ok
    # held since it was printed (no pose in the state): placed on the worktable like any tool
    held = State(facts=printed.facts - {(ON, "screwdriver", PRINTER)}, domain=st.domain, scene=st.scene,
                 objects=st.objects, poses=st.poses, catalogue=st.catalogue)
    assert orc.place(held, "screwdriver", ON, "worktable", "upper_floor").ok
    # the disk cache keeps the printed answer apart from the unprinted one
    again = DrakeOracle(sc, cache=tmp_path)
    assert again.grasp(printed, "screwdriver", "upper_floor").ok
    assert not again.grasp(st, "screwdriver", "upper_floor").ok
    assert again.hits >= 1


# ---------------------------------------------------------------------- the refiner


def _on_upper(sc, x: float, y: float, yaw: float):
    """The start GeoState with the robot's base at (x, y, yaw) on the upper level, arm tucked."""
    z = sc.poses["upper_floor"].z + sc.catalogue["upper_floor"].size[2]
    geo = initial_geo(sc)
    return geo.with_q([x, y, yaw] + list(geo.q9[3:])).with_level("upper_floor", z)


def test_print_holds_for_its_duration_and_puts_the_object_on_the_printer():
    sc = load_scene("factory", 3)
    orc = DrakeOracle(sc, cache=False)
    ref = Refiner(sc, orc, 0, math.inf, False, None)
    st = initial_state(sc).replace(remove=[("robot_at", "start"), ("robot_on", "floor")],
                                   add=[("robot_at", PRINTER), ("robot_on", "upper_floor")])
    after_sym = st.replace(remove=[(ABSENT, "screwdriver")], add=[(ON, "screwdriver", PRINTER)])
    step = Step("print", ("screwdriver", PRINTER, "upper_floor"), 20.0)
    assert family("print") == "print"
    # where a move to the printer stops: a free base on a ring around it
    pp = sc.poses[PRINTER]
    geo = _on_upper(sc, pp.x - 2.0, pp.y + 2.0, 0.0)
    geo = _on_upper(sc, *ref.motions.free_base(geo, PRINTER))
    assert ref.cx.valid(geo, None)(geo.q)
    segs, after = ref.refine_step(0, [step], [st, after_sym], geo)
    assert [s.kind for s in segs] == ["hold"]
    assert segs[0].duration == BY_NAME["print"].duration
    assert tuple(after.q9) == tuple(geo.q9)
    p = after.poses["screwdriver"]
    assert not is_parked(p.z)
    _, facts = geometric_state(sc, after, after_sym)
    assert (ON, "screwdriver", PRINTER) in facts
    # too far from the printer: no print
    far = _on_upper(sc, pp.x - 1.0, pp.y + 0.5 * sc.catalogue[PRINTER].size[1] + PRINT_REACH + 0.5, 0.0)
    with pytest.raises(StepFailure) as e:
        ref.refine_step(0, [step], [st, after_sym], far)
    assert e.value.blocked.kind is Kind.NOT_AT
    # already printed: no second print
    with pytest.raises(StepFailure) as e:
        ref.refine_step(0, [step], [st, after_sym], after)
    assert e.value.blocked.kind is Kind.NOT_ABSENT


@pytest.mark.slow
def test_tools_on_worktable_with_the_screwdriver_printed_plans_and_validates():
    from planners.tamp_search import plan_tamp
    from planners.validate import symbolic_states, validate_plan
    sc = load_scene("factory", 3)
    goal = goal_from_key("factory", "tools_on_worktable", initial_state(sc))
    r = plan_tamp(sc, goal, seed=0, time_limit=120)
    assert r.solved, r.reason
    actions = [s.action for s in r.plan.steps]
    assert "print" in actions
    assert actions.index("print") < max(i for i, s in enumerate(r.plan.steps)
                                        if s.action.startswith("pick") and s.args[0] == "screwdriver")
    rep = validate_plan(sc, r.refined, goal, symbolic_states(sc, r.plan)[1:])
    assert rep.ok, str(rep)
    _, facts = geometric_state(sc, r.refined.final, symbolic_states(sc, r.plan)[-1])
    assert (ON, "screwdriver", "worktable") in facts
    # the animation shows it only once printed: parked out of view at first, on the worktable at the end
    from tamp.cli.plan import replay_frames
    frames = replay_frames(sc, r.refined, fps=1.0)
    assert is_parked(frames[0].objects["screwdriver"].translation()[2])
    end = frames[-1].objects["screwdriver"].translation()
    fin = r.refined.final.poses["screwdriver"]
    assert math.dist(end, (fin.x, fin.y, fin.z)) < 1e-6
