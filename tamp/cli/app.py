"""The `tamp` Typer app that every command module registers on.

User mistakes (TampError and its subclasses, bad options) end every command
the same way: one line `error: ...` on stderr and exit code 2, no traceback.
A new command module defines `@app.command()` functions here and is imported
once in tamp/cli/main.py; it keeps heavy imports (pydrake, torch) inside its
command functions so `tamp --help` and the symbolic commands stay fast.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

import typer
from typer.core import TyperGroup

from tamp.errors import TampError

USER_ERROR = 2


def fail(message: str, code: int = USER_ERROR) -> None:
    """Print `error: message` on stderr and exit with `code`."""
    first = " ".join(str(message).split())      # one line, whatever the message held
    typer.echo(f"error: {first}", err=True)
    sys.exit(code)


class TampGroup(TyperGroup):
    """A Typer group that turns user errors into one stderr line and exit code 2."""

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True, **extra: Any) -> Any:
        try:
            rv = super().main(args=args, prog_name=prog_name, complete_var=complete_var,
                              standalone_mode=False, **extra)
        except TampError as e:
            fail(str(e))
        except typer.TyperException as e:        # click usage errors: bad option value, missing option
            if type(e).__name__ == "NoArgsIsHelpError":
                typer.echo(e.format_message())
                sys.exit(0)
            fail(e.format_message())
        except typer.Abort:
            fail("aborted", 1)
        if not standalone_mode:
            return rv
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    name="tamp",
    cls=TampGroup,
    help="Task-and-motion planning for a mobile manipulator in home and factory scenes.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


@app.callback()
def _root() -> None:
    """Task-and-motion planning for a mobile manipulator in home and factory scenes."""
