"""Collision and visual geometry for every catalogue shape, in the object's own frame.

The object frame has its origin at the centre of the footprint, on the object's
base (z = 0 where it stands), local x along its length; an openable's door is on
its local +x face. Hollow furniture (cabinets, open boxes, trays, shelves) is made
of slabs so that things fit inside and the arm can reach in. Every part carries a
support role: "on" (things stand on its top face: OnTop), "in" (its top face is a
floor inside a container: Inside) or "solid". A mesh of one's own (shape `mesh`, a
scene file's new object; tamp.meshes) collides as its convex pieces and is drawn as itself. Inflation grows every collision
part by `inflate` on each side (Minkowski sum with a cube), except the top face
of surfaces the robot drives on (floors, the upper level, the lift).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from pydrake.common import MemoryFile
from pydrake.geometry import Box, Convex, Cylinder, InMemoryMesh, Mesh, Shape, Sphere
from pydrake.math import RigidTransform, RotationMatrix

from tamp.catalogue import ObjectType

# Slab thicknesses; they stay within tamp.scenes' inner clearances (3 cm walls,
# 1 cm tray base, 2 cm tray rim) so that placed objects never overlap a wall.
CABINET_WALL = 0.03
BOX_WALL = 0.02
TRAY_BASE = 0.01
TRAY_RIM = 0.015
SHELF_SLAB = 0.02
SHELF_PANEL = 0.01
TABLE_TOP = 0.04
TABLE_LEG = 0.05
FLOOR_THICKNESS = 0.05
DOOR_OPEN_ANGLE = -math.pi / 2   # hinge angle of an open door (swings towards local +x / the room)
DEFAULT_OPENING_HEIGHT = 2.0

ROLES = ("on", "in", "solid")


@dataclass(frozen=True)
class Part:
    """One primitive of an object: shape, pose in the object (or moving-part) frame, support role."""

    name: str
    shape: Shape
    X: RigidTransform
    role: str = "solid"
    collide: bool = True
    visual: bool = True      # drawn (a mesh object's convex pieces collide, its own mesh is drawn)


@dataclass(frozen=True)
class Moving:
    """A part on its own joint (a door on a hinge, a lift platform on a slide).

    `X_OJ` is the joint frame in the object frame; the joint turns (revolute) or
    slides (prismatic) about/along its z axis; `active` is the joint value when
    the state `state` holds (open / up), 0 otherwise.
    """

    kind: str            # "revolute" | "prismatic"
    state: str           # "open" | "up"
    X_OJ: RigidTransform
    active: float
    parts: tuple[Part, ...]

    def value(self, on: bool) -> float:
        return self.active if on else 0.0


@dataclass(frozen=True)
class ObjectGeometry:
    """All geometry of one object: rigid parts and at most one moving part."""

    parts: tuple[Part, ...]
    moving: Moving | None = None

    def all_parts(self) -> tuple[Part, ...]:
        return self.parts + (self.moving.parts if self.moving else ())


def _box(name: str, lo, hi, role: str = "solid", inflate: float = 0.0, keep_top: bool = False,
         collide: bool = True) -> Part:
    """An axis-aligned box from corner `lo` to corner `hi` (object frame), grown by `inflate`."""
    lo = np.asarray(lo, float) - inflate
    hi = np.asarray(hi, float) + inflate
    if keep_top:  # surfaces the robot drives on keep their height
        hi[2] -= inflate
    size = hi - lo
    return Part(name, Box(*size), RigidTransform((lo + hi) / 2), role, collide)


def _plain_box(o: ObjectType, inflate: float, role: str, keep_top: bool = False) -> list[Part]:
    l, w, h = o.size
    return [_box("body", (-l / 2, -w / 2, 0), (l / 2, w / 2, h), role, inflate, keep_top)]


def _cylinder(o: ObjectType, inflate: float) -> list[Part]:
    l, w, h = o.size
    r = max(l, w) / 2 + inflate
    return [Part("body", Cylinder(r, h + 2 * inflate), RigidTransform([0, 0, h / 2]), _role(o))]


def _sphere(o: ObjectType, inflate: float) -> list[Part]:
    r = max(o.size) / 2
    return [Part("body", Sphere(r + inflate), RigidTransform([0, 0, r]), _role(o))]


def _stick(o: ObjectType, inflate: float) -> list[Part]:
    l, w, h = o.size
    if abs(l - w) < 1e-9 and h > l:  # upright (mop): a cylinder standing on its end
        return [Part("body", Cylinder(l / 2 + inflate, h + 2 * inflate), RigidTransform([0, 0, h / 2]))]
    # lying along local x
    rot = RotationMatrix.MakeYRotation(math.pi / 2)
    return [Part("body", Cylinder(max(w, h) / 2 + inflate, l + 2 * inflate), RigidTransform(rot, [0, 0, h / 2]))]


def _role(o: ObjectType) -> str:
    return "on" if o.has("surface") else "solid"


def _cabinet(o: ObjectType, inflate: float) -> ObjectGeometry:
    """Hollow box: bottom, shelves at `levels`, top, back and sides; a hinged door on +x."""
    l, w, h = o.size
    t = CABINET_WALL
    levels = o.levels or (t,)
    hx, hy = l / 2, w / 2
    parts = [_box("bottom", (-hx, -hy, 0), (hx - t, hy, levels[0]), "in", inflate)]
    for i, z in enumerate(levels[1:], start=1):
        parts.append(_box(f"shelf_{i}", (-hx + t, -hy + t, z - SHELF_SLAB), (hx - t, hy - t, z), "in", inflate))
    parts += [
        _box("top", (-hx, -hy, h - t), (hx, hy, h), "on", inflate),
        _box("back", (-hx, -hy, levels[0]), (-hx + t, hy, h - t), "solid", inflate),
        _box("side_left", (-hx + t, hy - t, levels[0]), (hx - t, hy, h - t), "solid", inflate),
        _box("side_right", (-hx + t, -hy, levels[0]), (hx - t, -hy + t, h - t), "solid", inflate),
    ]
    # Door frame = hinge on the front right edge; closed it spans local y, open it
    # turns outwards about z by DOOR_OPEN_ANGLE to stand in front of the cabinet.
    door = _box("door", (-t, 0, 0), (0, w, h - t), "solid", inflate)
    moving = Moving("revolute", "open", RigidTransform([hx, -hy, 0]), DOOR_OPEN_ANGLE, (door,))
    return ObjectGeometry(tuple(parts), moving)


def _open_box(o: ObjectType, inflate: float) -> list[Part]:
    """Open-top container: a floor at levels[0] and four walls."""
    l, w, h = o.size
    t = BOX_WALL
    floor_h = o.levels[0] if o.levels else CABINET_WALL
    hx, hy = l / 2, w / 2
    return [
        _box("bottom", (-hx, -hy, 0), (hx, hy, floor_h), "in", inflate),
        _box("wall_px", (hx - t, -hy, floor_h), (hx, hy, h), "solid", inflate),
        _box("wall_nx", (-hx, -hy, floor_h), (-hx + t, hy, h), "solid", inflate),
        _box("wall_py", (-hx + t, hy - t, floor_h), (hx - t, hy, h), "solid", inflate),
        _box("wall_ny", (-hx + t, -hy, floor_h), (hx - t, -hy + t, h), "solid", inflate),
    ]


def _tray(o: ObjectType, inflate: float) -> list[Part]:
    """A flat base (things stand on it) with a rim of the tray's height."""
    l, w, h = o.size
    t = TRAY_RIM
    hx, hy = l / 2, w / 2
    return [
        _box("base", (-hx, -hy, 0), (hx, hy, TRAY_BASE), "on", inflate),
        _box("rim_px", (hx - t, -hy, TRAY_BASE), (hx, hy, h), "solid", inflate),
        _box("rim_nx", (-hx, -hy, TRAY_BASE), (-hx + t, hy, h), "solid", inflate),
        _box("rim_py", (-hx + t, hy - t, TRAY_BASE), (hx - t, hy, h), "solid", inflate),
        _box("rim_ny", (-hx + t, -hy, TRAY_BASE), (hx - t, -hy + t, h), "solid", inflate),
    ]


