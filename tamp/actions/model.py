"""The action model of one scene: grounded operators, fast successors, and state updates.

`ActionModel(state)` grounds every schema from `state` (delete-relaxed fixpoint)
with geometric facts from the oracle (default: the metric stand-in). Successors
are looked up by where the robot is and what it stands on. Applying an operator
updates the facts and the approximate metric poses (the moved object and
everything on or in it).

With `lazy_geometry` the scene grounds without asking its geometric facts (and the
operators are kept in a disk cache, tamp.actions.ground_cache); `geo_ok(op)`
asks an operator's facts the first time the search needs it (the answers are cached by
the StaticFacts, so each fact is asked once), and operators found infeasible are dead.
"""

from __future__ import annotations

from collections import OrderedDict, defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import replace
from operator import itemgetter

from tamp.actions.ground_cache import ground_lazily_cached
from tamp.actions.grounding import Operator, geometric_atoms, ground, matches
from tamp.actions.library import all_schemas
from tamp.actions.schema import Schema
from tamp.actions.statics import StaticFacts
from tamp.actions.uses import USED, step_uses
from tamp.errors import TampError
from tamp.geometry_oracle import GeometricOracle, MetricFactTable, placement_pose
from tamp.plan import Plan, Step
from tamp.state import ROBOT_AT, ROBOT_ON, Fact, Pose, State

Facts = frozenset


