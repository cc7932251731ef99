"""The action-schema language: typed-by-predicate parameters, symbolic conditions and effects.

An atom is a tuple of strings; an argument starting with '?' is a parameter, '*'
(only in `neg` and `delete`) matches anything. `static` atoms are facts that no
action changes: object properties from the catalogue and geometric facts from the
oracle. The same schema drives our grounding and the PDDL export.
"""

from __future__ import annotations

from dataclasses import dataclass

Atom = tuple[str, ...]


@dataclass(frozen=True)
class Schema:
    """One action schema (a variant of a robot action for one configuration)."""

    name: str                       # unique, also the PDDL action name
    verb: str                       # user-facing action (pick, place on, climb up...)
    params: tuple[str, ...]
    pre: tuple[Atom, ...]           # fluent facts that must hold (bind parameters, in order)
    static: tuple[Atom, ...]        # static facts that must hold
    neg: tuple[Atom, ...] = ()      # fluent facts that must not hold ('*' = none may match)
    add: tuple[Atom, ...] = ()
    delete: tuple[Atom, ...] = ()   # '*' deletes every matching fact
    duration: float = 1.0           # nominal seconds
    pose: tuple[str, ...] = ()      # pose update: (kind, ?obj, relation, ?support[, ?near])

    def __post_init__(self):
        bound = {a for at in self.pre + self.static for a in at[1:] if a.startswith("?")}
        missing = [p for p in self.params if p not in bound]
        if missing:
            raise ValueError(f"schema {self.name}: parameters {missing} are bound by no condition")
        used = {a for at in self.neg + self.add + self.delete for a in at[1:] if a.startswith("?")}
        if used - set(self.params):
            raise ValueError(f"schema {self.name}: effects use unknown parameters {sorted(used - set(self.params))}")


def S(name: str, verb: str, params: str, pre=(), static=(), neg=(), add=(), delete=(),
      duration: float = 1.0, pose: tuple[str, ...] = ()) -> Schema:
    """Build a schema from a compact spelling: params 'o s l', atoms as tuples."""
    ps = tuple("?" + p for p in params.split())
    return Schema(name, verb, ps, tuple(pre), tuple(static), tuple(neg), tuple(add), tuple(delete),
                  float(duration), tuple(pose))


def is_var(a: str) -> bool:
    return a.startswith("?")
