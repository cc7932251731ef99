"""Scene files: loading, metric placement of every object, validation, initial state.

A scene names where each movable object is, by relation (`on: table_big`,
`inside: cupboard`, `on: floor, at: [x, y]`); the domain layout fixes the
furniture. Loading computes every object's pose and rejects files that name
unknown objects, put things on non-surfaces or in non-containers, or overlap
footprints.
"""

from __future__ import annotations

import functools
import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tamp.catalogue import STATE_KEYS, Catalogue, ObjectType, data_dir, load_catalogue, _check_domain
from tamp.errors import SceneError, TampError, suggest
from tamp.footprint import Footprint
from tamp.state import ABSENT, IN, NEAR, NEAR_GAP, ON, ROBOT_AT, ROBOT_ON, STATE_FACT, Fact, Pose, State
from tamp.scene_schema import check_scene_dict, show
from tamp.yaml_io import load_yaml, yaml_problem

# Shapes that lie flat or hang on a wall: they never block the floor.
_FLAT = frozenset({"floor", "wall", "door", "patch", "switch"})
_WALL_THICKNESS = 0.03   # inner clearance of containers
_TRAY_BASE = 0.01
_SLOT_MARGIN = 0.01
_GRASP_GAP = 0.12


@dataclass(frozen=True)
class Surface:
    """A horizontal rectangle things can stand on, at height z."""

    owner: str
    kind: str          # "on" or "in"
    level: int
    rect: Footprint
    z: float
    unbounded: bool = False


@dataclass(frozen=True)
class Scene:
    """A loaded, validated scene: where every present object is."""

    domain: str
    number: int
    path: str
    description: str
    catalogue: Catalogue = field(repr=False)
    poses: dict[str, Pose] = field(repr=False)
    supports: dict[str, tuple[str, str, int]] = field(repr=False)  # obj -> (rel, support, level)
    states: dict[str, dict[str, bool]] = field(repr=False)
    absent: tuple[str, ...] = ()
    robot_start: tuple[float, float, float] = (0.0, 0.0, 0.0)   # x, y, yaw (rad)
    heights: dict[str, float] = field(default_factory=dict, repr=False)

    @property
    def name(self) -> str:
        return f"{self.domain}/{self.number}"

    @property
    def objects(self) -> tuple[str, ...]:
        return tuple(n for n in self.catalogue.objects if n in self.poses)

    def surface(self, support: str, kind: str = "on", level: int | None = None) -> Surface:
        return support_surface(self.catalogue, self.poses, self.states, support, kind, level)


def scene_path(domain: str, number: int) -> Path:
    return data_dir() / domain / "scenes" / f"scene_{number:02d}.yaml"


def list_scenes(domain: str) -> list[int]:
    """Scene numbers shipped for `domain`."""
    _check_domain(domain)
    out = []
    for p in sorted((data_dir() / domain / "scenes").glob("scene_*.yaml")):
        m = re.fullmatch(r"scene_(\d+)\.yaml", p.name)
        if m:
            out.append(int(m.group(1)))
    return out


@functools.cache
def load_scene(domain: str, number: int) -> Scene:
    """A shipped scene by domain and number (1-10)."""
    _check_domain(domain)
    path = scene_path(domain, number)
    if not path.exists():
        valid = list_scenes(domain)
        raise TampError(f"no scene {number} in domain '{domain}'; valid scenes: "
                        f"{', '.join(map(str, valid))}")
    return load_scene_file(path)


