"""The scene file's schema (pydantic): types, ranges and keys, checked before any placement.

`check_scene_dict(raw, fname)` returns the file as plain, typed data or raises a SceneError
naming the file, the entry, the field, the bad value and what is valid. What the schema
cannot know (object names, surfaces, containers) is checked by tamp/scenes.py after it.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictInt, StrictStr, ValidationError

from tamp.catalogue import DOMAINS
from tamp.errors import SceneError, suggest

# Every number in a scene file is metres or degrees in a room of ~10 m: anything past these
# bounds is a typo (or a fuzzer), and would only overflow the geometry later.
COORD_MAX = 1000.0
YAW_MAX = 3600.0
HEIGHT_MAX = 10.0

Coord = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-COORD_MAX, le=COORD_MAX)]
Yaw = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-YAW_MAX, le=YAW_MAX)]
Height = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-HEIGHT_MAX, le=HEIGHT_MAX)]
Point = Annotated[list[Coord], Field(min_length=2, max_length=2)]
Name = Annotated[str, Field(strict=True, min_length=1, max_length=100)]

_STRICT = ConfigDict(extra="forbid", strict=True)


class EntryModel(BaseModel):
    """One object's entry: a relation to its support, an optional point, yaw, shelf level, states."""

    model_config = _STRICT
    on: Name | None = None
    inside: Name | None = None
    at: Point | None = None
    yaw: Yaw | None = None
    level: Annotated[StrictInt, Field(ge=0, le=20)] | None = None
    height: Height | None = None
    states: dict[StrictStr, StrictBool] | None = None


class RobotModel(BaseModel):
    """Where the robot starts: a point on the floor and a heading in degrees."""

    model_config = _STRICT
    at: Point
    yaw: Yaw = 0.0


class SceneModel(BaseModel):
    """The top level of a scene file."""

    model_config = _STRICT
    domain: StrictStr
    scene: Annotated[StrictInt, Field(ge=0, le=10**6)] = 0
    description: Annotated[StrictStr, Field(max_length=2000)] = ""
    absent: list[Name] | None = None
    objects: dict[Name, EntryModel | None] | None = None
    robot: RobotModel | None = None
    # objects of the scene's own (tamp.scenes.with_new_objects checks each description in detail)
    new_objects: dict[Name, dict[StrictStr, Any]] | None = None


# What each field accepts, said the way a user reads it.
_VALID = {
    "domain": f"one of {', '.join(DOMAINS)}",
    "scene": "a whole number such as 1",
    "description": "a line of text",
    "absent": "a list of object names such as [stool, hammer]",
    "objects": "a mapping of object name -> placement such as {milk: {on: fridge}}",
    "robot": "{at: [x, y], yaw: degrees}",
    "new_objects": "a mapping of new object name -> {shape, size: [l, w, h], properties, ...} or {mesh: file.obj, ...} (docs/toolnet.md)",
    "on": "the name of a surface, such as table_big",
    "inside": "the name of a container, such as fridge",
    "at": "[x, y]: two finite numbers in metres (within ±%g)" % COORD_MAX,
    "yaw": "a finite number of degrees (within ±%g), such as 90" % YAW_MAX,
    "level": "a whole number >= 0: the shelf or container level, 0 the lowest",
    "height": "a finite number of metres (within ±%g)" % HEIGHT_MAX,
    "states": "a mapping of state -> true/false, such as {open: true}",
}
_TOP_KEYS = "domain, scene, description, absent, objects, robot, new_objects"
_ENTRY_KEYS = "on, inside, at, yaw, level, height, states"


def show(value: Any, n: int = 60) -> str:
    """A value as one short line for an error message."""
    s = " ".join(repr(value).split())
    return s if len(s) <= n else s[: n - 3] + "..."


