"""The geometric world state carried along a refined plan (no pydrake: plain numbers only).

`GeoState` is immutable: robot q9 (x, y, yaw, 6 arm joints), what the robot
stands on and its base height, the held object with its grasp (pose in the
gripper frame, and its riders' poses in its frame, as 4x4 matrices), every
object's resting pose (tamp Pose: centre, base height, yaw), the full rest
transform of the objects that do not rest upright (`tilted`: a sheet stuck flat
on a wall), and the geometric joint states (door open, lift up). Updates return
new states; `key()` is a hashable digest for caches.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np

from drake_scenes.grasps import GRIPPER_OPENING
from tamp.state import Pose

Matrix = tuple[float, ...]   # a 4x4 homogeneous transform, row-major, 16 numbers


def as_matrix(m: Matrix) -> np.ndarray:
    """A Matrix as a 4x4 numpy array."""
    a = np.asarray(m, dtype=float)
    if a.shape != (16,):
        raise ValueError(f"a transform must have 16 numbers (row-major 4x4), got {a.shape}")
    return a.reshape(4, 4)


def to_matrix(a: np.ndarray) -> Matrix:
    a = np.asarray(a, dtype=float)
    if a.shape != (4, 4):
        raise ValueError(f"a transform must be 4x4, got {a.shape}")
    return tuple(float(v) for v in a.reshape(-1))


@dataclass(frozen=True)
class Grasp:
    """A carried object: its pose in the gripper body frame, and its riders' poses in its frame."""

    name: str
    X_GO: Matrix
    riders: tuple[tuple[str, Matrix], ...] = ()
    opening: float = GRIPPER_OPENING           # m between the gripper's pads while it is held

    @property
    def names(self) -> tuple[str, ...]:
        return (self.name,) + tuple(n for n, _ in self.riders)

    def to_dict(self) -> dict:
        return {"name": self.name, "X_GO": list(self.X_GO), "riders": [[n, list(m)] for n, m in self.riders],
                "opening": self.opening}

    @staticmethod
    def from_dict(d: dict) -> "Grasp":
        # plan files from before the fingers moved hold everything with the open gripper
        return Grasp(str(d["name"]), tuple(float(v) for v in d["X_GO"]),
                     tuple((str(n), tuple(float(v) for v in m)) for n, m in d.get("riders", [])),
                     float(d.get("opening", GRIPPER_OPENING)))


def opening_of(grasp: Grasp | None) -> float:
    """The gripper's opening while `grasp` is held (open when nothing is)."""
    return GRIPPER_OPENING if grasp is None else grasp.opening


