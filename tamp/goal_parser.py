"""Goal text -> Goal: natural-language goals, structured goal files, canonical ids.

A text goal is normalised (case, punctuation, contractions), lemmatised
against the domain's vocabulary (plurals, verb forms), segmented into the
longest known phrases (object names and their `words`, class words, verbs,
prepositions), split into clauses at "and"/"then" before a verb, and each
clause is read as a frame: verb + theme + relation + landmark. Frames become
constraint strings in the syntax of tamp/goals.py and are grounded in the
scene. A parsed goal that covers a canonical goal's main constraints (all but
closing the container it fills, or fuelling what it switches on) takes that
canonical goal's constraints and id.
"""

from __future__ import annotations

import difflib
import functools
import json
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from tamp.catalogue import DOMAINS, Catalogue, load_catalogue
from tamp.errors import GoalError, TampError, suggest
from tamp.goals import Constraint, Goal, GoalSpec, canonical_goals, ground_goal
from tamp.instruments import check_required, verb_tool
from tamp.state import State
from tamp.yaml_io import load_yaml

# ---------------------------------------------------------------- lexicon
# Verb lemma -> frame kind. A frame kind decides which predicate a clause makes.
_VERBS: dict[str, str] = {}
for _kind, _words in {
    "place": "put place move bring get take keep set store transfer carry throw toss drop stack load "
             "tidy return stow pack dump deposit leave relocate position lay insert fetch haul gather "
             "collect organize organise arrange sort deliver send stuff shift hide transport have",
    "push": "push slide shove drag pull roll nudge",
    "discard": "discard trash dispose bin",
    "clean": "clean mop wipe vacuum hoover sweep scrub wash dry dust remove clear soak absorb",
    "switch": "switch turn flip toggle flick power",
    "on": "start activate enable run ignite launch boot fire crank",
    "off": "deactivate disable kill extinguish douse",
    "stop": "stop",
    "open": "open unlock",
    "close": "close shut lock",
    "stick": "stick glue tape paste affix pin hang post tack adhere",
    "fix": "fix attach nail screw mount bolt secure fasten install",
    "weigh": "weigh weight anchor prevent",
    "weld": "assemble weld join fuse combine build",
    "paint": "paint spray colour color coat",
    "fuel": "fuel refuel gas fill",
    "cut": "cut saw chop slice",
    "drill": "drill bore perforate",
    "drive": "drive hammer",
    "hold": "hold grab grasp pick seize",
    "raise": "raise lift elevate",
    "lower": "lower",
}.items():
    for _w in _words.split():
        _VERBS[_w] = _kind
_VERB_PHRASES = {("get", "rid", "of"): "clean", ("spray", "paint"): "paint", ("put", "together"): "weld",
                 ("throw", "away"): "discard", ("throw", "out"): "discard", ("dispose", "of"): "discard",
                 ("make", "sure"): "", ("see", "to", "it", "that"): ""}

_PREPS = {
    ("in",): "in", ("into",): "in", ("inside",): "in", ("within",): "in", ("inside", "of"): "in",
    ("in", "to"): "in",
    ("on",): "on", ("onto",): "on", ("on", "to"): "on", ("upon",): "on", ("atop",): "on",
    ("on", "top", "of"): "on", ("over",): "on", ("top", "of"): "on",
    ("near",): "near", ("near", "to"): "near", ("close", "to"): "near", ("next", "to"): "near",
    ("beside",): "near", ("by",): "near", ("alongside",): "near", ("adjacent", "to"): "near",
    ("against",): "near", ("in", "front", "of"): "near", ("nearby",): "near", ("closer", "to"): "near",
    ("to",): "to", ("toward",): "to", ("towards",): "to", ("up", "to"): "to",
    ("with",): "with", ("using",): "with",
    ("from",): "from", ("off", "of"): "from", ("out", "of"): "from", ("off",): "from",
}
# Relations people say that no goal predicate expresses.
_UNSUPPORTED_PREPS = {"under", "underneath", "below", "beneath", "behind", "above", "outside", "beyond",
                      "across", "around", "between", "among", "along", "through", "far", "away from"}
_PARTICLES = {"on", "off", "up", "down", "away", "out", "together", "back"}
_QUANTS = {"all": "all", "every": "all", "each": "all", "both": "all", "all of": "all", "whole": "all",
           "any": "some", "some": "some", "one": "some", "a": "some", "an": "some", "any of": "some"}
_EXIST = {"something", "anything", "object", "thing", "weight", "item", "paperweight", "stuff"}
_PRONOUNS = {"it", "them", "they", "those", "these", "this", "that one"}
_CONJ = {"and", "then", ",", ";", "also", "plus", "afterwards", "after that", "and then", "finally", "next"}
_BE = {"is", "are", "be", "been", "being", "stay", "stays", "remain", "remains", "was", "were", "end up"}
_NEG = {"not", "no longer", "never"}
_MOTION = {"fly", "blow", "flutter", "float", "drift", "fall", "move around", "wind"}
_STOP = set("""the please kindly can could would will should must shall may might you i we me us my your our
his her their its want need like let go try so there here now just really robot hey ok okay of for
do does properly carefully neatly quickly safely completely fully entirely gently ensure sure yourself
heavy hole holes dirty spilled spilt whole entire cold fresh little remaining over there""".split())
_STATE_ADJ = {"closed": "close", "shut": "close", "opened": "open", "clean": "clean", "running": "on",
              "fueled": "fuel", "fuelled": "fuel", "welded": "weld", "assembled": "weld", "painted": "paint",
              "stuck": "stick", "glued": "stick", "taped": "stick", "fixed": "fix", "attached": "fix",
              "raised": "raise", "lowered": "lower", "drilled": "drill", "cut": "cut"}
