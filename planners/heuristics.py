"""Relaxed-plan heuristics (h_add, h_FF) over an action model's grounded operators.

Deletes are ignored; a negative condition `not p` becomes a fact `~p` that holds
when p is absent and is produced by any operator deleting p ('*' patterns alike).
Fact costs are computed by vectorised Bellman-Ford sweeps (numpy), so one
evaluation over ~10^4 operators takes a few milliseconds.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from tamp.actions.grounding import Operator, matches
from tamp.goals import Goal

Fact = tuple[str, ...]
INF = float("inf")


@dataclass(frozen=True)
class GoalPart:
    """One goal condition: some alternative must hold (or, negated, none may)."""

    alternatives: tuple[Fact, ...]
    negated: bool = False


def compile_goal(goal: Goal, universe: Iterable[Fact], catalogue) -> tuple[GoalPart, ...]:
    """Ground a Goal's constraints over the reachable facts (existential slots -> alternatives)."""
    by_pred: dict[str, list[Fact]] = defaultdict(list)
    for f in universe:
        by_pred[f[0]].append(f)
    parts = []
    for c in goal.constraints:
        alts = []
        for f in by_pred.get(c.predicate, ()):
            if len(f) - 1 != len(c.args):
                continue
            if all(_arg_ok(a, v, catalogue) for a, v in zip(c.args, f[1:])):
                alts.append(f)
        if not c.negated and not any("?" in a for a in c.args):
            alts = [(c.predicate,) + c.args]
        if c.negated and not any(a.startswith("?") for a in c.args):
            alts = [(c.predicate,) + c.args]
        parts.append(GoalPart(tuple(sorted(set(alts))), c.negated))
    return tuple(parts)


def _arg_ok(pattern: str, value: str, cat) -> bool:
    if pattern == "?":
        return True
    if pattern.startswith("?"):
        return cat is not None and value in cat.classes.get(pattern[1:], ())
    return pattern == value


def goal_holds(parts: Sequence[GoalPart], facts: frozenset) -> bool:
    for p in parts:
        hit = any(a in facts for a in p.alternatives)
        if hit == p.negated:
            return False
    return True


