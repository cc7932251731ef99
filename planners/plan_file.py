"""The plan file (docs/plan_schema.md): written atomically, read back checking everything it claims.

`load_plan_file` trusts nothing in the file: the scene is found by content digest (its stored,
resolved path, then relative to the plan file, then the shipped scene), the goal is the constraints
as written (and must be the canonical goal's when a key is given too), the recorded final state,
durations, start times, step summaries, counts and tools must follow from the refined steps, and
every instrument the goal requires (goal.requires) must be used by some step.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from planners.motion_plan import SCHEMA_VERSION as REFINED_VERSION
from planners.motion_plan import RefinedPlan
from tamp.files import atomic_write
from tamp.errors import TampError
from tamp.goals import Goal
from tamp.plan import Plan
from tamp.scenes import Scene

if TYPE_CHECKING:
    from planners.tamp_search import TampResult

PLAN_FORMAT = "toolnet-tamp-plan"
PLAN_VERSION = 1
_TOL = 1e-3           # seconds / metres: the file rounds to 6 digits, so anything past this was edited


def scene_digest(scene: Scene) -> str:
    """A digest of the scene file's content (a plan belongs to one version of its scene)."""
    try:
        data = Path(scene.path).read_bytes()
    except OSError:
        data = repr(sorted((n, p.as_list()) for n, p in scene.poses.items())).encode()
    return hashlib.sha256(data).hexdigest()[:16]


def tools_used(scene: Scene, plan: Plan, goal: Goal) -> list[str]:
    """Catalogue tools the plan acts on that the goal does not name (in order of first use)."""
    cat = scene.catalogue
    goal_objs = set()
    for c in goal.constraints:
        goal_objs.update(a for a in c.args if not a.startswith("?") and a != "*")
    out: list[str] = []
    for s in plan.steps:
        for a in s.args:
            if a in cat.objects and cat[a].tool and a not in goal_objs and a not in out:
                out.append(a)
    return out


def _step_summaries(r: RefinedPlan) -> list[dict[str, Any]]:
    out = []
    for rs in r.steps:
        segs = rs.segments
        out.append({"action": rs.step.action, "verb": rs.step.verb, "args": list(rs.step.args),
                    "start_time": round(rs.start_time, 6), "duration": round(rs.duration, 6),
                    "segments": len(segs),
                    "path_length": round(sum(s.path.length for s in segs), 6),
                    "planners": sorted({s.method for s in segs if s.method})})
    return out


def plan_record(result: "TampResult") -> dict[str, Any]:
    """The plan file's content for a solved result (docs/plan_schema.md)."""
    if result.refined is None:
        raise TampError("no plan to write: the planner found none")
    r, sc = result.refined, result.scene
    return {"format": PLAN_FORMAT, "version": PLAN_VERSION,
            "domain": sc.domain, "scene": sc.number, "scene_file": str(Path(sc.path).resolve()),
            "scene_digest": scene_digest(sc),
            "goal": {"text": result.goal.text, "key": result.goal.key,
                     "constraints": [str(c) for c in result.goal.constraints],
                     "requires": list(result.goal.requires)},
            "seed": result.seed, "duration": round(r.duration, 6), "actions": len(r.steps),
            "tools": tools_used(result.scene, r.plan, result.goal),
            "stats": result.stats.to_dict(), "steps": _step_summaries(r), "refined": r.to_dict()}


def save_plan_file(result: "TampResult", path: str | Path) -> Path:
    """Write the plan file atomically (a temporary file renamed over `path`); the scene's path is stored
    resolved, and relative to the plan file's folder as a fallback when both move together."""
    path = Path(path)
    if path.is_dir():
        raise TampError(f"--json {path} is a folder; give a file name such as {path / 'plan.json'}")
    rec = plan_record(result)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        rec["scene_file_relative"] = os.path.relpath(rec["scene_file"], path.parent.resolve())
    except ValueError:       # another drive (Windows): no relative path
        pass
    text = json.dumps(rec, indent=1)
    atomic_write(path, text)
    return path


