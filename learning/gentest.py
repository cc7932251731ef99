"""GenTest I-V as real scene files: objects really moved, removed or replaced (TOOLNET.md section 4).

Each case is a shipped scene's file with one change, written as a scene file of its own (its `scene:`
number unique in the set, so its pair id is too), and a goal of the domain that still makes sense
after the change. The types:

- I   moved: two tools of the same kind swap places (the trays; the stool and the chair), or a goal
        object moves to another support (the milk from the fridge top onto a table: no tool needed);
- II  removed: a tool taken out (the paper's tray, mop, glue, box, blow dryer, brick, and the fastest
        tool of the base pair where the collected labels are given);
- III replaced by an unseen alternative of a plausible shape: a new object with its own name, the
        replaced tool's shape, size and properties (box -> crate or basket, stool -> seat or step
        ladder, toolbox -> bucket, mop -> washcloth);
- IV  replaced by an unrelated object: a new candidate with its own name, size and no use (stool ->
        headphones, wood cutter -> table lamp); it must not be predicted;
- V   the goal object replaced by an unseen one of its class (apple -> guava; a crate -> a barrel).

Every file is loaded back (`tamp.scenes.load_scene_file`) and its goal grounded before it is kept;
labels come from the planner: `tamp gentest --label` runs the collector on the cases (resumable), which
writes the same records as the tool table. No case is chosen with any model in view.
"""

from __future__ import annotations

import copy
import json
import random
import re
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import yaml

TYPES = ("I", "II", "III", "IV", "V")
FIRST_NUMBER = 1001          # case scene numbers start here (shipped scenes are 1-10)

# type I: tools of one kind whose places are swapped
SWAPS = {"home": [("tray", "tray_2"), ("tray", "big_tray"), ("tray_2", "big_tray"), ("stool", "chair"),
                  ("mop", "vacuum"), ("glue", "tape"), ("box", "big_tray")],
         "factory": [("stool", "ladder"), ("glue", "tape"), ("box", "toolbox"), ("tray", "box"),
                     ("trolley", "box"), ("hammer", "brick")]}
# type I: goal objects moved to other supports
MOVES = {"home": [("milk", "table_big"), ("milk", "table_small"), ("milk", "shelf"), ("paper", "floor"),
                  ("apple", "table_big"), ("banana", "floor")],
         "factory": [("paper", "worktable"), ("board", "worktable"), ("part_1", "worktable")]}
# type II: the paper's removed tools
REMOVALS = {"home": ["tray", "mop", "glue", "box", "stool", "big_tray", "stick", "vacuum"],
            "factory": ["blow_dryer", "brick", "glue", "box", "mop", "stool", "ladder", "hammer"]}
# type III: tool -> unseen alternatives of a plausible shape (the tool's own shape, size and properties)
ALTERNATIVES = {"home": {"box": [("crate", ["crate"]), ("basket", ["basket"])],
                         "stool": [("seat", ["seat"]), ("step_ladder", ["step ladder"])],
                         "mop": [("washcloth", ["washcloth", "cloth"])],
                         "tray": [("platter", ["platter"])], "big_tray": [("serving_board", ["serving board"])],
                         "glue": [("adhesive", ["adhesive"])], "vacuum": [("hoover", ["hoover"])]},
                "factory": {"toolbox": [("bucket", ["bucket"])], "stool": [("seat", ["seat"]), ("step_ladder", ["step ladder"])],
                            "box": [("basket", ["basket"]), ("carton", ["carton"])], "mop": [("washcloth", ["washcloth"])],
                            "ladder": [("stepladder", ["stepladder"])], "hammer": [("mallet", ["mallet"])],
                            "glue": [("adhesive", ["adhesive"])]}}
# type IV: tool -> unrelated objects (own size; a candidate with no use)
UNRELATED = {"headphones": ([0.2, 0.18, 0.08], "box"), "table_lamp": ([0.2, 0.2, 0.35], "cylinder"),
             "vase": ([0.15, 0.15, 0.3], "cylinder"), "laptop": ([0.35, 0.25, 0.03], "box")}
UNRELATED_FOR = {"home": ["stool", "chair", "tray", "box", "mop", "stick", "glue"],
                 "factory": ["stool", "ladder", "wood_cutter", "box", "brick", "toolbox", "trolley"]}
# type V: class members replaced by unseen ones (the goal names the class)
NEW_MEMBERS = {"home": {"fruit": ["guava", "pear", "mango", "plum", "peach"]},
               "factory": {"crate": ["barrel", "chest"], "part": ["gear", "bracket", "flange"]}}


@dataclass(frozen=True)
class GenCase:
    """One GenTest case: its type, base scene, goal, the change made, and its scene file."""

    id: str
    type: str
    domain: str
    base_scene: int
    number: int
    goal: str
    change: str
    file: str            # relative to the case folder