class RelaxedTask:
    """Delete-relaxed view of operators and a goal, for h_add / h_FF."""

    def __init__(self, ops: Sequence[Operator], goal: Sequence[GoalPart] = (), extra_neg: Iterable[Fact] = ()):
        self.ops = list(ops)
        self.goal = list(goal)
        ids: dict[Fact, int] = {}

        def fid(f: Fact) -> int:
            i = ids.get(f)
            if i is None:
                i = ids[f] = len(ids)
            return i

        neg_facts: set[Fact] = set()
        neg_pats: set[Fact] = set()
        for op in self.ops:
            neg_facts |= op.neg
            neg_pats.update(op.neg_patterns)
        for g in self.goal:
            if g.negated:
                neg_facts.update(g.alternatives)
        neg_facts.update(extra_neg)
        self.neg_facts = sorted(neg_facts)
        self.neg_pats = sorted(neg_pats)
        pats_by_pred: dict[str, list[Fact]] = defaultdict(list)
        for p in self.neg_pats:
            pats_by_pred[p[0]].append(p)
        negs_by_pred: dict[str, list[Fact]] = defaultdict(list)
        for n in self.neg_facts:
            negs_by_pred[n[0]].append(n)
        pre_flat, pre_op, add_flat, add_op = [], [], [], []
        by_delete: dict[Fact, list[int]] = {}
        by_pattern: dict[Fact, list[int]] = {}
        self.op_pre: list[list[int]] = []
        for k, op in enumerate(self.ops):
            pre = [fid(f) for f in op.pre] + [fid(("~",) + n) for n in op.neg] + \
                  [fid(("~*",) + p) for p in op.neg_patterns]
            adds = {fid(f) for f in op.add}
            for d in op.delete:   # every explicit delete yields its complement (goals may negate it)
                hit = by_delete.get(d)
                if hit is None:    # many operators delete the same facts: match each once
                    hit = by_delete[d] = [fid(("~",) + d)] + [fid(("~*",) + p) for p in pats_by_pred.get(d[0], ())
                                                              if matches(p, d)]
                adds.update(hit)
            for dp in op.del_patterns:
                hit = by_pattern.get(dp)
                if hit is None:
                    hit = by_pattern[dp] = [fid(("~",) + n) for n in negs_by_pred.get(dp[0], ()) if matches(dp, n)] \
                        + [fid(("~*",) + p) for p in pats_by_pred.get(dp[0], ()) if _unify(dp, p)]
                adds.update(hit)
            self.op_pre.append(pre)
            pre_flat += pre
            pre_op += [k] * len(pre)
            for a in sorted(adds):
                add_flat.append(a)
                add_op.append(k)
        for g in self.goal:
            for a in g.alternatives:
                fid(("~",) + a if g.negated else a)
        self.ids = ids
        self.n_facts = len(ids)
        self.cost = np.array([op.cost for op in self.ops], dtype=float)
        self.pre_flat = np.array(pre_flat, dtype=np.int64)
        self.pre_op = np.array(pre_op, dtype=np.int64)
        order = np.lexsort((np.array(add_op, dtype=np.int64), np.array(add_flat, dtype=np.int64))) if add_flat else np.array([], dtype=np.int64)
        self.add_fact_sorted = np.array(add_flat, dtype=np.int64)[order]
        self.add_op_sorted = np.array(add_op, dtype=np.int64)[order]
        if len(self.add_fact_sorted):
            change = np.flatnonzero(np.diff(self.add_fact_sorted)) + 1
            self.add_starts = np.concatenate(([0], change))
            self.add_targets = self.add_fact_sorted[self.add_starts]
        else:
            self.add_starts = self.add_targets = np.array([], dtype=np.int64)
        self.achievers: dict[int, np.ndarray] = {}
        for s, e in zip(self.add_starts, list(self.add_starts[1:]) + [len(self.add_fact_sorted)]):
            self.achievers[int(self.add_fact_sorted[s])] = self.add_op_sorted[s:e]
        tracked = [f[1:] for f in ids if f[0] == "~"]
        self.neg_ids = np.array([ids[("~",) + n] for n in tracked], dtype=np.int64)
        self._neg_index = {n: ids[("~",) + n] for n in tracked}
        self.goal_ids = self.goal_ids_for(self.goal) or []
        self._pat_index = [(p, ids[("~*",) + p]) for p in self.neg_pats if ("~*",) + p in ids]
        self._c0 = np.full(self.n_facts, INF)     # initial costs before a state's facts
        if len(self.neg_ids):
            self._c0[self.neg_ids] = 0.0
        for _, j in self._pat_index:
            self._c0[j] = 0.0
        self._fact_memo: dict[Fact, tuple[int, list[int]]] = {}
        self.excluded: set[int] = set()          # operators taken out of the task (see exclude)
        # relaxed plans by (goal, state), shared by the views; an entry goes when an operator of its
        # plan is disabled (see relaxed_plan for why no other entry changes)
        self._goal_key = tuple(tuple(a) for a in self.goal_ids)
        self._memo: dict[tuple, tuple[float, frozenset, frozenset]] = {}
        self._memo_by_op: dict[int, list[tuple]] = defaultdict(list)
        self.memo_stats = {"hits": 0, "misses": 0}
        self._index: dict[int, int] | None = None
        self._sweep = _Sweep.of(self)
        self._exact_last = False      # whether the last fact_costs summed exactly (the memo needs it)

    def goal_ids_for(self, parts: Sequence[GoalPart]) -> list[list[int]] | None:
        """Fact ids of each goal part's alternatives; None if a negated fact is not tracked."""
        out = []
        for g in parts:
            ids = []
            for a in g.alternatives:
                key = ("~",) + a if g.negated else a
                if key not in self.ids:
                    return None

                ids.append(self.ids[key])
            out.append(ids)
        return out

    def with_goal(self, parts: Sequence[GoalPart]) -> RelaxedTask:
        """A view of this task with another goal (operators shared); rebuilt if needed."""
        gids = self.goal_ids_for(parts)
        if gids is None:
            new = RelaxedTask(self.ops, parts)
            new.cost[np.isinf(self.cost)] = INF      # keep the disabled operators out
            new.excluded = set(self.excluded)
            return new
        view = object.__new__(RelaxedTask)
        view.__dict__.update(self.__dict__)
        view.goal, view.goal_ids = list(parts), gids
        view._goal_key = tuple(tuple(a) for a in gids)
        return view

    # -- fact costs --------------------------------------------------------------------
    # Two sweeps give the same costs. `_costs_full` (the reference, and the bench's baseline)
    # recomputes every operator and every fact each Bellman-Ford round with a bincount.
    # `_costs_fast` keeps the operators ordered by descending precondition count and sums the
    # j-th preconditions of all operators as one slice (`_Sweep.cols`), and in the rounds updates
    # only the facts that some operator needs; the others (goal-only facts, deletes nothing asks
    # about: a third of the effects) get their best achiever once at the end. Both give the same
    # floats because every sum is exact: costs are multiples of 1/1024 (durations: of 0.5 s; else
    # `_sweep` is None and the full sweep runs) and stay below EXACT_BELOW (checked per call), so
    # summation order does not matter and every change exceeds the 1e-9 tolerance.
    EXACT_BELOW = 2.0 ** 40
    fast: bool = True

    def _init(self, facts: frozenset) -> np.ndarray:
        if not self.fast:
            return self._init_full(facts)
        c = self._c0.copy()
        memo = self._fact_memo
        for f in facts:
            hit = memo.get(f)
            if hit is None:
                hit = memo[f] = self._fact_effect(f)
            zero, inf = hit
            if zero >= 0:
                c[zero] = 0.0
            if inf:
                c[inf] = INF
        return c

    def _fact_effect(self, f: Fact) -> tuple[int, list[int]]:
        """What a state fact does to the initial costs: its own id (cost 0, -1 if untracked) and
        the negated facts / patterns it falsifies (cost inf)."""
        inf = []
        j = self._neg_index.get(f)
        if j is not None:
            inf.append(j)
        inf += [j for p, j in self._pat_index if matches(p, f)]
        return self.ids.get(f, -1), inf

    def _init_full(self, facts: frozenset) -> np.ndarray:
        c = np.full(self.n_facts, INF)
        for f in facts:
            i = self.ids.get(f)
            if i is not None:
                c[i] = 0.0
        if len(self.neg_ids):
            c[self.neg_ids] = 0.0
            for f in facts:
                j = self._neg_index.get(f)
                if j is not None:
                    c[j] = INF
        if self._pat_index:
            by_pred: dict[str, list[Fact]] = defaultdict(list)
            for f in facts:
                by_pred[f[0]].append(f)
            for p, j in self._pat_index:
                c[j] = INF if any(matches(p, f) for f in by_pred.get(p[0], ())) else 0.0
        return c

    def fact_costs(self, facts: frozenset) -> tuple[np.ndarray, np.ndarray]:
        """h_add fact costs and operator costs (cost + summed precondition costs)."""
        c = self._init(facts)
        self._exact_last = False
        if self.fast and self._sweep is not None:
            c2, opc = self._costs_fast(c.copy())
            if float(np.max(c2, initial=0.0, where=c2 < INF)) < self.EXACT_BELOW:
                self._exact_last = True
                return c2, opc
        return self._costs_full(c)

    def _costs_full(self, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        opc = self.cost.copy()
        for _ in range(200):
            opc = self.cost + np.bincount(self.pre_op, weights=c[self.pre_flat], minlength=len(self.ops)) \
                if len(self.pre_flat) else self.cost.copy()
            if len(self.add_starts) == 0:
                break
            best = np.minimum.reduceat(opc[self.add_op_sorted], self.add_starts)
            cur = c[self.add_targets]
            better = best < cur - 1e-9
            if not better.any():
                break
            c[self.add_targets[better]] = best[better]
        return c, opc

    def _costs_fast(self, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        sw = self._sweep
        cost = self.cost[sw.perm]          # operators by descending precondition count
        acc = cost.copy()
        for _ in range(200):
            acc[:] = cost
            for col in sw.cols:     # the j-th precondition of the operators having one
                acc[:len(col)] += c[col]
            if not len(sw.need_targets):
                break
            best = np.minimum.reduceat(acc[sw.need_op], sw.need_starts)
            better = best < c[sw.need_targets] - 1e-9
            if not better.any():
                break
            c[sw.need_targets[better]] = best[better]
        if len(sw.rest_targets):
            best = np.minimum.reduceat(acc[sw.rest_op], sw.rest_starts)
            better = best < c[sw.rest_targets] - 1e-9
            c[sw.rest_targets[better]] = best[better]
        return c, acc[sw.inv]

    def h_add(self, facts: frozenset) -> float:
        c, _ = self.fact_costs(facts)
        return self._goal_cost(c)

    def _goal_cost(self, c: np.ndarray) -> float:
        total = 0.0
        for alts in self.goal_ids:
            v = min((c[a] for a in alts), default=INF)
            if v == INF:
                return INF
            total += v
        return total

    def disable(self, k: int) -> None:
        """Leave operator k out of every relaxed plan (its geometric facts failed); shared by views."""
        if self.cost[k] != INF:
            self.cost[k] = INF
            for key in self._memo_by_op.pop(k, ()):
                self._memo.pop(key, None)

    def exclude(self, k: int) -> None:
        """Take operator k out of the task, as if it had never been grounded: disabled, and left
        out of relevance too (a grounding blocked everywhere), so that the task equals one
        rebuilt without it; shared by views."""
        self.disable(k)
        self.excluded.add(k)

    def index_of(self, op: Operator) -> int | None:
        """The index of an operator (by identity) in this task, None if not in it."""
        if self._index is None:
            self._index = {id(o): k for k, o in enumerate(self.ops)}
        return self._index.get(id(op))

    def h_ff(self, facts: frozenset) -> tuple[float, set[int]]:
        """(relaxed plan cost, indices of preferred operators: relaxed-plan ops applicable now)."""
        h, preferred, _ = self.relaxed_plan(facts)
        return h, preferred

    # Relaxed plans are remembered across searches (the agenda's stages, the replans after a
    # refinement failure restart from the root). Disabling an operator k that is not in a state's
    # relaxed plan leaves that plan as it was: costs only rise, the chosen achievers' costs rest on
    # chosen achievers only (by induction on cost), so each stays the first cheapest and every
    # visited fact keeps its cost. That needs exact sums (the `_sweep` condition), so the memo is
    # used only then; `memo = False` turns it off (the bench's baseline).
    memo: bool = True
    MEMO_LIMIT = 200_000

    def relaxed_plan(self, facts: frozenset) -> tuple[float, set[int], set[int]]:
        """(relaxed plan cost, preferred operators, every operator of the relaxed plan)."""
        if not (self.memo and self._sweep is not None):
            return self._relaxed_plan(facts)
        key = (self._goal_key, facts)
        hit = self._memo.get(key)
        if hit is not None:
            self.memo_stats["hits"] += 1
            return hit[0], set(hit[1]), set(hit[2])
        self.memo_stats["misses"] += 1
        h, preferred, chosen = self._relaxed_plan(facts)
        if not self._exact_last:
            return h, preferred, chosen
        if len(self._memo) >= self.MEMO_LIMIT:
            self._memo.clear()
            self._memo_by_op.clear()
        self._memo[key] = (h, frozenset(preferred), frozenset(chosen))
        for k in chosen:
            self._memo_by_op[k].append(key)
        return h, preferred, chosen

    def _relaxed_plan(self, facts: frozenset) -> tuple[float, set[int], set[int]]:
        c, opc = self.fact_costs(facts)
        if self._goal_cost(c) == INF:
            return INF, set(), set()
        chosen: set[int] = set()
        todo = []
        for alts in self.goal_ids:
            a = min(alts, key=lambda x: c[x])
            todo.append(a)
        seen: set[int] = set()
        while todo:
            f = todo.pop()
            if f in seen or c[f] == 0.0:
                continue
            seen.add(f)
            ach = self.achievers.get(f)
            if ach is None:
                continue
            k = int(ach[np.argmin(opc[ach])])
            if k in chosen:
                continue
            chosen.add(k)
            todo.extend(self.op_pre[k])
        h = float(sum(self.cost[k] for k in chosen))
        preferred = {k for k in chosen if all(c[p] == 0.0 for p in self.op_pre[k])}
        return h, preferred, chosen


@dataclass(frozen=True)
class _Sweep:
    """Index arrays of a RelaxedTask for the fast sweep. Operators are ordered by descending
    precondition count, so the operators with a j-th precondition are a prefix (`cols[j]` holds
    those preconditions' fact ids) and a round sums them by slices; the achiever segments are
    split into facts that some operator needs and the rest (operator positions in that order)."""

    perm: np.ndarray          # position -> operator
    inv: np.ndarray           # operator -> position
    cols: tuple[np.ndarray, ...]
    need_op: np.ndarray
    need_starts: np.ndarray
    need_targets: np.ndarray
    rest_op: np.ndarray
    rest_starts: np.ndarray
    rest_targets: np.ndarray

    @staticmethod
    def of(t: RelaxedTask) -> _Sweep | None:
        """None where the fast sweep does not give the full sweep's floats (costs not multiples
        of 1/1024: sums in another order could round differently), or where nothing is to sweep."""
        fin = t.cost[np.isfinite(t.cost)] * 1024.0
        if not len(t.pre_flat) or not len(t.add_starts) or not np.all(fin == np.round(fin)) \
                or float(fin.sum()) >= 2.0 ** 50:
            return None
        n_pre = np.bincount(t.pre_op, minlength=len(t.ops))
        perm = np.argsort(-n_pre, kind="stable")
        inv = np.empty_like(perm)
        inv[perm] = np.arange(len(perm))
        # pre_flat is grouped by operator: an entry's rank within its operator is its column
        rank = np.arange(len(t.pre_flat)) - (np.cumsum(n_pre) - n_pre)[t.pre_op]
        mat = np.zeros((len(t.ops), int(n_pre.max())), dtype=np.int64)
        mat[inv[t.pre_op], rank] = t.pre_flat
        cols = tuple(np.ascontiguousarray(mat[:int((n_pre > j).sum()), j]) for j in range(mat.shape[1]))
        seg_len = np.diff(np.append(t.add_starts, len(t.add_fact_sorted)))
        needed = np.bincount(t.pre_flat, minlength=t.n_facts)[t.add_targets] > 0
        entry_needed = np.repeat(needed, seg_len)

        def part(seg_mask, entry_mask):
            lens = seg_len[seg_mask]
            return inv[t.add_op_sorted[entry_mask]], np.cumsum(lens) - lens, t.add_targets[seg_mask]

        return _Sweep(perm, inv, cols, *part(needed, entry_needed), *part(~needed, ~entry_needed))


def _unify(a: Fact, b: Fact) -> bool:
    return len(a) == len(b) and all(x == "*" or y == "*" or x == y for x, y in zip(a, b))


class HAdd:
    """h_add as a callable on facts."""

    name = "hadd"

    def __init__(self, task: RelaxedTask):
        self.task = task

    def __call__(self, facts: frozenset) -> float:
        return self.task.h_add(facts)


class HFF:
    """h_FF as a callable on facts; `preferred` keeps the last evaluation's helpful operators."""

    name = "hff"

    def __init__(self, task: RelaxedTask):
        self.task = task
        self.preferred: set[int] = set()
        self.plan: set[int] = set()

    def __call__(self, facts: frozenset) -> float:
        h, self.preferred, self.plan = self.task.relaxed_plan(facts)
        return h