class ActionModel:
    """Grounded operators of one scene from one initial state, with successor lookup."""

    def __init__(self, state: State, oracle: GeometricOracle | None = None,
                 objects: Iterable[str] | None = None, schemas: Sequence[Schema] | None = None,
                 lazy_geometry: bool = False, statics: StaticFacts | None = None, cache_grounding: bool = True,
                 exclude: Iterable[str] = (), require: Iterable[str] = ()):
        if state.catalogue is None:
            raise TampError("the action model needs a state with its catalogue (use tamp.scenes.initial_state)")
        self.initial = state
        self.cat = state.catalogue
        schemas = all_schemas() if schemas is None else schemas
        self.oracle = oracle or MetricFactTable(self.cat)
        # `statics`: answers already asked of the same oracle (shared, so each fact is asked once)
        self.statics = statics if statics is not None else StaticFacts(state, self.oracle)
        keep = None
        if objects is not None:
            wanted = set(objects)
            fixed = {n for n in state.objects if self.cat[n].fixed}
            keep = lambda v: v in wanted or v in fixed or v not in self.cat  # noqa: E731  (levels, constants)
        self.allowed = keep
        if lazy_geometry and keep is None and cache_grounding:
            # lazy grounding asks nothing of the oracle: the same scene grounds the same for every goal
            self.operators, self.reachable = ground_lazily_cached(state.facts, schemas, self.statics)
        else:
            self.operators, self.reachable = ground(state.facts, schemas, self.statics, keep, lazy_geometry)
        # objects kept out (tools a plan may not use) stay in the world as obstacles and are never
        # acted on: no operator names them. Filtering the full grounding keeps its disk cache; an
        # operator left in whose conditions only an excluded object could make true is never applicable.
        self.excluded = frozenset(exclude)
        if self.excluded:
            self.operators = [o for o in self.operators if self.excluded.isdisjoint(o.args)]
        # objects a plan must act on: each operator that acts on one (tamp.actions.uses) also adds
        # the mark ("used", x), which the search then asks for beside the goal
        self.required = tuple(dict.fromkeys(require))
        if self.required:
            need = set(self.required)
            self.operators = [_marked(o, need) for o in self.operators]
        self.dead: set[int] = set()        # ids of operators whose geometric facts failed
        self._by_key: dict[tuple[str | None, str | None], list[Operator]] = defaultdict(list)
        for op in self.operators:
            at = next((f[1] for f in op.pre if f[0] == ROBOT_AT), None)
            on = next((f[1] for f in op.pre if f[0] == ROBOT_ON), None)
            self._by_key[(at, on)].append(op)
        self._by_name: dict[tuple[str, tuple[str, ...]], Operator] = {(o.name, o.args): o for o in self.operators}
        # places whose spot is free only once things are taken off the support (statics.clear_first):
        # id(op) -> the facts that must not hold; indexed as the answers come
        self._clear: dict[int, frozenset[Fact]] = {}
        self._clear_seen = 0
        self._by_place_fact: dict[Fact, list[Operator]] | None = None

    # -- lazy geometry --------------------------------------------------------------------
    def geo_ok(self, op: Operator) -> bool:
        """Whether `op`'s geometric facts hold (asked now if never asked; always True when eager)."""
        if not op.geo:
            return True
        if id(op) in self.dead:
            return False
        # StaticFacts caches every answer, so asking again costs a lookup
        if all(self.statics.holds(atom) for atom in sorted(op.geo)):
            return True
        self.dead.add(id(op))
        return False

    def geo_known(self, op: Operator) -> bool:
        """Whether every geometric fact of `op` has been asked and holds (asks nothing)."""
        return id(op) not in self.dead and all(self.statics.known(a) is True for a in op.geo)

    def failed_geometry(self, op: Operator) -> list[Fact]:
        """The geometric facts of `op` known to fail."""
        return [a for a in sorted(op.geo) if self.statics.known(a) is False]

    # -- successors ---------------------------------------------------------------------
    def applicable(self, facts: Facts) -> list[Operator]:
        """Operators whose symbolic conditions hold in `facts` (geometric facts not asked yet are
        assumed to hold; operators whose geometry failed are left out)."""
        at = on = None
        preds: dict[str, list[Fact]] = defaultdict(list)
        for f in facts:
            preds[f[0]].append(f)
            if f[0] == ROBOT_AT:
                at = f[1]
            elif f[0] == ROBOT_ON:
                on = f[1]
        out = []
        for key in ((at, on), (None, on), (at, None), (None, None)):
            for op in self._by_key.get(key, ()):
                if op.pre <= facts and op.neg.isdisjoint(facts) and _no_match(op.neg_patterns, preds):
                    out.append(op)
        if self.dead:
            out = [o for o in out if id(o) not in self.dead]
        if self.statics.clear_first:
            need = self._clear_needs()
            out = [o for o in out if id(o) not in need or need[id(o)].isdisjoint(facts)]
        return out

    def _clear_needs(self) -> dict[int, frozenset[Fact]]:
        """id(op) -> the facts that must be gone before `op` (its place fact holds only then)."""
        cf = self.statics.clear_first
        if len(cf) != self._clear_seen:
            if self._by_place_fact is None:
                idx: dict[Fact, list[Operator]] = defaultdict(list)
                for op in self.operators:
                    for a in geometric_atoms(op):
                        if a[0].startswith("g_place"):
                            idx[a].append(op)
                self._by_place_fact = idx
            for atom in list(cf)[self._clear_seen:]:       # answers in the order they came
                for op in self._by_place_fact.get(atom, ()):
                    self._clear[id(op)] = self._clear.get(id(op), frozenset()) | cf[atom]
            self._clear_seen = len(cf)
        return self._clear

    def is_applicable(self, facts: Facts, op: Operator) -> bool:
        return op_applicable(facts, op)

    @staticmethod
    def successor(facts: Facts, op: Operator) -> Facts:
        """The facts after `op` (its conditions are assumed to hold)."""
        if op.del_patterns:
            dp = op.del_preds
            tests = [_matcher(p) for p in op.del_patterns]
            gone = {f for f in facts if f[0] in dp and any(len(f) == n and get(f) == v for n, get, v in tests)}
            return (facts - op.delete - gone) | op.add
        return (facts - op.delete) | op.add

    # -- states with poses --------------------------------------------------------------
    def apply(self, state: State, op: Operator) -> State:
        """The state after `op`, with the moved objects' approximate poses; raises if inapplicable."""
        if not self.is_applicable(state.facts, op):
            raise TampError(f"action {op} is not applicable: " + self.why_not(state.facts, op))
        if not self.geo_ok(op):
            raise TampError(f"action {op} is not possible: its geometric condition fails ("
                            + ", ".join(_fmt(a) for a in self.failed_geometry(op)) + ")")
        facts = self.successor(state.facts, op)
        new = State(facts=facts, domain=state.domain, scene=state.scene, objects=state.objects,
                    poses=state.poses, catalogue=state.catalogue)
        poses = self._poses(state, new, op)
        return new.replace(poses=poses) if poses else new

    def why_not(self, facts: Facts, op: Operator) -> str:
        miss = sorted(op.pre - facts)
        bad = sorted(op.neg & facts)
        pat = [p for p in op.neg_patterns if any(matches(p, f) for f in facts)]
        parts = []
        if miss:
            parts.append("missing " + ", ".join(_fmt(f) for f in miss))
        if bad or pat:
            parts.append("must not hold " + ", ".join(_fmt(f) for f in bad + pat))
        return "; ".join(parts) or "ok"

    def _poses(self, old: State, new: State, op: Operator) -> dict[str, Pose]:
        spec = op.schema.pose
        if not spec or spec[0] == "pick":
            return {}
        b = op.binding
        kind, obj = spec[0], b[spec[1]]
        rel, sup = spec[2], b.get(spec[3], spec[3])
        near = b.get(spec[4]) if len(spec) > 4 else None
        if kind == "wall":
            w = new.poses[sup]
            target = Pose(w.x, w.y, 1.0, w.yaw)
        elif kind in ("drop", "ramp"):
            target = placement_pose(new, obj, rel, sup, near=near)
        else:
            target = placement_pose(new, obj, rel, sup)
        out = {obj: target}
        prev = old.poses.get(obj)
        if prev is not None:
            dx, dy, dz = target.x - prev.x, target.y - prev.y, target.z - prev.z
            for c in new.carried_with(obj):
                if c in old.poses:
                    p = old.poses[c]
                    out[c] = Pose(p.x + dx, p.y + dy, p.z + dz, p.yaw)
        return out

    # -- plans ----------------------------------------------------------------------------
    def find(self, name: str, args: Sequence[str]) -> Operator:
        op = self._by_name.get((name, tuple(args)))
        if op is None:
            known = sorted({o.name for o in self.operators})
            if name not in known:
                from tamp.errors import suggest
                raise TampError(f"unknown action '{name}'" + suggest(name, known))
            raise TampError(f"action {name}({', '.join(args)}) is not possible in this scene "
                            "(no grounding: a static or geometric condition fails)")
        return op

    def step(self, op: Operator) -> Step:
        return Step(op.name, op.args, op.cost, op.schema.verb)

    def replay(self, state: State, steps: Iterable[Step | tuple[str, Sequence[str]]]) -> State:
        """Apply steps in order from `state`; raises TampError naming the first inapplicable one."""
        for i, s in enumerate(steps):
            name, args = (s.action, s.args) if isinstance(s, Step) else (s[0], tuple(s[1]))
            op = self.find(name, args)
            try:
                state = self.apply(state, op)
            except TampError as e:
                raise TampError(f"step {i + 1}: {e}") from None
        return state

    def cost_of(self, steps: Iterable[Step | tuple[str, Sequence[str]]]) -> float:
        total = 0.0
        for s in steps:
            name, args = (s.action, s.args) if isinstance(s, Step) else (s[0], tuple(s[1]))
            total += self.find(name, args).cost
        return round(total, 6)

    def plan(self, ops: Sequence[Operator], goal: str = "") -> Plan:
        return Plan(tuple(self.step(o) for o in ops), self.initial.domain, self.initial.scene, goal)


