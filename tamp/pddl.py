"""PDDL export of the action model: a lifted domain + problem, and a grounded STRIPS pair.

The lifted domain is written from the same schemas the planner grounds; the
problem holds the initial facts, the catalogue's static facts and the geometric
facts the oracle answered true. Durations become integer action costs (tenths of
a second). The grounded STRIPS form (one parameterless action per operator,
negative conditions compiled into complement facts) is for planners that read
only STRIPS (pyperplan).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from tamp.actions.grounding import Operator, matches
from tamp.actions.model import ActionModel
from tamp.actions.schema import Atom, Schema
from tamp.goals import Goal

COST_SCALE = 10     # PDDL costs are integers: tenths of a second


def _name(x: str) -> str:
    return x.replace("*", "?any")


# Catalogue predicates get a prefix in PDDL so they never share a name with an object
# (the door, the fuel...): some readers (unified-planning) confuse the two.
_STATIC_PREFIX = "is_"
_STATICS: set[str] = set()


def _pname(p: str) -> str:
    return _STATIC_PREFIX + p if p in _STATICS else p


def _atom(a: Atom) -> str:
    return "(" + " ".join((_pname(a[0]),) + tuple(a[1:])) + ")" if len(a) > 1 else f"({_pname(a[0])})"


def _wild(a: Atom, negate: bool) -> str:
    """An atom with '*' as a universally quantified literal."""
    vs, args = [], []
    for x in a[1:]:
        if x == "*":
            v = f"?z{len(vs)}"
            vs.append(v)
            args.append(v)
        else:
            args.append(x)
    lit = "(" + " ".join([_pname(a[0])] + args) + ")"
    lit = f"(not {lit})" if negate else lit
    return f"(forall ({' '.join(vs)}) {lit})" if vs else lit


def _predicates(schemas: Iterable[Schema], extra: Iterable[tuple[str, ...]]) -> dict[str, int]:
    ar: dict[str, int] = {}
    for s in schemas:
        for a in s.pre + s.static + s.neg + s.add + s.delete:
            ar[a[0]] = len(a) - 1
    for f in extra:
        ar.setdefault(f[0], len(f) - 1)
    return ar


def _constants(schemas: Iterable[Schema]) -> set[str]:
    out = set()
    for s in schemas:
        for a in s.pre + s.static + s.neg + s.add + s.delete:
            out.update(x for x in a[1:] if not x.startswith("?") and x != "*")
    return out


def domain_text(model: ActionModel, name: str | None = None, costs: bool = True) -> str:
    """The lifted PDDL domain of the model's schemas (those with at least one grounding)."""
    _set_statics(model)
    used = {o.schema.name for o in model.operators}
    schemas = [s for s in _schemas(model) if s.name in used]
    preds = _predicates(schemas, list(model.initial.facts) + model.statics.true_facts())
    reqs = ":strips :negative-preconditions :universal-preconditions :conditional-effects :disjunctive-preconditions"
    reqs += " :action-costs" if costs else ""
    lines = [f"(define (domain {name or 'tamp-' + model.initial.domain})", f"  (:requirements {reqs})"]
    consts = sorted(_constants(schemas))
    if consts:
        lines.append(f"  (:constants {' '.join(consts)})")
    lines.append("  (:predicates")
    for p, n in sorted(preds.items()):
        lines.append(f"    ({_pname(p)}{''.join(f' ?a{i}' for i in range(n))})")
    lines.append("  )")
    if costs:
        lines.append("  (:functions (total-cost) - number)")
    for s in schemas:
        lines.append(f"  (:action {s.name}")
        lines.append(f"    :parameters ({' '.join(s.params)})")
        conds = [_atom(a) for a in s.pre + s.static] + [_wild(a, True) if "*" in a else f"(not {_atom(a)})" for a in s.neg]
        lines.append(f"    :precondition (and {' '.join(conds)})")
        effs = [_wild(a, True) if "*" in a else f"(not {_atom(a)})" for a in s.delete] + [_atom(a) for a in s.add]
        if costs:
            effs.append(f"(increase (total-cost) {int(round(s.duration * COST_SCALE))})")
        lines.append(f"    :effect (and {' '.join(effs)}))")
    lines.append(")")
    return "\n".join(lines) + "\n"


