"""Entry point of the `tamp` console script: the app with every command module loaded.

To add commands, write tamp/cli/<name>.py with `@app.command()` functions
(importing `app` from tamp.cli.app) and add one import line below.
"""

from tamp.cli.app import app
from tamp.cli import info  # noqa: F401  (domains, scenes, goals)
from tamp.cli import show  # noqa: F401  (show, demo)
from tamp.cli import viz  # noqa: F401  (viz)
from tamp.cli import plan  # noqa: F401  (plan, replay; loads symbolic: pddl, plan --symbolic)
from tamp.cli import collect  # noqa: F401  (collect, data summary)
from tamp.cli import learn  # noqa: F401  (train, eval, predict; torch imported inside the commands)
from tamp.cli import bench  # noqa: F401  (bench: the guided-planning speed-up benchmark)

__all__ = ["app"]

if __name__ == "__main__":
    app()
