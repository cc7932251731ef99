"""Grounding: every operator reachable from a state when deletes are ignored.

Parameters are bound by joining fluent preconditions against the reached facts
and static facts against the scene's tables; geometric statics are asked only once
all their arguments are bound. The fixpoint over reached facts gives a finite
operator set that covers every state the search can reach.

With `lazy_geometry`, a geometric static not answered yet is not asked: the operator
keeps it in `geo` (assumed to hold) and the search asks it only when the operator
matters (ActionModel.geo_ok), so a scene grounds without thousands of IK questions.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field

from tamp.actions.library import HAND
from tamp.actions.schema import Atom, Schema
from tamp.actions.statics import GEOMETRIC, StaticFacts

Fact = tuple[str, ...]


@dataclass(frozen=True, eq=False)
class Operator:
    """A grounded action: exact preconditions, negative conditions and effects."""

    schema: Schema
    args: tuple[str, ...]
    pre: frozenset[Fact]
    neg: frozenset[Fact]                 # must be absent
    neg_patterns: tuple[Fact, ...]       # with '*': no fact may match
    add: frozenset[Fact]
    delete: frozenset[Fact]
    del_patterns: tuple[Fact, ...]       # with '*': every matching fact is deleted
    cost: float
    binding: dict[str, str] = field(repr=False, default_factory=dict)
    del_preds: frozenset[str] = frozenset()
    geo: frozenset[Fact] = frozenset()   # geometric statics not asked yet (lazy grounding)

    @property
    def name(self) -> str:
        return self.schema.name

    def __str__(self) -> str:
        return f"{self.schema.name}({', '.join(self.args)})"


def matches(pattern: Fact, fact: Fact) -> bool:
    return len(pattern) == len(fact) and all(p == "*" or p == f for p, f in zip(pattern, fact))


def _subst(atom: Atom, b: dict[str, str]) -> Fact:
    # a binding's keys are variables only, so constants map to themselves (map: the hot path
    # of grounding, twice the speed of a comprehension)
    return tuple(map(b.get, atom, atom))


class _Facts:
    """Facts by predicate and by (predicate, argument position, value), for joins."""

    def __init__(self, facts: Iterable[tuple[str, ...]] = ()):
        self.by_pred: dict[str, list[tuple[str, ...]]] = defaultdict(list)
        self.by_pos: dict[tuple[str, int, str], list[tuple[str, ...]]] = defaultdict(list)
        self.all: set[tuple[str, ...]] = set()
        for f in facts:
            self.add(f)

    def add(self, f: tuple[str, ...]) -> bool:
        """Add a fact given as (pred, args...); stores the argument tuple."""
        if f in self.all:
            return False
        self.all.add(f)
        args = f[1:]
        self.by_pred[f[0]].append(args)
        for i, v in enumerate(args):
            self.by_pos[(f[0], i, v)].append(args)
        return True

    def candidates(self, pred: str, ground: list[str | None]) -> Sequence[tuple[str, ...]]:
        """The argument tuples of `pred` agreeing with the bound positions of `ground` (a superset:
        the shortest index list). The index's own list, not a copy: grounding adds facts only
        between rounds, never while a round's joins iterate."""
        best = None
        for i, g in enumerate(ground):
            if g is not None:
                c = self.by_pos.get((pred, i, g), ())
                if best is None or len(c) < len(best):
                    best = c
                    if not c:
                        return ()
        return self.by_pred.get(pred, ()) if best is None else best


class _Statics:
    """Enumerable static tables of a StaticFacts, indexed like _Facts."""

    def __init__(self, st: StaticFacts):
        self.st = st
        self._idx: dict[str, _Facts] = {}

    def candidates(self, pred: str, ground: list[str | None]) -> Sequence[tuple[str, ...]]:
        idx = self._idx.get(pred)
        if idx is None:
            idx = self._idx[pred] = _Facts((pred,) + t for t in self.st.tuples(pred))
        return idx.candidates(pred, ground)