def _base(domain: str, scene: int) -> dict[str, Any]:
    from tamp.scenes import scene_path
    from tamp.yaml_io import load_yaml

    return load_yaml(scene_path(domain, scene).read_text())


def _rests_on(raw: dict, name: str) -> bool:
    return any(isinstance(e, dict) and name in (e.get("on"), e.get("inside")) for e in raw["objects"].values())


def _remove(raw: dict, name: str) -> dict:
    out = copy.deepcopy(raw)
    out["objects"].pop(name)
    out["absent"] = sorted(set(out.get("absent") or []) | {name})
    return out


def _replace(raw: dict, old: str, new: str, entry: dict) -> dict:
    out = _remove(raw, old)
    out.setdefault("new_objects", {})[new] = entry
    out["objects"][new] = copy.deepcopy(raw["objects"][old])
    return out


def _catalogue_entry(obj, name_words: list[str], **over) -> dict:
    from tamp.scenes import new_object_entry

    return new_object_entry(obj, name_words, **over)


def _changes(domain: str, scene: int, labels: dict | None) -> list[tuple[str, str, dict, set[str]]]:
    """(type, change, modified raw scene, objects the change touches) of one base scene."""
    from tamp.catalogue import load_catalogue

    cat = load_catalogue(domain)
    raw = _base(domain, scene)
    objs = raw["objects"]
    out: list[tuple[str, str, dict, set[str]]] = []
    for a, b in SWAPS[domain]:
        if a in objs and b in objs and not _rests_on(raw, a) and not _rests_on(raw, b):
            r = copy.deepcopy(raw)
            r["objects"][a], r["objects"][b] = copy.deepcopy(objs[b]), copy.deepcopy(objs[a])
            out.append(("I", f"{a} and {b} swap places", r, {a, b}))
    for o, sup in MOVES[domain]:
        if o in objs and isinstance(objs[o], dict) and objs[o].get("on") != sup and not _rests_on(raw, o):
            r = copy.deepcopy(raw)
            r["objects"][o] = {"on": sup}
            out.append(("I", f"{o} moved onto {sup}", r, {o}))
    removals = list(REMOVALS[domain])
    for (s, _g), lab in (labels or {}).items():
        if s == scene:
            removals += sorted(t for t in lab.fastest if t in cat and cat[t].tool)
    for t in dict.fromkeys(removals):
        if t in objs and not _rests_on(raw, t) and not cat[t].fixed:
            out.append(("II", f"{t} removed", _remove(raw, t), {t}))
    for t, alts in ALTERNATIVES[domain].items():
        if t in objs and not _rests_on(raw, t):
            for new, words in alts:
                out.append(("III", f"{t} replaced by a {new.replace('_', ' ')}",
                            _replace(raw, t, new, _catalogue_entry(cat[t], words)), {t}))
    for t in UNRELATED_FOR[domain]:
        if t in objs and not _rests_on(raw, t):
            for new, (size, shape) in UNRELATED.items():
                entry = {"shape": shape, "size": size, "properties": ["movable"], "tool": True,
                         "words": [new.replace("_", " ")]}
                out.append(("IV", f"{t} replaced by {new.replace('_', ' ')}", _replace(raw, t, new, entry), {t}))
    for cls, names in NEW_MEMBERS[domain].items():
        for member in cat.classes.get(cls, ()):
            if member in objs and not _rests_on(raw, member):
                for new in names:
                    entry = _catalogue_entry(cat[member], [new], **{"class": cls})
                    out.append(("V", f"{member} replaced by a {new}", _replace(raw, member, new, entry), {member}))
    return out


_WORD = re.compile(r"[a-z][a-z0-9_]*")


def relevant(typ: str, touched: set[str], goal: str, scene: int, named: set[str], cat, labels: dict | None) -> bool:
    """Whether a change bears on a goal: type V's new member is of a class the goal names; a moved
    object is one the goal names; a swapped, removed or replaced tool was used by a collected plan of
    the base pair (where labels are given; without them every goal that does not name it)."""
    def names_it(t: str) -> bool:
        return t in named or any(cls in named for cls in cat.class_of(t))

    if typ == "V":
        return any(names_it(t) for t in touched)
    if typ == "I" and not any(cat[t].tool for t in touched):
        return any(names_it(t) for t in touched)       # a moved goal object
    if any(names_it(t) for t in touched):
        return False                                  # the goal's own object (the box of cubes_in_box)
    if labels is not None:
        lab = labels.get((scene, goal))
        return lab is not None and bool(touched & set(lab.lenient))
    return True


