"""The guided-planning speed-up benchmark: every planner on the same (goal, scene) problems in one run.

    .venv/bin/python bench/guided_speedup.py --domain home [--planners none,toolnet,relaxed,random,oracle]
        --out bench_out/home [--time-limit 60] [--scenes 1,2] [--goals light_off] [--seed 0]
        [--checkpoint learning/checkpoints/home.pt] [--data data/plans] [--no-warm-up] [--in-process]

The same as `tamp bench` (tamp/cli/bench.py; the benchmark itself is learning/guided_bench.py):
a resumable journal (one line per problem, every planner's result), summary.md / summary.json,
time.png and branching.png under --out. Each run plans in a fresh process with the same time limit;
each problem is planned once first, unrecorded, so that every planner meets the same warm disk caches.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def main(argv: list[str] | None = None) -> None:
    from tamp.cli.main import app

    app(["bench", *(sys.argv[1:] if argv is None else argv)], prog_name="guided_speedup.py")


if __name__ == "__main__":
    main()