def _bindings(schema: Schema, full: _Facts, delta: _Facts | None, statics: _Statics, st: StaticFacts,
              allowed: Callable[[str], bool] | None,
              lazy: bool = False) -> Iterator[tuple[dict[str, str], frozenset[Fact]]]:
    """Parameter bindings; with `delta`, only those using at least one fact from it. With `lazy`,
    geometric statics not answered yet are assumed to hold: each binding comes with those it
    assumed (the operator's pending geometry; empty without `lazy`)."""
    conds = [(True, a[0], a[1:]) for a in schema.pre] + [(False, a[0], a[1:]) for a in schema.static
                                                         if a[0] not in GEOMETRIC]
    geo = [a for a in schema.static if a[0] in GEOMETRIC]
    n_pre = len(schema.pre)
    seeds = [None] if delta is None else list(range(n_pre))

    def rec(todo: list[int], b: dict[str, str], seed: int | None) -> Iterator[dict[str, str]]:
        if not todo:
            pending = []
            for g in geo:
                atom = _subst(g, b)
                if lazy:
                    k = st.known(atom)
                    if k is False:
                        return
                    if k is None:
                        pending.append(atom)
                elif not st.holds(atom):
                    return
            yield b, frozenset(pending)
            return
        # the most constrained condition next: the seed first, then most bound arguments
        best, best_c, best_ground = None, None, None
        for i in todo:
            fl, pred, args = conds[i]
            ground = [b.get(a) if a[0] == "?" else a for a in args]  # noqa: (hot loop)
            if all(g is not None for g in ground):
                if fl:
                    ok = (pred,) + tuple(ground) in (delta.all if i == seed else full.all)
                else:
                    ok = st.holds((pred,) + tuple(ground))
                if not ok:
                    return
                yield from rec([j for j in todo if j != i], b, seed)
                return
            if i == seed:
                c = delta.candidates(pred, ground)
                best, best_c, best_ground = i, c, ground
                break
            c = full.candidates(pred, ground) if fl else statics.candidates(pred, ground)
            if best_c is None or len(c) < len(best_c):
                best, best_c, best_ground = i, c, ground
        rest = [j for j in todo if j != best]
        args = conds[best][2]
        for vals in best_c:
            if len(vals) != len(args):
                continue
            nb = dict(b)
            good = True
            for a, g, v in zip(args, best_ground, vals):
                if g is None and a[0] == "?":
                    if a in nb and nb[a] != v or (allowed is not None and not allowed(v)):
                        good = False
                        break
                    nb[a] = v
            if good:
                yield from rec(rest, nb, seed)

    for seed in seeds:
        yield from rec(list(range(len(conds))), {}, seed)


def make_operator(schema: Schema, binding: dict[str, str]) -> Operator | None:
    """The operator of `schema` under `binding` (parameter -> object), None if self-contradictory."""
    return _make(schema, binding)


def geometric_atoms(op: Operator) -> frozenset[Fact]:
    """Every geometric static of a grounded operator (asked or not)."""
    return frozenset(_subst(g, op.binding) for g in op.schema.static if g[0] in GEOMETRIC)


def _make(schema: Schema, b: dict[str, str], geo: frozenset[Fact] = frozenset()) -> Operator | None:
    args = tuple(b[p] for p in schema.params)
    pre = frozenset(_subst(a, b) for a in schema.pre)
    negs = [_subst(a, b) for a in schema.neg]
    dels = [_subst(a, b) for a in schema.delete]
    add = frozenset(_subst(a, b) for a in schema.add)
    neg = frozenset(n for n in negs if "*" not in n)
    if neg & pre:
        return None
    return Operator(schema, args, pre, neg, tuple(n for n in negs if "*" in n), add,
                    frozenset(d for d in dels if "*" not in d), tuple(d for d in dels if "*" in d),
                    schema.duration, b, frozenset(d[0] for d in dels if "*" in d), geo)


def ground(facts: Iterable[Fact], schemas: Iterable[Schema], st: StaticFacts,
           allowed: Callable[[str], bool] | None = None,
           lazy_geometry: bool = False) -> tuple[list[Operator], set[Fact]]:
    """All operators reachable from `facts` ignoring deletes, and the reachable facts (semi-naive).
    With `lazy_geometry` the geometric statics not yet answered are assumed to hold (kept in
    each operator's `geo`), so the operators and facts are a superset of the eager ones."""
    full = _Facts(facts)
    statics = _Statics(st)
    schemas = list(schemas)
    seen: set[tuple[str, tuple[str, ...]]] = set()
    ops: list[Operator] = []
    delta: _Facts | None = None
    while True:
        new_facts: list[Fact] = []
        for sc in schemas:
            if delta is not None and not any(a[0] in delta.by_pred for a in sc.pre):
                continue
            for b, pending in _bindings(sc, full, delta, statics, st, allowed, lazy_geometry):
                key = (sc.name, tuple(b[p] for p in sc.params))
                if key in seen:
                    continue
                seen.add(key)
                op = _make(sc, b, pending)
                if op is None:
                    continue
                ops.append(op)
                new_facts.extend(op.add)
        fresh = [f for f in dict.fromkeys(new_facts) if f not in full.all]
        if not fresh:
            break
        delta = _Facts(fresh)
        for f in fresh:
            full.add(f)
    ops.sort(key=lambda o: (o.name, o.args))
    return ops, full.all


__all__ = ["Operator", "ground", "matches", "geometric_atoms", "HAND"]
