"""Rich tables for a scene's state and a goal, shared by `show`, `demo` and later `plan`."""

from __future__ import annotations

import math

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from tamp.goals import Goal
from tamp.scenes import Scene
from tamp.state import ABSENT, HOLDING, IN, NEAR, ON, ROBOT_AT, ROBOT_ON, State

# Unary facts with a readable word for when they hold and when they do not.
_STATE_WORDS = {"openable": ("open", "open", "closed"), "switchable": ("switched_on", "on", "off"),
                "cleanable": ("dirty", "dirty", "clean"), "liftable": ("up", "up", "down")}
_NOT_STATES = {HOLDING, ROBOT_AT, ROBOT_ON, ABSENT}


def _where(scene: Scene, name: str) -> str:
    if name not in scene.supports:
        return "fixed" if scene.catalogue[name].shape != "switch" else "on the wall"
    rel, sup, level = scene.supports[name]
    sup_obj = scene.catalogue[sup]
    where = f"{rel} {sup}"
    if sup_obj.levels and rel == IN and len(sup_obj.levels) > 1:
        where += f" (shelf {level})"
    elif sup_obj.shape == "shelf_unit" and level < len(sup_obj.levels):
        where += f" (shelf {level})"
    elif sup_obj.shape in ("cabinet", "shelf_unit") and rel == ON:
        where += " (top)"
    return where


def _states(state: State, name: str) -> str:
    cat = state.catalogue
    assert cat is not None
    words = []
    for prop, (pred, yes, no) in _STATE_WORDS.items():
        if cat[name].has(prop):
            words.append(yes if state.holds(pred, name) else no)
    known = {v[0] for v in _STATE_WORDS.values()}
    for f in sorted(state.facts):
        if len(f) == 2 and f[1] == name and f[0] not in known and f[0] not in _NOT_STATES:
            words.append(f[0])
    return ", ".join(words)


def _kind(scene: Scene, name: str) -> str:
    o = scene.catalogue[name]
    kind = "furniture" if o.fixed and not o.tool else "tool" if o.tool else "object"
    classes = scene.catalogue.class_of(name)
    return f"{kind} ({', '.join(classes)})" if classes else kind


def print_state(out: Console, scene: Scene, state: State) -> None:
    """The scene's objects (where, pose, states), relations, the robot and absent objects."""
    out.print(f"[bold]{scene.name}[/bold]: {escape(scene.description)}")
    t = Table(title="objects")
    for col in ("object", "kind", "where", "x", "y", "z", "yaw°", "state"):
        t.add_column(col, justify="right" if col in ("x", "y", "z", "yaw°") else "left")
    for name in scene.objects:
        o = scene.catalogue[name]
        if o.shape in ("floor", "wall"):
            continue
        p = scene.poses[name]
        t.add_row(name, _kind(scene, name), _where(scene, name), f"{p.x:.2f}", f"{p.y:.2f}", f"{p.z:.2f}",
                  f"{math.degrees(p.yaw):.0f}", _states(state, name))
    out.print(t)
    rel = Table(title="relations")
    rel.add_column("relation")
    rel.add_column("objects")
    near = sorted({tuple(sorted(f[1:])) for f in state.matching(NEAR)})
    if near:
        rel.add_row("near", "\n".join(f"{a} — {b}" for a, b in near))
    for f in sorted(state.facts):
        if len(f) == 3 and f[0] not in (ON, IN, NEAR):
            rel.add_row(f[0], ", ".join(f[1:]))
    if rel.row_count:
        out.print(rel)
    x, y, yaw = scene.robot_start
    held = state.held()
    out.print(f"robot: at {state.robot_at()} ({x:.2f}, {y:.2f}, yaw {math.degrees(yaw):.0f}°), "
              f"on {state.robot_on()}, holding {held or 'nothing'}")
    if scene.absent:
        printable = [n for n in scene.absent if scene.catalogue[n].has("printable")]
        line = f"absent: {', '.join(scene.absent)}"
        if printable:
            line += f" (printable: {', '.join(printable)})"
        out.print(line)


def print_goal(out: Console, goal: Goal, state: State) -> None:
    """A goal's constraints and whether each holds in `state`."""
    out.print(f"[bold]goal[/bold]: {escape(goal.text)}" + (f"  (canonical: {goal.key})" if goal.key else ""))
    t = Table()
    t.add_column("constraint")
    t.add_column("holds now")
    for c in goal.constraints:
        t.add_row(escape(str(c)), "yes" if c.holds(state) else "no")
    out.print(t)
    left = len(goal.unsatisfied(state))
    out.print("the goal holds already" if not left
              else f"{left} of {len(goal.constraints)} constraints to achieve")
    out.print(escape(requires_line(goal, state)))


def requires_line(goal: Goal, state: State) -> str:
    """'requires: tape (glue kept out)' for a goal that names its instruments; else the planner chooses."""
    from tamp.instruments import substitutes

    if not goal.requires:
        return "tools: the planner's choice (the goal names none)"
    cat = state.catalogue
    keep = set(goal.objects) | set(goal.requires)
    out = sorted(set().union(*(substitutes(cat, r, state.objects, keep) for r in goal.requires))) if cat else []
    return f"requires: {', '.join(goal.requires)}" + (f" ({', '.join(out)} kept out)" if out else "")