def load_scene_file(path: str | Path, catalogue: Catalogue | None = None) -> Scene:
    """Load and validate a scene file; raises SceneError naming file, entry, field, value and what is valid."""
    path = Path(path)
    fname = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TampError(f"scene file not found: {fname}") from None
    except IsADirectoryError:
        raise TampError(f"scene file {fname} is a folder; give a .yaml file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise SceneError(fname, "(file)", f"cannot be read as UTF-8 text: {type(e).__name__}") from None
    try:
        raw = load_yaml(text)
    except RecursionError:
        raise SceneError(fname, "(file)", "not valid YAML: nested too deeply") from None
    except Exception as e:  # yaml errors carry a line number
        raise SceneError(fname, "(file)", "not valid YAML: " + yaml_problem(e)) from None
    return scene_from_dict(raw, fname, catalogue)


def scene_from_dict(raw: Any, fname: str = "(scene)", catalogue: Catalogue | None = None) -> Scene:
    """A scene from the dictionary a scene file holds (checked and validated as a file's would be,
    `fname` naming it in errors): for scenes a program generates."""
    raw = check_scene_dict(raw, fname)
    if catalogue is None:
        catalogue = load_catalogue(raw["domain"])
    elif catalogue.domain != raw["domain"]:
        raise SceneError(fname, "domain", f"got {raw['domain']!r}; this catalogue is {catalogue.domain!r}")
    if raw.get("new_objects"):
        catalogue = with_new_objects(catalogue, raw["new_objects"], fname)
    return _build_scene(raw, catalogue, fname)


def new_object_entry(obj: ObjectType, words, **over) -> dict:
    """A scene file's `new_objects:` entry describing an object like `obj` (shape, size, properties,
    states, tool, class) under other words; `over` replaces fields."""
    e = {"shape": obj.shape, "size": list(obj.size), "properties": sorted(obj.properties), "words": list(words)}
    if obj.states:
        e["states"] = dict(obj.states)
    if obj.tool:
        e["tool"] = True
    if obj.cls:
        e["class"] = obj.cls
    e.update(over)
    return e


def with_new_objects(cat: Catalogue, entries: Any, fname: str) -> Catalogue:
    """The catalogue extended by a scene file's `new_objects:`: objects of its own, each described as a
    catalogue entry (shape: a primitive such as box or cylinder, size [l, w, h] in metres, properties,
    optional states, words, color, and `tool: true` to make it a candidate tool), or made from a mesh
    file (`mesh:`, see `mesh_entry`). They are movable and
    placed under `objects:` like any other; nothing of the domain's catalogue may be redefined."""
    import dataclasses

    from tamp.catalogue import _object
    from tamp.errors import CatalogueError

    if not isinstance(entries, dict):
        raise SceneError(fname, "new_objects", "must be a mapping of new object name -> description")
    new: dict[str, ObjectType] = {}
    for name, entry in entries.items():
        name = str(name)
        if name in cat:
            raise SceneError(fname, f"new_objects: {name}", f"'{name}' is already an object of "
                             f"{cat.domain}; give the new object a name of its own")
        if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
            raise SceneError(fname, f"new_objects: {name}", "a name is lower-case letters, digits and _")
        if isinstance(entry, dict) and "mesh" in entry:
            entry = mesh_entry(name, entry, fname)
        elif not isinstance(entry, dict) or "shape" not in entry or "size" not in entry:
            raise SceneError(fname, f"new_objects: {name}", "give at least shape and size [l, w, h], or "
                             "mesh: a file of one's own (OBJ, STL or GLB)")
        if entry.get("fixed"):
            raise SceneError(fname, f"new_objects: {name}", "new objects are movable; furniture comes from "
                             "the domain layout")
        try:
            obj = _object(name, {**entry, "properties": sorted({"movable", *(entry.get("properties") or [])})}, fname)
        except CatalogueError as e:
            raise SceneError(fname, f"new_objects: {name}", str(e).split(": ", 2)[-1]) from None
        if obj.shape in _FLAT or obj.shape in ("lift", "ramp"):
            raise SceneError(fname, f"new_objects: {name}", f"shape '{obj.shape}' is for the domain's "
                             "fixtures; use box, cylinder, sphere, tray, open_box or stick, or mesh: a file")
        if any(v <= 0 for v in obj.size):
            raise SceneError(fname, f"new_objects: {name}", "every size must be positive (metres)")
        new[name] = obj
    classes = dict(cat.classes)
    for n, o in new.items():
        if o.cls:
            classes[o.cls] = tuple(classes.get(o.cls, ())) + (n,)
    return dataclasses.replace(cat, objects={**cat.objects, **new}, classes=classes)


def mesh_entry(name: str, entry: dict, fname: str) -> dict:
    """A new object's description with `mesh: file` (OBJ, STL or GLB, relative to the scene file's
    folder) turned into a catalogue entry: the mesh read, checked, rested, sized (`size` [l, w, h] at
    rest, else its own extents) and cut into convex pieces (tamp.meshes), shape `mesh`."""
    from tamp.meshes import MeshError, load_mesh

    where = f"new_objects: {name}"
    ref = entry["mesh"]
    if not isinstance(ref, str) or not ref.strip():
        raise SceneError(fname, where, "mesh: give the path of an OBJ, STL or GLB file, relative to the scene "
                         f"file's folder, got {show(ref)}")
    if entry.get("shape") not in (None, "mesh"):
        raise SceneError(fname, where, f"give either shape (a primitive, here {entry['shape']!r}) or mesh (a file), "
                         "not both")
    try:
        mesh = load_mesh(Path(fname).parent / ref, entry.get("size"))
    except MeshError as e:
        raise SceneError(fname, where, f"mesh {ref}: {e}") from None
    return {**entry, "shape": "mesh", "size": list(mesh.size), "mesh": mesh}


def _build_scene(raw: dict, cat: Catalogue, fname: str) -> Scene:
    entries = raw.get("objects") or {}
    if not isinstance(entries, dict):
        raise SceneError(fname, "objects", "must be a mapping of object name -> placement")
    for name in entries:
        if name not in cat:
            raise SceneError(fname, str(name), f"unknown object for domain '{cat.domain}'"
                             + suggest(str(name), cat.objects))
    absent = tuple(raw.get("absent") or [])
    for name in absent:
        if name not in cat:
            raise SceneError(fname, f"absent: {name}", "unknown object" + suggest(name, cat.objects))
        if cat[name].fixed:
            raise SceneError(fname, f"absent: {name}", "furniture cannot be absent; only movable objects")
        if name in entries:
            raise SceneError(fname, name, "is both placed and listed as absent")

    states: dict[str, dict[str, bool]] = {n: dict(o.states) for n, o in cat.objects.items()}
    placement: dict[str, dict[str, Any]] = {n: {"_fixed": True} for n, o in cat.objects.items()
                                            if o.shape == "floor"}
    heights: dict[str, float] = {}
    for name, lp in cat.layout.items():
        placement[name] = {"on": lp.on, "at": list(lp.at), "yaw": lp.yaw, "_fixed": True}
        if lp.height is not None:
            heights[name] = float(lp.height)
    for name, entry in entries.items():
        obj = cat[name]
        entry = entry or {}
        if not isinstance(entry, dict):
            raise SceneError(fname, name, "placement must be a mapping such as {on: table_big}")
        for k, v in (entry.get("states") or {}).items():
            if k not in STATE_KEYS:
                raise SceneError(fname, name, f"unknown state '{k}'; valid: {', '.join(sorted(STATE_KEYS))}")
            if k not in states[name]:
                raise SceneError(fname, name, f"'{name}' has no state '{k}'; it has: "
                                 f"{', '.join(sorted(states[name])) or 'none'}")
            states[name][k] = bool(v)
        keys = set(entry) - {"states"}
        if obj.fixed:
            allowed = {"at", "height"} if obj.shape == "switch" else set()
            if keys - allowed:
                raise SceneError(fname, name, "furniture is placed by the domain layout; a scene may "
                                 "only change its states" + (" (a switch may set at/height)" if allowed else ""))
            if "at" in entry:
                placement[name]["at"] = list(entry["at"])
            if "height" in entry:
                heights[name] = float(entry["height"])
            continue
        bad = keys - {"on", "inside", "at", "yaw", "level"}
        if bad:
            raise SceneError(fname, name, f"unknown key '{sorted(bad)[0]}'; valid: on, inside, at, yaw, level, states")
        if ("on" in entry) == ("inside" in entry):
            raise SceneError(fname, name, "give exactly one of 'on: <surface>' or 'inside: <container>'")
        placement[name] = dict(entry)

    missing = [n for n, o in cat.objects.items()
               if not o.fixed and n not in placement and n not in absent]
    if missing:
        raise SceneError(fname, missing[0], "movable object is neither placed nor listed under 'absent'")

    poses, supports = _place_with_search(cat, placement, states, heights, fname, int(raw.get("scene", 0)))
    _check_floor_overlaps(cat, poses, supports, fname)
    _check_in_room(cat, poses, supports, fname)
    _check_clearance(cat, poses, supports, fname)
    rs = raw.get("robot") or cat.robot_start
    robot_start = (float(rs["at"][0]), float(rs["at"][1]), math.radians(float(rs.get("yaw", 0.0))))
    return Scene(domain=cat.domain, number=int(raw.get("scene", 0)), path=fname,
                 description=str(raw.get("description", "")), catalogue=cat, poses=poses,
                 supports=supports, states=states, absent=absent, robot_start=robot_start,
                 heights=heights)



class _FitError(SceneError):
    """An object found no room on its support; `auto`: it was placed automatically (no `at`)."""

    def __init__(self, file: str, entry: str, reason: str, auto: bool):
        super().__init__(file, entry, reason)
        self.auto = auto


# Orders of candidate spots a retry tries: centre-out, then packed from each corner of the surface.
_CORNERS = (None, (-1, -1), (1, 1), (-1, 1), (1, -1))
_RANDOM_TRIES = 8


def _place_with_search(cat: Catalogue, placement: dict, states, heights, fname: str, seed: int):
    """Every object's pose and support. File order first (the shipped scenes' poses); when an object
    placed automatically finds no room, the placement does not depend on file order: the objects
    with a given point go first, then the others largest first, packed from the centre or a corner,
    then in seeded random orders, until one placement fits."""
    import random

    names = list(placement)
    try:
        return _place_all(cat, placement, states, heights, fname, names, None)
    except _FitError as e:
        if not e.auto and not _blocked_by_auto(e, placement):
            raise
        first = e

    def area(n: str) -> float:
        o = cat[n]
        return o.size[0] * o.size[1]

    given = [n for n in names if "at" in placement[n] or placement[n].get("_fixed")]
    auto = sorted((n for n in names if n not in given), key=lambda n: (-area(n), names.index(n)))
    tries: list[tuple[list[str], Any]] = [(given + auto, c) for c in _CORNERS]
    rng = random.Random(seed)
    for _ in range(_RANDOM_TRIES):
        shuffled = auto[:]
        rng.shuffle(shuffled)
        tries.append((given + shuffled, random.Random(rng.random())))
    for order, spots in tries:
        try:
            return _place_all(cat, placement, states, heights, fname, order, spots)
        except _FitError as e:
            if not e.auto and not _blocked_by_auto(e, placement):
                raise SceneError(fname, e.entry, e.reason) from None     # a given point: no order helps
            continue
    others = sorted(n for n, p in placement.items() if p.get("on", p.get("inside")) ==
                    placement.get(first.entry, {}).get("on", placement.get(first.entry, {}).get("inside"))
                    and n != first.entry and not p.get("_fixed"))
    raise SceneError(fname, first.entry, first.reason + (
        f"; no order of placing it with {', '.join(others)} fits either" if others and first.auto else
        "; no other placement order fits either"))


def _blocked_by_auto(e: _FitError, placement: dict) -> bool:
    """Whether an object given a point collided with something placed automatically (a retry may help)."""
    m = re.search(r"overlaps (.+)$", e.reason)
    return bool(m) and any("at" not in placement.get(n.strip(), {"at": 0}) for n in m.group(1).split(","))


def _place_all(cat: Catalogue, placement: dict, states, heights, fname: str, order: list[str], spots):
    """Place every object of `placement` in `order` (supports before what rests on them)."""
    poses: dict[str, Pose] = {}
    supports: dict[str, tuple[str, str, int]] = {}
    siblings: dict[tuple[str, str, int], list[str]] = {}


    def place(name: str, stack: tuple[str, ...] = ()) -> None:
        if name in poses:
            return
        if name in stack:
            raise SceneError(fname, name, f"placement cycle: {' -> '.join(stack + (name,))}")
        p = placement[name]
        obj = cat[name]
        if obj.shape == "floor":
            poses[name] = Pose(cat.room["size"][0] / 2, cat.room["size"][1] / 2, 0.0)
            return
        rel = "in" if "inside" in p else "on"
        sup = p.get("inside", p.get("on"))
        if sup not in cat:
            raise SceneError(fname, name, f"'{rel}: {sup}' names an unknown object" + suggest(str(sup), cat.objects))
        if sup not in placement:
            raise SceneError(fname, name, f"'{rel}: {sup}' but {sup} is absent from this scene")
        sup_obj = cat[sup]
        if rel == "on" and not sup_obj.has("surface"):
            raise SceneError(fname, name, f"'on: {sup}' but {sup} is not a surface; surfaces: "
                             + ", ".join(n for n, o in cat.objects.items() if o.has("surface")))
        if rel == "in" and not sup_obj.has("container"):
            raise SceneError(fname, name, f"'inside: {sup}' but {sup} is not a container; containers: "
                             + ", ".join(n for n, o in cat.objects.items() if o.has("container")))
        place(sup, stack + (name,))
        level = p.get("level")
        try:
            surf = support_surface(cat, poses, states, sup, rel, level)
        except ValueError as e:
            raise SceneError(fname, name, str(e)) from None
        yaw = math.radians(float(p.get("yaw", 0.0)))
        key = (rel, sup, surf.level)
        sibs = siblings.setdefault(key, [])
        fp_at = None
        if obj.shape in ("switch",):
            x, y = p["at"]
            _check_switch(cat, name, float(x), float(y), heights.get(name, 1.0), fname)
            poses[name] = Pose(float(x), float(y), heights.get(name, 1.0), yaw)
            return
        if "at" in p:
            at = p["at"]
            if surf.unbounded or p.get("_fixed") or sup_obj.has("level"):
                # the floor and a floor level (upper_floor) take world coordinates
                fp_at = (float(at[0]), float(at[1]))
            else:  # an offset from the support surface's centre, in its frame
                c, s = math.cos(surf.rect.yaw), math.sin(surf.rect.yaw)
                fp_at = (surf.rect.x + c * at[0] - s * at[1], surf.rect.y + s * at[0] + c * at[1])
                yaw += surf.rect.yaw
        elif surf.unbounded:
            raise SceneError(fname, name, f"an object {rel} {sup} needs 'at: [x, y]'")
        fp = _fit(cat, obj, surf, yaw, fp_at, [_fp(cat, poses, s) for s in sibs if cat[s].shape not in _FLAT],
                  spots)
        if fp is None:
            where = f"at {fp_at}" if fp_at else "anywhere"
            why = "outside its surface or overlapping another object there"
            if fp_at is not None:  # name what is in the way
                want = Footprint(fp_at[0], fp_at[1], obj.size[0], obj.size[1], yaw)
                hits = [s for s in sibs if cat[s].shape not in _FLAT and want.overlaps(_fp(cat, poses, s))]
                why = f"its footprint overlaps {', '.join(hits)}" if hits else "outside its surface"
            raise _FitError(fname, name, f"does not fit {rel} {sup} {where}: {why}", auto=fp_at is None)
        poses[name] = Pose(fp.x, fp.y, surf.z, fp.yaw)
        if obj.shape not in ("wall", "door"):
            supports[name] = (rel, sup, surf.level)
        if obj.shape not in _FLAT:
            sibs.append(name)



    for name in order:
        place(name)
    return poses, supports

def _fp(cat: Catalogue, poses: dict[str, Pose], name: str) -> Footprint:
    p, o = poses[name], cat[name]
    return Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw)


