"""One skill per action family, and the one registry from schema name to skill.

Each module declares its skills (planners.refine.skills.base.Skill: schemas with argument roles, the
refining function, the oracle's answer and what its failure blocks); `REGISTRY` maps every
schema of both domains to exactly one of them. Adding an action: its schema in
tamp/actions/library.py, its skill in a module here (listed in `_MODULES`), and its
geometric fact where facts are declared (tamp/actions/facts.py). From outside these modules
the same three go through tamp.actions.library.register_schema, tamp.actions.facts.declare_fact
and `register_skill` (tests/drake/test_new_action.py does so).
"""

from __future__ import annotations

from planners.refine.skills import board, door, fuel, level, move, operate, pick, place, press, printer, pull, push, ramp
from planners.blocked import Blocked
from planners.refine.skills.base import Args, Roles, Skill, StepInput

__all__ = ["Args", "REGISTRY", "Roles", "SKILLS", "Skill", "StepInput", "blocked_by", "family", "register_skill", "skill_for", "skill_of",
           "unregister_skill"]

_MODULES = (move, pick, place, press, operate, pull, door, level, ramp, push, board, fuel, printer)
SKILLS: tuple[Skill, ...] = tuple(s for m in _MODULES for s in m.SKILLS)


def _registry(skills: tuple[Skill, ...]) -> dict[str, Skill]:
    out: dict[str, Skill] = {}
    for s in skills:
        for name in s.schemas:
            if name in out:
                raise ValueError(f"schema {name} is claimed by skills {out[name].name!r} and {s.name!r}")
            out[name] = s
    return out


REGISTRY: dict[str, Skill] = _registry(SKILLS)


def register_skill(skill: Skill) -> Skill:
    """Add a skill outside this package (an extension's, a test's) for schemas no skill refines
    yet (register the schemas first: a Skill checks its roles against them)."""
    taken = [n for n in skill.schemas if n in REGISTRY]
    if taken:
        raise ValueError(f"schemas {taken} have a skill already")
    REGISTRY.update({n: skill for n in skill.schemas})
    return skill


def unregister_skill(skill: Skill) -> None:
    """Undo register_skill; the built-in skills stay."""
    if skill in SKILLS:
        raise ValueError(f"skill {skill.name} is built in")
    for n in skill.schemas:
        if REGISTRY.get(n) is skill:
            del REGISTRY[n]


def skill_for(action: str) -> Skill | None:
    """The skill that refines schema `action` (None for a name that is no schema)."""
    return REGISTRY.get(action)


def family(action: str) -> str:
    """The family of a schema name ('unsupported' for actions without a refiner)."""
    s = REGISTRY.get(action)
    return s.family if s is not None else "unsupported"


def skill_of(step) -> Skill:
    """The skill of a step; a step of no schema is a failure the search blocks everywhere."""
    s = REGISTRY.get(step.action)
    if s is None:
        from planners.blocked import Blocked, Kind, StepFailure
        raise StepFailure(f"no motion refiner for action {step.action}", Blocked(Kind.UNREFINABLE, action=step.action))
    return s


def blocked_by(step, sym) -> Blocked:
    """The fact an IK failure of manipulation `step` blocks in symbolic state `sym` (the robot
    standing where `sym` has it)."""
    return skill_of(step).blocked(step, sym.robot_on())
