"""`tamp plan` (goal text in, a validated executable plan out) and `tamp replay` (a plan file read back).

`tamp plan --symbolic` runs the symbolic search only (tamp/cli/symbolic.py); without it the
combined search (planners/tamp_search.py) plans every motion and validates the plan.
The plan file (--json) is documented in docs/plan_schema.md.
"""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import typer

from tamp.cli import symbolic as _symbolic
from tamp.cli.app import NO_PLAN, app, fail
from tamp.errors import TampError

# One `tamp plan`: this module's. The symbolic variant stays reachable as `--symbolic`.
app.registered_commands[:] = [c for c in app.registered_commands if c.callback is not _symbolic.plan]

FPS = 10.0
# (an unexpected exception ends in one `internal error` line, exit 3: tamp/cli/app.py, for every command)


def _quiet_drake() -> None:
    """Drake's INFO lines (context allocation, Meshcat's port) are noise on a command's output."""
    import pydrake.common  # noqa: F401  (its logger level hook keeps Drake's C++ log in step)

    logging.getLogger("drake").setLevel(logging.WARNING)


def _load(domain: str | None, scene: int | None, scene_file: Path | None, goal: str | None):
    """(scene, initial state, goal) from the options; every mistake a TampError naming the input."""
    from tamp.cli.scene_args import resolve_goal, resolve_scene
    from tamp.scenes import initial_state

    if goal is None or not goal.strip():
        resolve_goal(goal, None)  # raises the hint before any slow loading
    sc = resolve_scene(domain, scene, scene_file)
    state = initial_state(sc)
    return sc, state, resolve_goal(goal, state)


def _check_out(path: Path | None, option: str, example: str) -> None:
    if path is None:
        return
    if path.is_dir():
        raise TampError(f"{option} {path} is a folder; give a file name such as {path / example}")
    if path.parent != Path("") and path.parent.exists() and not path.parent.is_dir():
        raise TampError(f"{option} {path}: {path.parent} is not a folder")


def _motion(rs) -> tuple[str, str, str]:
    """(segments, path length, planners) of a refined step, for the table."""
    import numpy as np

    base = arm = 0.0
    for s in rs.segments:
        w = s.path.waypoints
        if len(w) > 1:
            d = np.diff(w, axis=0)
            base += float(np.linalg.norm(d[:, :2], axis=1).sum())
            arm += float(np.linalg.norm(d[:, 3:], axis=1).sum())
    methods = sorted({s.method for s in rs.segments if s.method})
    length = ", ".join(p for p in (f"base {base:.2f} m" if base > 1e-6 else "",
                                   f"arm {arm:.2f} rad" if arm > 1e-6 else "") if p) or "-"
    return str(len(rs.segments)), length, ", ".join(methods) or "-"


def print_refined(out, refined, title: str) -> None:
    """The plan as a table (step, action, objects, duration, motion summary) and its execution time."""
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=escape(title))
    for col in ("step", "action", "objects", "duration (s)", "segments", "path length", "planner"):
        t.add_column(col, justify="right" if col in ("step", "duration (s)", "segments") else "left")
    for i, rs in enumerate(refined.steps, 1):
        segs, length, methods = _motion(rs)
        t.add_row(str(i), rs.step.verb or rs.step.action, ", ".join(rs.step.args), f"{rs.duration:.2f}",
                  segs, length, escape(methods))
    out.print(t)
    out.print(f"execution time {refined.duration:.2f} s over {len(refined.steps)} actions")


def print_requires(out, goal, state, plan) -> None:
    """'requires: tape (glue kept out); used by step 3' under a plan for a goal naming its instrument."""
    from rich.markup import escape

    from planners.tool_use import step_uses
    from tamp.cli.render import requires_line

    used = [str(i) for i, s in enumerate(plan.steps, 1) if set(goal.requires) & set(step_uses(s.action, s.args))]
    out.print(escape(requires_line(goal, state)) + f"; used by step{'s' if len(used) > 1 else ''} {', '.join(used)}")


def print_stats(out, s) -> None:
    """The combined search's statistics and time split."""
    out.print(f"search ({s.method}, {s.mode}): {s.nodes_expanded} nodes expanded, {s.nodes_generated} generated, "
              f"{s.searches} search(es), {s.replans} replan(s), {s.operators} grounded actions")
    out.print(f"refinement: {s.refinements_tried} tried, {s.refinements_failed} failed "
              f"({s.validations_failed} by validation), {s.motions} motions planned, "
              f"{s.step_cache_hits} steps from the cache" + (", final paths simplified" if s.simplified else ""))
    out.print(f"time {s.total_s:.2f} s: grounding {s.ground_s:.2f}, search {s.search_s:.2f}, IK {s.ik_s:.2f}, "
              f"motion planning {s.motion_s:.2f}, other refinement {s.refine_other_s:.2f}, "
              f"simplification {s.simplify_s:.2f}, validation "
              f"{s.validation_s:.2f} (of which in refinements that failed: {s.refine_failed_s:.2f}); "
              f"{s.geometric_questions} geometric facts asked")
    for f in s.failures[-5:]:
        out.print(f"  backtracked: {f}")