def support_surface(cat: Catalogue, poses: dict[str, Pose], states, support: str, kind: str,
                    level: int | None) -> Surface:
    """The surface `kind` ('on'/'in') of `support` at `level`."""
    o: ObjectType = cat[support]
    p = poses[support]
    if o.shape == "floor":
        return Surface(support, kind, 0, Footprint(p.x, p.y, o.size[0], o.size[1]), 0.0, unbounded=True)
    fp = Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw)
    if kind == "in":
        levels = o.levels or (_WALL_THICKNESS,)
        idx = (1 if len(levels) > 1 else 0) if level is None else int(level)
        if not 0 <= idx < len(levels):
            raise ValueError(f"{support} has levels 0..{len(levels) - 1}, not {idx}")
        inner = Footprint(fp.x, fp.y, o.size[0] - 2 * _WALL_THICKNESS, o.size[1] - 2 * _WALL_THICKNESS, fp.yaw)
        return Surface(support, "in", idx, inner, p.z + levels[idx])
    if o.shape == "shelf_unit" and level is not None:
        if not 0 <= int(level) < len(o.levels):
            raise ValueError(f"{support} has shelf levels 0..{len(o.levels) - 1} (or its top), not {level}")
        return Surface(support, "on", int(level), fp, p.z + o.levels[int(level)])
    if o.shape == "tray":
        inner = Footprint(fp.x, fp.y, o.size[0] - 0.04, o.size[1] - 0.04, fp.yaw)
        return Surface(support, "on", 0, inner, p.z + _TRAY_BASE)
    top = p.z + o.size[2]
    if o.shape == "lift" and states.get(support, {}).get("up"):
        top += float(o.get("lift_height", 1.0))
    return Surface(support, "on", len(o.levels), fp, top)


