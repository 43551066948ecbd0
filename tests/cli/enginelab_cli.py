"""Running the ``enginelab`` command as a user does: in this process (its imports and compiled
programs then serve a test file's every command), or in a fresh one for what a process sets when it
starts (the compilation cache, what it imports)."""

import contextlib
import os
import shlex
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

from typer.testing import CliRunner

from enginelab.cli import app

# the subprocesses share the suite's persistent compilation cache
ENV = {**os.environ, "ENGINELAB_CACHE_DIR": str(Path(__file__).resolve().parents[2] / ".jax_cache")}


class Done(NamedTuple):
    returncode: int
    stdout: str
    stderr: str


def run(*args, cwd=None):
    """``enginelab args`` in this process, in folder ``cwd``: its exit code and what it printed."""
    with contextlib.chdir(cwd or os.getcwd()):
        result = CliRunner().invoke(app, list(args), catch_exceptions=False, prog_name="enginelab")
    return Done(result.exit_code, result.stdout, result.stderr)


def run_fresh(*args, cwd=None, env=None):
    """``enginelab args`` in a new process, with ``env`` added to its environment."""
    return subprocess.run([sys.executable, "-m", "enginelab", *args], capture_output=True, text=True, cwd=cwd,
                          env={**ENV, **(env or {})})


#: README commands that a test here runs as printed (adding only where its output goes) and checks
#: further; the README's own test leaves them to it, so that each runs once
README_COMMANDS_CHECKED_HERE = (
    'enginelab control speed --preset cng-4hf1 --at "speed=1500rpm,load=150Nm" --controller hinf',
    "enginelab map --speeds 1500rpm:4500rpm:3 --loads 0.4bar,0.7bar,1bar --ca50 8deg --vehicle midsize-6at",
    "enginelab free-piston run --set bounce_reference_pressure_pa=58psi",
)


def readme_args(command: str) -> list[str]:
    """The arguments of one of :data:`README_COMMANDS_CHECKED_HERE`, checked to be in the README as printed."""
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert command in README_COMMANDS_CHECKED_HERE and command in readme.splitlines(), command
    return shlex.split(command)[1:]
