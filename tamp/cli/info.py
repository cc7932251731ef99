"""`tamp domains`, `tamp scenes`, `tamp goals`: what the shipped data holds."""

from __future__ import annotations

import typer
from rich.table import Table

from tamp.cli.app import app
from tamp.cli.console import console

DomainOpt = typer.Option(..., "--domain", "-d", help="home or factory")


@app.command()
def domains() -> None:
    """List the domains with their object, scene and goal counts."""
    from tamp.catalogue import DOMAINS, load_catalogue
    from tamp.goals import canonical_goals
    from tamp.scenes import list_scenes

    t = Table(title="domains")
    for col in ("domain", "objects", "movable", "tools", "classes", "scenes", "goals"):
        t.add_column(col, justify="left" if col in ("domain", "classes") else "right")
    for d in DOMAINS:
        cat = load_catalogue(d)
        movable = sum(1 for o in cat.objects.values() if not o.fixed)
        t.add_row(d, str(len(cat.objects)), str(movable), str(len(cat.tools)),
                  ", ".join(sorted(cat.classes)), str(len(list_scenes(d))), str(len(canonical_goals(d))))
    console().print(t)


@app.command()
def scenes(domain: str = DomainOpt) -> None:
    """List the scenes of a domain: number, description, absent objects."""
    from tamp.catalogue import load_catalogue
    from tamp.scenes import list_scenes, load_scene

    load_catalogue(domain)
    nums = list_scenes(domain)
    out = console()
    if not nums:
        out.print(f"no scenes shipped for domain '{domain}' yet")
        return
    t = Table(title=f"{domain} scenes")
    t.add_column("scene", justify="right")
    t.add_column("description")
    t.add_column("absent")
    for n in nums:
        s = load_scene(domain, n)
        t.add_row(str(n), s.description, ", ".join(s.absent) or "-")
    out.print(t)


@app.command()
def goals(domain: str = DomainOpt) -> None:
    """List the canonical goals of a domain: id, text, constraints."""
    from tamp.catalogue import load_catalogue
    from tamp.goals import canonical_goals

    load_catalogue(domain)
    t = Table(title=f"{domain} goals")
    t.add_column("id")
    t.add_column("text")
    t.add_column("constraints")
    for key, spec in canonical_goals(domain).items():
        t.add_row(key, spec.text, "\n".join(spec.constraints))
    console().print(t)