@dataclass(frozen=True)
class PlanFile:
    """A plan file read back: the scene it was made for, the goal, the refined plan and its stats."""

    path: Path
    scene: Scene
    goal_text: str
    goal_key: str | None
    constraints: tuple[str, ...]
    seed: int
    refined: RefinedPlan
    stats: dict[str, Any]
    record: dict[str, Any]
    goal: Goal | None = None          # the constraints as written, grounded in the scene


def _show(v: Any, n: int = 50) -> str:
    s = " ".join(repr(v).split())
    return s if len(s) <= n else s[: n - 3] + "..."


def _need(d: dict, key: str, kind, where: str, fname: str):
    if key not in d:
        raise TampError(f"{fname}: {where} has no '{key}'")
    v = d[key]
    if not isinstance(v, kind) or (kind is int and isinstance(v, bool)):
        names = kind.__name__ if isinstance(kind, type) else "/".join(k.__name__ for k in kind)
        raise TampError(f"{fname}: {where}.{key} must be {names}, got {type(v).__name__} {_show(v)}")
    return v


def _number(d: dict, key: str, where: str, fname: str) -> float:
    v = _need(d, key, (int, float), where, fname)
    if isinstance(v, bool) or not math.isfinite(v):
        raise TampError(f"{fname}: {where}.{key} must be a finite number, got {_show(v)}")
    return float(v)


def _find_scene(d: dict, path: Path, fname: str, scene_file, domain: str, number: int):
    """The scene whose content has the plan's digest: --scene-file, the stored path, that path relative to
    the plan file, the shipped scene; a TampError naming what was tried when none matches."""
    from tamp.scenes import load_scene, load_scene_file, scene_path

    digest = d.get("scene_digest")
    if digest is not None and not isinstance(digest, str):
        raise TampError(f"{fname}: scene_digest must be a string, got {_show(digest)}")
    tried: list[str] = []
    places: list[Path] = []
    if scene_file is not None:
        places.append(Path(scene_file))
    else:
        for key in ("scene_file", "scene_file_relative"):
            sf = d.get(key)
            if isinstance(sf, str) and sf and "\x00" not in sf and len(sf) < 4096:
                p = Path(sf)
                places += [p] if p.is_absolute() else [path.parent / p, p]
        try:
            places.append(scene_path(domain, number))
        except (TypeError, ValueError):
            pass
    seen: set[str] = set()
    first = None
    for p in places:
        key = str(p)
        if key in seen:
            continue
        seen.add(key)
        try:
            if not p.is_file():
                tried.append(f"{p} (missing)")
                continue
            sc = load_scene_file(p) if scene_file is not None or p != scene_path(domain, number) \
                else load_scene(domain, number)
        except TampError as e:
            if scene_file is not None:
                raise TampError(f"{fname}: cannot load the plan's scene: {e}") from None
            tried.append(f"{p} ({e})")
            continue
        except OSError as e:
            tried.append(f"{p} ({type(e).__name__})")
            continue
        first = first or sc
        if digest is None or scene_digest(sc) == digest:
            return sc
        tried.append(f"{p} (another version: digest {scene_digest(sc)})")
    if first is not None:
        raise TampError(f"{fname}: the plan was made for another version of scene {domain}/{number} "
                        f"(digest {digest}); tried {'; '.join(tried)}; plan again or give --scene-file")
    raise TampError(f"{fname}: cannot load the plan's scene {domain}/{number}: tried "
                    f"{'; '.join(tried) or 'nothing'}")