def _check_guide(guide: str | None, checkpoint: Path | None) -> None:
    """An unknown --guide, or --checkpoint beside another guide, before anything slow is loaded."""
    from learning.guide import GUIDES

    if guide is not None and guide not in GUIDES:
        from tamp.errors import suggest

        raise TampError(f"unknown --guide '{guide}'" + suggest(guide, list(GUIDES)) + f"; valid: {', '.join(GUIDES)}")
    if checkpoint is not None and guide not in (None, "toolnet"):
        raise TampError(f"--checkpoint is ToolNet's; it does not go with --guide {guide}")


def print_guide(out, name: str, chosen: bool, scorer, guided) -> None:
    """Which guide ran (and why, when it was the default), the attempt that found the plan, the likelihoods."""
    from rich.markup import escape

    why = " (the default: a ToolNet checkpoint exists for this domain)" if chosen and name == "toolnet" else \
        " (the default: no ToolNet checkpoint for this domain; `tamp train` makes one)" if chosen else ""
    if guided is None:
        out.print(f"guide: none{why}: one search over every object")
        return
    label = scorer.describe() if hasattr(scorer, "describe") else name
    top = ", ".join(f"{t} {p:.2f}" for t, p in guided.likelihoods[:4])
    out.print(escape(f"guide: {label}{why}; likelihoods {top}"))
    tries = "; ".join(f"{i}. {'full problem' if a.full else ', '.join(a.allowed) or 'no tool'}: "
                      f"{'skipped' if a.skipped else 'plan' if a.solved else 'failed'} ({a.wall_s:.2f} s)"
                      for i, a in enumerate(guided.attempts, 1))
    out.print(escape(f"{guided.summary()}; attempts: {tries}"))
    last = getattr(scorer, "last", None)
    for key, src in (getattr(last, "sources", None) or {}).items():
        out.print(escape(f"  new {key.split(':', 1)[0]} '{key.split(':', 1)[1]}': embedded now ({src})"))


def _validity(value: float, option: str) -> None:
    if not (value > 0) or not math.isfinite(value):
        raise TampError(f"{option} must be a positive number of seconds, got {value}")


def _names(text: str | None, option: str, state) -> tuple[str, ...]:
    """Object names separated by commas, each present in the scene."""
    from tamp.errors import suggest

    names = tuple(dict.fromkeys(n.strip() for n in (text or "").split(",") if n.strip()))
    for n in names:
        if n not in state.objects:
            raise TampError(f"{option} {n}: no such object in this scene" + suggest(n, list(state.objects))
                            + f"; objects: {', '.join(sorted(state.objects))}")
    return names


