"""Goals as constraints over the symbolic state, and the domains' canonical goals.

Constraint syntax (one string each, as in the domain files or a structured
goal file):

    in(milk, fridge)              a fact that must hold
    not open(fridge)              a fact that must not hold
    stuck(paper, ?wall)           some member of class `wall` fills the slot
    on(?, paper)                  some object fills the slot
    forall fruit: in(*, cupboard) one constraint per member of `fruit` in the scene
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

from tamp.catalogue import Catalogue, load_catalogue
from tamp.errors import GoalError, suggest
from tamp.state import Fact, State

# Predicates a goal may constrain, with their arity.
GOAL_PREDICATES = {
    "in": 2, "on": 2, "near": 2, "open": 1, "switched_on": 1, "dirty": 1, "sticky": 1,
    "stuck": 2, "fueled": 1, "cut": 1, "welded": 1, "painted": 1, "drilled": 1,
    "driven": 2, "fixed": 2, "holding": 1, "up": 1,
}

_RX = re.compile(r"^\s*(?:forall\s+(?P<cls>\w+)\s*:\s*)?(?P<neg>not\s+)?(?P<pred>\w+)\s*\((?P<args>[^()]*)\)\s*$")


@dataclass(frozen=True)
class Constraint:
    """One grounded goal condition; an argument '?cls' or '?' is existential."""

    predicate: str
    args: tuple[str, ...]
    negated: bool = False

    def __str__(self) -> str:
        return f"{'not ' if self.negated else ''}{self.predicate}({', '.join(self.args)})"

    def candidates(self, state: State) -> list[Fact]:
        """Facts of the state that satisfy the positive form of this constraint."""
        cat = state.catalogue
        out = []
        for f in state.matching(self.predicate):
            if len(f) - 1 != len(self.args):
                continue
            if all(_arg_ok(a, v, cat) for a, v in zip(self.args, f[1:])):
                out.append(f)
        return out

    def holds(self, state: State) -> bool:
        found = bool(self.candidates(state))
        return not found if self.negated else found

    @property
    def objects(self) -> tuple[str, ...]:
        return tuple(a for a in self.args if not a.startswith("?"))


def _arg_ok(pattern: str, value: str, cat: Catalogue | None) -> bool:
    if pattern == "?":
        return True
    if pattern.startswith("?"):
        return cat is not None and value in cat.classes.get(pattern[1:], ())
    return pattern == value


@dataclass(frozen=True)
class Goal:
    """A goal for one scene: its text and grounded constraints (all must hold).

    `requires`: objects the goal names as its instruments ("tape the poster to the wall" requires
    tape); a plan for the goal must use each of them (tamp/instruments.py). Empty: the planner
    chooses the tools.
    """

    text: str
    constraints: tuple[Constraint, ...]
    key: str = ""
    requires: tuple[str, ...] = ()

    def satisfied(self, state: State) -> bool:
        return all(c.holds(state) for c in self.constraints)

    def unsatisfied(self, state: State) -> list[Constraint]:
        return [c for c in self.constraints if not c.holds(state)]

    @property
    def objects(self) -> tuple[str, ...]:
        """Objects the goal names (after class expansion)."""
        seen: dict[str, None] = {}
        for c in self.constraints:
            for o in c.objects:
                seen[o] = None
        return tuple(seen)


@dataclass(frozen=True)
class GoalSpec:
    """A domain's canonical goal before grounding in a scene."""

    key: str
    text: str
    constraints: tuple[str, ...]


@functools.cache
def canonical_goals(domain: str) -> dict[str, GoalSpec]:
    """The 8 goals of `domain`, keyed by id, in file order."""
    from tamp.yaml_io import load_yaml
    from tamp.catalogue import data_dir
    raw = load_yaml((data_dir() / domain / "domain.yaml").read_text())
    return {k: GoalSpec(k, v["text"], tuple(v["constraints"])) for k, v in raw["goals"].items()}


def parse_constraint(text: str, cat: Catalogue, present: tuple[str, ...] | None = None) -> list[Constraint]:
    """Parse one constraint string into grounded constraints (a forall expands)."""
    m = _RX.match(text)
    if not m:
        raise GoalError(f"cannot read constraint '{text}'; expected e.g. 'in(milk, fridge)', "
                        "'not open(fridge)', 'forall fruit: in(*, cupboard)'")
    pred = m.group("pred")
    if pred not in GOAL_PREDICATES:
        raise GoalError(f"unknown relation '{pred}' in '{text}'" + suggest(pred, GOAL_PREDICATES)
                        + f"; valid relations: {', '.join(sorted(GOAL_PREDICATES))}")
    args = tuple(a.strip() for a in m.group("args").split(",") if a.strip())
    if len(args) != GOAL_PREDICATES[pred]:
        raise GoalError(f"'{pred}' takes {GOAL_PREDICATES[pred]} argument(s), got {len(args)} in '{text}'")
    cls = m.group("cls")
    for a in args:
        if a in ("?", "*"):
            continue
        if a.startswith("?"):
            if a[1:] not in cat.classes:
                raise GoalError(f"unknown class '{a[1:]}' in '{text}'" + suggest(a[1:], cat.classes)
                                + f"; classes: {', '.join(sorted(cat.classes))}")
            continue
        if a not in cat:
            raise GoalError(f"unknown object '{a}' in '{text}' for domain '{cat.domain}'"
                            + suggest(a, cat.objects))
        if present is not None and a not in present:
            raise GoalError(f"the goal needs '{a}', which is absent from this scene")
    if cls is None:
        if "*" in args:
            raise GoalError(f"'*' needs a 'forall <class>:' prefix in '{text}'")
        return [Constraint(pred, args, bool(m.group("neg")))]
    if cls not in cat.classes:
        raise GoalError(f"unknown class '{cls}' in '{text}'" + suggest(cls, cat.classes)
                        + f"; classes: {', '.join(sorted(cat.classes))}")
    members = [o for o in cat.classes[cls] if present is None or o in present]
    if not members:
        raise GoalError(f"no {cls} is present in this scene, so '{text}' names nothing")
    return [Constraint(pred, tuple(o if a == "*" else a for a in args), bool(m.group("neg")))
            for o in members]


def ground_goal(spec_or_constraints: GoalSpec | list[str], state: State, text: str = "") -> Goal:
    """Ground constraint strings in a state's scene (class words -> its members)."""
    cat = state.catalogue if state.catalogue is not None else load_catalogue(state.domain)
    present = state.objects
    if isinstance(spec_or_constraints, GoalSpec):
        items, text, key = list(spec_or_constraints.constraints), spec_or_constraints.text, spec_or_constraints.key
    else:
        items, key = list(spec_or_constraints), ""
    out: list[Constraint] = []
    for c in items:
        out.extend(parse_constraint(c, cat, present))
    return Goal(text=text or "; ".join(items), constraints=tuple(out), key=key)