_IRREGULAR = {"kept": "keep", "got": "get", "gotten": "get", "took": "take", "taken": "take", "threw": "throw",
              "thrown": "throw", "brought": "bring", "swept": "sweep", "left": "leave", "held": "hold",
              "laid": "lay", "hung": "hang", "ran": "run", "blew": "blow", "blown": "blow", "flew": "fly",
              "flown": "fly", "dried": "dry", "lit": "on"}
_CONTRACTIONS = [(r"\bdon't\b", "do not"), (r"\bdoesn't\b", "does not"), (r"\bisn't\b", "is not"),
                 (r"\baren't\b", "are not"), (r"\bwon't\b", "will not"), (r"\bcan't\b", "can not"),
                 (r"\blet's\b", "let us"), (r"n't\b", " not"), (r"'s\b", ""), (r"'d\b", " would"),
                 (r"'ll\b", " will"), (r"'re\b", " are"), (r"'m\b", " am")]
# Class synonyms: words people use for a whole class.
_CLASS_WORDS = {"cube": ["block"], "part": ["piece", "component"], "fruit": [], "bottle": [],
                "crate": [], "tool": [], "wall": []}
_PARTICIPLE = {"switch": "switched on or off", "open": "opened", "close": "closed", "raise": "raised",
               "lower": "lowered", "cut": "cut", "fuel": "fueled", "paint": "painted", "weld": "welded",
               "drill": "drilled"}
_RELATIONS_HELP = "in/into/inside, on/onto/on top of, near/close to/next to"


# ---------------------------------------------------------------- tokens
@dataclass
class _Item:
    """One matched span of the goal text with every reading it may have."""

    text: str
    readings: dict[str, Any] = field(default_factory=dict)

    def has(self, kind: str) -> bool:
        return kind in self.readings

    @property
    def nounish(self) -> bool:
        return any(k in self.readings for k in ("obj", "cls", "exist", "pron", "ambiguous"))


@dataclass(frozen=True)
class _Ref:
    """A noun phrase: objects, a class (all or some of it), something, or a pronoun."""

    kind: str                      # obj | cls | exist | pron
    names: tuple[str, ...] = ()    # obj: the object(s); cls: the class name
    quant: str = "all"
    word: str = ""


@dataclass
class _Lexicon:
    """Per-domain phrase table and vocabulary."""

    cat: Catalogue
    phrases: dict[tuple[str, ...], dict[str, Any]]
    vocab: set[str]
    object_words: list[str]
    maxlen: int


def _normalise(text: str) -> list[str]:
    """Lowercase, expand contractions, split hyphens; commas/semicolons stay tokens."""
    t = text.lower().replace("\u2019", "'").replace("&", " and ")
    for rx, rep in _CONTRACTIONS:
        t = re.sub(rx, rep, t)
    t = re.sub(r"(?<=\w)[-_/](?=\w)", " ", t)
    t = re.sub(r"[,;]", lambda m: f" {m.group(0)} ", t)
    t = re.sub(r"[^a-z0-9,; ]+", " ", t)
    return t.split()


def _lemma(word: str, vocab: set[str]) -> str:
    """The vocabulary word `word` is a form of (plural, -ed, -ing), else the word itself."""
    if word in vocab:
        return word
    if word in _IRREGULAR:
        return _IRREGULAR[word]
    c: list[str] = []
    if word.endswith("ies") or word.endswith("ied"):
        c.append(word[:-3] + "y")
    if word.endswith("ves"):
        c.append(word[:-3] + "f")
    if word.endswith("es"):
        c.append(word[:-2])
    if word.endswith("s") and not word.endswith("ss"):
        c.append(word[:-1])
    for suf in ("ed", "ing"):
        if word.endswith(suf):
            stem = word[: -len(suf)]
            c += [stem, stem + "e"]
            if len(stem) > 2 and stem[-1] == stem[-2]:
                c.append(stem[:-1])      # stopped -> stop, putting -> put, fuelled -> fuel
    for w in c:
        if w in vocab:
            return w
    return word


def _phrase_key(words: str) -> tuple[str, ...]:
    return tuple(_normalise(words))


