"""Cluttered variants of a shipped scene: k times as many movable objects, the extras copies of the
scene's own tools and distractors (new objects with their template's shape, size, properties and
words), for the guided benchmark's "cost against scene size" figures.

Every extra is placed by the scene loader itself (tamp.scenes: on a surface with room for it, or on
the floor at a sampled point), so a cluttered scene is valid by the same rules as a shipped one.
What clutter must not do is change the problem: no copy of an object a goal of the domain names (a
second milk carton, a patch of dirt), nothing on or in a support a goal names (the fridge, the
box), and floor extras keep `FLOOR_GAP` metres from everything on the floor and `START_GAP` from
the robot's start, so the routes stay open. When no more extras fit, the variant has fewer than k
times the objects: `Clutter.added` says how many it got. Drake's shape check of the result is the
caller's (drake_scenes.scene_check; tamp/ imports no Drake).
"""

from __future__ import annotations

import copy
import functools
import math
import random
import re
from dataclasses import dataclass, replace
from typing import Any

from tamp.errors import SceneError, TampError

FLOOR_GAP = 0.7        # m between a floor extra and any other floor footprint: the base (about 0.6 m) passes
START_GAP = 1.2        # m between a floor extra and the robot's start
WALL_GAP = 0.3         # m between a floor extra and the room's edge
_TRIES = 60            # floor points sampled per extra
SURFACE_SHAPES = ("table", "shelf_unit", "cabinet")
_WORD = re.compile(r"[a-z][a-z0-9_]*")


@dataclass(frozen=True)
class Clutter:
    """A cluttered variant: its scene, the factor asked for, the movable objects before, and the extras
    added (name -> template)."""

    scene: Any
    factor: int
    movable: int
    added: dict[str, str]
    raw: dict[str, Any]

    @property
    def objects(self) -> int:
        return self.movable + len(self.added)

    @property
    def achieved(self) -> float:
        return self.objects / self.movable if self.movable else 1.0


def goal_names(domain: str) -> set[str]:
    """Every object a canonical goal of `domain` names (the goal's objects and its targets)."""
    from tamp.goals import canonical_goals

    out: set[str] = set()
    for spec in canonical_goals(domain).values():
        for c in spec.constraints:
            inner = c[c.find("(") + 1:c.rfind(")")] if "(" in c else ""
            out.update(_WORD.findall(inner))
    return out


def _entry(obj, words: tuple[str, ...]) -> dict[str, Any]:
    """A copy's new-object entry; a copied tool keeps its class (a second climbable), a distractor not."""
    from tamp.scenes import new_object_entry

    e = new_object_entry(obj, words)
    if not obj.tool:
        e.pop("class", None)
    return e


def _drop(raw: dict[str, Any], added: dict[str, str], names) -> None:
    """Take extras back out of the scene dictionary."""
    for n in names:
        raw["objects"].pop(n)
        raw["new_objects"].pop(n)
        added.pop(n)


def _floor_ok(fp, scene, placed_floor: list, cat) -> bool:
    w, h = cat.room["size"]
    if not (WALL_GAP + fp.l / 2 <= fp.x <= w - WALL_GAP - fp.l / 2 and
            WALL_GAP + fp.w / 2 <= fp.y <= h - WALL_GAP - fp.w / 2):
        return False
    sx, sy, _ = scene.robot_start
    if math.hypot(fp.x - sx, fp.y - sy) < START_GAP + max(fp.l, fp.w) / 2:
        return False
    grown = replace(fp, l=fp.l + 2 * FLOOR_GAP, w=fp.w + 2 * FLOOR_GAP)
    return not any(grown.overlaps(o) for o in placed_floor)


def _floor_footprints(scene) -> list:
    from tamp.footprint import Footprint

    cat = scene.catalogue
    out = []
    for n, p in scene.poses.items():
        o = cat[n]
        if o.shape in ("floor", "wall", "switch") or n in cat.classes.get("wall", ()):
            continue
        rel = scene.supports.get(n)
        if o.fixed or (rel and rel[1] == "floor"):
            out.append(Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw))
    return out


def cluttered(domain: str, number: int, factor: int, seed: int = 0, conflicts=None) -> Clutter:
    """Scene `number` of `domain` with about `factor` times its movable objects (see the module
    docstring); the same arguments give the same scene. factor 1 is the shipped scene.
    `conflicts(scene) -> [(a, b, depth), ...]` checks the real shapes (drake_scenes.scene_check.
    shape_conflicts): an extra in a conflict is dropped."""
    return _cluttered(domain, int(number), int(factor), int(seed), conflicts)