def _table(o: ObjectType, inflate: float) -> list[Part]:
    """A top on four legs at the corners: the base can drive partly under it."""
    l, w, h = o.size
    hx, hy = l / 2, w / 2
    parts = [_box("top", (-hx, -hy, h - TABLE_TOP), (hx, hy, h), "on", inflate)]
    inset = 0.03
    for sx in (-1, 1):
        for sy in (-1, 1):
            cx, cy = sx * (hx - inset - TABLE_LEG / 2), sy * (hy - inset - TABLE_LEG / 2)
            parts.append(_box(f"leg_{'p' if sx > 0 else 'n'}{'p' if sy > 0 else 'n'}",
                              (cx - TABLE_LEG / 2, cy - TABLE_LEG / 2, 0),
                              (cx + TABLE_LEG / 2, cy + TABLE_LEG / 2, h - TABLE_TOP), "solid", inflate))
    return parts


def _shelf_unit(o: ObjectType, inflate: float) -> list[Part]:
    """Open shelves at `levels` plus the top, between two side panels and a back panel."""
    l, w, h = o.size
    hx, hy = l / 2, w / 2
    p = SHELF_PANEL
    parts = []
    for i, z in enumerate(o.levels):
        parts.append(_box(f"shelf_{i}", (-hx + p, -hy + p, max(0.0, z - SHELF_SLAB)), (hx, hy - p, z), "on", inflate))
    parts += [
        _box("top", (-hx, -hy, h - SHELF_SLAB), (hx, hy, h), "on", inflate),
        _box("back", (-hx, -hy, 0), (-hx + p, hy, h - SHELF_SLAB), "solid", inflate),
        _box("side_left", (-hx + p, hy - p, 0), (hx, hy, h - SHELF_SLAB), "solid", inflate),
        _box("side_right", (-hx + p, -hy, 0), (hx, -hy + p, h - SHELF_SLAB), "solid", inflate),
    ]
    return parts


