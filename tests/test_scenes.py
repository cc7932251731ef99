"""The 20 shipped scenes: they load, pose every goal, vary as the paper's scenes do,
leave the robot room to move, and bad scene files get errors naming file, entry, reason."""

from __future__ import annotations

import math
from collections import deque
from pathlib import Path

import numpy as np
import pytest
import yaml

from tamp.catalogue import load_catalogue
from tamp.errors import GoalError, SceneError, TampError
from tamp.footprint import Footprint
from tamp.goals import canonical_goals, ground_goal
from tamp.yaml_io import load_yaml
from tamp.scenes import Scene, initial_state, list_scenes, load_scene, load_scene_file, scene_path

DOMAINS = ("home", "factory")
ALL = [(d, n) for d in DOMAINS for n in range(1, 11)]
BAD = Path(__file__).parent / "data" / "bad_scenes"

# (goal, scene) pairs that cannot be posed because an object the goal names is absent.
UNPOSABLE: set[tuple[str, str]] = set()

ROBOT_RADIUS = 0.45     # half the 0.9 m corridor a 0.67 m wide base needs, with margin
START_CLEARANCE = 0.6   # the base (0.99 x 0.67) turns in place within this radius
REACH = 1.0             # base centre to an object's footprint for the arm to work on it
GRID = 0.05

_FLAT = {"patch", "wall", "door", "switch", "floor"}


@pytest.fixture(scope="module", params=ALL, ids=[f"{d}-{n}" for d, n in ALL])
def scene(request) -> Scene:
    return load_scene(*request.param)


# ---- loading -------------------------------------------------------------------

@pytest.mark.parametrize("domain", DOMAINS)
def test_ten_scenes_per_domain(domain):
    assert list_scenes(domain) == list(range(1, 11))


def test_scene_loads_with_header(scene):
    assert scene.description.strip(), f"{scene.path} needs a one-line description"
    assert scene.number == int(Path(scene.path).stem.split("_")[1])
    assert scene.domain in DOMAINS
    cat = scene.catalogue
    # every movable object is placed or absent, never both
    for name, o in cat.objects.items():
        if not o.fixed:
            assert (name in scene.poses) != (name in scene.absent), name


def test_unknown_scene_number_lists_valid_ones():
    with pytest.raises(TampError, match=r"no scene 11 in domain 'home'; valid scenes: 1, 2"):
        load_scene("home", 11)


@pytest.mark.parametrize("domain", DOMAINS)
def test_furniture_identical_across_scenes(domain):
    base = load_scene(domain, 1)
    fixed = [n for n, o in base.catalogue.objects.items() if o.fixed and o.shape != "switch"]
    for n in range(2, 11):
        s = load_scene(domain, n)
        for name in fixed:
            assert s.poses[name] == base.poses[name], f"{domain}/{n} moved {name}"


# ---- goals ---------------------------------------------------------------------

def test_every_canonical_goal_is_posed_and_open(scene):
    state = initial_state(scene)
    for key, spec in canonical_goals(scene.domain).items():
        if (key, scene.name) in UNPOSABLE:
            with pytest.raises(GoalError):
                ground_goal(spec, state)
            continue
        goal = ground_goal(spec, state)
        assert goal.constraints
        assert not goal.satisfied(state), f"{key} already holds in {scene.name}"


# Groups of objects of which at least one must be in the scene (or be printable) so
# that every goal stays solvable: the tool alternatives of DOMAIN_FACTS.md.
NEEDED = {
    "home": {
        "climb (fridge/cupboard top)": ["stool", "chair"],
        "glue or tape (stick paper)": ["glue", "tape"],
        "cleaner (dirt)": ["mop", "sponge", "vacuum"],
        "box (cubes goal)": ["box"],
        "paper": ["paper"],
    },
    "factory": {
        "ramp or lift": ["ramp", "lift"],
        "glue or tape": ["glue", "tape"],
        "fuel": ["gasoline", "coal", "wood"],
        "welder": ["welder"], "spray paint": ["spray_paint"],
        "mop (oil)": ["mop"],
        "a fastener": ["screw", "nail"],
        "a driver": ["hammer", "brick", "screwdriver"],
        "climb (long shelf top)": ["ladder", "stool"],
    },
}


