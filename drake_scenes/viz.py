"""Meshcat views of a scene: a static snapshot or an animation, saved as self-contained HTML.

Meshcat serves on localhost only; `meshcat.StaticHtml()` then inlines the scene
(and any recording) into one page that needs no server.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.math import RigidTransform
from pydrake.planning import RobotDiagramBuilder

from drake_scenes.robot_model import GRIPPER_OPENING
from drake_scenes.world import World, finish, populate, start_q9
from tamp.scenes import Scene

@dataclass(frozen=True)
class Frame:
    """One view: robot configuration (x, y, yaw, 6 arm joints), level, moved objects' poses, the
    base's pitch (on a ramp's surface), the gripper's opening."""

    q9: Sequence[float]
    level: float = 0.0
    objects: dict[str, RigidTransform] = field(default_factory=dict)
    states: dict[tuple[str, str], bool] = field(default_factory=dict)   # (object, 'open'|'up') -> value
    pitch: float = 0.0
    opening: float = GRIPPER_OPENING


def _view_world(scene: Scene, meshcat: Meshcat):
    builder = RobotDiagramBuilder(time_step=0.0)
    builder_parts = populate(builder, scene, 0.0)[1]
    params = MeshcatVisualizerParams()
    params.role = Role.kIllustration
    viz = MeshcatVisualizer.AddToBuilder(builder.builder(), builder.scene_graph(), meshcat, params)
    return finish(builder, builder_parts), viz


def _apply(world: World, context, frame: Frame) -> None:
    world.set_robot(frame.q9, frame.level, context, pitch=frame.pitch, opening=frame.opening)
    for name, X in frame.objects.items():
        world.set_object_pose(name, X, context)
    for (name, key), value in frame.states.items():
        world.set_state(name, key, value, context)


def _camera(meshcat: Meshcat, scene: Scene) -> None:
    room = scene.catalogue.room.get("size", [7.0, 10.0])
    cx, cy = room[0] / 2, room[1] / 2
    span = max(room)
    meshcat.SetCameraPose(np.array([cx - 0.55 * span, cy - 0.75 * span, 0.9 * span]), np.array([cx, cy, 0.0]))


def render_html(scene: Scene, frames: Sequence[Frame] = (), fps: float = 10.0) -> str:
    """The page for `scene`: one frame is a snapshot (default: the robot's start), several an animation."""
    frames = list(frames) or [Frame(start_q9(scene))]
    meshcat = Meshcat()  # a fresh one: a reused Meshcat keeps old animation data in its page
    world, viz = _view_world(scene, meshcat)
    ctx = world.new_context()
    viz_ctx = viz.GetMyContextFromRoot(ctx)
    _camera(meshcat, scene)
    if len(frames) == 1:
        _apply(world, ctx, frames[0])
        viz.ForcedPublish(viz_ctx)
    else:
        viz.StartRecording(set_transforms_while_recording=False)
        for i, f in enumerate(frames):
            ctx.SetTime(i / fps)
            _apply(world, ctx, f)
            viz.ForcedPublish(viz_ctx)
        viz.StopRecording()
        viz.PublishRecording()
    return meshcat.StaticHtml()


def write_html(scene: Scene, out: str | Path, frames: Sequence[Frame] = (), fps: float = 10.0) -> Path:
    """Write the scene (or an animation of `frames`) to `out` atomically; returns the path."""
    out = Path(out)
    html = render_html(scene, frames, fps)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(html)
    tmp.replace(out)
    return out