def _wall(o: ObjectType, inflate: float) -> list[Part]:
    """A wall slab, split around its door opening (catalogue `opening`: offset, width)."""
    l, w, h = o.size
    hx, hy = l / 2, w / 2
    op = o.get("opening")
    if not op:
        return [_box("body", (-hx, -hy, 0), (hx, hy, h), "solid", inflate)]
    c, half = float(op["offset"]), float(op["width"]) / 2
    top = float(op.get("height", min(DEFAULT_OPENING_HEIGHT, h)))
    parts = [
        _box("left", (-hx, -hy, 0), (c - half, hy, h), "solid", inflate),
        _box("right", (c + half, -hy, 0), (hx, hy, h), "solid", inflate),
    ]
    if top < h:
        parts.append(_box("lintel", (c - half, -hy, top), (c + half, hy, h), "solid", inflate))
    return parts


def _door(o: ObjectType, inflate: float) -> ObjectGeometry:
    """A door leaf hinged at its local (-x, -y) edge; open, it turns into the room (local -y)."""
    l, w, h = o.size
    leaf = _box("leaf", (0, 0, 0), (l, w, h), "solid", inflate)
    return ObjectGeometry((), Moving("revolute", "open", RigidTransform([-l / 2, -w / 2, 0]), DOOR_OPEN_ANGLE, (leaf,)))


def _lift(o: ObjectType, inflate: float) -> ObjectGeometry:
    """A platform on a vertical slide with a scissor column under it (hidden in the floor when down)."""
    l, w, h = o.size
    travel = float(o.get("lift_height", 1.0))
    hx, hy = l / 2, w / 2
    platform = _box("platform", (-hx, -hy, 0), (hx, hy, h), "on", inflate, keep_top=True)
    column = _box("column", (-0.25, -0.25, -travel), (0.25, 0.25, 0), "solid", inflate)
    return ObjectGeometry((), Moving("prismatic", "up", RigidTransform(), travel, (platform, column)))


def _floor(o: ObjectType, inflate: float) -> list[Part]:
    # The floor spans [0, l] x [0, w] (room plus outside); its top stays at z = 0.
    l, w, _ = o.size
    return [_box("body", (-l / 2, -w / 2, -FLOOR_THICKNESS), (l / 2, w / 2, 0), "on", inflate, keep_top=True)]


def _patch(o: ObjectType, inflate: float) -> list[Part]:
    # Dirt and spills lie flat and never block anything: visual only.
    l, w, h = o.size
    return [_box("body", (-l / 2, -w / 2, 0), (l / 2, w / 2, h), "solid", 0.0, collide=False)]


def _switch(o: ObjectType, inflate: float) -> list[Part]:
    # Centred on its mounting height (the scene's z for a switch), flat on the wall.
    l, w, h = o.size
    return [_box("body", (-l / 2, -w / 2, -h / 2), (l / 2, w / 2, h / 2), "solid", inflate)]


