"""Output types of motion refinement: segments, refined steps, refined plans, failures.

JSON schema (`RefinedPlan.to_dict`), read back by `RefinedPlan.from_dict`:

    {"version": 1, "domain", "scene", "goal", "seed",
     "duration": total execution seconds, "stats": {...},
     "initial": GeoState, "final": GeoState,
     "steps": [{"step": tamp Step dict, "start_time": s, "duration": s,
                "after": GeoState,
                "segments": [{"kind": "base"|"arm"|"approach"|"retreat"|"whole_body"|"climb"|"lift"|"hold",
                              "waypoints": [[x, y, yaw, j1..j6], ...], "times": [s, ...] (from the step's start),
                              "level_z": m, "duration": s, "grasp": Grasp | null,
                              "ignored": [names], "method": "straight"|"RRTConnect"|...,
                              "contact": fraction of a lift-off's start that touches the support,
                              "surface": the ramp whose surface the base follows, or null
                                         (optional: then each waypoint's base height and pitch come
                                         from that ramp's pose, planners.surface)}]}]}

GeoState dicts: see planners.geo_state.GeoState.to_dict (q9, level, level_z, grasp,
poses {name: [x, y, z, yaw]}, joints [[name, key, value]], ignored, tilted [[name, 16 numbers]]
(optional: full rest transforms of objects not resting upright)).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planners.blocked import Blocked
from planners.geo_state import GeoState, Grasp
from planners.paths import Path
from tamp.plan import Plan, Step
from tamp.errors import TampError

SCHEMA_VERSION = 1
SEGMENT_KINDS = ("base", "arm", "approach", "retreat", "whole_body", "climb", "lift", "hold")


@dataclass(frozen=True)
class Segment:
    """One continuous robot motion: a piecewise-linear path at one base height (or, `surface`
    naming a ramp, its base resting on that ramp's surface all along), carrying `grasp`."""

    kind: str
    path: Path
    duration: float
    level_z: float = 0.0
    grasp: Grasp | None = None
    ignored: tuple[str, ...] = ()      # objects the robot may touch during it (what it stands on / grasps)
    method: str = ""
    times: tuple[float, ...] = ()      # waypoint times from the segment's start
    contact: float = 0.0               # fraction at the start in contact (a lifted object leaving its support)
    surface: str | None = None         # the ramp the base drives on: height and pitch from its pose, not level_z

    def __post_init__(self):
        if self.kind not in SEGMENT_KINDS:
            raise ValueError(f"segment kind must be one of {SEGMENT_KINDS}, got {self.kind!r}")

    @property
    def held(self) -> str | None:
        return self.grasp.name if self.grasp else None

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "waypoints": self.path.waypoints.round(6).tolist(),
                "times": [round(t, 6) for t in self.times], "level_z": self.level_z,
                "duration": round(self.duration, 6), "grasp": self.grasp.to_dict() if self.grasp else None,
                "ignored": list(self.ignored), "method": self.method,
                "contact": self.contact, "surface": self.surface}

    @staticmethod
    def from_dict(d: dict[str, Any]) -> "Segment":
        return Segment(str(d["kind"]), Path(np.array(d["waypoints"], dtype=float)), float(d["duration"]),
                       float(d.get("level_z", 0.0)), Grasp.from_dict(d["grasp"]) if d.get("grasp") else None,
                       tuple(d.get("ignored", ())), str(d.get("method", "")), tuple(d.get("times", ())),
                       float(d.get("contact", 0.0)),
                       None if d.get("surface") is None else str(d["surface"]))


@dataclass(frozen=True)
class RefinedStep:
    """A symbolic step with the motions that execute it and the geometric state after it."""

    step: Step
    segments: tuple[Segment, ...]
    after: GeoState
    start_time: float = 0.0

    @property
    def duration(self) -> float:
        return float(sum(s.duration for s in self.segments))

    def to_dict(self) -> dict[str, Any]:
        return {"step": self.step.to_dict(), "start_time": round(self.start_time, 6),
                "duration": round(self.duration, 6), "after": self.after.to_dict(),
                "segments": [s.to_dict() for s in self.segments]}

    @staticmethod
    def from_dict(d: dict[str, Any]) -> "RefinedStep":
        return RefinedStep(Step.from_dict(d["step"]), tuple(Segment.from_dict(s) for s in d["segments"]),
                           GeoState.from_dict(d["after"]), float(d.get("start_time", 0.0)))


@dataclass(frozen=True)
class RefinedPlan:
    """A symbolic plan refined into motions; `duration` is its execution time in seconds."""

    plan: Plan
    steps: tuple[RefinedStep, ...]
    initial: GeoState
    seed: int = 0
    stats: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def final(self) -> GeoState:
        return self.steps[-1].after if self.steps else self.initial

    @property
    def duration(self) -> float:
        return float(sum(s.duration for s in self.steps))

    def segments(self):
        for rs in self.steps:
            yield from rs.segments

    def to_dict(self) -> dict[str, Any]:
        return {"version": SCHEMA_VERSION, "domain": self.plan.domain, "scene": self.plan.scene,
                "goal": self.plan.goal, "seed": self.seed, "duration": round(self.duration, 6),
                "stats": self.stats, "initial": self.initial.to_dict(), "final": self.final.to_dict(),
                "plan": self.plan.to_dict(), "steps": [s.to_dict() for s in self.steps]}

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @staticmethod
    def from_dict(d: dict[str, Any]) -> "RefinedPlan":
        if not isinstance(d, dict) or d.get("version") != SCHEMA_VERSION or "steps" not in d:
            raise TampError(f"not a refined plan of schema version {SCHEMA_VERSION} "
                            "(needs 'version', 'initial', 'plan', 'steps')")
        return RefinedPlan(Plan.from_dict(d["plan"]), tuple(RefinedStep.from_dict(s) for s in d["steps"]),
                           GeoState.from_dict(d["initial"]), int(d.get("seed", 0)), dict(d.get("stats", {})))

    @staticmethod
    def from_json(text: str) -> "RefinedPlan":
        try:
            return RefinedPlan.from_dict(json.loads(text))
        except json.JSONDecodeError as e:
            raise TampError(f"refined plan is not valid JSON: {e}") from None


@dataclass(frozen=True)
class RefinementFailure:
    """Why a step could not be refined, and the symbolic fact whose branch the search should prune."""

    step_index: int
    step: Step
    reason: str
    blocked: Blocked | None = None      # what the search should prune (kind, object, level, tool, doors)
    partial: tuple[RefinedStep, ...] = ()  # the steps refined before it
    stats: dict = field(default_factory=dict)   # the refiner's time split up to the failure

    def __bool__(self) -> bool:       # a failure is falsy, a RefinedPlan truthy
        return False

    def __str__(self) -> str:
        return f"step {self.step_index + 1} {self.step}: {self.reason}" + (
            f" [block {self.blocked}]" if self.blocked else "")