def _set_statics(model: ActionModel) -> None:
    _STATICS.clear()
    _STATICS.update(model.statics.table)


def _schemas(model: ActionModel) -> list[Schema]:
    seen: dict[str, Schema] = {}
    for o in model.operators:
        seen.setdefault(o.schema.name, o.schema)
    from tamp.actions.library import SCHEMAS
    return [s for s in SCHEMAS if s.name in seen] + [s for n, s in seen.items() if n not in {x.name for x in SCHEMAS}]


def goal_formula(goal: Goal, model: ActionModel) -> str:
    parts = []
    reach = model.reachable | set(model.initial.facts)
    cat = model.cat
    for c in goal.constraints:
        if any(a.startswith("?") for a in c.args):
            alts = sorted(f for f in reach if f[0] == c.predicate and len(f) - 1 == len(c.args)
                          and all(_goal_arg(a, v, cat) for a, v in zip(c.args, f[1:])))
            if not alts:
                body = "(or)"
            else:
                body = "(or " + " ".join(_atom(f) for f in alts) + ")" if len(alts) > 1 else _atom(alts[0])
        else:
            body = _atom((c.predicate,) + c.args)
        parts.append(f"(not {body})" if c.negated else body)
    return "(and " + " ".join(parts) + ")"


def _goal_arg(pattern: str, value: str, cat) -> bool:
    if pattern == "?":
        return True
    if pattern.startswith("?"):
        return value in cat.classes.get(pattern[1:], ())
    return pattern == value


def problem_text(model: ActionModel, goal: Goal, name: str = "p", domain: str | None = None,
                 costs: bool = True, statics_for: Sequence[Operator] | None = None) -> str:
    """The PDDL problem: objects, initial + static + geometric facts, the goal, the cost metric.

    `statics_for` keeps only the static facts those operators need (a smaller file for
    validating one plan; dropping true static facts can only make a plan fail, never pass).
    """
    _set_statics(model)
    statics = set(model.statics.true_facts())
    if statics_for is not None:
        need = {tuple(o.binding.get(a, a) for a in atom) for o in statics_for for atom in o.schema.static}
        statics &= need
    init = sorted(set(model.initial.facts) | statics)
    objs = set()
    for f in init:
        objs.update(f[1:])
    for o in model.operators:
        objs.update(o.args)
    objs -= _constants(_schemas(model))
    lines = [f"(define (problem {name})", f"  (:domain {domain or 'tamp-' + model.initial.domain})",
             "  (:objects " + " ".join(sorted(objs)) + ")", "  (:init"]
    lines += [f"    {_atom(f)}" for f in init]
    if costs:
        lines.append("    (= (total-cost) 0)")
    lines.append("  )")
    lines.append(f"  (:goal {goal_formula(goal, model)})")
    if costs:
        lines.append("  (:metric minimize (total-cost))")
    lines.append(")")
    return "\n".join(lines) + "\n"


@dataclass
class GroundedExport:
    """A grounded STRIPS domain/problem and the map from its action names to operators."""

    domain: str
    problem: str
    actions: dict[str, Operator | None]    # None: a pseudo action that marks a goal alternative