@functools.cache
def _lexicon(domain: str) -> _Lexicon:
    cat = load_catalogue(domain)
    table: dict[tuple[str, ...], dict[str, Any]] = {}

    def add(key: tuple[str, ...], kind: str, value: Any) -> None:
        if key:
            table.setdefault(key, {})[kind] = value

    obj_phrases: dict[tuple[str, ...], set[str]] = {}
    for name, o in cat.objects.items():
        for p in {name, o.display_name, *o.words}:
            obj_phrases.setdefault(_phrase_key(p), set()).add(name)
    class_of_set = {frozenset(m): c for c, m in cat.classes.items()}
    for key, names in obj_phrases.items():
        if len(names) == 1:
            add(key, "obj", (next(iter(names)),))
        elif frozenset(names) in class_of_set:
            add(key, "cls", class_of_set[frozenset(names)])
        else:
            add(key, "ambiguous", tuple(sorted(names)))
    for c in cat.classes:
        for w in [c] + _CLASS_WORDS.get(c, []):
            if "obj" not in table.get((w,), {}):
                add((w,), "cls", c)
    # Head nouns: "table" for big table / small table, "carton" for milk carton.
    heads: dict[str, set[str]] = {}
    for key, names in obj_phrases.items():
        if len(key) > 1:
            heads.setdefault(key[-1], set()).update(names)
    lex_words = set(_VERBS) | set(_PARTICLES) | _STOP | _EXIST | _PRONOUNS | _CONJ | _BE | _NEG \
        | _MOTION | set(_QUANTS) | _UNSUPPORTED_PREPS | set(_STATE_ADJ)
    for w, names in heads.items():
        if (w,) in table or w in lex_words or any(w == k[0] for k in _PREPS if len(k) == 1):
            continue
        if len(names) == 1:
            add((w,), "obj", tuple(names))
        elif frozenset(names) in class_of_set:
            add((w,), "cls", class_of_set[frozenset(names)])
        else:
            add((w,), "ambiguous", tuple(sorted(names)))

    for w, kind in _VERBS.items():
        add((w,), "verb", kind)
    for k, kind in _VERB_PHRASES.items():
        add(k, "verb" if kind else "stop", kind or True)
    for k, rel in _PREPS.items():
        add(k, "prep", rel)
    for w in _UNSUPPORTED_PREPS:
        add(_phrase_key(w), "badprep", w)
    for w in _PARTICLES:
        add((w,), "particle", w)
    for w, q in _QUANTS.items():
        add(_phrase_key(w), "quant", q)
    for w in _EXIST:
        add((w,), "exist", True)
    for w in _PRONOUNS:
        add(_phrase_key(w), "pron", w)
    for w in _CONJ:
        add(_phrase_key(w), "conj", w)
    for w in _BE:
        add(_phrase_key(w), "be", True)
    for w in _NEG:
        add(_phrase_key(w), "neg", True)
    for w in _MOTION:
        add(_phrase_key(w), "motion", True)
    for w, kind in _STATE_ADJ.items():
        add((w,), "state", kind)
    for w in _STOP:
        if (w,) not in table:
            add((w,), "stop", True)
    vocab = {t for k in table for t in k}
    object_words = sorted({" ".join(k) for k, r in table.items() if "obj" in r or "cls" in r})
    return _Lexicon(cat, table, vocab, object_words, max(len(k) for k in table))


def _segment(text: str, lex: _Lexicon) -> list[_Item]:
    """Longest-match segmentation of the lemmatised tokens into items."""
    toks = [_lemma(t, lex.vocab) for t in _normalise(text)]
    items: list[_Item] = []
    i = 0
    while i < len(toks):
        for n in range(min(lex.maxlen, len(toks) - i), 0, -1):
            key = tuple(toks[i:i + n])
            if key in lex.phrases:
                r = dict(lex.phrases[key])
                if set(r) != {"stop"}:
                    items.append(_Item(" ".join(key), r))
                i += n
                break
        else:
            items.append(_Item(toks[i], {"unknown": True}))
            i += 1
    return items


# ---------------------------------------------------------------- clauses
def _clauses(items: list[_Item]) -> list[list[_Item]]:
    """Split at 'and'/'then'/',' when a new verb follows; else the conjunction joins nouns."""
    out: list[list[_Item]] = [[]]
    for i, it in enumerate(items):
        if not it.has("conj"):
            out[-1].append(it)
            continue
        nxt = next((x for x in items[i + 1:] if not x.has("conj")), None)
        cur = out[-1]
        starts = nxt is not None and nxt.has("verb") and not nxt.has("be")
        if starts and nxt.nounish:
            # "vacuum" after "and": a verb if an object follows it ("and vacuum the floor"),
            # a noun otherwise ("put the mop and vacuum in the box").
            j = items.index(nxt, i + 1) + 1
            after = items[j] if j < len(items) else None
            starts = after is not None and (after.nounish or after.has("quant")) and not after.has("prep")
        if starts or it.text in ("then", ";", "and then", "after that", "afterwards", "finally"):
            if cur:
                out.append([])
        else:
            cur.append(it)
    clauses = [c for c in out if c]
    # "assemble and paint all parts": a bare verb shares the next clause's arguments.
    for i in range(len(clauses) - 1):
        c = clauses[i]
        if c[0].has("verb") and not any(x.nounish or x.has("prep") for x in c[1:]):
            c.extend(x for x in clauses[i + 1][1:] if not x.has("particle"))
    return clauses


@dataclass
class _Frame:
    """One clause read as verb kind + theme + relation + landmark."""

    kind: str
    verb: str
    themes: list[_Ref]
    rel: str | None
    landmarks: list[_Ref]
    instruments: list[_Ref]
    particles: set[str]
    negated: bool
    motion: bool
    text: str
    with_word: str = "with"         # the preposition before the instruments ("with", "using")