def _fit(cat: Catalogue, obj: ObjectType, surf: Surface, yaw: float, at, others, spots=None) -> Footprint | None:
    """A footprint for `obj` on `surf`: at the given point, or the first free slot (centre-out by default;
    `spots` a corner (sx, sy) to pack from, or a random.Random to try the slots in random order)."""
    l, w = obj.size[0], obj.size[1]
    # an object as large as its support (a crate stacked on a crate) sits flush
    margin = _SLOT_MARGIN if min(surf.rect.l - l, surf.rect.w - w) >= 2 * _SLOT_MARGIN else 0.0

    def ok(fp: Footprint) -> bool:
        if not surf.unbounded and obj.shape != "patch" and not surf.rect.contains(fp, margin):
            # a flat patch (dirt) may cover the whole top; others must fit inside it
            return False
        if obj.shape == "patch" and not surf.unbounded:
            return True
        if obj.shape in _FLAT:
            return True
        if at is None:  # auto-placed objects keep room for the gripper's fingers
            fp = Footprint(fp.x, fp.y, fp.l + _GRASP_GAP, fp.w + _GRASP_GAP, fp.yaw)
        return not any(fp.overlaps(o) for o in others)

    if at is not None:
        fp = Footprint(at[0], at[1], l, w, yaw)
        return fp if ok(fp) else None
    r = surf.rect
    c, s = math.cos(r.yaw), math.sin(r.yaw)
    step = 0.02
    nx, ny = int(r.l / 2 / step), int(r.w / 2 / step)
    # Fill from the centre outwards, deterministically.
    cands = sorted(itertools.product(range(-nx, nx + 1), range(-ny, ny + 1)),
                   key=lambda ij: (abs(ij[0]) + abs(ij[1]), ij))
    if isinstance(spots, tuple):
        cands.sort(key=lambda ij: (-spots[1] * ij[1], -spots[0] * ij[0]))   # rows from that corner
    elif spots is not None:
        spots.shuffle(cands)
    for turn in (0.0, math.pi / 2):  # a long object may fit only turned across the surface
        for i, j in cands:
            dx, dy = i * step, j * step
            fp = Footprint(r.x + c * dx - s * dy, r.y + s * dx + c * dy, l, w, r.yaw + yaw + turn)
            if ok(fp):
                return fp
    return None


