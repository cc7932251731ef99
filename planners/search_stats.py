"""Statistics of one search, and the effective branching factor b*."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field


def effective_branching_factor(n: int, depth: int, tol: float = 1e-6) -> float:
    """b* solving N = b + b^2 + ... + b^d (N: nodes generated, d: solution depth)."""
    if depth <= 0 or n <= 0:
        return 0.0
    if depth == 1:
        return float(n)

    def total(b: float) -> float:
        if abs(b - 1.0) < 1e-12:
            return float(depth)
        return b * (b ** depth - 1.0) / (b - 1.0)

    if n <= depth:   # fewer nodes than the depth: b* < 1
        lo, hi = 0.0, 1.0
    else:
        lo, hi = 1.0, max(2.0, float(n))
    for _ in range(200):
        mid = (lo + hi) / 2
        if total(mid) < n:
            lo = mid
        else:
            hi = mid
        if hi - lo < tol:
            break
    return round((lo + hi) / 2, 4)


@dataclass
class SearchStats:
    """What a search did; `reason` says why it stopped ('solved', budget or 'exhausted')."""

    method: str = ""
    expanded: int = 0
    generated: int = 0
    evaluated: int = 0
    depth: int = 0
    cost: float = 0.0
    time_s: float = 0.0
    ground_time_s: float = 0.0
    operators: int = 0
    geo_failed: int = 0          # operators dropped because their geometric facts failed (lazy geometry)
    reason: str = ""
    stages: list[str] = field(default_factory=list)   # the goal agenda's stages, in order

    @property
    def successors_per_expansion(self) -> float:
        return round(self.generated / self.expanded, 3) if self.expanded else 0.0

    @property
    def branching_factor(self) -> float:
        return effective_branching_factor(self.generated, self.depth) if self.reason == "solved" else 0.0

    def to_dict(self) -> dict:
        d = asdict(self)
        d["successors_per_expansion"] = self.successors_per_expansion
        d["branching_factor"] = self.branching_factor
        return d
