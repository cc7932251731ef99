"""The geometric oracle as the search asks it: every answer timed, none after a deadline."""

from __future__ import annotations

import math
import time

from tamp.geometry_oracle import ORACLE_QUESTIONS, GeometricOracle


class OutOfTime(Exception):
    """Raised by a TimedOracle asked a question after its deadline (grounding cannot stop otherwise)."""


class TimedOracle:
    """Wraps a GeometricOracle, adding up the seconds its answers take (the IK time in search);
    past `deadline` (perf_counter seconds) every question raises OutOfTime. It answers exactly
    the protocol's questions (tamp.geometry_oracle.ORACLE_QUESTIONS), each by the inner oracle."""

    def __init__(self, inner, deadline: float = math.inf):
        self.inner = inner
        self.deadline = deadline
        self.seconds = 0.0
        self.calls = 0

    def _timed(self, fn, *args, **kwargs):
        t0 = time.perf_counter()
        if t0 > self.deadline:
            raise OutOfTime()
        try:
            return fn(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t0
            self.calls += 1


def _timed_question(name: str):
    def ask(self, *args, **kwargs):
        return self._timed(getattr(self.inner, name), *args, **kwargs)
    ask.__name__ = ask.__qualname__ = name
    ask.__doc__ = getattr(GeometricOracle, name).__doc__
    return ask


for _q in ORACLE_QUESTIONS:
    setattr(TimedOracle, _q, _timed_question(_q))
