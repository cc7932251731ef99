"""Best-first task search: methods, budgets, statistics, priority and object hooks, plans."""

from __future__ import annotations

import pytest

from planners.blocked import Blocked, Kind
from planners.search_stats import effective_branching_factor
from planners.task_search import (
    DEFAULT_AGENDA,
    OLD_AGENDA,
    Agenda,
    Priority,
    WeightedAStar,
    search,
    stage_share,
)
from tamp.actions.model import model_for
from tamp.errors import TampError
from tamp.goals import canonical_goals, ground_goal
from tamp.plan import Plan
from tamp.scenes import initial_state, load_scene


@pytest.fixture(scope="module")
def home1():
    return initial_state(load_scene("home", 1))


def goal(state, key):
    return ground_goal(canonical_goals(state.domain)[key], state)


def test_branching_factor_solves_the_series():
    b = effective_branching_factor(14, 3)          # 2 + 4 + 8
    assert abs(b - 2.0) < 1e-3
    assert effective_branching_factor(5, 1) == 5.0
    assert effective_branching_factor(0, 3) == 0.0


@pytest.mark.parametrize("method", ["ucs", "gbfs", "wastar"])
def test_methods_solve_light_off_and_plan_replays(home1, method):
    g = goal(home1, "light_off")
    r = search(home1, g, method)
    assert r.solved and g.satisfied(r.final_state)
    s = r.stats
    assert s.reason == "solved" and s.depth == len(r.plan) and s.expanded >= 1 and s.generated >= s.depth
    assert s.branching_factor > 0 and s.successors_per_expansion > 0
    assert abs(r.plan.cost - sum(x.duration for x in r.plan.steps)) < 1e-9


def test_ucs_is_no_worse_than_wastar(home1):
    g = goal(home1, "weight_on_paper")
    assert search(home1, g, "ucs").plan.cost <= search(home1, g, "wastar").plan.cost + 1e-9


def test_node_budget_is_reported(home1):
    r = search(home1, goal(home1, "fruits_in_cupboard"), "ucs", node_budget=5)
    assert not r.solved and r.stats.reason.startswith("node budget") and r.stats.expanded == 5


def test_time_budget_is_reported(home1):
    r = search(home1, goal(home1, "fruits_in_cupboard"), "ucs", time_budget=0.05)
    assert not r.solved and r.stats.reason.startswith("time budget")


def test_object_filter_restricts_the_plan(home1):
    g = goal(home1, "clean_dirt")
    r = search(home1, g, objects=["dirt", "vacuum"])
    assert r.solved and {a for s in r.plan.steps for a in s.args} & {"mop", "sponge"} == set()
    assert not search(home1, g, objects=["dirt"]).solved


def test_custom_priority_is_used(home1):
    calls = []

    class Counting(WeightedAStar):
        def __call__(self, g, h, depth, op, facts):
            calls.append(depth)
            return super().__call__(g, h, depth, op, facts)

    p = Counting(2.0)
    assert isinstance(p, Priority)
    r = search(home1, goal(home1, "light_off"), priority=p)
    assert r.solved and calls and r.stats.method.endswith("custom")


def test_bad_options_are_named(home1):
    with pytest.raises(TampError, match="unknown search method"):
        search(home1, goal(home1, "light_off"), "dfs")
    with pytest.raises(TampError, match="unknown heuristic"):
        search(home1, goal(home1, "light_off"), heuristic="lmcut")


def test_plan_json_round_trip(home1):
    r = search(home1, goal(home1, "stick_paper"))
    back = Plan.from_json(r.plan.to_json())
    assert back == r.plan and back.cost == r.plan.cost
    with pytest.raises(TampError):
        Plan.from_json("{not json")


@pytest.mark.parametrize("agenda", [DEFAULT_AGENDA, OLD_AGENDA, Agenda(order="overlap"), Agenda(soft=True)],
                         ids=["default", "old", "overlap", "soft"])
