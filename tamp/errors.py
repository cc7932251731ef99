"""User-facing errors: each names the bad input and what would be valid."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def one_line(text: str) -> str:
    """`text` with its unprintable characters (newlines, tabs, controls) written as escapes, so that a
    user's value inside a message cannot break it over lines: 'milk\\n' stays visible as such."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class TampError(Exception):
    """Base of every error caused by the user's input, printed without a traceback; its message is
    one line whatever values it quotes (`one_line`)."""

    def __init__(self, *args: object):
        if len(args) == 1 and isinstance(args[0], str):
            args = (one_line(args[0]),)
        super().__init__(*args)


class CatalogueError(TampError):
    """A domain file is malformed."""


class SceneError(TampError):
    """A scene file is malformed or physically inconsistent."""

    def __init__(self, file: str, entry: str, reason: str):
        self.file, self.entry, self.reason = file, entry, reason
        super().__init__(f"{file}: entry '{entry}': {reason}")


class GoalError(TampError):
    """A goal names an unknown word, object or relation, or an absent object."""


class NoPlanError(TampError):
    """No plan exists (or none was found within the budget); the reason says why."""


def suggest(word: str, valid: Iterable[str], n: int = 3) -> str:
    """Return ' (did you mean: a, b?)' for the closest valid names, or ''."""
    close = difflib.get_close_matches(word, list(valid), n=n, cutoff=0.5)
    return f" (did you mean: {', '.join(close)}?)" if close else ""