def _available(scene: Scene, name: str) -> bool:
    return name in scene.poses or (name in scene.absent and scene.catalogue[name].has("printable"))


def test_tool_alternatives_remain(scene):
    for why, group in NEEDED[scene.domain].items():
        assert any(_available(scene, o) for o in group), f"{scene.name}: nothing for {why}: {group}"
    if scene.domain == "home":
        # a switch behind the couch is out of the base's reach: the stick must be there
        sw, couch = scene.poses["light_switch"], scene.catalogue["couch"]
        cp = scene.poses["couch"]
        half = couch.size[1] / 2  # the couch is turned 90 deg: its length runs along x
        if abs(sw.x - cp.x) < half:
            assert "stick" in scene.poses, f"{scene.name}: switch behind the couch but no stick"
    if scene.domain == "factory" and "wood" in scene.poses and not any(
            o in scene.poses for o in ("gasoline", "coal")):
        assert "wood_cutter" in scene.poses


# ---- variation across a domain (DOMAIN_FACTS.md "Scenes: 10 per domain") ------

def _supports(domain: str, obj: str) -> set[tuple[str, str]]:
    out = set()
    for n in range(1, 11):
        s = load_scene(domain, n)
        if obj in s.supports:
            rel, sup, _ = s.supports[obj]
            out.add((rel, sup))
    return out


def test_home_variation():
    assert {("on", "fridge"), ("on", "shelf"), ("in", "cupboard"), ("on", "cupboard"),
            ("on", "table_big"), ("on", "table_small"), ("on", "floor")} <= _supports("home", "milk")
    fruit = set().union(*(_supports("home", f) for f in ("apple", "orange", "banana")))
    assert {("on", "table_small"), ("on", "shelf"), ("in", "cupboard"), ("on", "cupboard"),
            ("on", "couch"), ("on", "floor"), ("on", "table_big")} <= fruit
    assert {("on", "floor"), ("on", "fridge"), ("on", "cupboard")} <= _supports("home", "dirt")
    heights = {load_scene("home", n).poses["light_switch"].z for n in range(1, 11)}
    assert heights == {0.5, 1.2}
    absent = [set(load_scene("home", n).absent) for n in range(1, 11)]
    assert any(absent) and not all(absent)
    for a in absent:
        assert "box" not in a and not {"stool", "chair"} <= a and not {"glue", "tape"} <= a


def test_factory_variation():
    crates = set().union(*(_supports("factory", c) for c in ("crate_green", "crate_red", "crate_peach")))
    assert {("on", "floor"), ("on", "upper_floor"), ("on", "long_shelf"), ("on", "platform")} <= crates
    assert any(sup.startswith("crate_") for _, sup in crates), "no stacked crates in any scene"
    assert {("on", "long_shelf"), ("in", "cupboard")} <= _supports("factory", "coal")
    scenes = [load_scene("factory", n) for n in range(1, 11)]
    assert any(s.states["lift"]["up"] for s in scenes) and not all(s.states["lift"]["up"] for s in scenes)
    for obj in ("hammer", "screwdriver", "screw", "nail"):
        assert any(obj in s.absent for s in scenes), f"{obj} is never absent"
        assert any(obj in s.poses for s in scenes), f"{obj} is always absent"
    for s in scenes:
        for tool in ("screwdriver", "drill", "welder"):
            assert s.supports.get(tool, ("", ""))[1] != "worktable", f"{s.name}: {tool} starts on the worktable"
        for spill in ("water", "oil"):
            assert s.supports[spill][1] == "floor"
        assert s.supports["ramp"][1] == "floor" if "ramp" in s.poses else True
        assert {s.supports[p][1] for p in ("part_1", "part_2", "part_3")} <= {"assembly_station", "table", "worktable"}


# ---- room for the robot --------------------------------------------------------

