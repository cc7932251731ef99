"""Symbolic search speed: the old and new heuristic sweeps, and the replan view, as ratios in one run.

For each (domain, scene, goal) given, the same search (weighted A*, h_FF, goal agenda) runs
over a lazily grounded scene (Drake facts, asked lazily; IK answers come from the disk cache
after a first run) twice: with the full Bellman-Ford sweep (`RelaxedTask.fast = False`, the
old code path) and with the fast sweep. It prints, per path, the search time, expansions,
evaluations and milliseconds per h evaluation, the ratios, and whether both found the same
plan. A second line times what a replan costs after one grounding is banned everywhere:
rebuilding the relaxed task (old) against taking the operator out of the existing one (new).

    PYTHONPATH=$PWD python bench/search_speed.py factory/1/crates_on_platform home/1/cubes_in_box
    PYTHONPATH=$PWD python bench/search_speed.py --fast-facts --time-budget 10 factory/1/stick_paper

With --agenda, the goal agenda's strategies are compared instead (old: each stage gets half of
the time left, stages weighted A*; new: `DEFAULT_AGENDA`), same process, caches warmed by a
short run of every strategy first: first-proposal time (search only), solved count, plan cost.

    PYTHONPATH=$PWD python bench/search_speed.py --agenda --time-budget 30 factory/1/crates_on_platform
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

from planners.heuristics import RelaxedTask, compile_goal
from planners.task_search import (
    DEFAULT_AGENDA,
    OLD_AGENDA,
    Agenda,
    relaxed_task,
    search,
)
from tamp.actions import ActionModel
from tamp.cli.scene_args import resolve_goal
from tamp.scenes import initial_state, load_scene


@dataclass
class Run:
    """One search: what it did and how long the heuristic took."""

    time_s: float
    expanded: int
    evaluated: int
    h_calls: int
    h_s: float
    reason: str
    plan: tuple | None
    cost: float

    @property
    def ms_per_eval(self) -> float:
        return 1000.0 * self.h_s / self.h_calls if self.h_calls else 0.0


def _timed_relaxed_plan(counter: list[float]):
    inner = RelaxedTask.relaxed_plan

    def wrapped(self, facts):
        t = time.perf_counter()
        try:
            return inner(self, facts)
        finally:
            counter[0] += time.perf_counter() - t
            counter[1] += 1
    return inner, wrapped


def _model(scene, state, oracle):
    return ActionModel(state, oracle, lazy_geometry=True) if oracle is not None else ActionModel(state)


def run_once(scene, state, goal, oracle, fast: bool, time_budget: float) -> Run:
    model = _model(scene, state, oracle)
    counter = [0.0, 0]
    inner, wrapped = _timed_relaxed_plan(counter)
    RelaxedTask.fast, RelaxedTask.memo, RelaxedTask.relaxed_plan = fast, fast, wrapped
    try:
        t = time.perf_counter()
        r = search(state, goal, "wastar", model=model, time_budget=time_budget)
        dt = time.perf_counter() - t
    finally:
        RelaxedTask.fast, RelaxedTask.memo, RelaxedTask.relaxed_plan = True, True, inner
    plan = tuple((s.action, s.args) for s in r.plan.steps) if r.plan is not None else None
    return Run(dt, r.stats.expanded, r.stats.evaluated, int(counter[1]), counter[0], r.stats.reason, plan,
               r.plan.cost if r.plan is not None else float("nan"))


def replan_view(scene, state, goal, oracle, repeats: int = 3) -> tuple[float, float]:
    """(ms to rebuild the relaxed task after a ban, ms to exclude it from the existing task)."""
    from planners.blocking import BlockedModel, Blocker

    base = _model(scene, state, oracle)
    parts = compile_goal(goal, base.reachable, base.cat)
    rebuild = reuse = 0.0
    blocker = Blocker()
    task = relaxed_task(blocker.view(base)).with_goal(parts)
    victims = [task.ops[k] for k in sorted(task.relaxed_plan(state.facts)[2])][:repeats]
    for op in victims:
        blocker.banned.add((op.name, op.args))
        t = time.perf_counter()
        relaxed_task(BlockedModel(base, frozenset(blocker.banned)))
        rebuild += time.perf_counter() - t
        t = time.perf_counter()
        relaxed_task(blocker.view(base))
        reuse += time.perf_counter() - t
    n = max(len(victims), 1)
    return 1000 * rebuild / n, 1000 * reuse / n


def replans(scene, state, goal, oracle, fast: bool, n: int, time_budget: float) -> tuple[float, list, list]:
    """A refinement-failure loop as plan_tamp runs it: search, ban the plan's last step everywhere,
    search again from the root (n searches). Old path: full sweep, no memo, the relaxed task
    rebuilt after each ban; new: fast sweep, memo, the ban excluded in the existing task.
    Returns (seconds, per search (reason, expansions), the plans' step lists)."""
    from planners.blocking import BlockedModel, Blocker

    base = _model(scene, state, oracle)
    blocker = Blocker()
    plans, runs, total = [], [], 0.0
    RelaxedTask.fast = RelaxedTask.memo = fast
    try:
        for _ in range(n):
            t = time.perf_counter()
            model = blocker.view(base) if fast else BlockedModel(base, frozenset(blocker.banned))
            r = search(state, goal, "wastar", model=model, time_budget=time_budget)
            total += time.perf_counter() - t
            runs.append((r.stats.reason, r.stats.expanded))
            if r.plan is None:
                plans.append(None)
                break
            plans.append(tuple((s.action, s.args) for s in r.plan.steps))
            blocker.banned.add((r.operators[-1].name, r.operators[-1].args))
    finally:
        RelaxedTask.fast = RelaxedTask.memo = True
    return total, runs, plans


STRATEGIES: dict[str, Agenda | bool] = {
    "old": OLD_AGENDA,
    "new": DEFAULT_AGENDA,
    "even": Agenda(share="even"),
    "gbfs-half": Agenda(share="half", stage_method="gbfs"),
    "gbfs-overlap": Agenda(stage_method="gbfs", order="overlap"),
    "gbfs-soft": Agenda(stage_method="gbfs", soft=True),
    "gbfs-cap": Agenda(stage_method="gbfs", cap=5.0),
    "gbfs-nofb": Agenda(stage_method="gbfs", fallback=False, stage_nodes=None),
    "gbfs-fb-time": Agenda(stage_method="gbfs", stage_nodes=None),
    "none": False,
}


def agenda_once(state, goal, oracle, agenda, time_budget: float) -> tuple[float, object]:
    """(seconds, SearchResult) of one search from the root with the given agenda."""
    model = ActionModel(state, oracle, lazy_geometry=True) if oracle is not None else ActionModel(state)
    t = time.perf_counter()
    r = search(state, goal, "wastar", model=model, time_budget=time_budget, agenda=agenda)
    return time.perf_counter() - t, r


def compare_agendas(problems: list[str], names: list[str], time_budget: float, fast_facts: bool,
                    warm_budget: float) -> None:
    """The agenda table: per problem and strategy, result, time, expansions, cost; then totals."""
    from drake_scenes.reach import DrakeOracle

    print(f"{'problem':34} {'strategy':12} {'time s':>7} {'exp':>6} {'cost':>7}  result / stages")
    tot = {n: [0, 0.0, 0.0] for n in names}     # solved, seconds, cost over the problems all solve
    rows = []
    for spec in problems:
        dom, sc, key = spec.split("/", 2)
        scene = load_scene(dom, int(sc))
        state = initial_state(scene)
        goal = resolve_goal(key, state)
        oracle = None if fast_facts else DrakeOracle(scene)
        if oracle is not None:     # each strategy asks its own geometric questions: ask them all first
            for n in names:
                agenda_once(state, goal, oracle, STRATEGIES[n], warm_budget)
        res = {}
        for n in names:
            dt, r = agenda_once(state, goal, oracle, STRATEGIES[n], time_budget)
            res[n] = (dt, r)
            cost = f"{r.plan.cost:7g}" if r.plan is not None else "      -"
            why = r.stats.reason if r.stats.reason != "solved" else f"solved, {len(r.plan)} steps"
            print(f"{spec:34} {n:12} {dt:7.2f} {r.stats.expanded:6d} {cost}  {why}; "
                  + " | ".join(r.stats.stages), flush=True)
            tot[n][0] += r.solved
            tot[n][1] += dt
        if all(res[n][1].solved for n in names):
            for n in names:
                tot[n][2] += res[n][1].plan.cost
        rows.append(res)
    both = sum(all(res[n][1].solved for n in names) for res in rows)
    print(f"summary over {len(problems)} problems ({time_budget:g} s each; cost summed over the {both} all solve):")
    for n in names:
        s, t, c = tot[n]
        print(f"  {n:12} solved {s:2d}/{len(problems)}  time {t:8.2f} s  cost {c:g}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("problems", nargs="+", help="domain/scene/goal, e.g. factory/1/crates_on_platform")
    ap.add_argument("--time-budget", type=float, default=30.0, help="seconds per search")
    ap.add_argument("--replans", type=int, default=3, help="searches in the ban-and-replan loop (0: none)")
    ap.add_argument("--fast-facts", action="store_true", help="metric stand-in facts (eager) instead of Drake")
    ap.add_argument("--agenda", action="store_true", help="compare the goal agenda's strategies instead")
    ap.add_argument("--strategies", default="old,new", help=f"with --agenda: some of {','.join(STRATEGIES)}")
    ap.add_argument("--warm-budget", type=float, default=10.0, help="with --agenda: seconds of each warm-up run")
    a = ap.parse_args(argv)
    if a.agenda:
        compare_agendas(a.problems, a.strategies.split(","), a.time_budget, a.fast_facts, a.warm_budget)
        return
    print(f"{'problem':34} {'path':5} {'time s':>7} {'exp':>6} {'eval':>6} {'ms/eval':>8}  result")
    for spec in a.problems:
        dom, sc, key = spec.split("/", 2)
        scene = load_scene(dom, int(sc))
        state = initial_state(scene)
        goal = resolve_goal(key, state)
        oracle = None
        if not a.fast_facts:
            from drake_scenes.reach import DrakeOracle
            oracle = DrakeOracle(scene)
            run_once(scene, state, goal, oracle, True, min(a.time_budget, 5.0))   # warm the IK caches
        old = run_once(scene, state, goal, oracle, False, a.time_budget)
        new = run_once(scene, state, goal, oracle, True, a.time_budget)
        for name, r in (("old", old), ("new", new)):
            res = f"cost {r.cost:g}, {len(r.plan)} steps" if r.plan is not None else r.reason
            print(f"{spec:34} {name:5} {r.time_s:7.2f} {r.expanded:6d} {r.evaluated:6d} {r.ms_per_eval:8.2f}  {res}")
        same = ("same plan" if old.plan == new.plan else "different plans") if old.plan and new.plan else \
            "plans: " + ("both none" if old.plan is None and new.plan is None else "only one path found one")
        ratio_eval = old.ms_per_eval / new.ms_per_eval if new.ms_per_eval else float("nan")
        ratio_exp = (new.expanded / new.time_s) / (old.expanded / old.time_s) if old.expanded and new.time_s else 0
        print(f"{spec:34} ratio old/new: ms per eval {ratio_eval:.2f}x, expansions per second {ratio_exp:.2f}x, "
              f"{same}")
        if a.replans and new.plan is not None:
            if oracle is not None:     # the bans lead to new geometric questions: ask them before timing
                replans(scene, state, goal, oracle, True, a.replans, a.time_budget)
            (to, ro, po), (tn, rn, pn) = (replans(scene, state, goal, oracle, f, a.replans, a.time_budget)
                                          for f in (False, True))
            same = "same plans" if po == pn else "plans differ"
            print(f"{spec:34} {a.replans} searches, each after banning the last plan's last step: old {to:.2f} s, "
                  f"new {tn:.2f} s, {to / tn if tn else float('nan'):.2f}x, {same}")
            for name, runs in (("old", ro), ("new", rn)):
                print(f"{spec:34}   {name}: " + "; ".join(f"{why} ({e} exp)" for why, e in runs))
        rb, ru = replan_view(scene, state, goal, oracle)
        print(f"{spec:34} replan view after a ban: rebuild {rb:.1f} ms, exclude in place {ru:.1f} ms "
              f"({rb / ru if ru else float('nan'):.0f}x)")


if __name__ == "__main__":
    main()