class _Reader:
    """Reads clauses of one goal text into constraint strings for one state."""

    def __init__(self, text: str, state: State, lex: _Lexicon):
        self.text, self.state, self.lex, self.cat = text, state, lex, lex.cat
        self.present = set(state.objects)
        self.last: list[_Ref] = []
        # instruments named, in order: (the objects, how the goal names them)
        self.requires: list[tuple[tuple[str, ...], str]] = []

    # -- noun phrases
    def _ref(self, it: _Item, quant: str | None, instrument: str = "") -> _Ref:
        """The noun phrase `it` names; `instrument`: the preposition it follows ("with", "using")."""
        r = it.readings
        if "obj" in r:
            names = tuple(n for n in r["obj"])
            missing = [n for n in names if n not in self.present]
            if missing and instrument:      # "with the stool" in a scene without one
                check_required(self.cat, missing[0], tuple(self.state.objects), self._where(),
                               f"named after '{instrument}'")
            if missing:
                raise GoalError(f"'{it.text}' ({missing[0]}) is absent from this scene ({self._where()}); "
                                f"goal: '{self.text}'")
            return _Ref("obj", names, word=it.text)
        if "cls" in r:
            c = r["cls"]
            if not any(m in self.present for m in self.cat.classes[c]):
                raise GoalError(f"no {c} is present in this scene ({self._where()}), so '{it.text}' "
                                f"in '{self.text}' names nothing")
            return _Ref("cls", (c,), quant=quant or "all", word=it.text)
        if "ambiguous" in r:
            opts = [_say(self.cat, n) for n in r["ambiguous"] if n in self.present]
            if len(opts) == 1:
                n = next(n for n in r["ambiguous"] if n in self.present)
                return _Ref("obj", (n,), word=it.text)
            raise GoalError(f"'{it.text}' is ambiguous in domain '{self.cat.domain}'; say which: "
                            + ", ".join(opts or [_say(self.cat, n) for n in r["ambiguous"]]))
        if "exist" in r:
            return _Ref("exist", word=it.text)
        if "pron" in r:
            if not self.last:
                raise GoalError(f"'{it.text}' in '{self.text}' refers to nothing said before it")
            plural = r["pron"] in ("them", "they", "those", "these")
            for ref in reversed(self.last):     # "them" -> the last plural noun, "it" -> the last single one
                if plural == (ref.kind == "cls" or len(ref.names) > 1):
                    return ref
            return self.last[-1]
        raise AssertionError(it)

    def _noun_phrase(self, items: list[_Item], i: int, instrument: str = "") -> tuple[list[_Ref], int]:
        """Parse '[quant] noun (and [quant] noun)*' from position i (`instrument`: the 'with' before it)."""
        refs: list[_Ref] = []
        while i < len(items):
            quant = None
            if items[i].has("quant") and not items[i].nounish:
                quant = items[i].readings["quant"]
                i += 1
                if i < len(items) and items[i].has("quant") and not items[i].nounish:
                    i += 1          # "all the", "each of the"
            if i < len(items) and items[i].nounish:
                refs.append(self._ref(items[i], quant, instrument))
                i += 1
                if i < len(items) and items[i].has("conj") and i + 1 < len(items) and (
                        items[i + 1].nounish or items[i + 1].has("quant")):
                    i += 1
                    continue
            break
        return refs, i

    def _where(self) -> str:
        return self.state.scene or self.state.domain

    # -- frames
    def frame(self, clause: list[_Item]) -> _Frame:
        self._check_unknown(clause)
        verb_item = clause[0] if clause[0].has("verb") else None
        rest = clause[1:] if verb_item else clause
        kind = verb_item.readings["verb"] if verb_item else ""
        vword = verb_item.text if verb_item else ""
        # A noun phrase first: "the fridge should be closed", "lights off".
        themes: list[_Ref] = []
        rel, landmarks, instruments = None, [], []
        with_word = "with"
        particles: set[str] = set()
        negated = motion = False
        i = 0
        switching = kind in ("switch", "on", "off", "stop")
        while i < len(rest):
            it = rest[i]
            if it.has("neg"):
                negated = not negated
                i += 1
            elif it.has("be") or it.has("stop"):
                i += 1
            elif it.has("motion"):
                motion = True
                i += 1
            elif it.has("state") and not kind and not it.nounish:
                kind, vword = it.readings["state"], it.text
                i += 1
            elif it.has("verb") and not kind and not it.nounish and themes:
                kind, vword = it.readings["verb"], it.text      # "the paper glued to the wall"
                switching = kind in ("switch", "on", "off", "stop")
                i += 1
            elif it.has("particle") and (not it.has("prep") or switching or not _more_nouns(rest, i + 1)):
                # "on"/"off" are particles in "switch on the light", "lights off", relations otherwise
                particles.add(it.text)
                i += 1
            elif it.has("prep"):
                p = it.readings["prep"]
                refs, j = self._noun_phrase(rest, i + 1, instrument=it.text if p == "with" else "")
                if not refs:
                    if p in ("from",) or motion or kind in ("weigh", "stop"):
                        i += 1
                        continue
                    raise GoalError(f"'{it.text}' in '{self.text}' must be followed by an object"
                                    + _object_hint(self.lex))
                if p == "with":
                    instruments += refs
                    with_word = it.text
                elif p == "from":
                    pass            # a source place does not change the goal
                elif rel is None:
                    rel, landmarks = p, refs      # with no theme: "drill a hole in the board"
                else:
                    raise GoalError(f"'{self.text}' gives two places ('{it.text}' again); state one relation "
                                    "per part of the goal and join parts with 'and'")
                i = j
            elif it.has("badprep"):
                raise GoalError(f"relation '{it.text}' in '{self.text}' is not supported; a goal can say "
                                f"{_RELATIONS_HELP}")
            elif it.nounish or it.has("quant"):
                refs, j = self._noun_phrase(rest, i)
                if not refs:
                    i += 1          # a stray article
                    continue
                if rel is None:
                    themes += refs
                else:
                    landmarks += refs
                i = j
            else:
                i += 1              # a verb after the frame verb: "make sure ... gets switched off"
        if not kind:
            if rel is not None:
                kind = "place"
            elif particles & {"on", "off"}:
                kind = "switch"
            else:
                raise GoalError(f"no action or relation in '{self.text}'; say what should happen, e.g. "
                                "'put the milk in the fridge', 'switch off the light'")
        fr = _Frame(kind, vword, themes, rel, landmarks, instruments, particles, negated, motion, self.text,
                    with_word)
        return fr

    def _check_unknown(self, clause: list[_Item]) -> None:
        for pos, it in enumerate(clause):
            if not it.has("unknown"):
                continue
            w = it.text
            verbs = sorted(set(_VERBS))
            obj_score, verb_score = _closeness(w, self.lex.object_words), _closeness(w, verbs)
            before = clause[pos - 1] if pos else None
            after = clause[pos + 1] if pos + 1 < len(clause) else None
            other = _other_domain(w, self.cat.domain)
            typo_of_object = obj_score >= 0.75 or other is not None
            if pos == 0 and not typo_of_object and (
                    verb_score > obj_score or (after is not None and (after.nounish or after.has("quant")))):
                raise GoalError(f"unknown verb '{w}' in '{self.text}'" + suggest(w, verbs)
                                + "; known verbs include put, move, push, clean, switch on/off, open, close, "
                                "stick, fix, paint, weld, fuel")
            if before is not None and before.nounish and after is not None and (
                    after.nounish or after.has("quant")) and not typo_of_object:
                raise GoalError(f"unknown relation '{w}' in '{self.text}'; a goal can say {_RELATIONS_HELP}")
            hint = f"; '{w}' belongs to the {other} domain" if other else ""
            raise GoalError(f"unknown word '{w}' in '{self.text}' for domain '{self.cat.domain}'"
                            + suggest(w, self.lex.object_words) + hint)

    # -- frame -> constraints
    def constraints(self, fr: _Frame) -> list[str]:
        kind = fr.kind
        if kind == "place" and fr.motion:
            kind = "weigh"
        if kind == "stop":
            kind = "weigh" if fr.motion or fr.rel == "from" else "off"
        if kind == "hold" and "down" in fr.particles:
            kind = "weigh"
        if kind == "stick" and fr.verb == "pin" and "down" in fr.particles:
            kind = "weigh"
        if kind in ("place", "push") and fr.rel is None:
            kind = self._place_without_landmark(fr)
        if kind == "place" and "away" in fr.particles and fr.rel is None:
            kind = "discard"
        out = getattr(self, f"_k_{kind}")(fr)
        if not fr.negated:
            self._note_instruments(fr)
        if fr.themes:       # what later pronouns may refer to
            self.last = fr.themes + [r for r in fr.landmarks if r.kind == "obj"]
        if fr.negated:
            out = [_negate(c) for c in out]
        return out

    def _note_instruments(self, fr: _Frame) -> None:
        """Record what the clause names as its instrument: a verb that is a tool ("tape ..."), and
        the objects after "with"/"using" (a class only where one member is present)."""
        tool = verb_tool(self.cat, fr.verb)
        if tool is not None:
            self.requires.append(((tool,), f"the verb '{fr.verb}'"))
        for ref in fr.instruments:
            if ref.kind != "exist":             # "with something": the planner chooses
                self.requires.append((tuple(self._members(ref)), f"named after '{fr.with_word}'"))

    def _place_without_landmark(self, fr: _Frame) -> str:
        if "together" in fr.particles:
            return "weld"
        if "away" in fr.particles or "out" in fr.particles:
            return "discard"
        if fr.themes and all(self._all_have(t, "cleanable") for t in fr.themes if t.kind != "exist"):
            return "clean"           # "tidy up the dirt", "remove the oil"
        if fr.themes and "up" in fr.particles and all(self._all_have(t, "stickable") for t in fr.themes):
            return "stick"           # "put up the poster"
        if fr.verb in ("get", "take", "pick", "grab", "bring", "fetch", "carry", "hold"):
            return "hold"
        raise GoalError(f"'{fr.text}' does not say where: add e.g. 'in the cupboard', 'on the table', "
                        "'near the door'")

    def _members(self, ref: _Ref) -> list[str]:
        if ref.kind == "obj":
            return list(ref.names)
        if ref.kind == "cls":
            return [m for m in self.cat.classes[ref.names[0]] if m in self.present]
        return []

    def _all_have(self, ref: _Ref, prop: str) -> bool:
        ms = self._members(ref)
        return bool(ms) and all(self.cat[m].has(prop) for m in ms)

    def _any_wall(self, ref: _Ref) -> bool:
        return bool(self._members(ref)) and all(self.cat[m].shape == "wall" for m in self._members(ref))

    def _need_themes(self, fr: _Frame, what: str) -> list[_Ref]:
        if not fr.themes:
            raise GoalError(f"'{fr.text}' does not say what to {what}" + _object_hint(self.lex))
        return fr.themes

    def _slot(self, ref: _Ref) -> str:
        """A landmark as a constraint argument."""
        if ref.kind == "obj":
            if len(ref.names) != 1:
                raise GoalError(f"'{ref.word}' names several objects; a goal needs one place")
            return ref.names[0]
        if ref.kind == "cls":
            return f"?{ref.names[0]}"
        if ref.kind == "exist":
            return "?"
        raise AssertionError(ref)

    def _unary(self, fr: _Frame, pred: str, prop: str | None, what: str, negated: bool = False) -> list[str]:
        """One `pred(x)` per theme object; `what` is the verb for messages."""
        out = []
        for t in self._need_themes(fr, what):
            if t.kind == "exist":
                raise GoalError(f"'{fr.text}': say which object to {what}")
            if prop and not self._all_have(t, prop):
                able = [_say(self.cat, n) for n, o in self.cat.objects.items() if o.has(prop) and n in self.present]
                raise GoalError(f"'{t.word}' cannot be {_PARTICIPLE.get(what, what + 'ed')} (goal "
                                f"'{fr.text}'); objects that can: "
                                + (", ".join(able) or "none in this scene"))
            neg = "not " if negated else ""
            if t.kind == "cls" and t.quant == "all":
                out.append(f"forall {t.names[0]}: {neg}{pred}(*)")
            elif t.kind == "cls":
                out.append(f"{neg}{pred}(?{t.names[0]})")
            else:
                out += [f"{neg}{pred}({n})" for n in t.names]
        return out

    def _binary(self, pred: str, themes: list[_Ref], slot: str) -> list[str]:
        out = []
        for t in themes:
            if t.kind == "exist":
                out.append(f"{pred}(?, {slot})")
            elif t.kind == "cls" and t.quant == "all":
                out.append(f"forall {t.names[0]}: {pred}(*, {slot})")
            elif t.kind == "cls":
                out.append(f"{pred}(?{t.names[0]}, {slot})")
            else:
                out += [f"{pred}({n}, {slot})" for n in t.names]
        return out

    def _k_place(self, fr: _Frame) -> list[str]:
        themes = self._need_themes(fr, "move")
        if len(fr.landmarks) != 1:
            raise GoalError(f"'{fr.text}' names {len(fr.landmarks)} places; a goal needs one")
        lm = fr.landmarks[0]
        if self._any_wall(lm) and fr.rel in ("on", "to"):
            return self._k_stick(fr)
        if fr.rel == "near":
            return self._binary("near", themes, self._slot(lm))
        if self._all_have(lm, "fuelable") and all(self._all_have(t, "fuel") for t in themes):
            return [f"fueled({n})" for n in self._members(lm)]    # "put the gasoline in the generator"
        surface, container = self._all_have(lm, "surface"), self._all_have(lm, "container")
        rel = fr.rel
        if rel == "to":
            rel = "near" if fr.kind == "push" else ("in" if container else "on" if surface else "near")
        elif rel == "in" and not container and surface:
            rel = "on"               # "put the tools in the worktable"
        elif rel == "on" and not surface and container:
            rel = "in"               # "throw the bottles on the dumpster"
        if rel in ("in", "on") and not (surface or container) and lm.kind != "exist":
            raise GoalError(f"'{lm.word}' is neither a surface nor a container, so nothing can be put "
                            f"{rel} it (goal '{fr.text}')")
        return self._binary(rel, themes, self._slot(lm))

    _k_push = _k_place

    def _k_discard(self, fr: _Frame) -> list[str]:
        bins = [n for n, o in self.cat.objects.items() if o.has("container") and n in self.present and any(
            w in ("dumpster", "bin", "trash can", "garbage bin") for w in o.words)]
        if fr.landmarks:
            return self._k_place(fr)
        if not bins:
            raise GoalError(f"'{fr.text}': there is nothing to throw things into in this scene; say where")
        return self._binary("in", self._need_themes(fr, "throw away"), bins[0])

    def _k_clean(self, fr: _Frame) -> list[str]:
        out = []
        for t in self._need_themes(fr, "clean"):
            for m in self._members(t) or [None]:
                if m is not None and self.cat[m].has("cleanable"):
                    out.append(f"not dirty({m})")
                    continue
                on_it = [n for n in self.state.supported_by(m) if self.cat[n].has("cleanable")] if m else []
                if not on_it:
                    able = [_say(self.cat, n) for n, o in self.cat.objects.items()
                            if o.has("cleanable") and n in self.present]
                    raise GoalError(f"'{t.word}' cannot be cleaned and has nothing to clean on it (goal "
                                    f"'{fr.text}'); cleanable: {', '.join(able) or 'nothing in this scene'}")
                dirty = [n for n in on_it if self.state.holds("dirty", n)] or on_it
                out += [f"not dirty({n})" for n in dirty]
        return out

    def _k_switch(self, fr: _Frame) -> list[str]:
        p = fr.particles & {"on", "off"}
        if "down" in fr.particles and not p:
            p = {"off"}
        if "up" in fr.particles and not p and fr.verb in ("power", "fire", "start"):
            p = {"on"}
        if len(p) != 1:
            raise GoalError(f"'{fr.text}': say 'on' or 'off' (e.g. 'switch off the light')")
        return self._unary(fr, "switched_on", "switchable", "switch", negated=p == {"off"})

    def _k_on(self, fr: _Frame) -> list[str]:
        if "off" in fr.particles or "down" in fr.particles and fr.verb != "fire":
            return self._unary(fr, "switched_on", "switchable", "switch", negated=True)
        return self._unary(fr, "switched_on", "switchable", "switch")

    def _k_off(self, fr: _Frame) -> list[str]:
        return self._unary(fr, "switched_on", "switchable", "switch", negated=True)

    def _k_open(self, fr: _Frame) -> list[str]:
        return self._unary(fr, "open", "openable", "open")

    def _k_close(self, fr: _Frame) -> list[str]:
        if fr.particles & {"off", "down"}:
            return self._k_off(fr)
        return self._unary(fr, "open", "openable", "close", negated=True)

    def _wall_slot(self, fr: _Frame) -> str:
        if fr.landmarks:
            return self._slot(fr.landmarks[0])
        if "wall" in self.cat.classes:
            return "?wall"
        raise GoalError(f"'{fr.text}' does not say what to attach it to")

    def _k_stick(self, fr: _Frame) -> list[str]:
        themes = self._need_themes(fr, "stick")
        for t in themes:
            if t.kind != "exist" and not self._all_have(t, "stickable"):
                able = [_say(self.cat, n) for n, o in self.cat.objects.items() if o.has("stickable") and n in self.present]
                raise GoalError(f"'{t.word}' cannot be stuck (goal '{fr.text}'); stickable: {', '.join(able)}")
        return self._binary("stuck", themes, self._wall_slot(fr))

    def _k_fix(self, fr: _Frame) -> list[str]:
        themes = self._need_themes(fr, "fix")
        if all(self._all_have(t, "drivable") for t in themes) and fr.landmarks:
            return self._binary("driven", themes, self._slot(fr.landmarks[0]))   # "screw the screw into the board"
        if all(self._all_have(t, "drillable") for t in themes):
            return self._binary("fixed", themes, self._wall_slot(fr))
        return self._k_stick(fr)

    def _k_weigh(self, fr: _Frame) -> list[str]:
        themes = fr.themes or fr.landmarks
        if not themes:
            raise GoalError(f"'{fr.text}' does not say what to weigh down" + _object_hint(self.lex))
        out = []
        for t in themes:
            if fr.instruments:      # "weigh the paper down with the book": the book on it
                out += self._binary("on", fr.instruments, self._slot(t))
            else:
                out += [f"on(?, {n})" for n in self._members(t)]
        return out

    def _k_weld(self, fr: _Frame) -> list[str]:
        return self._unary(fr, "welded", "weldable", "weld")

    def _k_paint(self, fr: _Frame) -> list[str]:
        return self._unary(fr, "painted", "paintable", "paint")

    def _k_fuel(self, fr: _Frame) -> list[str]:
        if fr.verb == "fill" and fr.themes and not all(self._all_have(t, "fuelable") for t in fr.themes):
            if fr.instruments:      # "fill the box with the cubes"
                return self._binary("in", fr.instruments, self._slot(fr.themes[0]))
        return self._unary(fr, "fueled", "fuelable", "fuel")

    def _k_cut(self, fr: _Frame) -> list[str]:
        return self._unary(fr, "cut", "cuttable", "cut")

    def _k_drill(self, fr: _Frame) -> list[str]:
        fr2 = fr if fr.themes else replace(fr, themes=fr.landmarks)     # "drill a hole in the board"
        return self._unary(fr2, "drilled", "drillable", "drill")

    def _k_drive(self, fr: _Frame) -> list[str]:
        if not fr.landmarks:
            raise GoalError(f"'{fr.text}' does not say what to drive it into")
        return self._binary("driven", self._need_themes(fr, "drive"), self._slot(fr.landmarks[0]))

    def _k_hold(self, fr: _Frame) -> list[str]:
        themes = self._need_themes(fr, "hold")
        if len(themes) != 1 or themes[0].kind != "obj" or len(themes[0].names) != 1:
            raise GoalError(f"'{fr.text}': the robot can hold one object at a time")
        return [f"holding({themes[0].names[0]})"]

    def _k_raise(self, fr: _Frame) -> list[str]:
        return self._unary(fr, "up", "liftable", "raise")

    def _k_lower(self, fr: _Frame) -> list[str]:
        return self._unary(fr, "up", "liftable", "lower", negated=True)


