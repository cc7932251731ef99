"""The object catalogue of a domain: names, sizes, shapes, properties, layout.

Loaded from `tamp/data/<domain>/domain.yaml`, the single source of truth for
object names.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from tamp.yaml_io import load_yaml

from tamp.errors import CatalogueError, suggest

DOMAINS = ("home", "factory")

SHAPES = frozenset({
    "box", "cylinder", "sphere", "cabinet", "shelf_unit", "open_box", "tray", "table",
    "wall", "floor", "door", "patch", "switch", "stick", "lift", "ramp",
    "mesh",      # a scene file's new object made from a mesh file (tamp.meshes; ObjectType.get("mesh"))
})

# Every property a catalogue may give an object; the action schemas read them.
PROPERTIES = frozenset({
    "movable", "surface", "container", "openable", "switchable", "applicable", "cleaner",
    "cleanable", "stickable", "heavy", "printable", "drivable", "needs_hole", "drillable",
    "fuel", "fuelable", "cuttable", "cutter", "weldable", "paintable", "liftable", "oily",
    "climbable", "reach_extender", "pushable", "carrier", "wall", "level", "ramp",
    "printer", "assembly", "not_oil", "driller", "welder", "painter", "nail_driver",
    "screw_driver",
})

STATE_KEYS = frozenset({"open", "switched_on", "dirty", "up"})


@dataclass(frozen=True)
class ObjectType:
    """One object of a domain as the catalogue describes it."""

    name: str
    shape: str
    size: tuple[float, float, float]
    properties: frozenset[str]
    fixed: bool = False
    tool: bool = False
    states: tuple[tuple[str, bool], ...] = ()
    words: tuple[str, ...] = ()
    cls: str | None = None
    color: tuple[float, ...] = (0.7, 0.7, 0.7, 1.0)
    levels: tuple[float, ...] = ()
    extra: tuple[tuple[str, Any], ...] = ()

    def has(self, prop: str) -> bool:
        return prop in self.properties

    def get(self, key: str, default: Any = None) -> Any:
        """Shape-specific extra fields (opening, climb_height, lift_height...)."""
        return dict(self.extra).get(key, default)

    @property
    def display_name(self) -> str:
        return self.name.replace("_", " ")


@dataclass(frozen=True)
class Placement:
    """Where a fixed object stands: footprint centre, yaw (degrees), support."""

    at: tuple[float, float]
    yaw: float = 0.0
    on: str = "floor"
    height: float | None = None


@dataclass(frozen=True)
class Catalogue:
    """A domain's objects, classes and fixed layout."""

    domain: str
    objects: dict[str, ObjectType]
    classes: dict[str, tuple[str, ...]]
    layout: dict[str, Placement]
    room: dict[str, Any]
    robot_start: dict[str, Any]
    path: str = field(default="", compare=False)

    def __getitem__(self, name: str) -> ObjectType:
        try:
            return self.objects[name]
        except KeyError:
            raise CatalogueError(
                f"unknown object '{name}' in domain '{self.domain}'"
                + suggest(name, self.objects)
            ) from None

    def __contains__(self, name: str) -> bool:
        return name in self.objects

    def class_of(self, name: str) -> list[str]:
        """Classes (fruit, cube, wall...) that an object belongs to."""
        return [c for c, members in self.classes.items() if name in members]

    @property
    def tools(self) -> list[str]:
        return [n for n, o in self.objects.items() if o.tool]


def data_dir() -> Path:
    """The folder holding the shipped domain and scene files."""
    return Path(str(resources.files("tamp") / "data"))


def _check_domain(domain: str) -> None:
    if domain not in DOMAINS:
        raise CatalogueError(f"unknown domain '{domain}'; valid domains: {', '.join(DOMAINS)}"
                             + suggest(domain, DOMAINS))


def _object(name: str, raw: dict, path: str) -> ObjectType:
    if not isinstance(raw, dict):
        raise CatalogueError(f"{path}: object '{name}' must be a mapping")
    shape = raw.get("shape")
    if shape not in SHAPES:
        raise CatalogueError(f"{path}: object '{name}': unknown shape '{shape}'; valid: "
                             f"{', '.join(sorted(SHAPES))}")
    if shape == "mesh" and not hasattr(raw.get("mesh"), "pieces"):
        raise CatalogueError(f"{path}: object '{name}': shape 'mesh' comes from a mesh file: give "
                             "mesh: path/to/file.obj (OBJ, STL or GLB) in a scene file's new_objects")
    size = raw.get("size")
    if not (isinstance(size, list) and len(size) == 3 and all(isinstance(v, (int, float)) for v in size)):
        raise CatalogueError(f"{path}: object '{name}': size must be [l, w, h] in metres")
    props = frozenset(raw.get("properties", []))
    bad = props - PROPERTIES
    if bad:
        b = sorted(bad)[0]
        raise CatalogueError(f"{path}: object '{name}': unknown property '{b}'" + suggest(b, PROPERTIES))
    states = raw.get("states", {}) or {}
    for k in states:
        if k not in STATE_KEYS:
            raise CatalogueError(f"{path}: object '{name}': unknown state '{k}'; valid: "
                                 f"{', '.join(sorted(STATE_KEYS))}")
    color = tuple(float(c) for c in raw.get("color", [0.7, 0.7, 0.7]))
    if len(color) == 3:
        color = color + (1.0,)
    known = {"shape", "size", "properties", "fixed", "tool", "states", "words", "class", "color", "levels"}
    extra = tuple(sorted((k, v) for k, v in raw.items() if k not in known))
    return ObjectType(
        name=name, shape=shape, size=tuple(float(v) for v in size), properties=props,
        fixed=bool(raw.get("fixed", False)), tool=bool(raw.get("tool", False)),
        states=tuple(sorted((k, bool(v)) for k, v in states.items())),
        words=tuple(raw.get("words", [])), cls=raw.get("class"), color=color,
        levels=tuple(float(v) for v in raw.get("levels", [])), extra=extra,
    )


def load_catalogue_file(path: Path) -> Catalogue:
    """Parse and check one domain file."""
    try:
        raw = load_yaml(path.read_text())
    except yaml.YAMLError as e:
        raise CatalogueError(f"{path}: not valid YAML: {e}") from None
    objects = {n: _object(n, o, str(path)) for n, o in raw.get("objects", {}).items()}
    classes = {c: tuple(m) for c, m in (raw.get("classes") or {}).items()}
    for n, o in objects.items():
        if o.cls:
            classes.setdefault(o.cls, ())
            if n not in classes[o.cls]:
                classes[o.cls] = classes[o.cls] + (n,)
    for c, members in classes.items():
        for m in members:
            if m not in objects:
                raise CatalogueError(f"{path}: class '{c}' names unknown object '{m}'" + suggest(m, objects))
    layout = {}
    for n, p in (raw.get("layout") or {}).items():
        if n not in objects:
            raise CatalogueError(f"{path}: layout names unknown object '{n}'" + suggest(n, objects))
        layout[n] = Placement(at=tuple(float(v) for v in p["at"]), yaw=float(p.get("yaw", 0.0)),
                              on=p.get("on", "floor"), height=p.get("height"))
    return Catalogue(domain=raw["domain"], objects=objects, classes=classes, layout=layout,
                     room=raw.get("room", {}), robot_start=raw.get("robot_start", {}), path=str(path))


@functools.cache
def load_catalogue(domain: str) -> Catalogue:
    """The shipped catalogue of `domain` ('home' or 'factory')."""
    _check_domain(domain)
    return load_catalogue_file(data_dir() / domain / "domain.yaml")
