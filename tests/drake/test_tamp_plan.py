"""`tamp plan` end to end (issue 5): validated plans per domain, determinism, and every bad input ends cleanly."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.tamp_search import BlockedModel, load_plan_file, plan_tamp
from planners.validate import symbolic_states, validate_plan
from tamp.actions import ActionModel
from tamp.errors import TampError
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene, scene_path

pytestmark = pytest.mark.drake

# Script entry with the plan commands loaded (tamp/cli/main.py imports them once the lead adds the line).
ENTRY = "import sys, tamp.cli.main as m, tamp.cli.plan; sys.argv[0] = 'tamp'; m.app()"


def tamp(*args: str, timeout: float = 300.0) -> tuple[subprocess.CompletedProcess, float]:
    t0 = time.perf_counter()
    env = {**os.environ, "COLUMNS": "160"}
    env.pop("TAMP_DEBUG", None)
    r = subprocess.run([sys.executable, "-c", ENTRY, *args], capture_output=True, text=True, timeout=timeout, env=env)
    return r, time.perf_counter() - t0


def _plan(domain: str, number: int, goal_id: str, seed: int = 0, limit: float = 120.0):
    scene = load_scene(domain, number)
    goal = goal_from_key(domain, goal_id, initial_state(scene))
    return scene, goal, plan_tamp(scene, goal, seed=seed, time_limit=limit, fast_facts=True)


def _independently_valid(scene, goal, refined: RefinedPlan) -> None:
    rep = validate_plan(scene, refined, goal, symbolic_states(scene, refined.plan)[1:])
    assert rep.ok, str(rep)
    assert goal.satisfied(symbolic_states(scene, refined.plan)[-1])


@pytest.mark.slow
@pytest.mark.parametrize("domain, number, goal_id", [("home", 1, "light_off"), ("factory", 1, "clean_water")])
def test_plan_per_domain_passes_independent_validation(domain, number, goal_id):
    scene, goal, res = _plan(domain, number, goal_id)
    assert res.solved, res.reason
    r = res.refined
    assert len(r.steps) >= 2 and r.duration > 0
    assert all(seg.duration >= 0 for seg in r.segments())
    assert {"base"} <= {seg.kind for seg in r.segments()}
    _independently_valid(scene, goal, r)
    s = res.stats
    assert s.refinements_tried >= 1 and s.nodes_expanded >= 1 and s.total_s > 0
    assert s.motion_s > 0 and s.validation_s > 0


@pytest.mark.slow
def test_same_seed_same_plan():
    _, _, a = _plan("home", 1, "light_off", seed=3)
    _, _, b = _plan("home", 1, "light_off", seed=3)
    assert a.solved and b.solved
    da, db = a.refined.to_dict(), b.refined.to_dict()
    da.pop("stats"), db.pop("stats")
    assert da == db


@pytest.mark.slow
def test_cli_plan_writes_json_and_html_that_replay(tmp_path):
    js, html = tmp_path / "p.json", tmp_path / "p.html"
    r, _ = tamp("plan", "-d", "home", "-s", "1", "-g", "switch off the light", "--fast-facts", "--seed", "1",
                "--json", str(js), "--html", str(html))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    for word in ("switch off", "execution time", "nodes expanded", "refinement:", "motion planning"):
        assert word in r.stdout
    umask = os.umask(0)
    os.umask(umask)
    assert js.stat().st_mode & 0o777 == 0o666 & ~umask      # readable like any file written here
    pf = load_plan_file(js)
    assert pf.seed == 1 and pf.goal_key == "light_off" and pf.refined.steps
    assert html.stat().st_size > 10_000 and "<html" in html.read_text()[:2000].lower()
    out = tmp_path / "again.html"
    r, _ = tamp("replay", str(js), "--check", "--html", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "validated" in r.stdout and out.exists()


def test_blocked_model_drops_groundings():
    scene = load_scene("home", 1)
    state = initial_state(scene)
    base = ActionModel(state)    # the metric stand-in: no IK needed to check the view's bookkeeping
    ops = base.applicable(state.facts)
    first, second = ops[0], ops[1]
    view = BlockedModel(base, banned=frozenset({(first.name, first.args)}),
                        pairs=frozenset({(second.name, second.args, state.facts)}))
    names = {(o.name, o.args) for o in view.applicable(state.facts)}
    assert (first.name, first.args) not in names and (second.name, second.args) not in names
    assert len(view.operators) == len(base.operators) - 1
    assert view.reachable is base.reachable


# ------------------------------------------------------------------------------- bad and impossible input


def _scene_without(tmp_path, drop: list[str]):
    lines = [ln for ln in scene_path("home", 1).read_text().splitlines()
             if not any(ln.startswith(f"  {d}:") for d in drop)]
    lines.append("absent: [" + ", ".join(drop) + "]")
    p = tmp_path / "scene.yaml"
    p.write_text("\n".join(lines) + "\n")
    return p


def _clean_failure(r, elapsed: float, limit: float, *words: str) -> None:
    text = r.stdout + r.stderr
    assert r.returncode != 0, text
    assert "Traceback" not in text, text
    assert elapsed < limit + 20, f"took {elapsed:.1f} s for a {limit} s limit"
    assert r.stderr.strip().splitlines()[-1].startswith("error: "), r.stderr
    for w in words:
        assert w in r.stderr, r.stderr


def test_unknown_goal_word():
    r, dt = tamp("plan", "-d", "home", "-s", "1", "-g", "put the unicorn in the fridge", "-t", "20")
    _clean_failure(r, dt, 20, "unknown word 'unicorn'")


def test_scene_file_that_does_not_validate(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(scene_path("home", 1).read_text().replace("milk: {on: fridge,", "milk: {on: fridge_top_shelf,"))
    r, dt = tamp("plan", "--scene-file", str(bad), "-g", "milk_in_fridge", "-t", "20")
    _clean_failure(r, dt, 20, str(bad), "milk")


def test_goal_whose_objects_are_absent(tmp_path):
    r, dt = tamp("plan", "--scene-file", str(_scene_without(tmp_path, ["milk"])), "-g",
                 "put the milk in the fridge", "-t", "20")
    _clean_failure(r, dt, 20, "milk", "absent")


def test_goal_no_tool_makes_reachable(tmp_path):
    """The milk is on top of the fridge in home/1; without anything to climb or to reach with, no plan."""
    sf = _scene_without(tmp_path, ["stool", "chair", "stick"])
    r, dt = tamp("plan", "--scene-file", str(sf), "-g", "milk_in_fridge", "--fast-facts", "-t", "30")
    _clean_failure(r, dt, 30, "no plan", "in(milk, fridge)")


@pytest.mark.slow
def test_default_mode_on_a_cold_scene_says_no_plan_within_the_limit(tmp_path):
    """Drake facts (the default) on a scene never seen (empty disk cache): the facts are asked
    lazily, so the missing climbable is found by IK and reported, well within the limit."""
    sf = _scene_without(tmp_path, ["stool", "chair", "stick"])
    env_cache = tmp_path / "cache"
    os.environ["TOOLNET_CACHE"] = str(env_cache)
    try:
        r, dt = tamp("plan", "--scene-file", str(sf), "-g", "milk_in_fridge", "-t", "30")
    finally:
        os.environ.pop("TOOLNET_CACHE")
    _clean_failure(r, dt, 30, "no plan", "in(milk, fridge)")


def test_the_limit_counts_from_when_the_caller_started():
    """A caller that spent its limit loading (started long ago) gets a time-limit answer at once."""
    import time

    from planners.tamp_search import plan_tamp
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene
    sc = load_scene("home", 1)
    goal = goal_from_key("home", "light_off", initial_state(sc))
    t = time.perf_counter()
    res = plan_tamp(sc, goal, time_limit=5.0, fast_facts=True, started=t - 5.0)
    assert not res.solved and "time limit (5 s)" in res.reason, res.reason
    assert time.perf_counter() - t < 2.0


@pytest.mark.parametrize("args, words", [
    (["-d", "home", "-s", "1", "-g", "light_off", "--search", "dfs"], ["--search 'dfs'", "wastar"]),
    (["-d", "home", "-s", "1", "-g", "light_off", "-t", "-3"], ["--time-limit"]),
    (["-d", "home", "-s", "42", "-g", "light_off"], ["no scene 42"]),
    (["-d", "kitchen", "-s", "1", "-g", "light_off"], ["kitchen"]),
    (["-d", "home", "-s", "1"], ["--goal"]),
])
def test_bad_options(args, words):
    r, dt = tamp("plan", *args)
    _clean_failure(r, dt, 20, *words)


def test_replay_of_a_corrupt_file(tmp_path):
    p = tmp_path / "p.json"
    p.write_text('{"format": "toolnet-tamp-plan", "version": 1, "domain": "home"')
    r, dt = tamp("replay", str(p))
    _clean_failure(r, dt, 20, "not valid JSON")


def test_one_plan_command_with_the_symbolic_path():
    r, _ = tamp("--help")
    assert [ln for ln in r.stdout.splitlines() if ln.strip("│ ").startswith("plan ")].__len__() == 1
    r, _ = tamp("plan", "-d", "home", "-s", "1", "-g", "light_off", "--symbolic", "--fast-facts")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "steps" in r.stdout and "switch off" in r.stdout and "metric stand-in" in r.stdout


def test_a_failed_move_is_blocked_wherever_the_robot_carries_the_same():
    from planners.blocked import Blocked, Kind
    from planners.blocking import Blocker
    scene = load_scene("home", 1)
    state = initial_state(scene)
    base = m = ActionModel(state)
    s1 = m.replay(state, [("move_to_object", ("stool", "floor")), ("pick_up", ("stool", "floor"))]).facts
    move = m.find("move_to", ("fridge", "floor"))
    assert move in m.applicable(s1)
    b = Blocker()
    where = b.block(move, s1, Blocked(Kind.NO_BASE_POSE, obj="fridge"))
    assert "holds" in where
    view = b.view(base)
    # another state holding the stool (the light switched off meanwhile): still blocked
    s2 = (s1 - {("switched_on", "light_switch")}) if ("switched_on", "light_switch") in s1 else s1 | {("dirty", "x")}
    assert move not in view.applicable(s1) and move not in view.applicable(frozenset(s2))
    # with the hand empty the move to the fridge is allowed again
    s0 = m.replay(state, [("move_to_object", ("stool", "floor"))]).facts
    assert any(o.name == "move_to" and o.args == ("fridge", "floor") for o in view.applicable(s0))


def test_drake_rejects_a_stand_in_proposal_before_any_motion_is_planned():
    """Guided search: the stand-in believes an apple set on the fridge top is in reach from the
    stool; Drake's IK says no, so the proposal is refused by its fact, not by a motion. (The blue
    bottle behind the red and grey ones is no example: its grasp fact holds optimistically.)"""
    from planners.tamp_search import _drake_check
    from tamp.actions.statics import StaticFacts
    scene = load_scene("home", 1)
    state = initial_state(scene)
    m = ActionModel(state)
    ops = [m.find("move_to", ("fridge", "floor")), m.find("pick_from", ("apple", "fridge", "stool"))]
    bad = _drake_check(ops, StaticFacts(state, DrakeOracle(scene)))
    assert bad == (1, ("g_reach_on", "apple", "fridge", "stool", "hand"))


@pytest.mark.slow
def test_guided_search_plans_and_validates():
    scene = load_scene("home", 1)
    goal = goal_from_key("home", "light_off", initial_state(scene))
    r = plan_tamp(scene, goal, seed=0, time_limit=60, guided=True)
    assert r.solved and r.stats.guided, r.reason
    rep = validate_plan(scene, r.refined, goal, symbolic_states(scene, r.plan)[1:])
    assert rep.ok, str(rep)


def test_final_simplification_shortens_in_place_and_still_validates():
    """The accepted plan's free-space paths are shortcut without re-planning: same ends, same
    symbolic steps, never longer, deterministic, and the result passes the validator."""
    import numpy as np

    from planners.simplify_plan import simplify_refined

    scene = load_scene("home", 1)
    goal = goal_from_key("home", "clean_dirt", initial_state(scene))
    res = plan_tamp(scene, goal, seed=0, time_limit=120, fast_facts=True, final_simplify=False)
    assert res.solved, res.reason
    assert not res.stats.simplified
    ref = res.refined
    out, rep = simplify_refined(scene, ref, seed=0)
    again, _ = simplify_refined(scene, ref, seed=0)
    assert out.to_dict() == again.to_dict()
    assert rep.complete and rep.segments >= 1
    assert out.duration <= ref.duration + 1e-9
    assert [s.step for s in out.steps] == [s.step for s in ref.steps]
    for a, b in zip(ref.steps, out.steps):
        assert a.after == b.after and abs(b.start_time - sum(s.duration for s in out.steps[:out.steps.index(b)])) < 1e-9
        for sa, sb in zip(a.segments, b.segments):
            assert np.allclose(sa.path.waypoints[[0, -1]], sb.path.waypoints[[0, -1]])
            assert sb.duration <= sa.duration + 1e-9 and len(sb.times) == len(sb.path.waypoints)
    _independently_valid(scene, goal, out)
    # past its deadline it keeps every path as planned
    late, rep2 = simplify_refined(scene, ref, seed=0, deadline=0.0)
    assert not rep2.complete and late.to_dict()["steps"] == ref.to_dict()["steps"]


def test_a_proposal_refining_when_the_limit_passes_is_finished_within_the_grace(monkeypatch):
    """refine_grace: the limit stops the search, not a refinement under way (a guided attempt's share
    runs out on a plan it was refining); without it the same run ends with no plan."""
    import planners.refine as refine_mod

    real = refine_mod.refine_plan
    sc = load_scene("home", 1)
    goal = goal_from_key("home", "light_off", initial_state(sc))
    oracle = DrakeOracle(sc)
    limit = 4.0
    start = [0.0]

    def slow(scene, plan, goal, *, time_limit, **kw):
        # the limit passes while this proposal is being refined
        wait = max(0.0, start[0] + limit + 0.3 - time.perf_counter())
        time.sleep(wait)
        return real(scene, plan, goal, time_limit=max(time_limit - wait, 0.01), **kw)

    monkeypatch.setattr(refine_mod, "refine_plan", slow)
    start[0] = time.perf_counter()
    cut = plan_tamp(sc, goal, time_limit=limit, oracle=oracle, fast_facts=True, started=start[0])
    assert not cut.solved and "time limit (4 s) reached while refining" in cut.reason, cut.reason
    start[0] = time.perf_counter()
    res = plan_tamp(sc, goal, time_limit=limit, oracle=oracle, fast_facts=True, started=start[0], refine_grace=60.0)
    assert res.solved, res.reason
    assert res.stats.total_s > limit and res.stats.refinements_tried == 1
    rep = validate_plan(sc, res.refined, goal, symbolic_states(sc, res.plan)[1:])
    assert rep.ok, str(rep)
    with pytest.raises(TampError, match="refine_grace must be a finite number of seconds >= 0"):
        plan_tamp(sc, goal, time_limit=limit, refine_grace=-1.0)