def _more_nouns(items: list[_Item], i: int) -> bool:
    return any(x.nounish for x in items[i:])


def _negate(c: str) -> str:
    m = re.match(r"^(forall \w+: )?(not )?(.*)$", c)
    assert m
    return f"{m.group(1) or ''}{'' if m.group(2) else 'not '}{m.group(3)}"


def _object_hint(lex: _Lexicon) -> str:
    return f"; objects in domain '{lex.cat.domain}' include: " + ", ".join(lex.object_words[:12]) + ", ..."


def _closeness(word: str, pool: list[str]) -> float:
    """Similarity (0..1) of `word` to its closest word in `pool`."""
    return max((difflib.SequenceMatcher(None, word, p).ratio() for p in pool), default=0.0)


def _say(cat: Catalogue, name: str) -> str:
    """The name people use for an object: its first synonym, else its display name."""
    o = cat[name]
    return o.words[0] if o.words and o.words[0] != "wall" else o.display_name


def _other_domain(word: str, domain: str) -> str | None:
    for d in DOMAINS:
        if d != domain and (word,) in _lexicon(d).phrases and any(
                k in _lexicon(d).phrases[(word,)] for k in ("obj", "cls")):
            return d
    return None


# ---------------------------------------------------------------- structured goals
def _split_top(s: str) -> list[str]:
    """Split 'a(x, y), b(z)' at commas outside parentheses."""
    out, depth, cur = [], 0, ""
    for ch in s:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "," and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    out.append(cur)
    return [x.strip().strip("'\"").strip() for x in out if x.strip()]


