"""The rich console the commands print to."""

from __future__ import annotations

import sys

from rich.console import Console


def console() -> Console:
    """A console on the current stdout; wide enough for tables when output is not a terminal."""
    return Console(file=sys.stdout, width=None if sys.stdout.isatty() else 120, highlight=False)