def test_agenda_stages_reach_the_goal_and_repeat(home1, agenda):
    g = goal(home1, "cubes_in_box")
    r = search(home1, g, agenda=agenda)
    assert r.solved and g.satisfied(r.final_state) and r.stats.reason == "solved"
    n = len(g.constraints)
    assert [s.split(":")[0].split()[0] for s in r.stats.stages] == [f"{k}/{n}" for k in range(1, n + 1)]
    assert g.satisfied(model_for(home1).replay(home1, r.plan.steps))     # one plan of the model
    assert r.plan.cost == pytest.approx(sum(o.cost for o in r.operators))
    again = search(home1, g, agenda=agenda)
    assert again.plan == r.plan and len(again.stats.stages) == n


def test_a_failed_agenda_leaves_the_whole_goal_to_a_complete_search(home1):
    g = goal(home1, "cubes_in_box")
    for agenda in (Agenda(cap=1e-9), Agenda(cap=1e-9, soft=True)):
        r = search(home1, g, agenda=agenda)
        assert r.solved and g.satisfied(r.final_state)
        assert r.stats.stages[0].startswith("1/") and "time budget" in r.stats.stages[0]
        assert r.stats.stages[-1].startswith("full: solved")
    soft = search(home1, g, agenda=Agenda(cap=1e-9, soft=True)).stats.stages
    assert soft[1].startswith("rest: time budget")
    # a gbfs stage out of time is searched again with the caller's method before the agenda gives up
    tried = search(home1, g, agenda=Agenda(stage_method="gbfs", cap=1e-9)).stats.stages
    assert tried[0].startswith("1/4 gbfs: time budget") and tried[1].startswith("1/4: time budget")
    plain = search(home1, g, agenda=False)
    assert search(home1, g, agenda=Agenda(cap=1e-9)).plan == plain.plan   # the full search is the plain one


def test_even_share_leaves_time_for_the_stages_after():
    assert stage_share(OLD_AGENDA, 30.0, 3) == 15.0
    assert stage_share(Agenda(), 30.0, 3) == 7.5 and stage_share(Agenda(), 30.0, 1) == 15.0
    assert stage_share(Agenda(cap=5.0), 30.0, 1) == 5.0 and stage_share(Agenda(), -1.0, 2) == 0.0


def test_unknown_agenda_order_is_named(home1):
    with pytest.raises(TampError, match="unknown agenda order"):
        search(home1, goal(home1, "cubes_in_box"), agenda=Agenda(order="random"))


@pytest.mark.slow
def test_a_few_benchmark_problems():
    for dom, sc, key in (("home", 2, "bottles_in_dumpster"), ("factory", 1, "generator_on"),
                         ("factory", 3, "fix_board")):
        st = initial_state(load_scene(dom, sc))
        g = ground_goal(canonical_goals(dom)[key], st)
        r = search(st, g, time_budget=60)
        assert r.solved and g.satisfied(r.final_state), (dom, sc, key, r.stats.reason)


def _walk(model, facts, n, seed):
    """States along a seeded random walk of applicable operators."""
    import random

    rng = random.Random(seed)
    out = [facts]
    for _ in range(n):
        ops = model.applicable(facts)
        if not ops:
            break
        facts = model.successor(facts, rng.choice(ops))
        out.append(facts)
    return out


@pytest.mark.parametrize("dom,sc,key", [("home", 1, "cubes_in_box"), ("factory", 1, "crates_on_platform"),
                                        ("factory", 1, "clean_water")])
def test_fast_sweep_gives_the_full_sweeps_costs_and_relaxed_plans(dom, sc, key):
    import random

    import numpy as np

    from planners.heuristics import compile_goal
    from planners.task_search import relaxed_task
    from tamp.actions import ActionModel

    st = initial_state(load_scene(dom, sc))
    model = ActionModel(st)
    task = relaxed_task(model).with_goal(compile_goal(goal(st, key), model.reachable, model.cat))
    assert task._sweep is not None      # durations are multiples of 0.5 s: the fast sweep applies
    for k in random.Random(1).sample(range(len(task.ops)), 30):
        task.disable(k)
    for facts in _walk(model, st.facts, 40, seed=2):
        task.fast = False
        c1, o1 = task.fact_costs(facts)
        r1 = task.relaxed_plan(facts)
        task.fast = True
        c2, o2 = task.fact_costs(facts)
        r2 = task.relaxed_plan(facts)
        assert np.array_equal(c1, c2) and np.array_equal(o1, o2) and r1 == r2


