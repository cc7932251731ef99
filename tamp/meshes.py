"""Meshes of one's own for a scene file's new objects: a file read with trimesh, checked to be a closed
solid, turned into its most probable resting pose, sized, and cut into convex collision pieces.

trimesh is imported here, and only when a scene file names a mesh, so scenes without meshes never pay
its import (~1-2 s). The result, a `MeshShape`, holds plain tuples and lives in the object's catalogue
entry (`ObjectType.get("mesh")`): the symbolic layer sees an object of its resting size like any
other, and `drake_scenes.shapes` gives Drake one Convex shape per piece (nothing here imports Drake).

The object frame is the catalogue's: origin at the centre of the footprint on the object's base (z = 0
where it rests), local x along the longer side of its footprint. Convex pieces: the convex hull of each
connected body of the mesh (no approximate convex decomposition is available offline), so a concave
body (a bowl, an L-shaped bracket made as one body) collides as its hull; model such a thing as
several bodies in one file to keep its hollows.
"""

from __future__ import annotations

import functools
import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

SUFFIXES = (".obj", ".stl", ".glb")
MAX_EXTENT = 10.0          # metres: a mesh larger than a room across is a unit mistake (millimetres?)
MIN_EXTENT = 1e-4          # metres: below this a side is degenerate

Vec3 = tuple[float, float, float]


class MeshError(ValueError):
    """A mesh file that cannot serve as a solid object (the message names what is wrong and what is valid)."""


@dataclass(frozen=True)
class ConvexPiece:
    """One convex collision piece in the object frame: its hull's vertices and triangles."""

    vertices: tuple[Vec3, ...]
    faces: tuple[tuple[int, int, int], ...]


@dataclass(frozen=True)
class MeshShape:
    """A mesh ready for a scene: at rest, sized, centred in the object frame, with convex pieces."""

    source: str                          # the file, resolved
    digest: str                          # first 16 hex digits of the SHA-256 of its bytes
    size: Vec3                           # [l, w, h] at rest, metres
    scale: Vec3                          # per-axis factors applied (after the resting rotation)
    pose_probability: float              # trimesh's probability of the resting pose chosen (the largest)
    vertices: tuple[Vec3, ...] = field(repr=False, default=())
    faces: tuple[tuple[int, int, int], ...] = field(repr=False, default=())
    pieces: tuple[ConvexPiece, ...] = field(repr=False, default=())

    def obj_text(self) -> str:
        """The whole mesh (at rest, sized) as Wavefront OBJ text."""
        return obj_text(self.vertices, self.faces)


def obj_text(vertices: Sequence[Sequence[float]], faces: Sequence[Sequence[int]]) -> str:
    """Vertices and 0-based triangles as Wavefront OBJ text."""
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in vertices]
    lines += ["f " + " ".join(str(int(i) + 1) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


def file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def check_size(size) -> Vec3 | None:
    """`size` as three positive finite metres, or None when absent; a MeshError otherwise."""
    if size is None:
        return None
    ok = isinstance(size, (list, tuple)) and len(size) == 3 and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0 for v in size)
    if not ok:
        raise MeshError(f"size must be [l, w, h], three positive numbers of metres (the object at rest), "
                        f"got {size!r}")
    return tuple(float(v) for v in size)


def load_mesh(path: str | Path, size: Sequence[float] | None = None) -> MeshShape:
    """Read a mesh file (OBJ, STL or GLB), check that it is a closed solid, rest it in its most probable
    stable pose, align its footprint with the axes (longer side along x), scale it to `size` [l, w, h]
    at rest (per axis; its own extents in metres when `size` is None) and cut it into convex pieces.
    Every problem is a MeshError saying what is wrong and what is valid."""
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise MeshError(f"'{p.name}' is not a mesh file this reads; valid: {', '.join(s[1:].upper() for s in SUFFIXES)} "
                        f"({', '.join(SUFFIXES)})")
    if not p.is_file():
        raise MeshError(f"mesh file not found: {p} (a path is relative to the scene file's folder)")
    want = check_size(size)
    return _load(str(p.resolve()), file_digest(p), want)


@functools.lru_cache(maxsize=64)
def _load(path: str, digest: str, size: Vec3 | None) -> MeshShape:
    import numpy as np
    import trimesh

    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as e:  # noqa: BLE001 - every loader raises its own types
        raise MeshError(f"cannot be read as a mesh ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}); "
                        "give an OBJ, STL or GLB file of triangles") from None
    if not isinstance(mesh, trimesh.Trimesh) or mesh.is_empty or len(mesh.faces) == 0:
        raise MeshError("holds no triangles: give a closed (watertight) triangle mesh")
    if not mesh.is_watertight:
        open_edges = len(trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1))
        raise MeshError(f"is not a closed solid: not watertight ({open_edges} edge(s) belong to one face only); "
                        "give a watertight mesh (every edge shared by two faces)")
    if not mesh.is_winding_consistent:
        raise MeshError("is not a valid solid: its faces' winding is inconsistent; give a mesh whose faces "
                        "all turn the same way")
    if mesh.volume < 0:
        mesh.invert()                     # faces turned inwards: the same solid
    if not mesh.is_volume or mesh.volume <= 0:
        raise MeshError("is not a valid solid (no positive enclosed volume); give a watertight mesh of a solid")
    transforms, probs = trimesh.poses.compute_stable_poses(mesh)
    mesh.apply_transform(transforms[0])
    # footprint aligned with the axes, the longer side along x
    T2, ext = trimesh.bounds.oriented_bounds_2D(mesh.vertices[:, :2])
    T = np.eye(4)
    T[:2, :2], T[:2, 3] = T2[:2, :2], T2[:2, 2]
    mesh.apply_transform(T)
    if ext[1] > ext[0] + 1e-12:
        mesh.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, [0, 0, 1]))
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    extents = mesh.extents
    if min(extents) < MIN_EXTENT:
        raise MeshError(f"is flat at rest (extents {_fmt(extents)} m); give a solid with some thickness")
    if size is None:
        if max(extents) > MAX_EXTENT:
            raise MeshError(f"is {max(extents):.4g} m across (a file in millimetres?); give size: [l, w, h] in "
                            f"metres, or a mesh at most {MAX_EXTENT:g} m across")
        scale = (1.0, 1.0, 1.0)
    else:
        scale = tuple(float(s / e) for s, e in zip(size, extents))
        mesh.apply_transform(np.diag([*scale, 1.0]))
    lo, hi = mesh.bounds
    out_size = tuple(float(v) for v in (hi - lo)) if size is None else size
    bodies = mesh.split(only_watertight=False) if mesh.body_count > 1 else [mesh]
    pieces = []
    for body in sorted(bodies, key=lambda b: tuple(np.round(b.bounds[0], 9))):
        hull = body.convex_hull
        pieces.append(ConvexPiece(_vertices(hull.vertices), _faces(hull.faces)))
    return MeshShape(path, digest, out_size, scale, float(probs[0]), _vertices(mesh.vertices), _faces(mesh.faces),
                     tuple(pieces))


def _vertices(v) -> tuple[Vec3, ...]:
    return tuple((float(x), float(y), float(z)) for x, y, z in v)


def _faces(f) -> tuple[tuple[int, int, int], ...]:
    return tuple((int(a), int(b), int(c)) for a, b, c in f)


def _fmt(v) -> str:
    return " x ".join(f"{float(x):.4g}" for x in v)


__all__ = ["SUFFIXES", "MAX_EXTENT", "MeshError", "ConvexPiece", "MeshShape", "obj_text", "check_size", "load_mesh"]