def _goal_of(d: dict, goal: dict, scene: Scene, fname: str) -> Goal:
    """The goal as its constraints are written; with a key too, they must be that canonical goal's."""
    from tamp.goal_parser import goal_from_key
    from tamp.goals import parse_constraint
    from tamp.scenes import initial_state

    cons = _need(goal, "constraints", list, "goal", fname)
    text = _need(goal, "text", str, "goal", fname)
    key = goal.get("key", "")
    if key is None:
        key = ""
    if not isinstance(key, str):
        raise TampError(f"{fname}: goal.key must be a string, got {_show(key)}")
    if not cons:
        raise TampError(f"{fname}: goal.constraints is empty; a plan file states what its plan achieves")
    state = initial_state(scene)
    parsed = []
    for c in cons:
        if not isinstance(c, str):
            raise TampError(f"{fname}: goal.constraints holds {_show(c)}; each must be a string like 'in(milk, fridge)'")
        try:
            parsed += parse_constraint(c, scene.catalogue, state.objects)
        except TampError as e:
            raise TampError(f"{fname}: goal.constraints: {e}") from None
    g = Goal(text=text, constraints=tuple(parsed), key=key, requires=_requires_of(goal, scene, state, fname))
    if key:
        try:
            canon = goal_from_key(scene.domain, key, state)
        except TampError as e:
            raise TampError(f"{fname}: goal.key: {e}") from None
        if set(canon.constraints) != set(g.constraints):
            extra = sorted(map(str, set(g.constraints) - set(canon.constraints)))
            lack = sorted(map(str, set(canon.constraints) - set(g.constraints)))
            raise TampError(f"{fname}: goal.constraints do not match goal key '{key}'"
                            + (f": {', '.join(extra)} not in it" if extra else "")
                            + (f"; missing {', '.join(lack)}" if lack else ""))
    return g


def _requires_of(goal: dict, scene: Scene, state, fname: str) -> tuple[str, ...]:
    """The instruments the goal requires as the file writes them (none when the key is missing)."""
    from tamp.instruments import check_required

    req = goal.get("requires", [])
    if not isinstance(req, list) or not all(isinstance(r, str) for r in req):
        raise TampError(f"{fname}: goal.requires must be a list of object names such as [\"tape\"], got {_show(req)}")
    for r in req:
        try:
            check_required(scene.catalogue, r, tuple(state.objects), scene.name, "in goal.requires")
        except TampError as e:
            raise TampError(f"{fname}: {e}") from None
    if len(set(req)) != len(req):
        raise TampError(f"{fname}: goal.requires names an object twice: {_show(req)}")
    return tuple(req)


def load_plan_file(path: str | Path, scene_file: str | Path | None = None) -> PlanFile:
    """Read and check a plan file; raises TampError naming the file and what is wrong.

    Checks the format and version, the scene (by content digest), the goal as written, that every
    step's motions are well formed, and that every derived claim (final state, durations, start times,
    step summaries, counts, tools) follows from the refined steps. `scene_file` overrides the scene.
    """
    path = Path(path)
    fname = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TampError(f"plan file not found: {fname}") from None
    except IsADirectoryError:
        raise TampError(f"plan file {fname} is a folder; give the .json file `tamp plan --json` wrote") from None
    except (OSError, UnicodeDecodeError) as e:
        raise TampError(f"cannot read plan file {fname}: {type(e).__name__}") from None
    try:
        d = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as e:
        raise TampError(f"{fname} is not valid JSON ({' '.join(str(e).split())[:120]}); "
                        "was it cut short or edited?") from None
    if not isinstance(d, dict) or d.get("format") != PLAN_FORMAT:
        raise TampError(f"{fname} is not a toolnet-tamp plan file (expected \"format\": \"{PLAN_FORMAT}\"; "
                        "write one with `tamp plan ... --json FILE`)")
    if d.get("version") != PLAN_VERSION or isinstance(d.get("version"), bool):
        raise TampError(f"{fname}: plan file version {_show(d.get('version'))} is not supported (this build reads "
                        f"version {PLAN_VERSION})")
    domain = _need(d, "domain", str, "the file", fname)
    number = _need(d, "scene", int, "the file", fname)
    goal = _need(d, "goal", dict, "the file", fname)
    seed = _need(d, "seed", int, "the file", fname)
    raw = _need(d, "refined", dict, "the file", fname)
    if raw.get("version") != REFINED_VERSION or isinstance(raw.get("version"), bool):
        raise TampError(f"{fname}: refined-plan version {_show(raw.get('version'))}; this build reads {REFINED_VERSION}")
    from tamp.catalogue import DOMAINS
    if domain not in DOMAINS:
        raise TampError(f"{fname}: cannot load the plan's scene: the plan is for a {_show(domain)[1:-1]} scene; "
                        f"valid domains: {', '.join(DOMAINS)}")
    scene = _find_scene(d, path, fname, scene_file, domain, number)
    if scene.domain != domain:
        raise TampError(f"{fname}: the plan is for a {domain} scene, the scene given is {scene.domain}")
    g = _goal_of(d, goal, scene, fname)
    try:
        refined = RefinedPlan.from_dict(raw)
    except TampError as e:
        raise TampError(f"{fname}: {e}") from None
    except (RecursionError, MemoryError):
        raise TampError(f"{fname}: malformed refined plan (nested too deeply or too large)") from None
    except Exception as e:  # noqa: BLE001 - any shape of bad data is a malformed file, not a crash
        raise TampError(f"{fname}: malformed refined plan ({type(e).__name__}: "
                        f"{' '.join(str(e).split())[:120]})") from None
    _check_refined(refined, scene, fname, d)
    _check_claims(refined, scene, g, fname, d, raw)
    stats = d.get("stats", {})
    if not isinstance(stats, dict):
        raise TampError(f"{fname}: stats must be an object, got {_show(stats)}")
    return PlanFile(path, scene, g.text, g.key or None, tuple(str(c) for c in g.constraints), seed, refined,
                    dict(stats), d, g)