@dataclass(frozen=True)
class GeoState:
    """Where everything is, geometrically, between two plan steps."""

    q9: tuple[float, ...]
    level: str = "floor"                       # what the robot stands on (floor, stool, lift, upper_floor)
    level_z: float = 0.0                       # base height above the floor
    grasp: Grasp | None = None                 # what the gripper holds
    poses: Mapping[str, Pose] = field(default_factory=dict)        # resting objects (held ones excluded)
    joints: Mapping[tuple[str, str], bool] = field(default_factory=dict)  # (object, 'open'|'up') -> value
    ignored: tuple[str, ...] = ()              # objects the robot may touch (the climbable it stands on)
    # full rest transforms (row-major 4x4) of resting objects that are not upright, sorted by
    # name; their geometry rests there, their Pose keeps the same origin and heading
    tilted: tuple[tuple[str, Matrix], ...] = ()

    def __post_init__(self):
        q = tuple(float(v) for v in self.q9)
        if len(q) != 9 or not all(np.isfinite(q)):
            raise ValueError(f"GeoState.q9 must be 9 finite numbers (x, y, yaw, 6 arm joints), got {self.q9!r}")
        object.__setattr__(self, "q9", q)
        if not isinstance(self.poses, MappingProxyType):
            object.__setattr__(self, "poses", MappingProxyType(dict(self.poses)))
        if not isinstance(self.joints, MappingProxyType):
            object.__setattr__(self, "joints", MappingProxyType(dict(self.joints)))
        items = self.tilted.items() if isinstance(self.tilted, Mapping) else self.tilted
        tilted = tuple(sorted((str(n), to_matrix(as_matrix(m))) for n, m in items))
        stray = [n for n, _ in tilted if n not in self.poses]
        if stray:
            raise ValueError(f"GeoState.tilted names objects with no resting pose: {stray}")
        object.__setattr__(self, "tilted", tilted)
        object.__setattr__(self, "_tilts", dict(tilted))   # (not a field: a look-up for the syncs)

    @property
    def held(self) -> str | None:
        return self.grasp.name if self.grasp else None

    @property
    def q(self) -> np.ndarray:
        return np.array(self.q9)

    @property
    def base(self) -> np.ndarray:
        return np.array(self.q9[:3])

    @property
    def arm(self) -> np.ndarray:
        return np.array(self.q9[3:])

    def tilt(self, name: str) -> np.ndarray | None:
        """The full rest transform (4x4) of `name` when it does not rest upright, else None."""
        m = self._tilts.get(name)
        return None if m is None else as_matrix(m)

    def rest_key(self, name: str) -> tuple:
        """What places `name`'s resting geometry: its Pose and its tilted transform (or None)."""
        return self.poses.get(name), self._tilts.get(name)

    def with_q(self, q9: Sequence[float]) -> "GeoState":
        return replace(self, q9=tuple(float(v) for v in q9))

    def with_level(self, level: str, level_z: float, ignored: Sequence[str] = ()) -> "GeoState":
        return replace(self, level=level, level_z=float(level_z), ignored=tuple(ignored))

    def picked(self, grasp: Grasp) -> "GeoState":
        """The gripper now holds `grasp` (its objects leave their resting poses)."""
        poses = {n: p for n, p in self.poses.items() if n not in grasp.names}
        tilted = tuple((n, m) for n, m in self.tilted if n not in grasp.names)
        return replace(self, grasp=grasp, poses=poses, tilted=tilted)

    def released(self, poses: Mapping[str, Pose], tilted: Mapping[str, Matrix] | None = None) -> "GeoState":
        """The held objects rest at `poses` (one per held object and rider); those in `tilted`
        rest at that full transform (its origin and heading are their Pose)."""
        if self.grasp is None:
            raise ValueError("nothing is held: cannot release")
        missing = [n for n in self.grasp.names if n not in poses]
        if missing:
            raise ValueError(f"release needs a resting pose for {missing}")
        return replace(self, grasp=None, poses={**self.poses, **poses},
                       tilted=self._retilted(poses, tilted or {}))

    def with_poses(self, poses: Mapping[str, Pose]) -> "GeoState":
        """`poses` moved (upright: a moved object loses its tilt)."""
        return replace(self, poses={**self.poses, **poses}, tilted=self._retilted(poses, {}))

    def _retilted(self, moved: Mapping[str, Pose], tilted: Mapping[str, Matrix]) -> tuple:
        """The tilted entries after `moved` objects came to rest, tilted as `tilted` says."""
        keep = [(n, m) for n, m in self.tilted if n not in moved]
        return tuple(keep) + tuple((n, tuple(m)) for n, m in tilted.items())

    def with_joint(self, name: str, key: str, value: bool) -> "GeoState":
        return replace(self, joints={**self.joints, (name, key): bool(value)})

    def env_key(self) -> str:
        """Digest of everything the robot can collide with (poses, joint states, level, held)."""
        h = hashlib.sha256()
        for n in sorted(self.poses):
            h.update(f"{n}:{self.poses[n].as_list()};".encode())
        for k in sorted(self.joints):
            h.update(f"{k}={self.joints[k]};".encode())
        for n, m in self.tilted:
            h.update(f"{n}~{tuple(round(v, 4) for v in m)};".encode())
        h.update(f"{self.level}:{round(self.level_z, 4)}:{self.ignored}".encode())
        if self.grasp:
            h.update(repr((self.grasp.name, tuple(round(v, 4) for v in self.grasp.X_GO),
                           tuple((n, tuple(round(v, 4) for v in m)) for n, m in self.grasp.riders),
                           round(self.grasp.opening, 4))).encode())
        return h.hexdigest()[:20]

    def key(self) -> str:
        """env_key plus the robot configuration (rounded to 0.1 mm / 0.1 mrad)."""
        return self.env_key() + ":" + ",".join(f"{v:.4f}" for v in self.q9)

    def to_dict(self) -> dict:
        return {"q9": list(self.q9), "level": self.level, "level_z": self.level_z,
                "grasp": self.grasp.to_dict() if self.grasp else None,
                "poses": {n: [p.x, p.y, p.z, p.yaw] for n, p in sorted(self.poses.items())},
                "joints": [[n, k, v] for (n, k), v in sorted(self.joints.items())],
                "ignored": list(self.ignored), "tilted": [[n, list(m)] for n, m in self.tilted]}

    @staticmethod
    def from_dict(d: dict) -> "GeoState":
        return GeoState(tuple(d["q9"]), str(d["level"]), float(d["level_z"]),
                        Grasp.from_dict(d["grasp"]) if d.get("grasp") else None,
                        {n: Pose(*map(float, p)) for n, p in d["poses"].items()},
                        {(n, k): bool(v) for n, k, v in d["joints"]}, tuple(d.get("ignored", ())),
                        tuple((str(n), tuple(float(v) for v in m)) for n, m in d.get("tilted", ())))