def grounded_strips(model: ActionModel, goal: Goal, ops: Sequence[Operator] | None = None,
                    costs: bool = False) -> GroundedExport:
    """One parameterless STRIPS action per operator; '~' complement facts stand for negations."""
    ops = list(model.operators if ops is None else ops)
    reach = set(model.reachable) | set(model.initial.facts)
    by_pred: dict[str, list] = defaultdict(list)
    for f in reach:
        by_pred[f[0]].append(f)
    ids: dict[tuple, str] = {}

    def fid(f: tuple) -> str:
        if f not in ids:
            ids[f] = f"f{len(ids)}"
        return ids[f]

    def expand(p: tuple) -> list:
        return [f for f in by_pred.get(p[0], ()) if matches(p, f)]

    # A '*' pattern whose matches never coexist (every operator adding a match first
    # requires none) becomes one exact "none matches" fact; others expand to complements.
    single: dict[tuple, str] = {}
    pats = {p for o in ops for p in o.neg_patterns}
    for p in sorted(pats):
        adders_guarded = all(p in o.neg_patterns for o in ops if any(matches(p, f) for f in o.add))
        if adders_guarded and sum(matches(p, f) for f in model.initial.facts) <= 1:
            single[p] = fid(("none",) + p)
    negated: set[tuple] = set()
    for o in ops:
        negated |= o.neg
        for p in o.neg_patterns:
            if p not in single:
                negated.update(expand(p))
    gparts = []
    for c in goal.constraints:
        if any(a.startswith("?") for a in c.args):
            alts = [f for f in reach if f[0] == c.predicate and len(f) - 1 == len(c.args)
                    and all(_goal_arg(a, v, model.cat) for a, v in zip(c.args, f[1:]))]
        else:
            alts = [(c.predicate,) + c.args]
        if c.negated:
            negated.update(alts)
        gparts.append((c.negated, sorted(alts)))
    actions: dict[str, Operator | None] = {}
    body = []
    for k, o in enumerate(ops):
        extra_add: list[str] = []
        pre = [fid(f) for f in o.pre] + [fid(("~",) + n) for n in o.neg]
        for p in o.neg_patterns:
            pre += [single[p]] if p in single else [fid(("~",) + f) for f in expand(p)]
        dels = set(o.delete)
        for p in o.del_patterns:
            dels.update(expand(p))
        dels -= o.add
        for p, sid in single.items():
            if any(matches(p, f) for f in o.add):
                dels.add(("__single__", sid))
            elif any(matches(p, f) for f in dels):
                extra_add.append(sid)
        sdel = [d[1] for d in dels if d[0] == "__single__"]
        dels = {d for d in dels if d[0] != "__single__"}
        eff = [fid(f) for f in o.add] + extra_add + [f"(not ({fid(f)}))" for f in sorted(dels)] + \
              [f"(not ({x}))" for x in sdel]
        eff = [e if e.startswith("(") else f"({e})" for e in eff]
        eff += [f"({fid(('~',) + f)})" for f in sorted(dels) if f in negated]
        eff += [f"(not ({fid(('~',) + f)}))" for f in sorted(o.add) if f in negated]
        if costs:
            eff.append(f"(increase (total-cost) {int(round(o.cost * COST_SCALE))})")
        nm = f"a{k}"
        actions[nm] = o
        body.append(f"  (:action {nm} :parameters () :precondition (and {' '.join(f'({x})' for x in pre)})"
                    f" :effect (and {' '.join(eff)}))")
    goal_atoms = []
    for i, (neg, alts) in enumerate(gparts):
        if neg:
            goal_atoms += [fid(("~",) + f) for f in alts]
        elif len(alts) == 1:
            goal_atoms.append(fid(alts[0]))
        else:
            g = fid(("goal", str(i)))
            goal_atoms.append(g)
            for j, f in enumerate(alts):
                nm = f"goal{i}_{j}"
                actions[nm] = None
                body.append(f"  (:action {nm} :parameters () :precondition (and ({fid(f)})) :effect (and ({g})))")
    init = {fid(f) for f in model.initial.facts}
    init |= {fid(("~",) + f) for f in negated if f not in model.initial.facts}
    init |= {sid for p, sid in single.items() if not any(matches(p, f) for f in model.initial.facts)}
    dom = ["(define (domain tamp-grounded)", f"  (:requirements :strips{' :action-costs' if costs else ''})",
           "  (:predicates " + " ".join(f"({v})" for v in sorted(ids.values(), key=lambda x: int(x[1:]))) + ")"]
    if costs:
        dom.append("  (:functions (total-cost) - number)")
    dom += body + [")"]
    init_s = " ".join(f"({x})" for x in sorted(init)) + (" (= (total-cost) 0)" if costs else "")
    prob = ["(define (problem p) (:domain tamp-grounded)", f"  (:init {init_s})",
            "  (:goal (and " + " ".join(f"({x})" for x in goal_atoms) + "))"
            + ("\n  (:metric minimize (total-cost))" if costs else "") + ")"]
    return GroundedExport("\n".join(dom) + "\n", "\n".join(prob) + "\n", actions)


