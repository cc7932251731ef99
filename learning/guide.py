"""The tool scorers that need learning or the collected data, for the guided planner (planners.guidance).

`planners` defines the scorer interface (`ToolScorer`: a query in, a likelihood per candidate tool and
"no tool" out) and never imports torch or `learning`; this module implements it:

- `ToolNetScorer`: a trained checkpoint's likelihoods (learning.predict), new objects of a scene file
  scored through their names like any other;
- `OracleScorer`: the tool table's labels (learning.dataset.labels): the fastest tools of the pair
  first, then the acceptable ones, then those any plan used; the ceiling for any predictor.

`make_scorer` builds a scorer from a guide name (the CLI and the benchmark use it); torch is imported
only for `toolnet`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planners.guidance import NO_TOOL, PloiScorer, RandomScorer, RelaxedScorer, ToolQuery, ToolScorer
from tamp.errors import TampError

GUIDES = ("none", "toolnet", "relaxed", "ploi", "random", "oracle")


class ToolNetScorer:
    """ToolNet's likelihoods from a checkpoint (a path or a loaded learning.checkpoint.Checkpoint).
    The model is loaded once and kept warm; `last` holds the latest Prediction (its embedding sources
    and unscored tools, for the output)."""

    name = "toolnet"

    def __init__(self, checkpoint: Any, domain: str | None = None):
        from learning import checkpoint as ckm
        from learning.predict import Predictor

        ck = checkpoint if isinstance(checkpoint, ckm.Checkpoint) else ckm.load(checkpoint, domain)
        if domain is not None and ck.domain != domain:
            raise ckm.CheckpointError(f"the checkpoint is a {ck.domain} model, not {domain}")
        self.checkpoint = ck
        self.path = None if isinstance(checkpoint, ckm.Checkpoint) else Path(checkpoint)
        self.predictor = Predictor(ck)
        self.last = None

    def describe(self) -> str:
        where = f" {self.path}" if self.path is not None else ""
        return f"toolnet ({self.checkpoint.variant}{where})"

    def warm(self) -> None:
        """Load the word model that embeds names and texts the checkpoint has not stored (a scene file's
        new objects, a new goal text), as the checkpoint itself is loaded: part of setting the guide up,
        which the benchmark does before its clock starts."""
        self.predictor.embedder.warm()

    def score(self, query: ToolQuery) -> dict[str, float]:
        if query.scene.domain != self.checkpoint.domain:
            raise TampError(f"the ToolNet checkpoint is a {self.checkpoint.domain} model; "
                            f"the scene is {query.scene.name}")
        self.last = self.predictor.predict_state(query.scene, query.state, query.goal)
        return dict(self.last.likelihoods)


@dataclass
class OracleScorer:
    """The tool table's answer for a collected (scene, goal): the fastest tool set's tools score
    `fastest`, the other acceptable ones (within 1.25x) `acceptable`, those any collected plan used
    `lenient`, the rest 0. "No tool" likewise, where a plan without tools is among them."""

    labels: Mapping[tuple[int, str], Any]
    source: str = ""
    fastest: float = 1.0
    acceptable: float = 0.4
    lenient: float = 0.1
    name: str = field(default="oracle", init=False)

    @staticmethod
    def from_data(folder: str | Path, domain: str) -> "OracleScorer":
        """The oracle of the data set under `folder` (data/plans or data/plans/<domain>, `tamp collect`)."""
        from learning.data import labels_by_pair, load_dataset

        ds = load_dataset(folder, domain)
        if not ds.cells:
            raise TampError(f"the {domain} data set at {ds.source} holds no tool-table cells: the oracle "
                            "guide needs a collected tool table (`tamp collect`)")
        return OracleScorer(labels_by_pair(ds), ds.source)

    def score(self, query: ToolQuery) -> dict[str, float]:
        key = (query.scene.number, query.goal.key)
        lab = self.labels.get(key)
        if lab is None:
            known = sorted({f"{s}/{g}" for s, g in self.labels})
            raise TampError(f"the oracle guide has no tool-table entry for {query.scene.name} goal "
                            f"'{query.goal.key or query.goal.text}' (in {self.source or 'its table'}: "
                            f"{', '.join(known[:8])}{' ...' if len(known) > 8 else ''}); it knows collected "
                            "pairs of canonical goals only")
        out = {}
        for t in (*query.candidates, NO_TOOL):
            out[t] = self.fastest if t in lab.fastest else self.acceptable if t in lab.acceptable else \
                self.lenient if t in lab.lenient else 0.0
        return out


def default_guide(domain: str) -> str:
    """The guide `tamp plan` uses unless told: `none` for now, in every domain. Guidance becomes the
    default once bench/guided_speedup.py has shown it pays on the 160 pairs (issue 18); until then a
    shipped checkpoint (learning/checkpoints/<domain>.pt) is used only with `--guide toolnet`, and the
    time limits of existing plans and tests keep their meaning."""
    return "none"


def make_scorer(guide: str, domain: str, *, seed: int = 0, checkpoint: str | Path | None = None,
                data: str | Path = "data/plans") -> ToolScorer | None:
    """The scorer of a guide name (None for `none`); every mistake is one TampError naming the input:
    an unknown guide, a missing or wrong checkpoint for `toolnet`, a data set without a tool table
    for `oracle`."""
    if guide not in GUIDES:
        from tamp.errors import suggest

        raise TampError(f"unknown --guide '{guide}'" + suggest(guide, list(GUIDES)) + f"; valid: {', '.join(GUIDES)}")
    if guide == "none":
        return None
    if guide == "random":
        return RandomScorer(seed)
    if guide == "relaxed":
        return RelaxedScorer()
    if guide == "ploi":
        return PloiScorer()
    if guide == "oracle":
        return OracleScorer.from_data(data, domain)
    from learning.checkpoint import default_path

    path = Path(checkpoint) if checkpoint is not None else default_path(domain)
    if not path.exists():
        raise TampError(f"--guide toolnet: checkpoint {path} not found (train one with `tamp train --domain "
                        f"{domain}`, give --checkpoint, or use --guide none)")
    return ToolNetScorer(path, domain)


__all__ = ["GUIDES", "ToolNetScorer", "OracleScorer", "default_guide", "make_scorer"]
