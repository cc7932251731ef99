"""`tamp pddl` (export a problem) and `tamp plan --symbolic` (task search, table of steps + statistics)."""

from __future__ import annotations

from pathlib import Path

import typer

from tamp.cli.app import NO_PLAN, app, fail
from tamp.errors import TampError


def _state_and_goal(domain: str | None, scene: int | None, goal: str | None):
    from tamp.cli.scene_args import GOAL_HINT, resolve_goal, resolve_scene
    from tamp.scenes import initial_state

    if goal is None:
        raise TampError(GOAL_HINT)
    state = initial_state(resolve_scene(domain, scene))
    return state, resolve_goal(goal, state)


DRAKE_FACTS_HELP = ("ask the geometric facts of Drake IK and collision checks (cached on disk) instead of "
                    "the metric stand-in")
FAST_FACTS_HELP = ("FAST MODE: geometric facts from the metric stand-in instead of Drake IK "
                   "(a PDDL export asks every fact of the scene: minutes with Drake on a cold cache)")


def _model(state, drake_facts: bool, lazy: bool = True, exclude: frozenset[str] = frozenset(),
           require: tuple[str, ...] = ()):
    """The action model, with Drake's geometric facts or the metric stand-in (fast mode); `lazy`:
    facts asked only when the search needs them (a PDDL export needs them all); `exclude`: objects
    no action may act on (they stay as obstacles)."""
    from tamp.actions import ActionModel, model_for

    if not drake_facts:
        return ActionModel(state, None, exclude=exclude, require=require) if exclude or require else model_for(state)
    from drake_scenes.reach import DrakeOracle
    from tamp.scenes import load_scene

    domain, number = state.scene.split("/")
    return ActionModel(state, DrakeOracle(load_scene(domain, int(number))), lazy_geometry=lazy, exclude=exclude,
                       require=require)


def _facts_label(drake_facts: bool) -> str:
    return "Drake IK and collision checks" if drake_facts else "metric stand-in (fast mode)"


@app.command()
def pddl(
    domain: str = typer.Option(None, "--domain", "-d", help="home or factory"),
    scene: int = typer.Option(None, "--scene", "-s", help="scene number"),
    goal: str = typer.Option(None, "--goal", "-g", help="goal text, a goal id, or constraints"),
    out: Path = typer.Option(Path("pddl_out"), "--out", "-o", help="folder for domain.pddl and problem.pddl"),
    grounded: bool = typer.Option(False, "--grounded", help="also write a grounded STRIPS pair (for pyperplan)"),
    fast_facts: bool = typer.Option(False, "--fast-facts", help=FAST_FACTS_HELP),
) -> None:
    """Write the PDDL domain and problem (same actions, grounded geometric facts) for a scene and goal."""
    from tamp.pddl import grounded_strips, write_pddl

    state, g = _state_and_goal(domain, scene, goal)
    model = _model(state, not fast_facts, lazy=False)
    d, p = write_pddl(model, g, out)
    typer.echo(f"wrote {d} and {p} ({len(model.operators)} grounded operators; {_facts_label(not fast_facts)})")
    if g.requires:
        typer.echo(f"note: the goal requires {', '.join(g.requires)}; PDDL states only its constraints, so a "
                   "classical planner may choose another tool")
    if grounded:
        gx = grounded_strips(model, g)
        (out / "grounded_domain.pddl").write_text(gx.domain)
        (out / "grounded_problem.pddl").write_text(gx.problem)
        typer.echo(f"wrote {out / 'grounded_domain.pddl'} and {out / 'grounded_problem.pddl'}")


@app.command()
def plan(
    domain: str = typer.Option(None, "--domain", "-d", help="home or factory"),
    scene: int = typer.Option(None, "--scene", "-s", help="scene number"),
    goal: str = typer.Option(None, "--goal", "-g", help="goal text, a goal id, or constraints"),
    symbolic: bool = typer.Option(False, "--symbolic", help="symbolic task search only (no motion planning)"),
    search_method: str = typer.Option("wastar", "--search", help="ucs | gbfs | wastar"),
    heuristic: str = typer.Option("hff", "--heuristic", help="hff | hadd"),
    weight: float = typer.Option(3.0, "--weight", help="w in g + w*h (wastar)"),
    node_budget: int = typer.Option(200_000, "--node-budget", help="most node expansions"),
    time_budget: float = typer.Option(30.0, "--time-budget", help="most seconds of search"),
    json_out: Path = typer.Option(None, "--json", help="also write the plan as JSON to this file"),
    drake_facts: bool = typer.Option(False, "--drake-facts", help=DRAKE_FACTS_HELP),
) -> None:
    """Plan for a goal; with --symbolic, print the symbolic plan (step, action, arguments, duration) and search stats."""
    if not symbolic:
        raise TampError("only symbolic planning is available in this command so far: add --symbolic")
    from planners.task_search import HEURISTICS, METHODS, search
    from rich.table import Table

    from tamp.cli.console import console

    if search_method not in METHODS:
        raise TampError(f"unknown --search '{search_method}'; valid: {', '.join(METHODS)}")
    if heuristic not in HEURISTICS:
        raise TampError(f"unknown --heuristic '{heuristic}'; valid: {', '.join(HEURISTICS)}")
    if node_budget < 1 or time_budget <= 0:
        raise TampError("--node-budget must be >= 1 and --time-budget > 0")
    from planners.tool_use import instrument_exclusions, instrument_shortfall

    state, g = _state_and_goal(domain, scene, goal)
    kept_out = instrument_exclusions(g, state.catalogue, state.objects)     # a goal naming its instrument
    res = search(state, g, search_method, heuristic=heuristic, weight=weight, node_budget=node_budget,
                 time_budget=time_budget, model=_model(state, drake_facts, exclude=kept_out, require=g.requires))
    out = console()
    s = res.stats
    why = s.reason if res.plan is None else None     # why there is no plan (None: planned)
    if res.plan is None or len(res.plan):            # (a goal that holds already needs no instrument)
        why = instrument_shortfall(g, res.plan, s.reason, kept_out, state) or why
    if why is None:
        t = Table(title=f"{state.scene}: {g.text}")
        for col in ("step", "action", "arguments", "duration (s)"):
            t.add_column(col)
        for i, st in enumerate(res.plan.steps, 1):
            t.add_row(str(i), st.verb or st.action, ", ".join(st.args), f"{st.duration:g}")
        out.print(t)
        out.print(f"plan: {len(res.plan)} steps, cost {res.plan.cost:g} s")
        if g.requires:
            from tamp.cli.render import requires_line

            out.print(requires_line(g, state))
        if json_out is not None:
            json_out.write_text(res.plan.to_json())
    out.print(f"search {s.method}: expanded {s.expanded}, generated {s.generated}, "
              f"successors/expansion {s.successors_per_expansion}, depth {s.depth}, "
              f"b* {s.branching_factor}, time {s.time_s:.3f} s, operators {s.operators}, reason: {s.reason}")
    out.print(f"geometric facts: {_facts_label(drake_facts)}")
    if why is not None:
        fail(f"no plan for '{g.text}' in {state.scene}: {why}", NO_PLAN)