def _data_loc(loc: tuple, raw: Any, missing: bool) -> list:
    """The parts of a pydantic error location that are keys or indexes of the file's data, in order:
    the schema's own tags (union members such as 'EntryModel', 'function-after[...]', 'nullable') are
    left out, whatever a user's key looks like; a missing key, the last part, is kept."""
    out, node = [], raw
    for k, p in enumerate(loc):
        if isinstance(node, dict) and p in node:
            out.append(p)
            node = node[p]
        elif isinstance(node, list) and isinstance(p, int) and 0 <= p < len(node):
            out.append(p)
            node = node[p]
        elif missing and k == len(loc) - 1:
            out.append(p)
    return out


def _first_error(e: ValidationError, raw: dict) -> tuple[str, str]:
    """(entry, reason) of the first schema error, with the field, the bad value and what is valid."""
    err = e.errors()[0]
    loc = _data_loc(err["loc"], raw, err["type"] == "missing")
    value = err.get("input")
    if err["type"] == "extra_forbidden":
        key = loc[-1]
        if len(loc) == 1:
            return "(file)", f"unknown key {show(key)}; valid keys: {_TOP_KEYS}"
        if loc[0] == "robot":
            return "robot", f"unknown key {show(key)}; valid keys: at, yaw"
        return str(loc[1]), f"unknown key {show(key)}; valid: {_ENTRY_KEYS}"
    if err["type"] == "missing":
        key = loc[-1]
        where = "(file)" if len(loc) == 1 else str(loc[0])
        return where, f"missing '{key}': give {_VALID.get(str(key), 'a value')}"
    if loc and loc[0] == "objects" and len(loc) >= 2:
        entry = str(loc[1])
        field = next((str(p) for p in loc[2:] if isinstance(p, str)), None)
        if field is None:
            if len(loc) == 2 and err["type"] != "model_type":
                # a bad key, not a bad value: the name itself
                return show(loc[1]), "object names are text such as milk"
            return entry, (f"placement {show(value)} is not a mapping; write e.g. {{on: table_big}} "
                           "or {on: floor, at: [x, y]}")
        if field == "states":
            key = loc[3] if len(loc) > 3 else None
            if key is not None and err["type"].startswith("bool"):
                return entry, f"field 'states.{key}': got {show(value)}; valid: true or false"
            return entry, f"field 'states': got {show(value)}; valid: {_VALID['states']}"
        whole = (raw.get("objects") or {}).get(loc[1], {}) if isinstance(raw.get("objects"), dict) else {}
        got = whole.get(field, value) if isinstance(whole, dict) else value
        return entry, f"field '{field}': got {show(got)}; valid: {_VALID[field]}"
    field = str(loc[0]) if loc else "(file)"
    if field == "robot" and len(loc) >= 2 and isinstance(loc[1], str):
        sub = str(loc[1])
        got = raw.get("robot", {}).get(sub, value) if isinstance(raw.get("robot"), dict) else value
        return "robot", f"field '{sub}': got {show(got)}; valid: {_VALID[sub]}"
    got = raw.get(field, value)
    return field, f"got {show(got)}; valid: {_VALID.get(field, err['msg'])}"


def check_scene_dict(raw: Any, fname: str) -> dict[str, Any]:
    """The scene file's content checked against the schema, as plain data (unset keys left out)."""
    if not isinstance(raw, dict):
        raise SceneError(fname, "(file)", f"a scene file must be a mapping with 'domain' and 'objects', "
                         f"got {show(raw)}")
    bad = [k for k in raw if not isinstance(k, str)]
    if bad:
        raise SceneError(fname, "(file)", f"key {show(bad[0])} is not text; valid keys: {_TOP_KEYS}")
    try:
        m = SceneModel.model_validate(raw)
    except ValidationError as e:
        entry, reason = _first_error(e, raw)
        raise SceneError(fname, entry, reason) from None
    if m.domain not in DOMAINS:
        raise SceneError(fname, "domain", f"unknown domain {show(m.domain)}; valid domains: {', '.join(DOMAINS)}"
                         + suggest(m.domain, DOMAINS))
    out = m.model_dump(exclude_unset=True)
    for name, entry in (out.get("objects") or {}).items():
        if entry is None:
            out["objects"][name] = {}
    return out
