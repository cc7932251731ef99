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
import statistics
import sys
import time
from pathlib import Path

from planners.classical_peers import PEERS, solve_with_peer
from planners.task_search import search
from tamp.actions import model_for
from tamp.goals import canonical_goals, ground_goal
from tamp.pddl import validate_plan
from tamp.scenes import initial_state, list_scenes, load_scene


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
    for peer in peers:
        if peer not in PEERS:
            raise SystemExit(f"unknown peer '{peer}'; valid: {', '.join(PEERS)}")
        row[peer] = solve_with_peer(model, st, goal, peer, timeout if peer == "lmcut" else timeout * 2)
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