@app.command()
def plan(
    domain: str = typer.Option(None, "--domain", "-d", help="home or factory"),
    scene: int = typer.Option(None, "--scene", "-s", help="scene number (see `tamp scenes`)"),
    goal: str = typer.Option(None, "--goal", "-g", help="goal text, a goal id, or constraints"),
    scene_file: Path = typer.Option(None, "--scene-file", help="a scene YAML file instead of --scene"),
    seed: int = typer.Option(0, "--seed", help="seed of every random choice (same seed, same plan)"),
    time_limit: float = typer.Option(60.0, "--time-limit", "-t",
                                     help="most seconds from loading the scene to the validated plan"),
    json_out: Path = typer.Option(None, "--json", help="write the plan (steps, trajectories, stats) here"),
    html_out: Path = typer.Option(None, "--html", help="write an animated 3-D replay (Meshcat HTML) here"),
    search_method: str = typer.Option("wastar", "--search", help="wastar | gbfs | ucs"),
    fast_facts: bool = typer.Option(False, "--fast-facts",
                                    help="FAST MODE: ground with the metric stand-in instead of Drake IK "
                                         "(motions are still planned and validated in Drake)"),
    symbolic: bool = typer.Option(False, "--symbolic", help="symbolic task search only (no motion planning)"),
    heuristic: str = typer.Option("hff", "--heuristic", help="hff | hadd (with --symbolic)"),
    weight: float = typer.Option(3.0, "--weight", help="w in g + w*h (with --symbolic)"),
    node_budget: int = typer.Option(200_000, "--node-budget", help="most node expansions per search"),
    anytime: bool = typer.Option(False, "--anytime",
                                 help="after the first validated plan, search on for faster ones until --time-limit"),
    travel_costs: bool = typer.Option(False, "--travel-costs",
                                      help="the search costs a move by the base's travel distance, not a flat 8 s"),
    use: str = typer.Option(None, "--use", help="tools the plan must use, e.g. stool or stool,tray"),
    without: str = typer.Option(None, "--without",
                                help="objects the plan may not act on (they stay in the world as obstacles)"),
    guide: str = typer.Option(None, "--guide",
                              help="tool guidance: toolnet | none | relaxed | random | oracle (default: none, "
                                   "until the guided benchmark has been run)"),
    checkpoint: Path = typer.Option(None, "--checkpoint", "-c",
                                    help="the ToolNet checkpoint for --guide toolnet (default learning/checkpoints/<domain>.pt)"),
    data: Path = typer.Option(Path("data/plans"), "--data", help="the collected tool table for --guide oracle"),
) -> None:
    """Plan a goal: symbolic search, every motion planned by OMPL in Drake, the plan validated."""
    _validity(time_limit, "--time-limit")
    _check_guide(guide, checkpoint)
    if symbolic:
        if scene_file is not None or html_out is not None:
            raise TampError("--symbolic plans symbolically only: drop --scene-file and --html")
        if guide not in (None, "none") or checkpoint is not None:
            raise TampError("--guide and --checkpoint steer the combined planner; --symbolic searches over every "
                            "object: drop them or --symbolic")
        _symbolic.plan(domain=domain, scene=scene, goal=goal, symbolic=True, search_method=search_method,
                       heuristic=heuristic, weight=weight, node_budget=node_budget, time_budget=time_limit,
                       json_out=json_out, drake_facts=not fast_facts)
        return
    from planners.tamp_search import SEARCH_METHODS

    if search_method not in SEARCH_METHODS:
        raise TampError(f"unknown --search '{search_method}'; valid: {', '.join(SEARCH_METHODS)}")
    if node_budget < 1:
        raise TampError(f"--node-budget must be at least 1, got {node_budget}")
    _check_out(json_out, "--json", "plan.json")
    _check_out(html_out, "--html", "plan.html")
    started = time.perf_counter()     # --time-limit covers loading the scene and Drake too
    sc, state, g = _load(domain, scene, scene_file, goal)
    _quiet_drake()
    from planners.tamp_search import plan_tamp, save_plan_file
    from tamp.cli.console import console

    require, exclude = _names(use, "--use", state), _names(without, "--without", state)
    both = sorted(set(require) & set(exclude))
    if both:
        raise TampError(f"{', '.join(both)}: in both --use and --without")
    from learning.guide import default_guide, make_scorer

    name = guide or ("toolnet" if checkpoint is not None else default_guide(sc.domain))
    scorer = make_scorer(name, sc.domain, seed=seed, checkpoint=checkpoint, data=data)
    kw = dict(seed=seed, time_limit=time_limit, method=search_method, fast_facts=fast_facts, node_budget=node_budget,
              started=started, anytime=anytime, travel_costs=travel_costs, require=require, exclude=exclude)
    if scorer is None:
        res = plan_tamp(sc, g, **kw)
        res.stats.guide = "none"
        guided = None
    else:
        from planners.guidance import plan_guided

        guided = plan_guided(sc, g, scorer, **kw)
        res = guided.result
    out = console()
    mode = " [fast mode: stand-in facts]" if fast_facts else ""
    if not res.solved:
        print_stats(out, res.stats)
        print_guide(out, name, guide is None and checkpoint is None, scorer, guided)
        fail(f"no plan for '{g.text}' in {sc.name}{mode}: {res.reason}", NO_PLAN)
    title = f"{sc.name}: {g.text}{mode}"
    print_refined(out, res.refined, title)
    if g.requires:
        print_requires(out, g, state, res.refined.plan)
    print_stats(out, res.stats)
    print_guide(out, name, guide is None and checkpoint is None, scorer, guided)
    out.print("validated on the real geometry: every motion collision free at 1 cm steps, goal holds")
    if json_out is not None:
        p = save_plan_file(res, json_out)
        out.print(f"wrote {p}")
    if html_out is not None:
        p = write_replay_html(sc, res.refined, html_out)
        out.print(f"wrote {p} ({p.stat().st_size / 1e6:.1f} MB, {FPS:g} fps)")