def test_blocking_disables_in_the_existing_task_like_a_rebuild():
    """A view that bans more groundings reuses the previous view's relaxed task with them taken
    out: same h, same relaxed plan (as operators) and same relevant operators as a rebuilt task."""
    from planners.heuristics import compile_goal
    from planners.blocking import BlockedModel, Blocker
    from planners.task_search import relaxed_task, relevant_operators
    from tamp.actions import ActionModel

    st = initial_state(load_scene("home", 1))
    base = ActionModel(st)
    g = goal(st, "cubes_in_box")
    parts = compile_goal(g, base.reachable, base.cat)
    blocker = Blocker()
    first = blocker.view(base)
    t_first = relaxed_task(first)
    plan_ops = [t_first.ops[k] for k in sorted(t_first.with_goal(parts).relaxed_plan(st.facts)[2])]
    assert len(plan_ops) >= 3
    for op in plan_ops:                 # ban three operators of the relaxed plan that leave a plan
        trial = frozenset(blocker.banned | {(op.name, op.args)})
        if relaxed_task(BlockedModel(base, trial)).with_goal(parts).h_add(st.facts) < float("inf"):
            blocker.banned.add((op.name, op.args))
        if len(blocker.banned) == 3:
            break
    assert len(blocker.banned) == 3
    reused = blocker.view(base)
    assert reused is not first and relaxed_task(reused) is t_first
    rebuilt = relaxed_task(BlockedModel(base, frozenset(blocker.banned)))
    assert rebuilt is not t_first
    a, b = t_first.with_goal(parts), rebuilt.with_goal(parts)
    assert {id(a.ops[k]) for k in relevant_operators(a)} == {id(b.ops[k]) for k in relevant_operators(b)}
    for facts in _walk(base, st.facts, 25, seed=3):
        ha, pa, ra = a.relaxed_plan(facts)
        hb, pb, rb = b.relaxed_plan(facts)
        assert ha == hb
        assert {id(a.ops[k]) for k in ra} == {id(b.ops[k]) for k in rb}
        assert {id(a.ops[k]) for k in pa} == {id(b.ops[k]) for k in pb}
    r1, r2 = search(st, g, model=reused), search(st, g, model=BlockedModel(base, frozenset(blocker.banned)))
    assert (r1.stats.reason, r1.stats.expanded, r1.stats.cost) == (r2.stats.reason, r2.stats.expanded, r2.stats.cost)
    assert r1.solved and r1.plan == r2.plan


def test_successor_deletes_what_the_patterns_match():
    """The fast pattern test in successors deletes exactly the facts `matches` says."""
    from tamp.actions import ActionModel
    from tamp.actions.grounding import matches

    st = initial_state(load_scene("factory", 1))
    model = ActionModel(st)
    n_patterned = 0
    for facts in _walk(model, st.facts, 60, seed=4):
        for op in model.applicable(facts):
            if not op.del_patterns:
                continue
            n_patterned += 1
            gone = {f for f in facts if any(matches(p, f) for p in op.del_patterns)}
            assert model.successor(facts, op) == (facts - op.delete - gone) | op.add
    assert n_patterned > 100


def test_remembered_relaxed_plans_equal_fresh_ones_after_disabling():
    """The relaxed-plan memo drops exactly the plans a disabled operator could change."""
    import random

    from planners.heuristics import compile_goal
    from planners.task_search import relaxed_task
    from tamp.actions import ActionModel

    st = initial_state(load_scene("home", 1))
    model = ActionModel(st)
    task = relaxed_task(model).with_goal(compile_goal(goal(st, "cubes_in_box"), model.reachable, model.cat))
    states = _walk(model, st.facts, 40, seed=5)
    rng = random.Random(6)
    for rnd in range(3):
        plans = [task.relaxed_plan(f) for f in states]
        in_plans = sorted({k for _, _, ch in plans for k in ch})
        assert len(in_plans) >= 3 or rnd > 0
        if not in_plans:
            break
        for k in rng.sample(in_plans, 1) + rng.sample(range(len(task.ops)), 20):
            task.disable(k)
        hits = task.memo_stats["hits"]
        for f in states:
            assert task.relaxed_plan(f) == task._relaxed_plan(f)
        assert task.memo_stats["hits"] > hits          # some plans survived the disabling