def _check_refined(r: RefinedPlan, scene: Scene, fname: str, d: dict) -> None:
    """Structural checks of a refined plan against its scene (motions, times, names)."""
    import numpy as np

    known = set(scene.catalogue.objects)
    for k, rs in enumerate(r.steps, 1):
        bad = [a for a in rs.step.args if a not in known and a not in ("hand", "floor", "upper_floor", "start")]
        if bad:
            raise TampError(f"{fname}: step {k} {rs.step} names {bad}, not objects of {scene.domain}")
        for j, s in enumerate(rs.segments, 1):
            w = s.path.waypoints
            where = f"step {k} segment {j}"
            if w.ndim != 2 or w.shape[1] != 9 or len(w) < 1:
                raise TampError(f"{fname}: {where}: waypoints must be rows of 9 numbers, got shape {w.shape}")
            if not np.all(np.isfinite(w)):
                raise TampError(f"{fname}: {where}: waypoints hold non-finite numbers")
            if not all(math.isfinite(t) for t in s.times) or not math.isfinite(s.duration):
                raise TampError(f"{fname}: {where}: times and duration must be finite numbers")
            if s.times and (len(s.times) != len(w) or any(b < a - 1e-9 for a, b in zip(s.times, s.times[1:]))):
                raise TampError(f"{fname}: {where}: 'times' must be non-decreasing, one per waypoint "
                                f"({len(s.times)} times for {len(w)} waypoints)")
            if s.duration < 0 or (s.times and abs(s.times[-1] - s.duration) > _TOL):
                raise TampError(f"{fname}: {where}: duration {s.duration} disagrees with its times")
            if s.surface is not None and (s.surface not in known or not scene.catalogue[s.surface].has("ramp")):
                raise TampError(f"{fname}: {where}: 'surface' {_show(s.surface)} is not a ramp of {scene.domain}")
        for n in rs.after.poses:
            if n not in known:
                raise TampError(f"{fname}: step {k} rests '{n}', which is not an object of {scene.domain}")
    if len(r.plan.steps) != len(r.steps):
        raise TampError(f"{fname}: the plan has {len(r.plan.steps)} steps but {len(r.steps)} refined steps")
    for k, (s, rs) in enumerate(zip(r.plan.steps, r.steps), 1):
        if (s.action, tuple(s.args)) != (rs.step.action, tuple(rs.step.args)):
            raise TampError(f"{fname}: step {k}: the symbolic plan says {s}, the refined step {rs.step}")


