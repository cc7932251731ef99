"""A Skill: how the refiner turns the steps of a family of action schemas into motions.

A skill names the schemas it refines with the part each parameter plays (`Roles`: the target
the hand or base goes to, what it rests on or is put on, the held tool), the geometric facts
those schemas rest on (read off the schemas' static conditions), the function that refines a
step (`run(refiner, step, args)`, calling the helper of its job: `refiner.manip`,
`refiner.levels`, ...), the oracle's IK answer a manipulation starts from (`ask(cx, state, args,
level)` over the StepContext) and the fact that answer's failure blocks (`blocks`). The
manipulation motions read what differs between skills from the skill's fields (`tip`,
`relation`, `wall`, ...), never from the schema's name. planners.refine.skills.REGISTRY maps every schema name to one skill.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from planners.blocked import Blocked, Kind, StepFailure
from tamp.actions.library import BY_NAME
from tamp.plan import Step
from tamp.state import State

if TYPE_CHECKING:      # the refiner imports the registry; skills only call its helpers
    from drake_scenes.reach import ReachAnswer
    from planners.geo_state import GeoState
    from planners.refine import Refiner
    from planners.refine.context import StepContext


@dataclass(frozen=True)
class Roles:
    """Which parameter of a schema (its name without '?') plays which part in a skill.

    `target`: what the hand or the base goes to (the object picked, the switch pressed, the
    place driven to); `support`: what the target rests on, is put on / in / against (a wall),
    or is set down near; `tool`: the held tool that does the work."""

    target: str
    support: str | None = None
    tool: str | None = None


@dataclass(frozen=True)
class Args:
    """A step's arguments by role (`Roles` bound to the step's objects)."""

    target: str
    support: str | None = None
    tool: str | None = None


@dataclass(frozen=True)
class StepInput:
    """The step being refined, with the plan around it: its index, the plan's steps, the
    symbolic states before every step (and after the last) and the geometric state now."""

    index: int
    steps: Sequence[Step]
    syms: Sequence[State]
    geo: GeoState

    @property
    def step(self) -> Step:
        return self.steps[self.index]

    @property
    def sym(self) -> State:
        return self.syms[self.index]

    @property
    def sym_after(self) -> State:
        return self.syms[self.index + 1]


Run = Callable[["Refiner", StepInput, Args], "tuple[list, GeoState]"]
Ask = Callable[["StepContext", State, Args, str], "ReachAnswer"]
Blocks = Callable[[Args, str], Blocked]


def _unrefined(ref: Refiner, s: StepInput, a: Args) -> tuple[list, GeoState]:
    raise StepFailure(f"no motion refiner for action {s.step.action} yet",
                      Blocked(Kind.UNREFINABLE, action=s.step.action))


@dataclass(frozen=True)
class Skill:
    """How one family of schemas is refined (see the module's docstring).

    `family`: the kind of step for the search's blocking policy and the manipulation motions
    (move, pick, place, press, operate, door, push, level, ramp, fuel, print); `tip`: a held
    tool works with its far end (an operate, a press with a reach extender); `relation`: a
    place's ON / IN onto a support; `wall`: laid flat against a wall; `floor_spot`: set down on
    the floor by something (more spots are tried); `bin_drop`: let go above a bin's rim;
    `pulls`: the held stick drags the target off its support; `transparent`: a move's
    look-ahead passes over this step to the manipulation after it (a door, climbing up)."""

    name: str
    family: str
    schemas: Mapping[str, Roles]
    run: Run = _unrefined
    ask: Ask | None = None
    blocks: Blocks | None = None
    why: Callable[[Args, str], str] | None = None
    tip: bool = False
    relation: str | None = None
    wall: bool = False
    floor_spot: bool = False
    bin_drop: bool = False
    pulls: bool = False
    transparent: bool = False
    doc: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        for name, roles in self.schemas.items():
            schema = BY_NAME.get(name)
            if schema is None:
                raise ValueError(f"skill {self.name}: no schema {name!r}")
            for role in (roles.target, roles.support, roles.tool):
                if role is not None and "?" + role not in schema.params:
                    raise ValueError(f"skill {self.name}: schema {name} has no parameter ?{role}")

    def args(self, step: Step) -> Args:
        """The step's arguments by role."""
        roles = self.schemas[step.action]
        params = BY_NAME[step.action].params
        pick = lambda r: None if r is None else step.args[params.index("?" + r)]  # noqa: E731
        return Args(pick(roles.target), pick(roles.support), pick(roles.tool))

    def works_with_tip(self, holding: bool) -> bool:
        """Whether a step works with the far end of the held tool rather than the fingertips."""
        return holding and self.tip

    def facts(self) -> frozenset[str]:
        """The geometric facts (g_* static conditions) its schemas rest on."""
        return frozenset(a[0] for n in self.schemas for a in BY_NAME[n].static if a[0].startswith("g_"))

    def answer(self, cx: StepContext, st: State, step: Step, level: str) -> ReachAnswer:
        """The oracle's IK answer this manipulation starts from in state `st`; a StepFailure
        blocking `blocks` when there is none."""
        if self.ask is None:
            raise StepFailure(f"no manipulation refiner for {step.action}",
                              Blocked(Kind.UNREFINABLE, action=step.action))
        a = self.args(step)
        ans = self.ask(cx, st, a, level)
        if not ans.ok or ans.solution is None:
            raise StepFailure(self.why(a, level) if self.why else f"IK found no solution for {step}",
                              self.blocked(step, level))
        return ans

    def blocked(self, step: Step, level: str) -> Blocked:
        """The fact an IK failure of this manipulation blocks (the robot standing on `level`)."""
        a = self.args(step)
        if self.blocks is None:
            return Blocked(Kind.CANNOT_REACH, obj=a.target, level=level, tool=a.tool)
        return self.blocks(a, level)

    def refine(self, ref: Refiner, s: StepInput) -> tuple[list, GeoState]:
        """The motions of step `s` and the geometric state after them."""
        return self.run(ref, s, self.args(s.step))


def roles(names: Sequence[str] | str, target: str, support: str | None = None, tool: str | None = None
          ) -> dict[str, Roles]:
    """The same Roles for each of `names` (a schema name or several)."""
    names = [names] if isinstance(names, str) else list(names)
    r = Roles(target, support, tool)
    return {n: r for n in names}


def merge(*parts: Mapping[str, Any]) -> dict[str, Any]:
    """One mapping of several (schema name -> Roles), refusing a name given twice."""
    out: dict[str, Any] = {}
    for p in parts:
        for k, v in p.items():
            if k in out:
                raise ValueError(f"schema {k} given twice")
            out[k] = v
    return out
