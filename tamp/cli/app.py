"""The `tamp` Typer app that every command module registers on.

Exit codes, the same for every command (README, "Exit codes"):

    0  done: planned (a validated plan), shown, written
    1  no plan: the planner found none, or the plan file does not validate; the reason on stderr
    2  bad input: a TampError (scene file, plan file, goal, option...) or a usage error, as one line
       `error: ...` on stderr naming the input and what is valid

No input gives anything else and nothing prints a traceback: an unexpected exception is a bug,
reported as one `error: internal error: ...` line with exit code 3 (INTERNAL; TAMP_DEBUG=1 re-raises
it); the fuzz tests (tests/test_fuzz_inputs.py) check that no mutated input reaches it.
A new command module defines `@app.command()` functions here and is imported
once in tamp/cli/main.py; it keeps heavy imports (pydrake, torch) inside its
command functions so `tamp --help` and the symbolic commands stay fast.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from typing import Any

import typer
from typer.core import TyperGroup

from tamp.errors import TampError

NO_PLAN = 1
USER_ERROR = 2
INTERNAL = 3          # a bug, never an input's fault (see the module docstring)


def fail(message: str, code: int = USER_ERROR) -> None:
    """Print `error: message` on stderr and exit with `code`."""
    first = " ".join(str(message).split())      # one line, whatever the message held
    typer.echo(f"error: {first}", err=True)
    sys.exit(code)


class TampGroup(TyperGroup):
    """A Typer group that turns user errors into one stderr line and exit code 2, and any other
    exception of a command into one `internal error` line (exit 3) instead of a traceback."""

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
        except (SystemExit, KeyboardInterrupt):
            raise
        except Exception as e:  # noqa: BLE001 - the CLI never prints a traceback
            _internal(e)
        if not standalone_mode:
            return rv
        sys.exit(rv if isinstance(rv, int) else 0)


def _internal(e: Exception) -> None:
    """End on an unexpected exception: one line naming it (TAMP_DEBUG=1: re-raise for the traceback)."""
    if os.environ.get("TAMP_DEBUG"):
        raise e
    fail(f"internal error: {type(e).__name__}: {e} (a bug; set TAMP_DEBUG=1 for the traceback)", INTERNAL)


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
