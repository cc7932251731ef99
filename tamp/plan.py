"""Plan and Step: a sequence of grounded actions with nominal durations, JSON (de)serialisable."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

from tamp.errors import TampError


@dataclass(frozen=True)
class Step:
    """One grounded action: schema name, its arguments and a nominal duration in seconds."""

    action: str
    args: tuple[str, ...]
    duration: float
    verb: str = ""          # the user-facing action word (pick, place on, climb up...)

    def __str__(self) -> str:
        return f"{self.action}({', '.join(self.args)})"

    def to_dict(self) -> dict[str, Any]:
        return {"action": self.action, "args": list(self.args), "duration": self.duration, "verb": self.verb}

    @staticmethod
    def from_dict(raw: dict[str, Any]) -> Step:
        try:
            return Step(str(raw["action"]), tuple(str(a) for a in raw["args"]), float(raw["duration"]),
                        str(raw.get("verb", "")))
        except (KeyError, TypeError, ValueError) as e:
            raise TampError(f"bad plan step {raw!r}: needs action, args, duration ({e})") from None


@dataclass(frozen=True)
class Plan:
    """A symbolic plan for one (domain, scene, goal); cost is the summed duration."""

    steps: tuple[Step, ...]
    domain: str = ""
    scene: str = ""
    goal: str = ""
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def cost(self) -> float:
        return round(sum(s.duration for s in self.steps), 6)

    def __len__(self) -> int:
        return len(self.steps)

    def to_dict(self) -> dict[str, Any]:
        return {"domain": self.domain, "scene": self.scene, "goal": self.goal, "cost": self.cost,
                "steps": [s.to_dict() for s in self.steps], "meta": self.meta}

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @staticmethod
    def from_dict(raw: dict[str, Any]) -> Plan:
        if not isinstance(raw, dict) or not isinstance(raw.get("steps"), list):
            raise TampError("a plan must be a JSON object with a 'steps' list")
        return Plan(tuple(Step.from_dict(s) for s in raw["steps"]), str(raw.get("domain", "")),
                    str(raw.get("scene", "")), str(raw.get("goal", "")), dict(raw.get("meta", {})))

    @staticmethod
    def from_json(text: str) -> Plan:
        try:
            raw = json.loads(text)
        except json.JSONDecodeError as e:
            raise TampError(f"plan is not valid JSON: {e}") from None
        return Plan.from_dict(raw)
