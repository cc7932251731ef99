"""Where the search blocks a grounded action whose refinement failed, read from its typed Blocked.

`Blocker.block` decides from the failure's kind (planners.blocked.Kind) and the action's family
whether the grounding is blocked in that state only, wherever a context holds (a move: what
the robot holds and stands on and which doors are open; a grasp: what rests beside the object;
a drive sealed off by open doors: those doors), or everywhere (an IK failure seen in several
states, a schema without a refiner). `BlockedModel` is the action model the search then
expands: the base model without the blocked groundings.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

from planners.blocked import FACT_KINDS, MOVE_KINDS, Blocked, Kind
from planners.refine.skills import family
from tamp.geometry_oracle import FLOOR_LEVELS
from tamp.state import HOLDING, IN, NEAR, ON, OPEN, ROBOT_AT, ROBOT_ON

GLOBAL_BAN_AFTER = 2      # a grounded action whose IK failed in this many states is dropped everywhere
MOTION_BAN_AFTER = 3      # ... a manipulation whose motions failed in this many states
IN_MOVE_CONTEXT = "wherever the robot holds and stands on the same and the same doors are open"


class BlockedModel:
    """An ActionModel view without blocked groundings: some forbidden in one state, some everywhere.

    The search asks it for operators and successors like the model it wraps; the
    relaxed task (heuristic) is rebuilt only when the everywhere-set changes.
    """

    def __init__(self, base, banned: frozenset = frozenset(), pairs: frozenset = frozenset(),
                 schemas: frozenset = frozenset(), contexts: frozenset = frozenset(),
                 grasps: frozenset = frozenset(), prev: BlockedModel | None = None,
                 sealed: frozenset = frozenset()):
        self._base = base
        self.banned = banned          # {(name, args)}: everywhere
        self.pairs = pairs            # {(name, args, facts)}: in that state only
        self.schemas = schemas        # {name}: every grounding of the schema (no refiner for it)
        self.contexts = contexts      # {(name, args, move_context(facts))}: wherever that context holds
        self.grasps = grasps          # {(name, args, grasp_context(facts, obj))}: likewise, for picks
        self.sealed = sealed          # {(name, args, hold_context(facts), doors)}: moves sealed off by doors
        self.operators = [o for o in base.operators if not self._out(o)]
        self._relaxed = None          # the heuristic's task over these operators (task_search builds it)
        if prev is not None and prev._base is base and prev._relaxed is not None \
                and prev.banned <= banned and prev.schemas <= schemas:
            # more blocked than the previous view: take the newly blocked operators out of its
            # task (the same heuristic as a task rebuilt without them, without the rebuild)
            task = prev._relaxed
            dead = getattr(base, "dead", ())
            for o in base.operators:
                k = task.index_of(o)
                if k is None:             # blocked before the task was built: not in it
                    continue
                if self._out(o) and not prev._out(o):
                    task.exclude(k)
                elif id(o) in dead:       # geometry found infeasible since (a rebuilt task disables these)
                    task.disable(k)
            self._relaxed = task

    def _out(self, o) -> bool:
        return o.name in self.schemas or (o.name, o.args) in self.banned

    def __getattr__(self, name):       # everything else (apply, plan, cat, reachable...) is the base model's
        return getattr(self._base, name)

    def applicable(self, facts):
        out = self._base.applicable(facts)
        if not self.banned and not self.pairs and not self.schemas and not self.contexts and not self.grasps \
                and not self.sealed:
            return out
        ctx = move_context(facts) if self.contexts else None
        return [o for o in out if not self._out(o) and (o.name, o.args, facts) not in self.pairs
                and (ctx is None or (o.name, o.args, ctx) not in self.contexts)
                and not (self.grasps and _grasp_blocked(self.grasps, o, facts))
                and not (self.sealed and _sealed_off(self.sealed, o, facts))]


def _grasp_blocked(grasps: frozenset, o, facts: frozenset) -> bool:
    # the context is computed only for the few picks that failed somewhere
    return any(g[0] == o.name and g[1] == o.args for g in grasps) and \
        (o.name, o.args, grasp_context(facts, o.args[0])) in grasps


def _sealed_off(sealed: frozenset, o, facts: frozenset) -> bool:
    # computed only for the few moves whose drive an open door sealed off somewhere
    hold = None
    for name, args, ctx, doors in sealed:
        if name != o.name or args != o.args:
            continue
        hold = hold_context(facts) if hold is None else hold
        if ctx == hold and outside_doors(facts, doors):
            return True
    return False


def hold_context(facts: frozenset) -> frozenset:
    """What the robot holds and stands on (the width and height it drives with)."""
    return frozenset(f for f in facts if f[0] in (HOLDING, ROBOT_ON))


def outside_doors(facts: frozenset, doors: Iterable[str]) -> bool:
    """Whether every door in `doors` is open and the robot stands away from them: at neither a door's
    furniture, nor a thing near one, nor a thing it holds (picked up where it stands, unknown here)."""
    # a drive an open door sealed off fails from every such start; from beside the door the robot
    # may already stand in front of it (the milk set down by the fridge, picked up again)
    doors = tuple(doors)
    if not all((OPEN, d) in facts for d in doors):
        return False
    at = [f[1] for f in facts if f[0] == ROBOT_AT]
    if not at:
        return False
    x = at[0]
    return x not in doors and (HOLDING, x) not in facts and not any((NEAR, x, d) in facts for d in doors)


def held_on_top(operators, c: str, held: str, confirmed=None) -> tuple:
    """The operators that need `held` in the hand while the robot stands on climbable `c`; none
    when an operator whose geometry is `confirmed` (every one, by default) takes `held` into the
    hand up there (then it need not be carried up; a pick up there whose IK was never asked does
    not count)."""
    on, hold = (ROBOT_ON, c), (HOLDING, held)
    if any(on in o.pre and hold in o.add and (confirmed is None or confirmed(o)) for o in operators):
        return ()
    return tuple(o for o in operators if on in o.pre and hold in o.pre)


def move_context(facts: frozenset) -> frozenset:
    """What a drive's feasibility depends on symbolically: what the robot holds and stands on,
    and which doors are open (a base pose by the fridge with the stool in the hand fails in
    every state that agrees on these)."""
    return frozenset(f for f in facts if f[0] in (HOLDING, ROBOT_ON, OPEN))


def grasp_context(facts: frozenset, obj: str) -> frozenset:
    """What a grasp's IK depends on symbolically: the objects resting on / in the grasped object's
    support (its neighbours, which may stand in the way), whether that support is open, and what
    the robot holds and stands on (a grasp that fails beside the red and grey bottles fails in
    every state that has them there, and may hold once one is gone)."""
    sup = _support(facts, obj)
    return frozenset(f for f in facts if f[0] in (HOLDING, ROBOT_ON)
                     or (f[0] in (ON, IN) and f[2] == sup) or (f[0] == OPEN and f[1] == sup))


def _support(facts: frozenset, obj: str) -> str | None:
    return next((f[2] for f in facts if f[0] in (ON, IN) and f[1] == obj), None)


@dataclass
class Blocker:
    """The blocked groundings collected from refinement failures."""

    banned: set = field(default_factory=set)
    pairs: set = field(default_factory=set)
    schemas: set = field(default_factory=set)
    contexts: set = field(default_factory=set)
    grasps: set = field(default_factory=set)
    sealed: set = field(default_factory=set)
    strikes: dict = field(default_factory=dict)
    _view: BlockedModel | None = None

    def block(self, op, facts: frozenset, why: Blocked, out_of_reach=None, operators=None, confirmed=None) -> str:
        """Block `op` for the failure `why` (RefinementFailure.blocked); says where it is blocked.
        `out_of_reach` (a callable, asked only for a failure that would be blocked state by state):
        whether no state can make this grounding refine (`_never_from_floor`); `operators`: the
        model's grounded operators (what a climb that fails with a held thing takes with it) and
        `confirmed`, whether an operator's geometric facts are known to hold (`held_on_top`)."""
        kind = why.kind
        key = (op.name, op.args)
        if kind is Kind.UNREFINABLE and why.action == op.name and why.obj is None:
            self.schemas.add(op.name)
            return f"everywhere (every {op.name} action)"
        if kind is Kind.UNREFINABLE:
            self.banned.add(key)
            return "everywhere"
        if family(op.name) == "move" and kind is Kind.NO_PATH and why.sealed:
            # the open doors alone seal the goal off (the refiner found a path with them shut): the
            # other doors do not matter, and from beside those doors the drive may hold
            doors = why.doors
            self.sealed.add((op.name, op.args, hold_context(facts), doors))
            where = f"wherever the robot holds and stands on the same and stands away from the open {', '.join(doors)}"
            if not outside_doors(facts, doors):
                # the facts say it stood beside the door (it stepped out of the door's swing to the
                # far side): this state too, or the search proposes the same plan again
                self.pairs.add((op.name, op.args, facts))
                where += ", and in that state"
            return where
        if family(op.name) == "move" and kind in MOVE_KINDS:
            self.contexts.add((op.name, op.args, move_context(facts)))
            return IN_MOVE_CONTEXT
        if op.name == "climb_up" and kind is Kind.CANNOT_STAND:
            # no side to climb onto the top from: what blocks it is what the robot carries up (the
            # vacuum held out hits the cupboard) and which doors stand open, as for a drive
            self.contexts.add((op.name, op.args, move_context(facts)))
            where = IN_MOVE_CONTEXT
            held = next((f[1] for f in facts if f[0] == HOLDING), None)
            if held is None or operators is None:
                return where
            key = (op.name, op.args, held)
            self.strikes[key] = self.strikes.get(key, 0) + 1
            uses = held_on_top(operators, op.args[0], held, confirmed) if self.strikes[key] >= GLOBAL_BAN_AFTER else ()
            if not uses:
                return where
            # carried up in no state so far: what needs it held up there is dropped everywhere, so
            # that the relaxed plan (the heuristic) stops counting on it (the vacuum's clean from
            # the stool; the sponge's is the plan)
            self.banned.update((o.name, o.args) for o in uses)
            return where + f"; the {len(uses)} action(s) needing {held} held on {op.args[0]} everywhere"
        if kind is Kind.PATH_BLOCKED:
            # what a pulled object slides into rests on its support: the pull may hold once the
            # search has taken those things away (the robot's stand, what it holds, the same)
            self.grasps.add((op.name, op.args, grasp_context(facts, op.args[0])))
            return "wherever the same objects rest on the pulled object's support"
        if family(op.name) == "pick" and kind is Kind.CANNOT_GRASP and _support(facts, op.args[0]) not in FLOOR_LEVELS:
            # a grasp's IK depends on the neighbours on the same support: never banned everywhere
            self.grasps.add((op.name, op.args, grasp_context(facts, op.args[0])))
            return "wherever the same objects rest on its support"
        self.pairs.add((op.name, op.args, facts))
        # an IK failure is about the action's geometry; a manipulation whose motions keep failing
        # (its goal posture collides, no approach) is too, once seen in several states; a move's
        # failure depends on what the robot carries, so moves stay blocked state by state
        # (a grasp from the floor, where everything else rests too, is banned after three states)
        limit = (GLOBAL_BAN_AFTER + (kind is Kind.CANNOT_GRASP)) if kind in FACT_KINDS else (
            MOTION_BAN_AFTER if family(op.name) not in ("move", "level", "door") and kind is not Kind.INVALID_PLAN else 0)
        if limit:
            self.strikes[key] = self.strikes.get(key, 0) + 1
            if self.strikes[key] >= limit:
                self.banned.add(key)
                return "everywhere"
        if out_of_reach is not None and out_of_reach():
            self.banned.add(key)
            return "everywhere (Drake finds no grasp from the floor even with the neighbours taken away)"
        return "in that state"

    def view(self, base) -> BlockedModel:
        v = self._view
        if v is None or v._base is not base or v.banned != frozenset(self.banned) \
                or v.schemas != frozenset(self.schemas):
            self._view = BlockedModel(base, frozenset(self.banned), frozenset(self.pairs), frozenset(self.schemas),
                                      frozenset(self.contexts), frozenset(self.grasps), prev=v,
                                      sealed=frozenset(self.sealed))
        else:   # same operator set: keep the relaxed task, refresh the state-specific blocks
            v.pairs, v.contexts, v.grasps = frozenset(self.pairs), frozenset(self.contexts), frozenset(self.grasps)
            v.sealed = frozenset(self.sealed)
        return self._view