@functools.lru_cache(maxsize=256)   # bounded: one hull per mesh shape and inflation (tens per domain)
def _hull_obj(points: tuple[tuple[float, float, float], ...], inflate: float) -> str:
    """OBJ text of the convex hull of `points`, Minkowski-grown by `inflate` (each point moved to the
    8 corners of a cube of half side `inflate`), by Drake's own hull (trimesh's import alone took
    1.1-1.7 s of the first ramp scene's planning)."""
    pts = np.asarray(points, float)
    if inflate > 0:
        offs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float) * inflate
        pts = (pts[:, None, :] + offs[None, :, :]).reshape(-1, 3)
    # the points as a mesh of one face: Drake's Convex takes the hull of every vertex
    cloud = "".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in pts) + "f 1 2 3\n"
    hull = Convex(InMemoryMesh(mesh_file=MemoryFile(cloud, ".obj", "hull_points.obj"))).GetConvexHull()
    lines = [f"v {float(c[0])!r} {float(c[1])!r} {float(c[2])!r}" for c in
             (hull.vertex(i) for i in range(hull.num_vertices()))]
    for f in range(hull.num_faces()):
        e = hull.element(f)
        lines.append("f " + " ".join(str(e.vertex(k) + 1) for k in range(e.num_vertices())))
    return "\n".join(lines) + "\n"


def _wedge_obj(l: float, w: float, h: float, inflate: float) -> str:
    """OBJ text of a wedge (rising along +x), Minkowski-grown by `inflate`."""
    hx, hy = l / 2, w / 2
    return _hull_obj(((-hx, -hy, 0.0), (-hx, hy, 0.0), (hx, -hy, 0.0), (hx, hy, 0.0), (hx, -hy, h), (hx, hy, h)),
                     inflate)


def _ramp(o: ObjectType, inflate: float) -> list[Part]:
    l, w, h = o.size
    mesh = InMemoryMesh(mesh_file=MemoryFile(_wedge_obj(l, w, h, inflate), ".obj", f"ramp_{l}_{w}_{h}_{inflate}.obj"))
    return [Part("wedge", Convex(mesh), RigidTransform(), "on")]


def _mesh(o: ObjectType, inflate: float) -> list[Part]:
    """A mesh of one's own (tamp.meshes.MeshShape, already at rest and sized in the object frame): one
    Convex collision piece per body (grown by `inflate`), and the mesh itself drawn."""
    m = o.get("mesh")
    if m is None:
        raise ValueError(f"object '{o.name}': shape 'mesh' without its mesh (tamp.meshes.load_mesh)")
    tag = f"{o.name}_{m.digest}"
    parts = [Part("mesh", Mesh(InMemoryMesh(mesh_file=MemoryFile(m.obj_text(), ".obj", f"{tag}.obj"))),
                  RigidTransform(), _role(o), collide=False)]
    for k, piece in enumerate(m.pieces):
        text = _hull_obj(piece.vertices, inflate)
        parts.append(Part(f"piece_{k}", Convex(InMemoryMesh(mesh_file=MemoryFile(text, ".obj", f"{tag}_{k}_{inflate}.obj"))),
                          RigidTransform(), _role(o), visual=False))
    return parts


_BUILDERS = {
    "box": lambda o, i: _plain_box(o, i, _role(o), keep_top=o.has("level")),
    "cylinder": _cylinder,
    "sphere": _sphere,
    "stick": _stick,
    "open_box": _open_box,
    "tray": _tray,
    "table": _table,
    "shelf_unit": _shelf_unit,
    "wall": _wall,
    "floor": _floor,
    "patch": _patch,
    "switch": _switch,
    "ramp": _ramp,
    "cabinet": _cabinet,
    "door": _door,
    "lift": _lift,
    "mesh": _mesh,
}


def object_geometry(obj: ObjectType, inflate: float = 0.0) -> ObjectGeometry:
    """The geometry of a catalogue object; collision parts grown by `inflate` metres."""
    if inflate < 0:
        raise ValueError(f"inflate must be >= 0, got {inflate}")
    try:
        build = _BUILDERS[obj.shape]
    except KeyError:
        raise ValueError(f"object '{obj.name}': no geometry for shape '{obj.shape}'; "
                         f"valid: {', '.join(sorted(_BUILDERS))}") from None
    out = build(obj, inflate)
    return out if isinstance(out, ObjectGeometry) else ObjectGeometry(tuple(out))