def _items_of(raw: Any, source: str) -> tuple[list[str], str, str, list[str]]:
    """(constraint strings, text, key, required instruments) from a loaded structured goal."""
    text, key, requires = "", "", []
    if isinstance(raw, dict):
        text, key = str(raw.get("text", "")), str(raw.get("key", raw.get("id", "")) or "")
        requires = raw.get("requires") or []
        if isinstance(requires, str):
            requires = [requires]
        if not isinstance(requires, list) or not all(isinstance(r, str) for r in requires):
            raise GoalError(f"{source}: 'requires' is a list of object names such as [tape]; got {requires!r}")
        if "constraints" not in raw and not key:
            raise GoalError(f"{source}: a goal mapping needs 'constraints: [...]' (or 'key: <goal id>'); "
                            f"got keys {', '.join(map(str, raw)) or 'none'}")
        raw = raw.get("constraints", [])
    if isinstance(raw, str):
        raw = [raw]
    if not isinstance(raw, list):
        raise GoalError(f"{source}: a structured goal is a list of constraints such as "
                        "[\"in(milk, fridge)\", \"not open(fridge)\"]")
    items = []
    for x in raw:
        if isinstance(x, dict) and len(x) == 1:          # YAML reads "forall fruit: in(*, cupboard)" as a mapping
            k, v = next(iter(x.items()))
            x = f"{k}: {v}"
        if not isinstance(x, str):
            raise GoalError(f"{source}: constraint {x!r} must be a string like 'in(milk, fridge)'")
        items.append(x)
    return items, text, key, requires


