"""The scene and goal a command's --domain / --scene / --scene-file / --goal options name."""

from __future__ import annotations

from pathlib import Path

from tamp.errors import TampError

GOAL_HINT = "give --goal, e.g. --goal 'put the milk in the fridge' or a goal id such as milk_in_fridge"


def resolve_scene(domain: str | None, scene: int | None, scene_file: Path | None = None, shapes: bool = True):
    """A shipped scene (--domain + --scene) or a scene file; every mistake a TampError naming the option.
    A scene file is checked on its real shapes too (Drake) unless `shapes` is false."""
    from tamp.catalogue import load_catalogue
    from tamp.scenes import load_scene, load_scene_file

    if scene_file is not None:
        if scene is not None:
            raise TampError("give either --scene N or --scene-file PATH, not both")
        sc = load_scene_file(scene_file)
        if domain is not None and domain != sc.domain:
            raise TampError(f"--domain {domain} but {scene_file} is a {sc.domain} scene")
        if shapes:
            # a user's scene is also checked on its real shapes (Drake, imported only here); the
            # shipped scenes pass this check in tests/drake/test_scene_check.py
            from drake_scenes.scene_check import check_scene_shapes

            check_scene_shapes(sc)
        return sc
    if domain is None or scene is None:
        raise TampError("give --domain and --scene (e.g. --domain home --scene 1), or --scene-file PATH")
    load_catalogue(domain)
    return load_scene(domain, scene)


def resolve_goal(goal: str | None, state):
    """The parsed goal; a missing or empty --goal is a TampError."""
    from tamp.goal_parser import parse_goal

    if goal is None or not goal.strip():
        raise TampError(GOAL_HINT)
    return parse_goal(goal, state)


def scene_numbers(text: str | None, option: str) -> list[int] | None:
    """Scene numbers given as `1,2,5` (None when not given); anything else is a TampError naming `option`."""
    if not text:
        return None
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise TampError(f"{option} takes scene numbers separated by commas, e.g. {option} 1,2,5; got {text!r}") from None
