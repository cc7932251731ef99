"""`tamp show` (a scene's state and a parsed goal) and `tamp demo`."""

from __future__ import annotations

from pathlib import Path

import typer

from tamp.cli.app import app
from tamp.cli.console import console
from tamp.errors import TampError

DEMO = {"domain": "home", "scene": 1, "goal": "put the milk in the fridge"}


def show_scene(domain: str | None, scene: int | None, goal: str | None, scene_file: Path | None) -> None:
    """Load a scene (shipped or from a file), print its state and, if given, the parsed goal."""
    from tamp.cli.scene_args import resolve_goal, resolve_scene
    from tamp.scenes import initial_state

    sc = resolve_scene(domain, scene, scene_file)
    state = initial_state(sc)
    parsed = resolve_goal(goal, state) if goal is not None else None   # a bad goal fails before any output
    from tamp.cli.render import print_goal, print_state

    out = console()
    print_state(out, sc, state)
    if parsed is not None:
        print_goal(out, parsed, state)


@app.command()
def show(
    domain: str = typer.Option(None, "--domain", "-d", help="home or factory"),
    scene: int = typer.Option(None, "--scene", "-s", help="scene number (see `tamp scenes`)"),
    goal: str = typer.Option(None, "--goal", "-g",
                             help="goal text, a canonical goal id, a constraint list, or a .yaml/.json file"),
    scene_file: Path = typer.Option(None, "--scene-file", help="a scene YAML file instead of --domain/--scene"),
) -> None:
    """Print a scene's state as tables and, with --goal, the goal's constraints."""
    show_scene(domain, scene, goal, scene_file)


@app.command()
def demo() -> None:
    """Show home scene 1 with the goal 'put the milk in the fridge' (planning comes later)."""
    show_scene(DEMO["domain"], DEMO["scene"], DEMO["goal"], None)
