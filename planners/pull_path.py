"""The path of an object a stick pulls off its support, and whether it goes through anything: one
check that the refiner (choosing where the object lands) and the validator (on the replayed
plan) both ask.

The object slides level, as the stick's tip drags it, from where it rests towards where it
lands until it is over that spot (past the support's edge), then falls straight down onto it.
Along that path it must go through nothing (drake_scenes.sweeps): not the furniture, not the
things beside it on the support, not the robot where it stands when the pull is done; the stick
(it drags the object) and what rides on the object are the declared contacts.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from pydrake.math import RigidTransform

from drake_scenes.sweeps import straight_poses, sweep_probe
from drake_scenes.world import pose_to_transform
from planners.geo_drake import held_in_gripper, rest_transform
from planners.geo_state import GeoState
from tamp.scenes import Scene
from tamp.state import Pose

PATH_TOL = 0.002         # m: deeper than this into anything is a collision (a resting contact is ~0)
PATH_STEP = 0.01         # m between the sampled poses of the path


def pull_path(start: RigidTransform, end: RigidTransform, step: float = PATH_STEP) -> list[RigidTransform]:
    """Poses of the pulled object: slid level from `start` until over `end`, then down onto it."""
    over = RigidTransform(end.rotation(), [end.translation()[0], end.translation()[1], start.translation()[2]])
    return straight_poses(start, over, step) + straight_poses(over, end, step)[1:]


def path_hits(scene: Scene, obj: str, start: Pose | RigidTransform, end: Pose | RigidTransform,
              world: GeoState, q9: Sequence[float], level_z: float, skip: Iterable[str] = (),
              tol: float = PATH_TOL) -> dict[str, float]:
    """{thing: penetration (m)} deeper than `tol` of `obj` along `pull_path(start, end)`, the other
    objects resting as in `world`, the robot at (q9, level_z) holding world.grasp ("robot" names
    it), `skip` (and the held objects) left out."""
    X_a = start if isinstance(start, RigidTransform) else pose_to_transform(start)
    X_b = end if isinstance(end, RigidTransform) else pose_to_transform(end)
    probe = sweep_probe(scene)
    held = held_in_gripper(world.grasp)
    poses = {n: rest_transform(world, n) for n in world.poses if n != obj}
    probe.load(q9, level_z, poses, dict(world.joints), held)
    depths = probe.along(obj, pull_path(X_a, X_b), skip=[n for n, _ in held] + list(skip))
    return {n: d for n, d in depths.items() if d > tol}


PULLS = ("pull_with",)    # the steps that drag their first argument off its support with a held tool


def pull_errors(scene: Scene, step, before: GeoState, after: GeoState, level_z: float, q9) -> list[str]:
    """The validator's check of a pull `step`: the pulled object gets from where it rested in
    `before` to where it lands in `after` through nothing, what rides on it going with it, the
    robot at (q9, level_z) where the step leaves it."""
    if step.action not in PULLS:
        return []
    obj = step.args[0]
    if obj not in before.poses or obj not in after.poses:
        return [f"the pulled '{obj}' has no resting pose before or after the pull"]
    riders = [n for n in after.poses if n != obj and before.poses.get(n) != after.poses[n]]
    hits = path_hits(scene, obj, rest_transform(before, obj), rest_transform(after, obj), after, q9, level_z, skip=riders)
    return [f"the pulled {obj} goes {d * 100:.1f} cm into {n} on its way to where it lands"
            for n, d in sorted(hits.items())]