def _structured(spec: str, state: State) -> Goal | None:
    s = spec.strip()
    if Path(s).suffix.lower() in (".yaml", ".yml", ".json") and "\n" not in s:
        p = Path(s)
        if not p.is_file():
            raise GoalError(f"goal file not found: {s}")
        body = p.read_text()
        try:
            raw = json.loads(body) if p.suffix.lower() == ".json" else load_yaml(body)
        except Exception as e:
            raise GoalError(f"{s}: cannot read the goal file: {e}") from None
        source = s
    elif s.startswith("[") or s.startswith("{"):
        source = "structured goal"
        try:
            raw = json.loads(s)
        except json.JSONDecodeError:
            if s.startswith("[") and s.endswith("]"):
                raw = _split_top(s[1:-1])
            else:
                try:
                    raw = load_yaml(s)
                except Exception as e:
                    raise GoalError(f"cannot read structured goal '{s}': {e}") from None
    else:
        return None
    items, text, key, requires = _items_of(raw, source)
    named = [((r,), "in its 'requires'") for r in requires]
    if key and not items:
        return with_requires(goal_from_key(state.domain, key, state), named, state)
    if not items:
        raise GoalError(f"{source}: the goal has no constraints")
    g = ground_goal(items, state, text=text or "; ".join(items))
    return with_requires(_canonical_key(g, state, exact=True), named, state)