def _check_floor_overlaps(cat: Catalogue, poses: dict[str, Pose], supports, fname: str) -> None:
    by_level: dict[str, list[str]] = {}
    for n in poses:
        o = cat[n]
        if o.shape in _FLAT:
            continue
        sup = supports.get(n, ("on", "floor", 0))[1] if n in supports else None
        if sup is None:
            sup = "floor"
        if sup in ("floor", "upper_floor") and (n in supports or o.fixed):
            by_level.setdefault(sup, []).append(n)
    for lvl, names in by_level.items():
        for a, b in itertools.combinations(names, 2):
            if _fp(cat, poses, a).overlaps(_fp(cat, poses, b), tol=1e-4):
                raise SceneError(fname, b, f"footprint on the {lvl.replace('_', ' ')} overlaps {a}")



SWITCH_MIN_Z = 0.1      # a switch's centre above the floor: below it the base's bumper hides it
SWITCH_WALL_GAP = 0.05  # how far a switch may stand off its wall's inner face
_LEVEL_SLACK = 0.005    # a shelf board's thickness is not modelled: an object may fill its gap to 5 mm


def room_areas(cat: Catalogue) -> list[Footprint]:
    """The rectangles the robot's world covers on the floor: the room and its declared outside area."""
    w, h = cat.room["size"]
    out = [Footprint(w / 2, h / 2, w, h)]
    if "outside" in cat.room:
        (x0, y0), (x1, y1) = cat.room["outside"]
        out.append(Footprint((x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0))
    return out


def wall_pieces(cat: Catalogue, poses: dict[str, Pose]) -> list[tuple[str, Footprint]]:
    """Every wall's footprint, split around its opening (the doorway), as (wall, rectangle)."""
    out = []
    for n, o in cat.objects.items():
        if o.shape != "wall" or n not in poses:
            continue
        p, (l, w) = poses[n], o.size[:2]
        op = o.get("opening")
        cuts = [(-l / 2, l / 2)]
        if op:
            a, b = op["offset"] - op["width"] / 2, op["offset"] + op["width"] / 2
            cuts = [(-l / 2, a), (b, l / 2)]
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        for a, b in cuts:
            if b - a > 1e-9:
                m = (a + b) / 2
                out.append((n, Footprint(p.x + c * m, p.y + s * m, b - a, w, p.yaw)))
    return out


def _span(fp: Footprint) -> str:
    xs, ys = [c[0] for c in fp.corners()], [c[1] for c in fp.corners()]
    return f"x {min(xs):.2f}..{max(xs):.2f}, y {min(ys):.2f}..{max(ys):.2f}"


def _check_in_room(cat: Catalogue, poses: dict[str, Pose], supports, fname: str) -> None:
    """Every object on the floor lies inside the room (or its outside area) and clear of the walls."""
    areas, walls = room_areas(cat), wall_pieces(cat, poses)
    w, h = cat.room["size"]
    for n, (rel, sup, _) in supports.items():
        o = cat[n]
        if sup != "floor" or o.shape in ("wall", "door", "switch", "floor"):
            continue
        fp = _fp(cat, poses, n)
        hits = sorted({wn for wn, wfp in walls if fp.overlaps(wfp, tol=1e-4)})
        inside = any(a.contains(fp, -1e-6) for a in areas)
        if not inside or hits:
            where = "leaves the room" + (" and its outside area" if len(areas) > 1 else "") + \
                f" (x 0..{w:g}, y 0..{h:g})" if not inside else "stands in the wall"
            raise SceneError(fname, n, f"its footprint ({_span(fp)}) {where}"
                             + (f"; it overlaps {', '.join(hits)}" if hits else ""))


def _check_switch(cat: Catalogue, name: str, x: float, y: float, z: float, fname: str) -> None:
    """A switch sits on a wall's inner face, inside the room, between the floor and the wall's top."""
    walls = [(n, cat[n]) for n in cat.objects if cat[n].shape == "wall" and n in cat.layout]
    best = None
    for n, o in walls:
        lp = cat.layout[n]
        c, s = math.cos(math.radians(lp.yaw)), math.sin(math.radians(lp.yaw))
        dx, dy = x - lp.at[0], y - lp.at[1]
        along, across = c * dx + s * dy, -s * dx + c * dy
        gap = abs(across) - o.size[1] / 2
        if abs(along) <= o.size[0] / 2 and (best is None or gap < best[1]):
            best = (n, gap, o.size[2])
    room = room_areas(cat)[0]
    if best is None or not room.contains(Footprint(x, y, 0.0, 0.0)) or not -1e-6 <= best[1] <= SWITCH_WALL_GAP:
        raise SceneError(fname, name, f"field 'at': got [{x:g}, {y:g}]; valid: a point inside the room within "
                         f"{SWITCH_WALL_GAP * 100:g} cm of a wall's inner face"
                         + (f" (the nearest, {best[0]}, is {best[1]:.2f} m away)" if best else ""))
    if not SWITCH_MIN_Z <= z <= best[2] - 0.05:
        raise SceneError(fname, name, f"field 'height': got {z:g}; valid: {SWITCH_MIN_Z:g}..{best[2] - 0.05:g} m "
                         f"(on {best[0]}, {best[2]:g} m high)")


def _check_clearance(cat: Catalogue, poses: dict[str, Pose], supports, fname: str) -> None:
    """An object on a shelf or inside a cabinet fits under the board above it."""
    for n, (rel, sup, level) in supports.items():
        so = cat[sup]
        if so.shape not in ("cabinet", "shelf_unit") or not so.levels:
            continue
        if rel == "on" and (so.shape != "shelf_unit" or level >= len(so.levels)):
            continue            # the top of a cabinet or shelf: open above
        tops = list(so.levels[level + 1:]) + [so.size[2] - (0.03 if so.shape == "cabinet" else 0.0)]
        room = tops[0] - so.levels[level]
        if cat[n].size[2] > room + _LEVEL_SLACK:
            raise SceneError(fname, n, f"is {cat[n].size[2]:.2f} m tall but {sup} level {level} has "
                             f"{room:.2f} m of room; valid: a lower object or another level of {sup} "
                             f"(levels 0..{len(so.levels) - 1})")


def without_objects(scene: Scene, names) -> Scene:
    """The scene with the movable objects `names` taken out (listed as absent), for augmentation and
    GenTest: nothing may rest on or in a removed object, and fixed furniture cannot be removed."""
    import dataclasses

    names = tuple(dict.fromkeys(names))
    if not names:
        return scene
    cat = scene.catalogue
    for n in names:
        if n not in scene.poses:
            raise SceneError(scene.path, n, "cannot be removed: not in this scene"
                             + suggest(n, list(scene.poses)))
        if cat[n].fixed:
            raise SceneError(scene.path, n, "cannot be removed: fixed furniture; only movable objects")
        on_it = sorted(o for o, (_, sup, _) in scene.supports.items() if sup == n and o not in names)
        if on_it:
            raise SceneError(scene.path, n, f"cannot be removed: {', '.join(on_it)} rest(s) on or in it")
    gone = set(names)
    return dataclasses.replace(
        scene,
        poses={k: v for k, v in scene.poses.items() if k not in gone},
        supports={k: v for k, v in scene.supports.items() if k not in gone},
        states={k: v for k, v in scene.states.items() if k not in gone},
        absent=tuple(scene.absent) + tuple(n for n in names if n not in scene.absent),
        heights={k: v for k, v in scene.heights.items() if k not in gone})


def initial_state(scene: Scene) -> State:
    """The symbolic state a scene starts in."""
    cat = scene.catalogue
    facts: set[Fact] = {(ROBOT_AT, "start"), (ROBOT_ON, "floor")}
    for name, (rel, sup, _) in scene.supports.items():
        facts.add((IN if rel == "in" else ON, name, sup))
    for name in scene.poses:
        for key, val in scene.states[name].items():
            if val:
                facts.add((STATE_FACT[key], name))
    objects = list(scene.objects)
    for name in scene.absent:
        if cat[name].has("printable"):
            facts.add((ABSENT, name))
            objects.append(name)
    facts |= near_facts(scene)
    return State(facts=frozenset(facts), domain=scene.domain, scene=scene.name,
                 objects=tuple(objects), poses=dict(scene.poses), catalogue=cat)


def near_facts(scene: Scene) -> set[Fact]:
    """Near(a, b) for objects standing on the same level whose footprints are within NEAR_GAP."""
    cat = scene.catalogue
    ground: dict[str, list[str]] = {}
    for n, (rel, sup, _) in scene.supports.items():
        if sup in ("floor", "upper_floor") and cat[n].shape not in ("wall", "door", "switch"):
            ground.setdefault(sup, []).append(n)
    out: set[Fact] = set()
    for names in ground.values():
        for a, b in itertools.combinations(sorted(names), 2):
            if _fp(cat, scene.poses, a).gap(_fp(cat, scene.poses, b)) <= NEAR_GAP:
                out.add((NEAR, a, b))
                out.add((NEAR, b, a))
    return out
