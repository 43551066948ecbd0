"""The ``enginelab`` command line: one module per verb (``control``, ``cycle``, ``cylinder``, ``drive``,
``engine``, ``free-piston``, ``heat-release``, ``ignition-control``, ``linearize``, ``map``, ``presets``) on the
shared pieces of :mod:`enginelab.cli.common`.

Exit codes: 0 success, 2 bad input (the message names the field, value and allowed range),
1 a computation that failed, 130 interrupted (Ctrl-C). The help, the version and the preset list
do not import JAX (they answer in a fraction of a second); the commands that compute import it
when they run.
"""

from __future__ import annotations

import typer

from .. import __version__
from . import (  # noqa: F401  (each registers its commands on the app)
    control,
    cycle,
    cylinder,
    drive,
    engine,
    free_piston,
    heat_release,
    ignition,
    linearize,
    map,
    presets,
)
from .common import app, console, exit_on_interrupt


def _print_version(value: bool):
    if value:
        console.print(f"enginelab {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: bool = typer.Option(False, "--version", callback=_print_version, is_eager=True,
                                      help="Print the version and exit.")):
    """enginelab: engines, powertrains and vehicles from physics."""


def run() -> None:
    """The ``enginelab`` program: the app, with Ctrl-C ending it at once (exit code 130)."""
    exit_on_interrupt()
    app(prog_name="enginelab")


__all__ = ["app", "run"]
