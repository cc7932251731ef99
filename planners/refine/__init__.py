"""Motion refinement: every step of a symbolic plan becomes OMPL motions checked against Drake.

    plan.py      refine_plan and the Refiner (a step dispatched to its schema's skill; the
                 helpers below composed over one StepContext)
    skills/      one skill per action family and the registry from schema name to skill
    context.py   the StepContext: worlds, Drake context, seed stream, deadline, stats, memos
    motions.py   the shared motions (arm, drive, straight, hold, a free base pose)
    tip.py, placing.py, pull.py, manip.py, move.py, tools.py, ramp.py, level.py, printer.py
                 the helpers of the families (held things, places, pulls, manipulation, ...)
    common.py    constants, the refinement cache, statistics; worlds.py the collision worlds

The names below are loaded on first use, so that the skill registry (which the search's
blocking policy reads) imports without pydrake.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["Refiner", "RefinementCache", "StepFailure", "family", "initial_geo", "refine_plan", "symbolic_states"]

_FROM = {"Refiner": "planners.refine.plan", "refine_plan": "planners.refine.plan",
         "RefinementCache": "planners.refine.common", "StepFailure": "planners.blocked",
         "family": "planners.refine.skills", "initial_geo": "planners.refine.worlds",
         "symbolic_states": "planners.validate"}


def __getattr__(name: str) -> Any:
    mod = _FROM.get(name)
    if mod is None:
        raise AttributeError(f"module 'planners.refine' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value