@app.command()
def replay(
    plan_file: Path = typer.Argument(..., help="a plan file written by `tamp plan --json`"),
    html_out: Path = typer.Option(None, "--html", help="write an animated 3-D replay (Meshcat HTML) here"),
    scene_file: Path = typer.Option(None, "--scene-file", help="the scene file, when it is not the shipped one"),
    check: bool = typer.Option(False, "--check", help="re-validate every motion on the real geometry"),
) -> None:
    """Read a plan file back (checked on load), print it and optionally write its animated replay."""
    from planners.tamp_search import load_plan_file
    from tamp.cli.console import console

    _check_out(html_out, "--html", "replay.html")
    pf = load_plan_file(plan_file, scene_file)
    out = console()
    print_refined(out, pf.refined, f"{pf.scene.name}: {pf.goal_text} (seed {pf.seed})")
    if check:
        _quiet_drake()
        from planners.validate import validate_plan

        # the goal as the file writes its constraints (load_plan_file checked them against its key)
        rep = validate_plan(pf.scene, pf.refined, pf.goal)
        if not rep.ok:
            fail(f"{plan_file} does not validate: " + "; ".join(rep.failures[:3]), NO_PLAN)
        out.print(f"validated: {rep.checked_segments} segments, {rep.checked_edges} edges, {rep.seconds:.1f} s")
    if html_out is not None:
        _quiet_drake()
        p = write_replay_html(pf.scene, pf.refined, html_out)
        out.print(f"wrote {p} ({p.stat().st_size / 1e6:.1f} MB, {FPS:g} fps)")


# ------------------------------------------------------------------------------- replay frames


def replay_frames(scene, refined, fps: float = FPS) -> list:
    """Frames sampled from the trajectories at `fps`: held objects ride the gripper, placed ones stay put,
    doors and the lift take each step's state."""
    import numpy as np
    from pydrake.math import RigidTransform

    from drake_scenes.viz import Frame
    from drake_scenes.world import build_world, parked_poses
    from planners.geo_state import as_matrix, opening_of
    from planners.surface import seg_stance
    from planners.validate import rest_transform

    world = build_world(scene)
    ctx = world.new_context()
    # (printable absent objects too: parked, out of view, until a print step makes them)
    movable = [n for n in list(scene.poses) + list(parked_poses(scene)) if n in world.bodies and world.is_movable(n)]
    park = {n: RigidTransform([-50.0 - 3.0 * k, -50.0, -50.0]) for k, n in enumerate(movable)}
    dt = 1.0 / fps
    frames = []

    def resting(geo, held) -> dict:
        objs = {}
        for n in movable:
            if n in held:
                continue
            objs[n] = rest_transform(geo, n) if n in geo.poses else park[n]
        return objs

    def joints(geo) -> dict:
        return {(n, k): bool(v) for (n, k), v in geo.joints.items()}

    first = refined.initial
    frames.append(Frame(first.q9, first.level_z, resting(first, ()), joints(first)))
    before = refined.initial
    for rs in refined.steps:
        changes_joints = dict(before.joints) != dict(rs.after.joints)
        for seg in rs.segments:
            w = seg.path.waypoints
            times = np.asarray(seg.times if len(seg.times) == len(w) else np.linspace(0, seg.duration, len(w)))
            n = max(1, int(round(seg.duration * fps)))
            geo = before if seg.grasp == before.grasp else rs.after
            held = seg.grasp.names if seg.grasp else ()
            rest = resting(geo, held)
            st = joints(rs.after if changes_joints and seg.kind in ("hold", "lift", "climb") else geo)
            z0 = before.level_z if seg.kind in ("climb", "lift") else seg.level_z
            for k in range(1, n + 1):
                t = min(seg.duration, k * dt) if n > 1 else seg.duration
                q = np.array([np.interp(t, times, w[:, j]) for j in range(9)]) if len(w) > 1 else w[0]
                frac = t / seg.duration if seg.duration > 0 else 1.0
                z, pitch = z0 + frac * (seg.level_z - z0), 0.0
                if seg.surface:     # the base rests on the ramp's surface: its stance at q
                    st_q = seg_stance(scene, geo, seg, q)
                    z, pitch = st_q.z, st_q.pitch
                objs = dict(rest)
                if seg.grasp is not None:
                    world.set_robot(q, z, ctx, pitch=pitch)
                    X_WO = world.gripper_pose(ctx) @ RigidTransform(as_matrix(seg.grasp.X_GO))
                    objs[seg.grasp.name] = X_WO
                    for r, m in seg.grasp.riders:
                        objs[r] = X_WO @ RigidTransform(as_matrix(m))
                frames.append(Frame(tuple(q), z, objs, st, pitch, opening_of(seg.grasp)))
        before = rs.after
    return frames


def write_replay_html(scene, refined, out: Path, fps: float = FPS) -> Path:
    """Write the animated replay of `refined` as one self-contained HTML page."""
    from drake_scenes.viz import write_html

    return write_html(scene, out, replay_frames(scene, refined, fps), fps)