def test_fast_sweep_and_memo_only_where_sums_are_exact():
    """Costs that are not multiples of 1/1024 could round differently in another summation
    order: no fast sweep (nor memo) for them."""
    from planners.heuristics import RelaxedTask, _Sweep
    from tamp.actions import ActionModel

    st = initial_state(load_scene("home", 1))
    task = RelaxedTask(ActionModel(st).operators)
    assert _Sweep.of(task) is not None
    task.cost[0] = 0.1
    assert _Sweep.of(task) is None


def test_a_move_an_open_door_seals_off_is_blocked_on_that_door_away_from_it():
    """The drive back to the fridge, sealed off by its open door (home/4), is blocked whichever other
    doors are open, and not once the fridge is shut or from beside it (the milk set down by it)."""
    from planners.blocking import Blocker
    from tamp.actions import ActionModel

    st = initial_state(load_scene("home", 4))
    base = ActionModel(st)
    move = next(o for o in base.operators if o.name == "move_to" and o.args == ("fridge", "floor"))
    # the milk fetched from the cupboard's top, the fridge opened before
    away = frozenset(f for f in st.facts if f[0] != "robot_at" and f[:2] != ("on", "milk")) \
        | {("robot_at", "cupboard"), ("holding", "milk"), ("open", "fridge")}
    blocker = Blocker()
    where = blocker.block(move, away, Blocked(Kind.NO_PATH, obj="fridge", doors=("fridge",)))
    assert "fridge" in where
    view = blocker.view(base)

    def blocked(facts):
        assert move in base.applicable(facts)
        return move not in view.applicable(facts)

    assert blocked(away)
    assert blocked(away | {("open", "cupboard")})          # the cupboard's door does not matter
    assert not blocked(away - {("open", "fridge")})          # shut, the way in is free
    beside = away - {("robot_at", "cupboard")} | {("robot_at", "milk")}
    assert not blocked(beside)                                # picked up again where it was set down
    assert not blocked(away - {("holding", "milk")})          # another width to drive with
    # sealed off though the facts say beside the door (it stepped out of the swing to the far
    # side): that state is blocked too, or the search proposes the same plan again
    blocker.block(move, beside, Blocked(Kind.NO_PATH, obj="fridge", doors=("fridge",)))
    view = blocker.view(base)
    assert blocked(beside) and not blocked(beside | {("open", "cupboard")})


def test_a_pull_whose_path_a_book_blocks_is_blocked_until_the_book_is_gone():
    """home/9: the paper's pull off the big table fails as path_blocked (the book and the tape in
    its way): blocked wherever the same things rest on the table, applicable once one is gone."""
    from planners.blocking import Blocker
    from tamp.actions import ActionModel

    st = initial_state(load_scene("home", 9))
    base = ActionModel(st)
    pull = next(o for o in base.operators if o.name == "pull_with"
                and o.args == ("paper", "table_big", "floor", "stick", "floor"))
    at = frozenset(f for f in st.facts if f[0] != "robot_at") | {("robot_at", "table_big"), ("holding", "stick")}
    blocker = Blocker()
    where = blocker.block(pull, at, Blocked(Kind.PATH_BLOCKED, obj="paper", support="table_big",
                                            others=("book", "tape")))
    assert "support" in where and not blocker.banned
    view = blocker.view(base)
    assert pull in base.applicable(at) and pull not in view.applicable(at)
    assert pull not in view.applicable(at | {("open", "fridge")})       # a door elsewhere: the same
    book_gone = at - {("on", "book", "table_big")} | {("on", "book", "floor")}
    assert pull in view.applicable(book_gone)


