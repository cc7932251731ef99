"""Static facts of one scene: catalogue properties (enumerable) and geometric facts (asked lazily).

Each geometric fact is declared once in tamp.actions.facts (its roles, its hypothetical world,
the oracle's questions); this module builds the hypothetical worlds and caches the answers.

Geometric facts (`g_*`) are answered by the oracle on a hypothetical state in which
the object stands at the spot the action model would give it there: its scene pose
when that is where the scene put it, otherwise `placement_pose`. They are cached, so
a search asks each question once, and the PDDL export writes the ones that hold.

A grasp fact is optimistic about the neighbours: one asked once for every state cannot
know which of the movable things beside the object are still there, so a grasp that
fails with them in place holds when it succeeds with them taken away (the refiner, which
plans in the real state, then decides, and the search blocks it where it fails). A place
fact is answered in the same way, but what it learns is kept: when the spot is free only once
some movable things on the support are gone (the fewest found: one alone, else all), the fact
holds with the condition that they are not there (`clear_first`), and the action model offers
the place only in states where they have been taken away.

A ramp fact (`g_ramp`: some spot against the raised level is free as the scene stands) has a
companion for each movable thing `b` on a floor level (`g_ramp_clear`: none is, but one is once
`b` is gone): then `move_aside(b)` sets `b` down off that spot (it stays on the floor, so the
condition is the fact `moved(b)` that this step adds), and `place_ramp_clear` requires it; the
refiner finds the spot free on the real geometry.

A floor grasp has its companion too (`g_grasp_clear(o, f, b)`: no grasp of `o` from floor level `f`
as the scene stands, one once `b` is gone), for a `b` that can be taken away (held, or pushed like
the trolley, too wide to hold) and stands near `o` (`may_block`, from the scene's footprints): then
`push_aside(b, o)` sets `b` down off the robot's stand, adding `cleared_for(b, o)`, which
`pick_up_cleared` requires; the refiner finds the stand free on the real geometry.

A fact about a heavy object stands for states in which nothing rests on it: every heavy pick
requires it clear (`("on", "*", "?o")` negated) and a heavy object goes only onto a bare
carrier, so what is stacked on it in the scene is taken away before the question is asked
(the search must first take it off, as its preconditions require).
"""

from __future__ import annotations

import dataclasses
from collections import defaultdict

from tamp.actions.facts import FACTS, GEOMETRIC  # noqa: F401  (GEOMETRIC: re-exported)
from tamp.actions.library import HAND
from tamp.geometry_oracle import FLOOR_LEVELS, GeometricOracle, placement_pose, printed_pose
from tamp.state import ABSENT, IN, ON, OPEN, Pose, State

# a place refused beside this many movable neighbours or fewer asks once per neighbour taken away
MAX_SINGLE_CLEARS = 3
# m: a thing farther than this from a floor object's footprint leaves the grasp bases nearer the
# object free (the robot's base is 0.99 x 0.67 m), so it is never all that stands in the way
BLOCK_GAP = 1.2

