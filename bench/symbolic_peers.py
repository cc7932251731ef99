"""Symbolic planning against classical peers on the same problems (16 goals x 10 scenes).

For every (domain, scene, goal): our weighted A* (h_FF), Fast Downward lama-first
(up-fast-downward's bundled binary) and pyperplan (GBFS + h_FF) solve the same
problem (the peers read its grounded STRIPS export); every peer plan is replayed
in our action model, every plan of ours is checked by unified-planning's
sequential plan validator on the lifted PDDL export. Prints one row per problem
and the medians; results go to a JSONL file (resumable: done problems are kept).

    .venv/bin/python bench/symbolic_peers.py [--domains home,factory] [--scenes 1-10]
        [--goals KEY,...] [--peers lama,pyperplan[,lmcut]] [--timeout 30] [--out bench/results/symbolic_peers.jsonl]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from planners.task_search import search
from tamp.actions import model_for
from tamp.goals import canonical_goals, ground_goal
from tamp.pddl import grounded_strips, validate_plan
from tamp.scenes import initial_state, list_scenes, load_scene


def _fd_script() -> str | None:
    try:
        import up_fast_downward
    except ImportError:
        return None
    return os.path.join(os.path.dirname(up_fast_downward.__file__), "downward", "fast-downward.py")


def run_fd(dom: str, prob: str, workdir: Path, alias: str | None, search_opt: str | None, timeout: float) -> dict:
    """Fast Downward on a (domain, problem) text pair; plan as action names."""
    fd = _fd_script()
    if fd is None:
        return {"status": "missing"}
    d, p, plan = workdir / "fd_domain.pddl", workdir / "fd_problem.pddl", workdir / "sas_plan"
    d.write_text(dom)
    p.write_text(prob)
    if plan.exists():
        plan.unlink()
    cmd = [sys.executable, fd, "--plan-file", str(plan)]
    cmd += ["--alias", alias, str(d), str(p)] if alias else [str(d), str(p), "--search", search_opt]
    t = time.perf_counter()
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=workdir)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "time_s": round(time.perf_counter() - t, 3)}
    el = round(time.perf_counter() - t, 3)
    exp = re.findall(r"Expanded (\d+) state", r.stdout)
    if not plan.exists():
        return {"status": "no plan" if "unsolvable" in r.stdout.lower() else f"failed (exit {r.returncode})",
                "time_s": el}
    names = [ln.strip().strip("()").split()[0] for ln in plan.read_text().splitlines()
             if ln.strip() and not ln.startswith(";")]
    return {"status": "solved", "time_s": el, "expanded": int(exp[-1]) if exp else None, "plan": names}


def run_pyperplan(dom: str, prob: str, workdir: Path, timeout: float) -> dict:
    """pyperplan (GBFS, h_FF) on a grounded STRIPS pair; plan as action names."""
    try:
        import pyperplan  # noqa: F401
    except ImportError:
        return {"status": "missing"}
    d, p = workdir / "pp_domain.pddl", workdir / "pp_problem.pddl"
    d.write_text(dom)
    p.write_text(prob)
    soln = Path(str(p) + ".soln")
    if soln.exists():
        soln.unlink()
    t = time.perf_counter()
    try:
        r = subprocess.run([sys.executable, "-m", "pyperplan", "-H", "hff", "-s", "gbf", str(d), str(p)],
                           capture_output=True, text=True, timeout=timeout, cwd=workdir)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "time_s": round(time.perf_counter() - t, 3)}
    el = round(time.perf_counter() - t, 3)
    out = r.stdout + r.stderr
    exp = re.findall(r"(\d+) Nodes expanded", out)
    if not soln.exists():
        return {"status": "no plan", "time_s": el}
    names = [ln.strip().strip("()").split()[0] for ln in soln.read_text().splitlines() if ln.strip()]
    return {"status": "solved", "time_s": el, "expanded": int(exp[-1]) if exp else None, "plan": names}


def one_problem(dom: str, sc: int, key: str, peers: list[str], timeout: float, validate: bool) -> dict:
    st = initial_state(load_scene(dom, sc))
    t0 = time.perf_counter()
    model = model_for(st)
    t_model = time.perf_counter() - t0
    goal = ground_goal(canonical_goals(dom)[key], st)
    res = search(st, goal, "wastar", model=model, time_budget=timeout)
    s = res.stats
    row = {"domain": dom, "scene": sc, "goal": key,
           "ours": {"status": "solved" if res.solved else s.reason, "cost": s.cost if res.solved else None,
                    "length": s.depth if res.solved else None, "expanded": s.expanded, "generated": s.generated,
                    "time_s": round(s.time_s, 4), "ground_s": round(t_model, 4), "b_star": s.branching_factor}}
    if res.solved:
        row["ours"]["replayed"] = goal.satisfied(model.replay(st, res.plan.steps))
        if validate:
            try:
                v = validate_plan(model, goal, [(x.action, x.args) for x in res.plan.steps])
                row["ours"]["validator"] = "valid" if v.valid else f"INVALID: {v.reason}"
            except ImportError:
                row["ours"]["validator"] = "missing"
    if not peers:
        return row
    from planners.task_search import relaxed_task, relevant_operators
    from planners.heuristics import compile_goal
    task = relaxed_task(model).with_goal(compile_goal(goal, model.reachable, model.cat))
    ops = [task.ops[k] for k in relevant_operators(task)]
    with tempfile.TemporaryDirectory(prefix="tamp-peers-") as tmp:
        w = Path(tmp)
        gx_cost = grounded_strips(model, goal, ops, costs=True)
        gx = grounded_strips(model, goal, ops, costs=False)
        for peer in peers:
            if peer == "lama":
                r = run_fd(gx_cost.domain, gx_cost.problem, w, "lama-first", None, timeout * 2)
                amap = gx_cost.actions
            elif peer == "lmcut":
                r = run_fd(gx_cost.domain, gx_cost.problem, w, None, "astar(lmcut())", timeout)
                amap = gx_cost.actions
            elif peer == "pyperplan":
                r = run_pyperplan(gx.domain, gx.problem, w, timeout * 2)
                amap = gx.actions
            else:
                raise SystemExit(f"unknown peer '{peer}'; valid: lama, lmcut, pyperplan")
            if r.get("status") == "solved":
                steps = [amap[n] for n in r.pop("plan") if amap.get(n) is not None]
                final = st
                try:
                    for op in steps:
                        final = model.apply(final, op)
                    r["replayed"] = goal.satisfied(final)
                except Exception as e:  # noqa: BLE001  (a peer plan our model rejects)
                    r["replayed"] = f"rejected: {e}"
                r["cost"] = round(sum(o.cost for o in steps), 6)
                r["length"] = len(steps)
            row[peer] = r
    return row


def _ratio(rows, peer, field):
    vals = []
    for r in rows:
        a, b = r["ours"], r.get(peer, {})
        if a.get("status") == "solved" and b.get("status") == "solved" and a.get(field) and b.get(field):
            vals.append(a[field] / b[field])
    return (round(statistics.median(vals), 3), len(vals)) if vals else (None, 0)


def summarise(rows: list[dict], peers: list[str]) -> str:
    n = len(rows)
    lines = [f"problems: {n}"]
    ours_ok = sum(r["ours"]["status"] == "solved" for r in rows)
    times = [r["ours"]["time_s"] for r in rows]
    tot = [r["ours"]["time_s"] + r["ours"].get("ground_s", 0.0) for r in rows]
    val = sum(r["ours"].get("validator") == "valid" for r in rows)
    rep = sum(r["ours"].get("replayed") is True for r in rows)
    lines.append(f"ours (wastar+hFF): solved {ours_ok}/{n}, replayed to goal {rep}, validator-accepted {val}; "
                 f"search time median {statistics.median(times):.3f} s, max {max(times):.3f} s; "
                 f"with grounding median {statistics.median(tot):.3f} s, max {max(tot):.3f} s")
    for p in peers:
        ok = sum(r.get(p, {}).get("status") == "solved" for r in rows)
        rp = sum(r.get(p, {}).get("replayed") is True for r in rows)
        c, nc = _ratio(rows, p, "cost")
        e, ne = _ratio(rows, p, "expanded")
        t, nt = _ratio(rows, p, "time_s")
        lines.append(f"{p}: solved {ok}/{n} (replayed to goal in our model {rp}); median ratios ours/{p}: "
                     f"cost {c} (n={nc}), expansions {e} (n={ne}), time {t} (n={nt})")
    return "\n".join(lines)


def _range(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        elif part:
            out.append(int(part))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--domains", default="home,factory")
    ap.add_argument("--scenes", default="1-10")
    ap.add_argument("--goals", default="")
    ap.add_argument("--peers", default="lama,pyperplan")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--no-validate", action="store_true")
    ap.add_argument("--out", default="bench/results/symbolic_peers.jsonl")
    ap.add_argument("--fresh", action="store_true", help="ignore earlier results in --out")
    a = ap.parse_args(argv)
    peers = [p for p in a.peers.split(",") if p]
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    done: dict[tuple, dict] = {}
    if out.exists() and not a.fresh:
        for ln in out.read_text().splitlines():
            try:
                r = json.loads(ln)
                done[(r["domain"], r["scene"], r["goal"])] = r
            except (json.JSONDecodeError, KeyError):
                continue       # a line cut short by an interruption
    rows = []
    todo = [(d, s, k) for d in a.domains.split(",") for s in _range(a.scenes) if s in list_scenes(d)
            for k in canonical_goals(d) if not a.goals or k in a.goals.split(",")]
    for i, key in enumerate(todo, 1):
        if key in done:
            rows.append(done[key])
            continue
        r = one_problem(*key, peers, a.timeout, not a.no_validate)
        rows.append(r)
        with out.open("a") as f:       # one complete line per problem: resumable
            f.write(json.dumps(r) + "\n")
        o = r["ours"]
        peer_txt = "  ".join(f"{p}={r[p].get('status')} c={r[p].get('cost')} e={r[p].get('expanded')} "
                             f"t={r[p].get('time_s')}" for p in peers if p in r)
        print(f"[{i}/{len(todo)}] {key[0]}/{key[1]} {key[2]}: ours={o['status']} c={o['cost']} "
              f"e={o['expanded']} t={o['time_s']} val={o.get('validator')}  {peer_txt}", flush=True)
    print(summarise(rows, peers))
    return 0


if __name__ == "__main__":
    sys.exit(main())
