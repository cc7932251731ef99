"""Classical planners as peers of our symbolic search: Fast Downward (lama-first, A* with LM-cut) and
pyperplan (GBFS + h_FF) solve the grounded STRIPS export of the same problem, and their plans are
replayed in our action model. Used by bench/symbolic_peers.py and by `tamp bench`'s lama-first and
pyperplan columns. They solve the symbolic part only: nothing here refines a plan in Drake.

Both peers come from the optional `peers` extra (up-fast-downward, pyperplan); a missing one gives
the status "missing", never an exception.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

PEERS = ("lama", "lmcut", "pyperplan")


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
    gen = re.findall(r"Generated (\d+) state", r.stdout)
    if not plan.exists():
        return {"status": "no plan" if "unsolvable" in r.stdout.lower() else f"failed (exit {r.returncode})",
                "time_s": el}
    names = [ln.strip().strip("()").split()[0] for ln in plan.read_text().splitlines()
             if ln.strip() and not ln.startswith(";")]
    return {"status": "solved", "time_s": el, "expanded": int(exp[-1]) if exp else None,
            "generated": int(gen[-1]) if gen else None, "plan": names}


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


def solve_with_peer(model, state, goal, peer: str, timeout: float) -> dict[str, Any]:
    """`peer` (one of PEERS) on the grounded export of (model, goal) restricted to the operators relevant
    to the goal, its plan replayed in `model` from `state`. Adds `export_s` (grounding the export),
    `cost`, `length` and `replayed` (True, or why our model rejects the plan) when it solved."""
    from planners.heuristics import compile_goal
    from planners.task_search import relaxed_task, relevant_operators
    from tamp.pddl import grounded_strips

    if peer not in PEERS:
        raise ValueError(f"unknown peer '{peer}'; valid: {', '.join(PEERS)}")
    t0 = time.perf_counter()
    task = relaxed_task(model).with_goal(compile_goal(goal, model.reachable, model.cat))
    ops = [task.ops[k] for k in relevant_operators(task)]
    gx = grounded_strips(model, goal, ops, costs=peer != "pyperplan")
    export_s = round(time.perf_counter() - t0, 4)
    with tempfile.TemporaryDirectory(prefix="tamp-peers-") as tmp:
        w = Path(tmp)
        if peer == "lama":
            r = run_fd(gx.domain, gx.problem, w, "lama-first", None, timeout)
        elif peer == "lmcut":
            r = run_fd(gx.domain, gx.problem, w, None, "astar(lmcut())", timeout)
        else:
            r = run_pyperplan(gx.domain, gx.problem, w, timeout)
    r["export_s"] = export_s
    if r.get("status") == "solved":
        steps = [gx.actions[n] for n in r.pop("plan") if gx.actions.get(n) is not None]
        final = state
        try:
            for op in steps:
                final = model.apply(final, op)
            r["replayed"] = goal.satisfied(final)
        except Exception as e:  # noqa: BLE001  (a peer plan our model rejects)
            r["replayed"] = f"rejected: {e}"
        r["cost"] = round(sum(o.cost for o in steps), 6)
        r["length"] = len(steps)
    return r


__all__ = ["PEERS", "run_fd", "run_pyperplan", "solve_with_peer"]