def _check_initial(r: RefinedPlan, scene: Scene, fname: str) -> None:
    """The plan starts where its scene does: the robot at the scene's start, every object at its pose."""
    x, y, yaw = scene.robot_start
    q = r.initial.q9
    if max(abs(q[0] - x), abs(q[1] - y), abs(math.remainder(q[2] - yaw, 2 * math.pi))) > _TOL:
        raise TampError(f"{fname}: refined.initial puts the robot at ({q[0]:.3f}, {q[1]:.3f}), not at the "
                        f"scene's start ({x:.3f}, {y:.3f})")
    cat = scene.catalogue
    for n, p in scene.poses.items():
        if cat[n].fixed or cat[n].shape == "floor":
            continue
        got = r.initial.poses.get(n)
        if got is None or max(abs(a - b) for a, b in zip(got.as_list(), p.as_list())) > _TOL:
            raise TampError(f"{fname}: refined.initial has {n} at {_show(got.as_list() if got else None)}, the scene "
                            f"at {_show(p.as_list())}")


def _norm(v: Any) -> Any:
    """A value as JSON reads it back (tuples as lists, floats as written)."""
    return json.loads(json.dumps(v))


def _check_claims(r: RefinedPlan, scene: Scene, goal: Goal, fname: str, d: dict, raw: dict) -> None:
    """Every claim the file makes that follows from the refined steps must agree with them."""
    t = 0.0
    for k, rs in enumerate(r.steps, 1):
        if abs(rs.start_time - t) > _TOL:
            raise TampError(f"{fname}: step {k} starts at {rs.start_time} s but the steps before it end at {t:.3f} s")
        t += rs.duration
    if abs(_number(d, "duration", "the file", fname) - r.duration) > _TOL:
        raise TampError(f"{fname}: duration {d['duration']} disagrees with its steps ({r.duration:.3f} s)")
    if "duration" in raw and abs(_number(raw, "duration", "refined", fname) - r.duration) > _TOL:
        raise TampError(f"{fname}: refined.duration {raw['duration']} disagrees with its steps ({r.duration:.3f} s)")
    if _need(d, "actions", int, "the file", fname) != len(r.steps):
        raise TampError(f"{fname}: actions {d['actions']} but the plan has {len(r.steps)} steps")
    if "final" in raw and _norm(raw["final"]) != _norm(r.final.to_dict()):
        raise TampError(f"{fname}: refined.final is not the state after the last step (was it edited?)")
    if raw.get("seed", d["seed"]) != d["seed"]:
        raise TampError(f"{fname}: refined.seed {_show(raw.get('seed'))} disagrees with seed {d['seed']}")
    if (raw.get("domain", scene.domain), raw.get("scene", scene.name)) != (scene.domain, scene.name) or \
            (r.plan.domain, r.plan.scene) != (scene.domain, scene.name):
        raise TampError(f"{fname}: the refined plan names scene {_show(raw.get('scene'))}, not {scene.name}")
    _check_initial(r, scene, fname)
    steps = _need(d, "steps", list, "the file", fname)
    want = _norm(_step_summaries(r))
    if len(steps) != len(want):
        raise TampError(f"{fname}: steps lists {len(steps)} summaries for {len(want)} refined steps")
    for k, (a, b) in enumerate(zip(steps, want), 1):
        if not isinstance(a, dict):
            raise TampError(f"{fname}: steps[{k - 1}] must be an object, got {_show(a)}")
        for key, v in b.items():
            got = a.get(key)
            same = (isinstance(got, (int, float)) and not isinstance(got, bool) and isinstance(v, (int, float))
                    and abs(got - v) <= _TOL) if isinstance(v, float) else got == v
            if not same:
                raise TampError(f"{fname}: steps[{k - 1}].{key} is {_show(got)} but the refined step gives {_show(v)}")
    tools = _need(d, "tools", list, "the file", fname)
    if tools != tools_used(scene, r.plan, goal):
        raise TampError(f"{fname}: tools {_show(tools)} but the plan uses {tools_used(scene, r.plan, goal)}")
    from planners.tool_use import uses_object

    lack = [t for t in goal.requires if not uses_object(r.plan, t)]
    if lack:
        raise TampError(f"{fname}: goal.requires {', '.join(lack)} but no step of the plan uses "
                        f"{'them' if len(lack) > 1 else 'it'}")


__all__ = ["PLAN_FORMAT", "PLAN_VERSION", "PlanFile", "load_plan_file", "plan_record", "save_plan_file",
           "scene_digest", "tools_used"]