def write_pddl(model: ActionModel, goal: Goal, out_dir: str | Path, stem: str = "problem") -> tuple[Path, Path]:
    """Write domain.pddl and <stem>.pddl into `out_dir`; returns both paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    d, p = out / "domain.pddl", out / f"{stem}.pddl"
    d.write_text(domain_text(model))
    p.write_text(problem_text(model, goal, name=stem))
    return d, p


def parse_plan_lines(lines: Iterable[str]) -> list[tuple[str, tuple[str, ...]]]:
    """Read '(action a b c)' lines (Fast Downward / VAL style) into (action, args); ';' comments skipped."""
    out = []
    for ln in lines:
        ln = ln.strip()
        if not ln or ln.startswith(";"):
            continue
        if ":" in ln.split("(")[0]:           # "0: (a b)" time-stamped
            ln = ln.split(":", 1)[1].strip()
        ln = ln.split(";")[0].split("[")[0].strip().strip("()")
        toks = ln.split()
        if toks:
            out.append((toks[0].lower(), tuple(t.lower() for t in toks[1:])))
    return out


@dataclass
class Validation:
    """The independent validator's verdict on one plan."""

    valid: bool
    validator: str
    reason: str = ""


def validate_plan(model: ActionModel, goal: Goal, steps: Sequence[tuple[str, Sequence[str]]],
                  workdir: str | Path | None = None) -> Validation:
    """Check a plan with unified-planning's sequential plan validator on the lifted PDDL export.

    The validator shares no code with our planner: it parses the PDDL text and simulates
    the plan. Raises ImportError when unified-planning is not installed.
    """
    import tempfile
    import warnings

    import unified_planning.shortcuts as ups
    from unified_planning.io import PDDLReader
    from unified_planning.plans import ActionInstance, SequentialPlan

    env = ups.get_environment()
    env.credits_stream = None
    env.error_used_name = False      # an action and a fluent may share a name (open, cut)
    ops = []
    for name, args in steps:
        try:
            ops.append(model.find(name, tuple(args)))
        except Exception as e:  # a step our model does not know: invalid by definition
            return Validation(False, "action model", str(e))
    tmp = Path(workdir) if workdir else Path(tempfile.mkdtemp(prefix="tamp-val-"))
    tmp.mkdir(parents=True, exist_ok=True)
    d, p = tmp / "domain.pddl", tmp / "problem.pddl"
    d.write_text(domain_text(model))
    p.write_text(problem_text(model, goal, statics_for=ops))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prob = PDDLReader(env).parse_problem(str(d), str(p))
        acts = [ActionInstance(prob.action(n), [prob.object(a) for a in args]) for n, args in steps]
        plan = SequentialPlan(acts)
        with ups.PlanValidator(problem_kind=prob.kind, plan_kind=plan.kind) as v:
            res = v.validate(prob, plan)
            name = v.name
    ok = res.status.name == "VALID"
    return Validation(ok, name, "" if ok else str(getattr(res, "reason", res.status)))
