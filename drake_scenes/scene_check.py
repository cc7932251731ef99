"""The scene checked on its real shapes (Drake) when it loads: no two objects interpenetrate, except an
object and what it rests on or in, and fixed furniture among itself (the layout's doors stand in walls)."""

from __future__ import annotations

import time

from tamp.errors import SceneError
from tamp.scenes import Scene

PENETRATION_TOL = 0.005   # m: resting contact and rounding; deeper than this is an overlap


def shape_conflicts(scene: Scene) -> list[tuple[str, str, float]]:
    """(a, b, depth in m) for every pair of objects whose collision shapes overlap more than the tolerance."""
    from pydrake.geometry import CollisionFilterDeclaration, GeometrySet

    from drake_scenes.world import build_world

    world = build_world(scene)
    # the planning world filters object-object pairs (only the robot is checked against them): lift
    # that filter in a context of our own, so the check sees every pair of objects
    ctx = world.new_context()
    ids = [g for gs in world.geometry_ids.values() for g in gs]
    world.scene_graph.collision_filter_manager(world.sg_context(ctx)).Apply(
        CollisionFilterDeclaration().AllowWithin(GeometrySet(ids)))
    qo = world.query_object(ctx)
    owner = {g: n for n, ids in world.geometry_ids.items() for g in ids}
    robot = set(world.robot_geometry_ids)
    rests = {(o, sup) for o, (_rel, sup, _l) in scene.supports.items()}
    cat = scene.catalogue
    worst: dict[tuple[str, str], float] = {}
    for pp in qo.ComputePointPairPenetration():
        if pp.id_A in robot or pp.id_B in robot or pp.depth <= PENETRATION_TOL:
            continue
        a, b = owner.get(pp.id_A), owner.get(pp.id_B)
        if a is None or b is None or a == b or (a, b) in rests or (b, a) in rests:
            continue
        if cat[a].fixed and cat[b].fixed:
            continue
        if a not in scene.poses or b not in scene.poses:
            continue            # printable absent objects, parked out of the world
        key = tuple(sorted((a, b)))
        worst[key] = max(worst.get(key, 0.0), float(pp.depth))
    return sorted((a, b, d) for (a, b), d in worst.items())


def check_scene_shapes(scene: Scene) -> float:
    """Raise a SceneError naming the objects in conflict; returns the seconds the check took."""
    t0 = time.perf_counter()
    bad = shape_conflicts(scene)
    if bad:
        a, b, d = max(bad, key=lambda x: x[2])
        more = f" (and {len(bad) - 1} more pair(s): " + ", ".join(f"{x}/{y}" for x, y, _ in bad[:4]
                                                               if (x, y) != (a, b)) + ")" if len(bad) > 1 else ""
        raise SceneError(scene.path, a, f"its shape overlaps {b} by {d * 100:.1f} cm on the real geometry"
                         f"{more}; move one of them")
    return time.perf_counter() - t0
