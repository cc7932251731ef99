"""ToolNet checkpoints: written atomically, read back with `weights_only`, refused in one line if wrong.

A checkpoint holds the variant and sizes, the weights, the embedding kind with the vectors of every
name and goal text it knows (so prediction needs no embedding model for them), the vocabulary order,
the domain's tool list, the training settings and results, the data digest and the code version.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tamp.errors import TampError

FORMAT = "toolnet-checkpoint"
CODE_VERSION = "toolnet-2"   # 2: catalogue properties among the node features
VECTOR_BUFFERS = ("name_vectors", "text_vectors")


class CheckpointError(TampError):
    """A missing, unreadable, corrupt or mismatched checkpoint."""


@dataclass
class Checkpoint:
    """Everything needed to rebuild a trained model and to say what it was trained on."""

    domain: str
    variant: str
    config: dict
    state_dict: dict
    embedding: dict                  # EmbeddingTable.to_state()
    vocab_names: list[str]
    vocab_texts: list[str]
    tools: list[str]
    data_digest: str
    train: dict = field(default_factory=dict)
    results: dict = field(default_factory=dict)
    code_version: str = CODE_VERSION

    def vectors(self):
        """The name and goal-text vectors in vocabulary order, from the stored embedding table."""
        import numpy as np
        import torch

        from learning.embeddings import EmbeddingTable

        table = EmbeddingTable.from_state(self.embedding)
        missing = [n for n in self.vocab_names if n not in table.names] + \
                  [t for t in self.vocab_texts if t not in table.texts]
        if missing:
            raise ValueError(f"the embedding table lacks '{missing[0]}'")
        empty = np.zeros((0, table.dim), np.float32)
        names = np.stack([table.names[n] for n in self.vocab_names]) if self.vocab_names else empty
        texts = np.stack([table.texts[t] for t in self.vocab_texts]) if self.vocab_texts else empty
        return torch.from_numpy(names), torch.from_numpy(texts)

    def model(self):
        """The ToolNet these weights belong to, in eval mode (the word vectors come from the table)."""
        from learning.models import ModelConfig, ToolNet

        cfg = ModelConfig(**self.config)
        m = ToolNet(cfg, *self.vectors())
        missing, unexpected = m.load_state_dict(self.state_dict, strict=False)
        if set(missing) - set(VECTOR_BUFFERS) or unexpected:
            raise ValueError(f"weights {', '.join(unexpected) or 'missing: ' + ', '.join(missing)} do not fit "
                             f"a {cfg.variant} model")
        m.eval()
        return m


def weights_of(model) -> dict:
    """A model's weights without its word-vector buffers (the checkpoint's embedding table has them)."""
    return {k: v.detach().clone() for k, v in model.state_dict().items() if k not in VECTOR_BUFFERS}


def save(ck: Checkpoint, path: str | Path) -> Path:
    """Write `ck` to `path` atomically (a temporary file in the same folder, then a rename)."""
    import torch

    import io

    from tamp.files import atomic_write

    buf = io.BytesIO()
    torch.save({"format": FORMAT, **ck.__dict__}, buf)
    return atomic_write(path, buf.getvalue())


def load(path: str | Path, domain: str | None = None) -> Checkpoint:
    """Read a checkpoint; every problem is a CheckpointError naming the file and what is wrong."""
    import torch

    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"checkpoint {path} not found (train one with `tamp train --domain {domain or 'home'}`)")
    try:
        raw = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # noqa: BLE001 - torch raises many types for a damaged file
        raise CheckpointError(f"checkpoint {path} is corrupt or not a ToolNet checkpoint "
                              f"({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})") from None
    if not isinstance(raw, dict) or raw.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not a ToolNet checkpoint (no '{FORMAT}' format tag)")
    if raw.get("code_version") != CODE_VERSION:
        raise CheckpointError(f"checkpoint {path} was written by code version {raw.get('code_version')!r}; "
                              f"this code reads {CODE_VERSION!r}: train it again")
    fields = set(Checkpoint.__dataclass_fields__)
    missing = sorted(fields - set(raw))
    if missing:
        raise CheckpointError(f"checkpoint {path} lacks {', '.join(missing)}")
    ck = Checkpoint(**{k: raw[k] for k in fields})
    if not isinstance(ck.config, dict) or not isinstance(ck.state_dict, dict):
        raise CheckpointError(f"checkpoint {path} is corrupt: its config or weights are not mappings")
    from learning.models import VARIANTS, variant

    if ck.variant not in VARIANTS or ck.config.get("variant") != ck.variant:
        raise CheckpointError(f"checkpoint {path} names variant {ck.variant!r} (config: "
                              f"{ck.config.get('variant')!r}); valid: {', '.join(VARIANTS)}")
    kind = ck.embedding.get("kind") if isinstance(ck.embedding, dict) else None
    if kind != variant(ck.variant).embedding:
        raise CheckpointError(f"checkpoint {path}: a {ck.variant} model reads {variant(ck.variant).embedding} "
                              f"vectors, but its embedding table is {kind!r}")
    if domain is not None and ck.domain != domain:
        raise CheckpointError(f"checkpoint {path} is a {ck.domain} model, not {domain}")
    try:
        ck.model()
    except Exception as e:  # noqa: BLE001 - weights that do not fit the recorded sizes
        raise CheckpointError(f"checkpoint {path} does not match its recorded model "
                              f"({type(e).__name__}: {str(e).splitlines()[0]})") from None
    return ck


def default_path(domain: str) -> Path:
    """The shipped checkpoint of a domain: learning/checkpoints/<domain>.pt in the package."""
    return Path(__file__).resolve().parent / "checkpoints" / f"{domain}.pt"


__all__ = ["FORMAT", "CODE_VERSION", "CheckpointError", "Checkpoint", "save", "load", "default_path", "weights_of"]
