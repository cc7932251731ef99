"""One place that imports torch and PyG for the learning modules: thread count and a PyG/torch shim.

torch 2.16 removed `torch.jit.script`, which torch-geometric 2.8.1 still calls at import time on two
small output classes (SelectOutput, ConnectOutput) to make them TorchScript-compatible. Nothing here
uses TorchScript, so where `torch.jit.script` is missing it is replaced by the identity before PyG is
imported; where it exists (older torch) nothing changes.
"""

from __future__ import annotations

import os

import torch

if not hasattr(torch.jit, "script"):  # torch >= 2.16: TorchScript removed, PyG 2.8.1 still calls it
    torch.jit.script = lambda obj, *args, **kwargs: obj  # type: ignore[attr-defined]

import torch_geometric  # noqa: E402,F401  (after the shim)

DEFAULT_THREADS = 1


def set_threads(n: int | None = None) -> int:
    """Set torch's intra-op threads (`TOOLNET_THREADS`, else 1): the machine's cores are shared."""
    n = int(n or os.environ.get("TOOLNET_THREADS", DEFAULT_THREADS))
    torch.set_num_threads(max(1, n))
    return torch.get_num_threads()


def deterministic(seed: int) -> None:
    """Seed torch and ask for deterministic kernels, so one seed gives one checkpoint."""
    torch.manual_seed(seed)
    torch.use_deterministic_algorithms(True)