def generate(domain: str, folder: str | Path, per_type: int = 100, seed: int = 0,
             labels: dict | None = None, scenes: list[int] | None = None) -> tuple[list[GenCase], Counter]:
    """Write up to `per_type` cases of each type for `domain` under `folder` (scene files in
    `folder/scenes/`, the list in `folder/cases.jsonl`); returns the cases and why others were skipped.
    `labels`: the base pairs' labels ((scene, goal) -> PairLabels) for type II's fastest-tool removals.
    A folder that holds cases already keeps them, their numbers and files (and so their labels): only
    new cases are added, numbered after them, until each type has `per_type`."""
    from tamp.errors import TampError
    from tamp.goal_parser import goal_from_key
    from tamp.goals import canonical_goals
    from tamp.scenes import initial_state, list_scenes, load_scene_file

    folder = Path(folder)
    (folder / "scenes").mkdir(parents=True, exist_ok=True)
    goals = list(canonical_goals(domain))
    pool: dict[str, list[tuple[int, str, dict, str]]] = {t: [] for t in TYPES}
    skipped: Counter = Counter()
    from tamp.catalogue import load_catalogue

    cat = load_catalogue(domain)
    specs = canonical_goals(domain)

    def names(g: str) -> set[str]:
        """The objects and classes a goal's constraints name."""
        return {w for c in specs[g].constraints for w in _WORD.findall(c)}

    for scene in scenes or list_scenes(domain):
        for typ, change, raw, touched in _changes(domain, scene, labels):
            for g in goals:
                if not relevant(typ, touched, g, scene, names(g), cat, labels):
                    continue
                pool[typ].append((scene, change, raw, g))
    rng = random.Random(f"gentest/{domain}/{seed}")
    cases: list[GenCase] = read_cases(folder) if (folder / "cases.jsonl").exists() else []
    wrong = [c.id for c in cases if c.domain != domain]
    if wrong:
        raise TampError(f"{folder / 'cases.jsonl'} holds cases of another domain ({wrong[0]}): give another --out")
    have = {(c.type, c.base_scene, c.change, c.goal) for c in cases}
    number = max((c.number for c in cases), default=FIRST_NUMBER - 1) + 1
    for typ in TYPES:
        cand = pool[typ]
        rng.shuffle(cand)
        kept = sum(c.type == typ for c in cases)
        for scene, change, raw, g in cand:
            if kept >= per_type:
                break
            if (typ, scene, change, g) in have:
                continue     # a case the folder has already
            r = copy.deepcopy(raw)
            r["scene"] = number
            r["description"] = f"GenTest {typ} from {domain}/{scene}: {change}"
            path = folder / "scenes" / f"case_{number:04d}.yaml"
            path.write_text(yaml.safe_dump(r, sort_keys=False))
            try:
                st = initial_state(load_scene_file(path))
                goal = goal_from_key(domain, g, st)
            except TampError as e:
                skipped[f"{typ}: {type(e).__name__}"] += 1
                path.unlink()
                continue
            new = set(raw.get("new_objects") or {})
            if typ == "V" and not new & set(goal.objects):
                skipped[f"{typ}: goal does not involve the new object"] += 1
                path.unlink()
                continue
            cases.append(GenCase(f"{domain}/{typ}/{number}", typ, domain, scene, number, g, change,
                                 str(path.relative_to(folder))))
            number += 1
            kept += 1
    from tamp.files import atomic_write

    atomic_write(folder / "cases.jsonl", "".join(json.dumps(asdict(c), sort_keys=True) + "\n" for c in cases))
    return cases, skipped


def read_cases(folder: str | Path) -> list[GenCase]:
    """The cases of a generated GenTest folder (`cases.jsonl`)."""
    from tamp.errors import TampError

    p = Path(folder) / "cases.jsonl"
    if not p.exists():
        raise TampError(f"{p} not found: generate the cases with `tamp gentest --domain D --out {folder}`")
    out = []
    for k, line in enumerate(p.read_text().splitlines(), 1):
        try:
            out.append(GenCase(**json.loads(line)))
        except (json.JSONDecodeError, TypeError) as e:
            raise TampError(f"{p}: line {k} is not a GenTest case ({e})") from None
    return out


def label_jobs(folder: str | Path, cases: list[GenCase]):
    """The collector's jobs that label `cases` (one tool table each, on its own scene file), taking the
    types in turn (the first case of each type, then the second...), so that a labelling stopped
    part-way has scored cases of every type."""
    from learning.dataset.collect import Job

    folder = Path(folder)
    by_type = [[c for c in cases if c.type == t] for t in TYPES] + [[c for c in cases if c.type not in TYPES]]
    turns = [c for k in range(max(map(len, by_type))) for group in by_type if k < len(group) for c in [group[k]]]
    return [Job(c.domain, c.number, c.goal, str(folder / c.file)) for c in turns]


__all__ = ["TYPES", "GenCase", "generate", "read_cases", "label_jobs"]