@functools.cache
def _cluttered(domain: str, number: int, factor: int, seed: int, conflicts) -> Clutter:
    from tamp.footprint import Footprint
    from tamp.scenes import load_scene, scene_from_dict, scene_path
    from tamp.yaml_io import load_yaml

    if factor < 1:
        raise TampError(f"a clutter factor is a whole number >= 1 (1: the shipped scene), got {factor}")
    base = load_scene(domain, number)
    cat = base.catalogue
    movable = [n for n in base.objects if not cat[n].fixed]
    raw = load_yaml(scene_path(domain, number).read_text())
    if factor == 1:
        return Clutter(base, 1, len(movable), {}, raw)
    named = goal_names(domain)
    templates = [n for n in movable if n not in named and cat[n].shape not in ("patch",)
                 and base.supports.get(n, ("on",))[0] == "on"]
    # furniture only: not the lift, a printer, a platform or an upper floor, whose tops take part in goals
    supports = sorted({n for n in base.objects if cat[n].fixed and cat[n].has("surface") and n not in named
                       and cat[n].shape in SURFACE_SHAPES})
    rng = random.Random(f"clutter/{domain}/{number}/{factor}/{seed}")
    want = (factor - 1) * len(movable)
    order = [templates[i % len(templates)] for i in range(want)]
    rng.shuffle(order)
    raw = copy.deepcopy(raw)
    raw.setdefault("new_objects", {})
    fname = f"{domain}/{number} cluttered x{factor}"
    surfaces = _surfaces(base, supports)
    taken: dict[tuple[str, int], list] = {k: [] for k in surfaces}
    for n, (rel, sup, level) in base.supports.items():
        if rel == "on" and (sup, level) in taken and cat[n].shape not in ("patch",):
            p = base.poses[n]
            taken[(sup, level)].append(Footprint(p.x, p.y, cat[n].size[0], cat[n].size[1], p.yaw))
    floor = _floor_footprints(base)
    added: dict[str, str] = {}
    counts: dict[str, int] = {}
    for t in order:
        obj = cat[t]
        # named as the catalogue names its copies (tray, tray_2): a copy's words are its template's
        k = counts.get(t, 1)
        while f"{t}_{k + 1}" in cat.objects or f"{t}_{k + 1}" in raw["new_objects"]:
            k += 1
        counts[t] = k + 1
        name = f"{t}_{k + 1}"
        # small things go on a surface while there is room, large or tall ones on the floor
        on_floor = obj.size[0] * obj.size[1] > 0.12 or obj.size[2] > 1.0
        spot = None if on_floor else _surface_spot(obj, surfaces, taken, rng)
        if spot is None:
            spot = _floor_spot(obj, base, floor, rng)
        if spot is None:
            continue
        raw["new_objects"][name] = _entry(obj, tuple(obj.words or t.split("_")))
        raw["objects"][name] = spot
        added[name] = t
    # one load decides; an extra it refuses (a shelf board too low, a rule checked only there) is dropped
    while True:
        try:
            scene = scene_from_dict(copy.deepcopy(raw), fname)
            break
        except SceneError as e:
            if e.entry not in added:
                raise
            _drop(raw, added, [e.entry])
    while conflicts is not None and added:
        bad = {n for a, b, _ in conflicts(scene) for n in (a, b) if n in added}
        if not bad:
            break
        _drop(raw, added, bad)
        scene = scene_from_dict(copy.deepcopy(raw), fname)
    raw["description"] = (raw.get("description", "") + f" Cluttered x{factor}: {len(added)} extra objects.").strip()
    return Clutter(scene, factor, len(movable), added, raw)


def _surfaces(scene, supports: list[str]) -> dict[tuple[str, int], Any]:
    """(support, level) -> (Surface, the scene file's level or None) for the top of each support and
    each shelf board."""
    out = {}
    for sup in supports:
        o = scene.catalogue[sup]
        levels = [None] + (list(range(len(o.levels))) if o.shape == "shelf_unit" else [])
        for lv in levels:
            try:
                surf = scene.surface(sup, "on", lv)
            except ValueError:
                continue
            out[(sup, surf.level)] = (surf, lv)      # lv: the scene file's `level:` (None: the top)
    return out


def _surface_spot(obj, surfaces: dict, taken: dict, rng: random.Random) -> dict[str, Any] | None:
    """A free point on one of the surfaces (as a scene file's surface-relative `at`), or None."""
    from tamp.footprint import Footprint

    keys = list(surfaces)
    rng.shuffle(keys)
    for key in keys:
        surf, file_level = surfaces[key]
        r = surf.rect
        for _ in range(12):
            yaw = rng.choice((0.0, 90.0))
            l, w = (obj.size[0], obj.size[1]) if yaw == 0.0 else (obj.size[1], obj.size[0])
            if l + 0.04 > r.l or w + 0.04 > r.w:
                break
            u = rng.uniform(-(r.l - l) / 2 + 0.02, (r.l - l) / 2 - 0.02)
            v = rng.uniform(-(r.w - w) / 2 + 0.02, (r.w - w) / 2 - 0.02)
            c, sn = math.cos(r.yaw), math.sin(r.yaw)
            fp = Footprint(r.x + c * u - sn * v, r.y + sn * u + c * v, obj.size[0], obj.size[1],
                           r.yaw + math.radians(yaw))
            grown = Footprint(fp.x, fp.y, fp.l + 0.04, fp.w + 0.04, fp.yaw)
            if any(grown.overlaps(o) for o in taken[key]):
                continue
            taken[key].append(fp)
            spot: dict[str, Any] = {"on": key[0], "at": [round(u, 3), round(v, 3)], "yaw": yaw}
            if file_level is not None:
                spot["level"] = file_level
            return spot
    return None


def _floor_spot(obj, scene, floor: list, rng: random.Random) -> dict[str, Any] | None:
    """A free point on the floor (world coordinates) clear of everything there, or None."""
    from tamp.footprint import Footprint

    cat = scene.catalogue
    w, h = cat.room["size"]
    for _ in range(_TRIES):
        x, y = rng.uniform(0.0, w), rng.uniform(0.0, h)
        yaw = rng.choice((0.0, 90.0))
        fp = Footprint(x, y, obj.size[0], obj.size[1], math.radians(yaw))
        if _floor_ok(fp, scene, floor, cat):
            floor.append(fp)
            return {"on": "floor", "at": [round(x, 3), round(y, 3)], "yaw": yaw}
    return None


__all__ = ["Clutter", "FLOOR_GAP", "START_GAP", "cluttered", "goal_names"]
