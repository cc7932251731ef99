"""`tamp viz`: a scene as a self-contained 3-D page (Meshcat static HTML)."""

from __future__ import annotations

from pathlib import Path

import typer

from tamp.cli.app import app
from tamp.errors import TampError


@app.command()
def viz(
    domain: str = typer.Option(..., "--domain", "-d", help="home or factory"),
    scene: int = typer.Option(..., "--scene", "-s", help="scene number (see `tamp scenes`)"),
    out: Path = typer.Option(Path("scene.html"), "--out", "-o", help="HTML file to write"),
) -> None:
    """Write the scene with the robot at its start as one HTML page (opens offline in a browser)."""
    from tamp.catalogue import load_catalogue
    from tamp.scenes import load_scene

    load_catalogue(domain)          # a bad domain fails before pydrake loads
    sc = load_scene(domain, scene)
    if out.is_dir():
        raise TampError(f"--out {out} is a folder; give a file name such as {out / 'scene.html'}")
    from drake_scenes.viz import write_html  # pydrake only when the command runs

    path = write_html(sc, out)
    typer.echo(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB): {sc.name}, robot at its start")