def op_applicable(facts: Facts, op: Operator) -> bool:
    """Whether `op`'s conditions (positive, negative and negative patterns) hold in `facts`."""
    preds: dict[str, list[Fact]] = defaultdict(list)
    for f in facts:
        preds[f[0]].append(f)
    return op.pre <= facts and op.neg.isdisjoint(facts) and _no_match(op.neg_patterns, preds)


_MATCHERS: dict[Fact, tuple] = {}


def _matcher(pattern: Fact) -> tuple:
    """(length, getter of the fixed positions, their values): `matches(pattern, f)` is
    `len(f) == length and getter(f) == values` (itemgetter runs in C; successors test many facts)."""
    m = _MATCHERS.get(pattern)
    if m is None:
        idx = [i for i, p in enumerate(pattern) if p != "*"]
        vals = tuple(pattern[i] for i in idx)
        if not idx:
            m = (len(pattern), lambda f: (), ())
        else:
            m = (len(pattern), itemgetter(*idx), vals if len(idx) > 1 else vals[0])
        _MATCHERS[pattern] = m
    return m


def _no_match(patterns: tuple[Fact, ...], preds: dict[str, list[Fact]]) -> bool:
    for p in patterns:
        n, get, v = _matcher(p)
        for f in preds.get(p[0], ()):
            if len(f) == n and get(f) == v:
                return False
    return True


def _fmt(f: Fact) -> str:
    return f"{f[0]}({', '.join(f[1:])})"


_CACHE: OrderedDict = OrderedDict()


def model_for(state: State, oracle: GeometricOracle | None = None,
              objects: Iterable[str] | None = None) -> ActionModel:
    """A cached ActionModel for (scene, facts, object subset) with the default oracle."""
    if oracle is not None:
        return ActionModel(state, oracle, objects)
    key = (state.domain, state.scene, state.facts, None if objects is None else frozenset(objects),
           tuple(sorted((k, v.as_list().__repr__()) for k, v in state.poses.items())))
    m = _CACHE.get(key)
    if m is None:
        m = ActionModel(state, None, objects)
        _CACHE[key] = m
        while len(_CACHE) > 16:
            _CACHE.popitem(last=False)
    else:
        _CACHE.move_to_end(key)
    return m


def _marked(op: Operator, need: set[str]) -> Operator:
    """`op`, adding ("used", x) for each required object x it acts on (itself where it acts on none)."""
    hit = need.intersection(step_uses(op.schema.name, op.args))
    return replace(op, add=op.add | {(USED, x) for x in hit}) if hit else op