def test_a_climb_that_fails_holding_the_vacuum_twice_bans_what_needs_it_held_up_there():
    """home/8: the stool cannot be climbed with the vacuum held (no side to climb from). Blocked in
    its context at first; after a second context, every action that needs the vacuum held on the
    stool's top is banned, so that the relaxed plan stops counting on the vacuum (the sponge is the
    plan); the sponge's clean from the top stays."""
    from planners.blocking import Blocker, held_on_top
    from tamp.actions import ActionModel

    st = initial_state(load_scene("home", 8))
    base = ActionModel(st, lazy_geometry=True)     # as the combined search grounds it
    climb = next(o for o in base.operators if o.name == "climb_up" and o.args == ("stool", "cupboard", "floor"))
    held = frozenset(f for f in st.facts if f[0] != "robot_at" and f[:2] != ("on", "vacuum")) \
        | {("robot_at", "cupboard"), ("holding", "vacuum"), ("near", "stool", "cupboard")}
    uses = held_on_top(base.operators, "stool", "vacuum", base.geo_known)
    assert uses and all(("holding", "vacuum") in o.pre and ("robot_on", "stool") in o.pre for o in uses)
    assert any(o.name == "clean" and "vacuum" in o.args for o in uses)
    blocker = Blocker()
    why = Blocked(Kind.CANNOT_STAND, level="stool")
    first = blocker.block(climb, held, why, operators=base.operators, confirmed=base.geo_known)
    assert "everywhere" not in first and not blocker.banned
    second = blocker.block(climb, held | {("open", "fridge")}, why, operators=base.operators,
                           confirmed=base.geo_known)
    assert "vacuum" in second and {(o.name, o.args) for o in uses} == blocker.banned
    assert not any("sponge" in args for _, args in blocker.banned)
    # a pick of the vacuum up there (set on the cupboard first) whose IK was never asked does not
    # count; one known to hold would: then the vacuum need not be carried up, and nothing is banned
    picks = [o for o in base.operators if ("robot_on", "stool") in o.pre and ("holding", "vacuum") in o.add]
    assert picks and not any(base.geo_known(o) for o in picks)
    assert held_on_top(base.operators, "stool", "vacuum", confirmed=lambda o: o in picks) == ()


def test_no_climbable_is_dropped_by_furniture_another_stands_by_until_it_is_set_aside():
    """factory/4: the stool climbed for the green crate stands in front of the long shelf; the
    ladder fetched for the peach crate is dropped there only after clear_swing has moved the stool.
    Other things are dropped there as before (home/5 sets the stick down by the cupboard)."""
    from tamp.actions import ActionModel

    st = initial_state(load_scene("factory", 4))
    base = ActionModel(st)
    drop = next(o for o in base.operators if o.name == "drop_climbable" and o.args == ("ladder", "long_shelf", "floor"))
    clear = next(o for o in base.operators if o.name == "clear_swing" and o.args == ("stool", "long_shelf", "floor"))
    facts = frozenset(f for f in st.facts if f[0] != "robot_at" and f[:2] not in (("on", "ladder"), ("on", "stool"))) \
        | {("robot_at", "long_shelf"), ("on", "stool", "floor"), ("near", "stool", "long_shelf"),
           ("near", "long_shelf", "stool")}
    stood = facts | {("stands_by", "stool", "long_shelf")}
    assert drop in base.applicable(facts | {("holding", "ladder")})
    assert drop not in base.applicable(stood | {("holding", "ladder")})
    assert clear in base.applicable(stood)
    after = base.successor(stood, clear)
    assert ("stands_by", "stool", "long_shelf") not in after
    assert drop in base.applicable(after | {("holding", "ladder")})
    # a climbable is dropped by drop_climbable only, anything else by drop
    assert not any(o.name == "drop" and o.args[0] in ("ladder", "stool") for o in base.operators)
    stick = next(o for o in base.operators if o.name == "drop" and o.args == ("stick", "long_shelf", "floor"))
    assert stick in base.applicable(stood | {("holding", "stick")})