def _standing_on(scene: Scene, level: str) -> list[str]:
    """Objects whose footprint stands directly on `level` (floor or upper_floor)."""
    return [n for n, (rel, sup, _) in scene.supports.items() if sup == level]


def _distance_field(fp: Footprint, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    c, s = math.cos(fp.yaw), math.sin(fp.yaw)
    dx, dy = xs - fp.x, ys - fp.y
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    ex = np.maximum(np.abs(lx) - fp.l / 2, 0.0)
    ey = np.maximum(np.abs(ly) - fp.w / 2, 0.0)
    return np.hypot(ex, ey)


def _reachable(bounds, obstacles: list[Footprint], start: tuple[float, float]):
    """Grid cells a disc robot of ROBOT_RADIUS reaches from `start` inside `bounds`."""
    (x0, y0), (x1, y1) = bounds
    xs1 = np.arange(x0 + ROBOT_RADIUS, x1 - ROBOT_RADIUS + 1e-9, GRID)
    ys1 = np.arange(y0 + ROBOT_RADIUS, y1 - ROBOT_RADIUS + 1e-9, GRID)
    xs, ys = np.meshgrid(xs1, ys1, indexing="ij")
    free = np.ones(xs.shape, dtype=bool)
    for fp in obstacles:
        free &= _distance_field(fp, xs, ys) > ROBOT_RADIUS
    i0 = int(np.argmin(np.abs(xs1 - start[0])))
    j0 = int(np.argmin(np.abs(ys1 - start[1])))
    assert free[i0, j0], f"start {start} is not free"
    seen = np.zeros_like(free)
    seen[i0, j0] = True
    todo = deque([(i0, j0)])
    while todo:
        i, j = todo.popleft()
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < free.shape[0] and 0 <= b < free.shape[1] and free[a, b] and not seen[a, b]:
                seen[a, b] = True
                todo.append((a, b))
    return xs[seen], ys[seen]


def _check_level(scene: Scene, level: str, bounds, start, skip=()) -> None:
    cat = scene.catalogue
    names = [n for n in _standing_on(scene, level) if n not in skip]
    # the robot drives onto the lift; flat patches do not block it
    obstacles = [n for n in names if cat[n].shape not in _FLAT and cat[n].shape != "lift"]
    if level == "floor" and "upper_floor" in scene.poses:
        obstacles.append("upper_floor")
    fps = {n: _fp(scene, n) for n in set(names) | set(obstacles)}
    xs, ys = _reachable(bounds, [fps[n] for n in obstacles], start)
    for n in names:
        d = float(_distance_field(fps[n], xs, ys).min())
        assert d <= REACH, f"{scene.name}: {n} on the {level} is {d:.2f} m from any free base position"


def _fp(scene: Scene, name: str) -> Footprint:
    p, o = scene.poses[name], scene.catalogue[name]
    return Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw)


def test_robot_start_is_clear(scene):
    x, y, _ = scene.robot_start
    here = Footprint(x, y, 0.0, 0.0)
    for n in _standing_on(scene, "floor"):
        if scene.catalogue[n].shape in _FLAT:
            continue
        assert _fp(scene, n).gap(here) >= START_CLEARANCE, f"{scene.name}: {n} crowds the robot start"


