"""Geometric relations from Drake poses and shapes: OnTop, Inside, Near.

Independent of tamp.scenes' placement code: the support of an object is found
by asking SceneGraph which collision geometry lies just under the centre of the
object's base (a signed-distance query at a point 2 mm below it); the role of
that geometry part (a top or shelf: OnTop; a container's floor or inner shelf:
Inside) gives the relation. Near compares footprints (Drake pose + catalogue
size) of objects standing on the same floor with tamp.state.NEAR_GAP.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import Context

from drake_scenes.world import World, build_world
from tamp.footprint import Footprint
from tamp.scenes import Scene, initial_state
from tamp.state import IN, NEAR, NEAR_GAP, ON, Fact

PROBE_DEPTH = 0.002     # how far under an object's base the support probe sits
PROBE_TOLERANCE = 0.004  # a support's surface must lie within this of the probe
_NO_SUPPORT = frozenset({"wall", "door", "switch", "floor"})
_GROUND = ("floor", "upper_floor")


@dataclass(frozen=True)
class RelationDiff:
    """Relations where the Drake geometry and the symbolic state disagree."""

    missing: frozenset[Fact]   # in the symbolic state, not found in the geometry
    extra: frozenset[Fact]     # found in the geometry, not in the symbolic state

    @property
    def ok(self) -> bool:
        return not self.missing and not self.extra

    def __str__(self) -> str:
        if self.ok:
            return "relations agree"
        return (f"missing from geometry: {sorted(self.missing)}; "
                f"extra in geometry: {sorted(self.extra)}")


def support_of(world: World, name: str, context: Context | None = None) -> tuple[str, str] | None:
    """(relation, support) for an object from the geometry under its base, or None."""
    X = world.object_pose(name, context)
    p = X.translation() - np.array([0.0, 0.0, PROBE_DEPTH])
    qo = world.query_object(context)
    own = set(world.geometry_ids.get(name, ()))
    best = None
    for r in qo.ComputeSignedDistanceToPoint(p, PROBE_TOLERANCE + PROBE_DEPTH):
        if r.id_G in own or r.id_G not in world.roles:
            continue
        owner, role = world.roles[r.id_G]
        if role == "solid" or owner == name:
            continue
        # The surface that the base sits on has the probe PROBE_DEPTH inside it.
        err = abs(r.distance + PROBE_DEPTH)
        if err <= PROBE_TOLERANCE and (best is None or err < best[0]):
            best = (err, IN if role == "in" else ON, owner)
    return None if best is None else (best[1], best[2])


def footprint(world: World, name: str, context: Context | None = None) -> Footprint:
    """The object's footprint from its Drake pose and catalogue size."""
    X = world.object_pose(name, context)
    R = X.rotation().matrix()
    t = X.translation()
    o = world.scene.catalogue[name]
    return Footprint(float(t[0]), float(t[1]), o.size[0], o.size[1], math.atan2(R[1, 0], R[0, 0]))


def relations(world: World, context: Context | None = None) -> frozenset[Fact]:
    """OnTop, Inside and Near facts of every object, read from the geometry in `context`."""
    cat = world.scene.catalogue
    facts: set[Fact] = set()
    grounded: dict[str, list[str]] = {}
    for name in world.objects_in(context):   # a parked (not yet printed) object stands nowhere
        if cat[name].shape in _NO_SUPPORT:
            continue
        sup = support_of(world, name, context)
        if sup is None:
            continue
        facts.add((sup[0], name, sup[1]))
        if sup[0] == ON and sup[1] in _GROUND:
            grounded.setdefault(sup[1], []).append(name)
    for names in grounded.values():
        fps = {n: footprint(world, n, context) for n in names}
        radius = {n: 0.5 * math.hypot(f.l, f.w) for n, f in fps.items()}
        for a, b in itertools.combinations(sorted(names), 2):
            fa, fb = fps[a], fps[b]
            # two rectangles are at least their centres' distance less both circumradii apart
            # (a cheap bound: most pairs on a floor are far apart)
            if math.hypot(fa.x - fb.x, fa.y - fb.y) - radius[a] - radius[b] > NEAR_GAP:
                continue
            if fa.gap(fb) <= NEAR_GAP:
                facts.add((NEAR, a, b))
                facts.add((NEAR, b, a))
    return frozenset(facts)


def compare_with_symbolic(scene: Scene) -> RelationDiff:
    """Compare relations from the scene's Drake world with `tamp.scenes.initial_state(scene)`."""
    world = build_world(scene)
    geo = relations(world, world.new_context())
    sym = frozenset(f for f in initial_state(scene).facts if f[0] in (ON, IN, NEAR))
    return RelationDiff(missing=sym - geo, extra=geo - sym)