# ---------------------------------------------------------------- canonical goals
def _side(c: Constraint, main: set[Constraint]) -> bool:
    """A constraint a canonical goal adds to what a user says: close what it fills, fuel what it starts."""
    if c.predicate == "open" and c.negated:
        return any(p.predicate == "in" and not p.negated and p.args[1] == c.args[0] for p in main)
    if c.predicate == "fueled" and not c.negated:
        return any(p.predicate == "switched_on" and not p.negated and p.args == c.args for p in main)
    return False


def _canonical_key(goal: Goal, state: State, exact: bool = False) -> Goal:
    """The canonical goal `goal` states (same constraints, or all but its side constraints)."""
    mine = set(goal.constraints)
    for key, spec in _canonical(state.domain).items():
        try:
            canon = ground_goal(spec, state)
        except TampError:
            continue                 # a canonical goal whose objects are absent here
        theirs = set(canon.constraints)
        if mine == theirs or (not exact and mine < theirs and all(_side(c, mine) for c in theirs - mine)):
            return Goal(text=goal.text, constraints=canon.constraints, key=key)
    return goal


@functools.cache
def _canonical(domain: str) -> dict[str, GoalSpec]:
    """canonical_goals, read once per process (the YAML parse is the slow part of parsing a goal)."""
    return canonical_goals(domain)


def goal_from_key(domain: str, key: str, state: State) -> Goal:
    """The canonical goal `key` of `domain` (e.g. 'milk_in_fridge'), grounded in `state`."""
    load_catalogue(domain)           # validates the domain name
    goals = _canonical(domain)
    if key not in goals:
        raise GoalError(f"unknown goal id '{key}' for domain '{domain}'" + suggest(key, goals)
                        + f"; valid ids: {', '.join(goals)}")
    if state.domain != domain:
        raise GoalError(f"goal '{key}' is a {domain} goal but the scene is in domain '{state.domain}'")
    return ground_goal(goals[key], state)


# ---------------------------------------------------------------- entry point
def parse_goal(text: str, state: State) -> Goal:
    """Parse a goal (English text, a canonical id, a constraint list, or a .yaml/.json file) for `state`."""
    if text is None or not str(text).strip():
        raise GoalError("empty goal; say e.g. 'put the milk in the fridge', or give constraints like "
                        "'[\"in(milk, fridge)\"]'")
    text = str(text)
    structured = _structured(text, state)
    if structured is not None:
        return structured
    if text.strip() in _canonical(state.domain):
        return goal_from_key(state.domain, text.strip(), state)
    lex = _lexicon(state.domain)
    items = _segment(text, lex)
    if not items or all(it.has("conj") for it in items):
        raise GoalError(f"empty goal '{text.strip()}': it names no action or object; say e.g. "
                        "'put the milk in the fridge'")
    reader = _Reader(text.strip(), state, lex)
    out: list[str] = []
    for clause in _clauses(items):
        for c in reader.constraints(reader.frame(clause)):
            if c not in out:
                out.append(c)
    # "take the milk off the shelf and put it in the fridge": holding it is a step, not the goal.
    placed = {re.sub(r"^(in|on|near)\((\w+),.*$", r"\2", c) for c in out if re.match(r"^(in|on|near)\(", c)}
    out = [c for c in out if not (c.startswith("holding(") and c[8:-1] in placed)]
    if not out:
        raise GoalError(f"no goal constraints in '{text.strip()}'")
    goal = ground_goal(out, state, text=text.strip())
    return with_requires(_canonical_key(goal, state), reader.requires, state)


def with_requires(goal: Goal, named: list[tuple[tuple[str, ...], str]], state: State) -> Goal:
    """`goal` requiring the instruments `named` ((objects, how the goal names them)); objects the
    goal's constraints name already are what it acts on, not instruments ("screw the screw into the
    board", "fill the box with the cubes"). A GoalError names an instrument that is absent from the
    scene or is no tool, and a class of several objects named as one instrument."""
    objs = set(goal.objects)
    req: list[str] = []
    for names, said in named:
        names = tuple(n for n in names if n not in objs)
        if len(names) > 1:
            raise GoalError(f"'{goal.text}' names a class of several objects as its instrument ({said}): "
                            f"{', '.join(names)}; say which one to use, or leave it out to let the planner choose")
        if not names or names[0] in req:
            continue
        check_required(state.catalogue or load_catalogue(state.domain), names[0], tuple(state.objects),
                       state.scene or state.domain, said)
        req.append(names[0])
    return replace(goal, requires=tuple(req)) if req else goal