def test_floor_objects_inside_the_room(scene):
    cat = scene.catalogue
    w, h = cat.room["size"]
    room = Footprint(w / 2, h / 2, w, h)
    outside = [Footprint((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, b[0] - a[0], b[1] - a[1])
               for a, b in [cat.room["outside"]]] if "outside" in cat.room else []
    for n in _standing_on(scene, "floor"):
        fp = _fp(scene, n)
        assert room.contains(fp) or any(o.contains(fp) for o in outside), f"{scene.name}: {n} leaves the room"


def test_every_floor_object_is_reachable(scene):
    cat = scene.catalogue
    w, h = cat.room["size"]
    x, y, _ = scene.robot_start
    # the dumpster stands outside the door; the door's inner side must be reachable instead
    skip = ("dumpster",) if scene.domain == "home" else ()
    _check_level(scene, "floor", ((0.0, 0.0), (w, h)), (x, y), skip)
    if scene.domain == "home":
        door = scene.poses["door"]
        xs, ys = _reachable(((0.0, 0.0), (w, h)),
                            [_fp(scene, n) for n in _standing_on(scene, "floor")
                             if cat[n].shape not in _FLAT and n != "dumpster"], (x, y))
        assert float(np.hypot(xs - door.x, ys - (door.y - 0.6)).min()) <= 0.2, "the door is blocked"


@pytest.mark.parametrize("n", range(1, 11))
def test_upper_level_is_reachable_from_the_lift(n):
    scene = load_scene("factory", n)
    up = _fp(scene, "upper_floor")
    lift = scene.poses["lift"]
    bounds = ((up.x - up.l / 2, up.y - up.w / 2), (up.x + up.l / 2, up.y + up.w / 2))
    _check_level(scene, "upper_floor", bounds, (up.x - up.l / 2 + ROBOT_RADIUS + 0.05, lift.y))


@pytest.mark.parametrize("n", range(1, 11))
def test_lift_is_reachable_on_the_floor(n):
    scene = load_scene("factory", n)
    cat = scene.catalogue
    w, h = cat.room["size"]
    obstacles = [_fp(scene, n) for n in _standing_on(scene, "floor")
                 if cat[n].shape not in _FLAT and cat[n].shape != "lift"]
    x, y, _ = scene.robot_start
    xs, ys = _reachable(((0.0, 0.0), (w, h)), obstacles, (x, y))
    lift = _fp(scene, "lift")
    # the base drives onto the lift from its open (west) end
    d = np.hypot(xs - (lift.x - lift.l / 2 - 0.5), ys - lift.y)
    assert float(d.min()) <= GRID * 2, f"{scene.name}: the way onto the lift is blocked"


# ---- bad scene files ----------------------------------------------------------

def _scene_01(domain: str = "home") -> dict:
    return load_yaml(scene_path(domain, 1).read_text())


def _write(tmp_path: Path, raw: dict, name: str = "bad.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(raw, sort_keys=False))
    return p


def _error(path: Path) -> SceneError:
    with pytest.raises(SceneError) as e:
        load_scene_file(path)
    err = e.value
    assert err.file == str(path) and str(path) in str(err)
    assert f"entry '{err.entry}'" in str(err)
    return err


def test_scene_01_round_trips_through_tmp(tmp_path):
    assert load_scene_file(_write(tmp_path, _scene_01())).poses == load_scene("home", 1).poses


def test_unknown_object_gets_a_suggestion(tmp_path):
    raw = _scene_01()
    raw["objects"]["milkk"] = raw["objects"].pop("milk")
    err = _error(_write(tmp_path, raw))
    assert err.entry == "milkk" and "unknown object" in err.reason and "did you mean: milk" in err.reason


def test_unknown_absent_object(tmp_path):
    raw = _scene_01()
    raw["absent"] = ["stoool"]
    err = _error(_write(tmp_path, raw))
    assert err.entry == "absent: stoool" and "stool" in err.reason


def test_on_a_non_surface(tmp_path):
    raw = _scene_01()
    raw["objects"]["milk"] = {"on": "mop"}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "milk" and "mop is not a surface" in err.reason and "table_big" in err.reason


def test_inside_a_non_container(tmp_path):
    raw = _scene_01()
    raw["objects"]["milk"] = {"inside": "table_big"}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "milk" and "table_big is not a container" in err.reason and "fridge" in err.reason


def test_overlapping_floor_footprints(tmp_path):
    raw = _scene_01()
    raw["objects"]["chair"] = {"on": "floor", "at": [4.6, 6.6]}  # onto the box at [4.5, 6.5]
    err = _error(_write(tmp_path, raw))
    assert {err.entry} <= {"chair", "box"} and "overlaps" in err.reason
    assert ({"chair", "box"} - {err.entry}).pop() in err.reason


def test_object_standing_in_furniture(tmp_path):
    raw = _scene_01()
    raw["objects"]["stool"] = {"on": "floor", "at": [0.4, 8.6]}  # inside the fridge's footprint
    err = _error(_write(tmp_path, raw))
    assert "overlaps" in err.reason and "fridge" in (err.entry + err.reason)


def test_movable_object_neither_placed_nor_absent(tmp_path):
    raw = _scene_01()
    del raw["objects"]["stick"]
    err = _error(_write(tmp_path, raw))
    assert err.entry == "stick" and "neither placed nor listed under 'absent'" in err.reason


def test_placed_and_absent(tmp_path):
    raw = _scene_01()
    raw["absent"] = ["stick"]
    err = _error(_write(tmp_path, raw))
    assert err.entry == "stick" and "both placed and listed as absent" in err.reason


def test_furniture_moved_by_a_scene(tmp_path):
    raw = _scene_01()
    raw["objects"]["fridge"] = {"on": "floor", "at": [3.0, 3.0]}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "fridge" and "placed by the domain layout" in err.reason


def test_furniture_cannot_be_absent(tmp_path):
    raw = _scene_01()
    raw["absent"] = ["couch"]
    err = _error(_write(tmp_path, raw))
    assert err.entry == "absent: couch" and "furniture cannot be absent" in err.reason


def test_unknown_state_key(tmp_path):
    raw = _scene_01()
    raw["objects"]["fridge"] = {"states": {"broken": True}}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "fridge" and "unknown state 'broken'" in err.reason and "open" in err.reason


def test_state_the_object_does_not_have(tmp_path):
    raw = _scene_01()
    raw["objects"]["couch"] = {"states": {"open": True}}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "couch" and "has no state 'open'" in err.reason


def test_does_not_fit_on_its_support(tmp_path):
    raw = _scene_01()
    raw["objects"]["big_tray"] = {"on": "tray"}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "big_tray" and "does not fit on tray" in err.reason


def test_support_absent(tmp_path):
    raw = _scene_01()
    raw["absent"] = ["tray"]
    del raw["objects"]["tray"]
    raw["objects"]["sponge"] = {"on": "tray"}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "sponge" and "tray is absent" in err.reason


def test_bad_yaml_fixture():
    path = BAD / "bad_yaml.yaml"
    err = _error(path)
    assert err.entry == "(file)" and "not valid YAML" in err.reason and "line" in err.reason


def test_unknown_object_fixture():
    err = _error(BAD / "unknown_object.yaml")
    assert err.entry == "bananna" and "did you mean: banana" in err.reason


def test_not_a_mapping_fixture():
    err = _error(BAD / "not_a_mapping.yaml")
    assert err.entry == "(file)" and "mapping" in err.reason


def test_unknown_domain(tmp_path):
    raw = _scene_01()
    raw["domain"] = "kitchen"
    err = _error(_write(tmp_path, raw))
    assert err.entry == "domain" and "valid domains: home, factory" in err.reason


def test_factory_scene_on_upper_floor_takes_world_coordinates(tmp_path):
    raw = _scene_01("factory")
    raw["objects"]["box"] = {"on": "upper_floor", "at": [9.3, 6.5]}
    s = load_scene_file(_write(tmp_path, raw))
    assert (s.poses["box"].x, s.poses["box"].y, s.poses["box"].z) == (9.3, 6.5, 1.0)
    raw["objects"]["box"] = {"on": "upper_floor", "at": [6.0, 6.5]}  # over the lower floor
    err = _error(_write(tmp_path, raw, "bad2.yaml"))
    assert err.entry == "box" and "does not fit on upper_floor" in err.reason


def test_unknown_support_gets_a_suggestion(tmp_path):
    raw = _scene_01()
    raw["objects"]["milk"] = {"on": "tabel_big"}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "milk" and "unknown object" in err.reason and "table_big" in err.reason


def test_level_out_of_range(tmp_path):
    raw = _scene_01()
    raw["objects"]["milk"] = {"inside": "fridge", "level": 5}
    err = _error(_write(tmp_path, raw))
    assert err.entry == "milk" and "levels 0..2" in err.reason