class StaticFacts:
    """Static facts of a scene; enumerable ones as sets, geometric ones computed on demand."""

    def __init__(self, state: State, oracle: GeometricOracle):
        self.state, self.oracle, self.cat = state, oracle, state.catalogue
        self.table: dict[str, set[tuple[str, ...]]] = defaultdict(set)
        self.geo: dict[tuple[str, ...], bool] = {}
        # a place fact that holds only once these facts are gone (things taken off its support)
        self.clear_first: dict[tuple[str, ...], frozenset[tuple[str, ...]]] = {}
        self._carried: dict[str, list[str]] = {}
        self._home = {o: state.support_of(o) for o in state.objects}
        self._build()

    def home(self, obj: str) -> tuple[str, str] | None:
        """Where the scene put `obj`: (relation, support), or None."""
        return self._home.get(obj)

    # -- enumerable facts ------------------------------------------------------------
    def _add(self, pred: str, *args: str) -> None:
        self.table[pred].add(tuple(args))

    def _build(self) -> None:
        cat, st = self.cat, self.state
        present = list(st.objects)
        levels = [f for f in FLOOR_LEVELS if f in st.poses]
        for f in levels:
            self._add("floorlevel", f)
            self._add("lowerlevel" if f == "floor" else "upperlevel", f)
        for n in present:
            o = cat[n]
            P = o.properties
            if o.fixed:
                lvl = cat.layout[n].on if n in cat.layout else "floor"
                lvl = lvl if lvl in FLOOR_LEVELS else "floor"
                if n not in FLOOR_LEVELS and o.shape != "floor":
                    self._add("level_of", n, lvl)
                    if "liftable" in P:
                        for u in levels:
                            if u != "floor":
                                self._add("upper_of", n, u)
                    else:
                        self._add("place", n)
                        door = self.oracle.door_to(st, n)
                        self._add("outside" if door else "inside", n)
                        if not door:
                            self._add("drop_spot", n)
                    if ("surface" in P or "container" in P) and "level" not in P:
                        if "surface" in P:
                            self._add("furniture", n)
                        if "container" in P:
                            self._add("lidded" if "openable" in P else "open_container", n)
                if o.shape == "door":
                    self._add("door", n)
                if "switchable" in P and "fuelable" not in P:
                    self._add("wall_switch", n)
            else:
                if "movable" in P:
                    self._add("movable", n)
                    if "climbable" not in P:
                        self._add("non_climbable", n)    # dropped by `drop`, a climbable by `drop_climbable`
                    self._add("heavy" if "heavy" in P else "light", n)
                    if self.oracle.can_hold(n):
                        self._add("holdable", n)
                    if "surface" in P and "climbable" not in P:
                        self._add("surface_carrier", n)
                    if "container" in P:
                        self._add("container_carrier", n)
                    if "pushable" in P and "ramp" not in P:
                        self._add("cart", n)
                if n in st.poses:
                    self._add("target_obj", n)
                    self._add("drop_spot", n)
                elif "printable" in P:
                    self._add("drop_spot", n)
                    self._add("target_obj", n)
            for prop, pred in (("openable", "openable"), ("climbable", "climbable"), ("reach_extender", "reach_extender"),
                               ("pushable", "pushable"), ("ramp", "ramp"), ("liftable", "liftable"),
                               ("applicable", "applicable"), ("stickable", "stickable"), ("wall", "wall"),
                               ("drillable", "board"), ("needs_hole", "needs_hole"), ("driller", "driller"),
                               ("welder", "welder"), ("painter", "painter"), ("cutter", "cutter"),
                               ("cuttable", "cuttable"), ("fuel", "fuel"), ("fuelable", "fuelable"),
                               ("printer", "printer"), ("printable", "printable"), ("assembly", "assembly"),
                               ("weldable", "weldable"), ("paintable", "paintable"), ("cleaner", "cleaner")):
                if prop in P:
                    self._add(pred, n)
            if "drivable" in P and "needs_hole" not in P:
                self._add("nail", n)
        self.table["fixed_support"] = {(n,) for n in present if cat[n].fixed}
        self._blockers(present)
        for t in present:
            ot = cat[t]
            if ot.has("cleaner"):
                for d in present:
                    od = cat[d]
                    if od.has("cleanable") and not (ot.has("not_oil") and od.has("oily")):
                        self._add("cleans", t, d)
            for x in present:
                ox = cat[x]
                if not ox.has("drivable"):
                    continue
                if (ox.has("needs_hole") and ot.has("screw_driver")) or (not ox.has("needs_hole") and ot.has("nail_driver")):
                    self._add("drives", t, x)

    def _takeable(self, n: str) -> bool:
        """Whether a plan can take `n` away from where it stands: held, or pushed (not the ramp)."""
        t = self.table
        return (n,) in t.get("holdable", ()) or (n,) in t.get("cart", ())

    def _blockers(self, present: list[str]) -> None:
        """may_block(b, o): `b`, takeable, stands on the floor level of the light, holdable `o` within
        BLOCK_GAP of it (both where the scene put them): the pairs a floor grasp may need cleared."""
        st, t = self.state, self.table
        floor = {}
        for n in present:
            home = self._home.get(n)
            if home is not None and home[0] == ON and home[1] in FLOOR_LEVELS and n in st.poses:
                floor[n] = home[1]
        for o, f in floor.items():
            if (o,) not in t.get("holdable", ()) or (o,) not in t.get("light", ()):
                continue
            fo = st.footprint(o)
            for b, fb in floor.items():
                if b != o and fb == f and self._takeable(b) and fo.gap(st.footprint(b)) <= BLOCK_GAP:
                    self._add("may_block", b, o)

    # -- access ----------------------------------------------------------------------
    def holds(self, atom: tuple[str, ...]) -> bool:
        pred = atom[0]
        if pred in GEOMETRIC:
            v = self.geo.get(atom)
            if v is None:
                v = self.geo[atom] = FACTS[pred](self, atom[1:])
            return v
        return atom[1:] in self.table.get(pred, ())

    def known(self, atom: tuple[str, ...]) -> bool | None:
        """A geometric fact's answer if it was asked already, else None (enumerable facts: their truth)."""
        if atom[0] in GEOMETRIC:
            return self.geo.get(atom)
        return atom[1:] in self.table.get(atom[0], ())

    def tuples(self, pred: str) -> set[tuple[str, ...]]:
        return self.table.get(pred, set())

    def true_facts(self) -> list[tuple[str, ...]]:
        """Every static fact that holds (enumerable ones, and geometric ones asked so far)."""
        out = [(p,) + t for p, ts in self.table.items() for t in ts]
        out += [a for a, v in self.geo.items() if v]
        return sorted(out)

    # -- geometric facts on hypothetical states -----------------------------------------
    def _spot(self, st: State, obj: str, rel: str, support: str) -> Pose:
        # The scene pose only while the support stands where the scene put it: a nail at home
        # in a toolbox moved onto the floor is in the toolbox there, not floating where it was.
        if (self._home.get(obj) == (rel, support) and obj in self.state.poses
                and st.poses.get(support) == self.state.poses.get(support)):
            return self.state.poses[obj]
        return placement_pose(st, obj, rel, support)

    def exists(self, st: State, obj: str) -> State:
        """`st` with `obj` in the world: a printable absent object printed first (on the printer),
        since a question about it (grasp it there, place it held) is one about it once printed."""
        if not st.holds(ABSENT, obj):
            return st
        st = st.replace(remove=[(ABSENT, obj)])
        pose = None if obj in st.poses else printed_pose(st, obj)
        if pose is None:
            return st
        printer = next(n for n in st.objects if self.cat[n].has("printer"))
        return st.replace(add=[(ON, obj, printer)], poses={obj: pose})

    def put(self, st: State, obj: str, rel: str, support: str) -> State:
        st = self.exists(st, obj)
        old = st.support_of(obj)
        remove = [(old[0], obj, old[1])] if old else []
        tmp = st.replace(add=[(rel, obj, support)], remove=remove)
        return tmp.replace(poses={obj: self._spot(tmp, obj, rel, support)})

    def opened(self, st: State, container: str) -> State:
        # Reaching inside a lidded container is only ever asked with its door open
        # (the actions require it), so the geometry must see the door open too.
        if self.cat[container].has("openable") and not st.holds(OPEN, container):
            return st.replace(add=[(OPEN, container)])
        return st

    def neighbours(self, st: State, obj: str, support: str, keep: tuple[str | None, ...] = ()) -> list[str]:
        """The movable, holdable things resting on / in `support` beside `obj` (and what they carry):
        the ones a plan may take away before it grasps `obj`; `keep` (what the robot stands on or
        holds) stays."""
        movable, holdable = self.table.get("movable", set()), self.table.get("holdable", set())
        out: set[str] = set()
        for n in st.supported_by(support):
            if n not in (obj, support) + keep and (n,) in movable and (n,) in holdable:
                out.add(n)
                out.update(st.carried_with(n))
        out.difference_update((obj,) + keep)
        return sorted(out)

    def without(self, st: State, names: list[str]) -> State:
        """`st` with `names` taken out of the world: no pose (so no body in the oracle's world,
        and a different state digest for its cache) and no facts about them."""
        gone = set(names)
        facts = frozenset(f for f in st.facts if not gone.intersection(f[1:]))
        poses = {n: p for n, p in st.poses.items() if n not in gone}
        return dataclasses.replace(st, facts=facts, poses=poses, objects=tuple(o for o in st.objects if o not in gone))

    def heavy(self, obj: str) -> bool:
        return (obj,) in self.table.get("heavy", set())

    def bare_in_scene(self, obj: str) -> bool:
        """Whether nothing rests on / in `obj` in the scene's state. The states facts are asked in
        are that state with some things put elsewhere, none of them onto `obj` (what a fact puts
        goes onto its support), so then nothing rests on `obj` there either, and `cleared` (a scan
        of the state's facts per level of stacking) can be skipped: eager grounding asks it for
        every grasp and place fact of a heavy object."""
        return not self.carried_in_scene(obj)

    def carried_in_scene(self, obj: str) -> list[str]:
        """What moves with `obj` in the scene's state (memoised: it never changes)."""
        v = self._carried.get(obj)
        if v is None:
            v = self._carried[obj] = self.state.carried_with(obj)
        return v

    def cleared(self, st: State, obj: str) -> State:
        """`st` with what rests on / in `obj` (recursively) taken away: the state a fact about
        picking a heavy `obj`, or putting a heavy object onto it, stands for (those actions
        require it clear)."""
        on_top = st.carried_with(obj)
        return self.without(st, on_top) if on_top else st

    def reaches(self, h: State, obj: str, support: str, lvl: str, tool: str | None) -> bool:
        """Whether the hand (or `tool`) reaches `obj` on `support` in `h` from `lvl`, perhaps only with
        the movable neighbours taken away (a grasp fact is optimistic about them)."""
        if tool is None and self.heavy(obj) and not self.bare_in_scene(obj):
            h = self.cleared(h, obj)
        if self.oracle.can_grasp(h, obj, lvl, tool):
            return True
        # only when the neighbours are in the way is the second (costlier) question asked
        near = self.neighbours(h, obj, support, (lvl, tool))
        return bool(near) and self.oracle.can_grasp(self.without(h, near), obj, lvl, tool)

    def places(self, atom: tuple[str, ...], h: State, obj: str, rel: str, support: str, lvl: str) -> bool:
        """Whether the held `obj` can be set on / in `support` from `lvl`, perhaps only once some
        movable things already there are taken away (then recorded in `clear_first[atom]`)."""
        if self.heavy(obj) and not self.cat[support].fixed and not self.bare_in_scene(support):
            h = self.cleared(h, support)     # only onto a bare carrier (place_heavy_on_carrier)
        if self.oracle.can_place(h, obj, rel, support, lvl):
            return True
        riders = () if self.bare_in_scene(obj) else h.carried_with(obj)
        near = [n for n in self.neighbours(h, obj, support, (lvl,)) if n not in riders]
        # with every movable neighbour gone first: a place out of reach anyway costs one question
        # (and no grasp questions about the neighbours)
        if not near or not self.oracle.can_place(self.without(h, near), obj, rel, support, lvl):
            return False
        gone = [n for n in near if self.removable(n, lvl)]
        if not gone or (gone != near and not self.oracle.can_place(self.without(h, gone), obj, rel, support, lvl)):
            return False
        # one thing taken away is the shorter plan
        if 1 < len(gone) <= MAX_SINGLE_CLEARS:
            gone = next(([n] for n in gone if self.oracle.can_place(self.without(h, [n]), obj, rel, support, lvl)),
                        gone)
        self.clear_first[atom] = frozenset(f for f in h.facts if f[0] in (ON, IN) and f[1] in gone and f[2] == support)
        return True

    def standing_levels(self) -> list[str]:
        """Everything the robot can stand on: the floor levels, the climbables, the lift."""
        out = [f for (f,) in sorted(self.table.get("floorlevel", ()))]
        for pred in ("climbable", "liftable"):
            out += [n for (n,) in sorted(self.table.get(pred, ())) if n in self.state.poses]
        return out

    def removable(self, n: str, first: str | None = None) -> bool:
        """Whether some pick can take `n` off the fixed furniture it rests on in the scene (its own
        grasp fact from some level, with the hand or, for a light thing, a reach extender's
        fetch): a place fact may count the spot `n` takes as free only then. Things on a floor
        level or a carrier count as removable (picked from where the robot stands at them).
        The level `first` is tried first (the place's own: the robot is already there)."""
        home = self._home.get(n)
        if home is None or home[1] in FLOOR_LEVELS or not self.cat[home[1]].fixed:
            return True
        rel, sup = home
        pred = "g_reach_in" if rel == IN else "g_reach_on"
        tools = [HAND] + ([t for (t,) in sorted(self.table.get("reach_extender", ()))]
                          if (n,) in self.table.get("light", set()) and rel == ON else [])
        levels = sorted(self.standing_levels(), key=lambda lv: lv != first)
        return any(self.holds((pred, n, sup, lv, t)) for t in tools for lv in levels)
