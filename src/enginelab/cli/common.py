"""What every verb of the command line shares: the app, the consoles, the output formats and
options, tables, the mapping of errors to exit codes, and the run folder a verb writes into."""

from __future__ import annotations

import atexit
import contextlib
import csv
import io
import json
import os
import signal
import socket
import sys
import threading
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from .. import __version__
from ..errors import DataError, EngineLabError, ParameterError, Problem, SimulationError
from ..io import discard_unfinished, run_folder

app = typer.Typer(help="enginelab: engines, powertrains and vehicles from physics.", no_args_is_help=True,
                  add_completion=False, pretty_exceptions_enable=False)

console = Console()
error_console = Console(stderr=True, soft_wrap=True)

#: the exit code of a run stopped by Ctrl-C (128 + SIGINT, as a shell reports it)
INTERRUPTED_EXIT = 130


class OutputFormat(str, Enum):
    table = "table"
    json = "json"
    csv = "csv"


class DataFormat(str, Enum):
    csv = "csv"
    parquet = "parquet"


ConfigOption = Annotated[Optional[Path], typer.Option("--config", help="TOML or YAML file of parameters.")]
SetOption = Annotated[Optional[list[str]], typer.Option("--set", help="Override a parameter: key=value, e.g. "
                                                             "manifold.volume_m3='2.5 L' (engine) or "
                                                             "compression_ratio=11 (cycle). Repeatable.")]
OutOption = Annotated[Optional[Path], typer.Option("--out", help="Folder of the results: each run writes a folder "
                                                        "of its own in it.")]
OverwriteOption = Annotated[bool, typer.Option("--overwrite", help="Replace the results of an earlier run of the "
                                                                   "same name in --out.")]
FormatOption = Annotated[OutputFormat, typer.Option("--format", help="Output on the terminal.")]
PlotOption = Annotated[bool, typer.Option("--plot/--no-plot", help="Write the plots (PNG) into the run's folder.")]


_INTERRUPT_SOCKETS: list = []


def exit_on_interrupt() -> None:
    """Make Ctrl-C end the process at once with exit code 130, whatever it is doing. Python would
    see the signal only once XLA's compilation returns, or lose it in a callback of JAX's, so
    Python's C-level handler is left to write the signal to a socket, and a thread waiting on the
    socket removes the unfinished run folders and exits."""
    if _INTERRUPT_SOCKETS or threading.current_thread() is not threading.main_thread():
        return
    reader, writer = _INTERRUPT_SOCKETS[:] = socket.socketpair()  # open as long as the process runs
    atexit.register(lambda: (writer.close(), reader.close()))
    writer.setblocking(False)
    signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
    signal.signal(signal.SIGINT, lambda number, frame: None)  # the thread acts, nothing is raised

    def wait():
        while (received := reader.recv(1)) != bytes([signal.SIGINT]):
            if not received:  # the socket closed: the process is ending anyway
                return
        discard_unfinished()
        os.write(2, b"interrupted\n")
        os._exit(INTERRUPTED_EXIT)
    threading.Thread(target=wait, name="enginelab-interrupt", daemon=True).start()


def run_guarded(action):
    """Run ``action``; map enginelab errors to exit codes 2 (bad input) and 1 (failed computation)."""
    try:
        return action()
    except (ParameterError, DataError) as exc:
        error_console.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False)
        raise typer.Exit(2) from None
    except (SimulationError, EngineLabError) as exc:
        error_console.print(f"[bold red]computation failed:[/] {escape(str(exc))}", highlight=False)
        raise typer.Exit(1) from None


@contextlib.contextmanager
def results_folder(out: Optional[Path], name: str, overwrite: bool):
    """The folder ``out/name`` a run writes into as one unit (:func:`enginelab.io.run_folder`),
    checked before the run; None (nothing is written) without ``--out``."""
    if out is None:
        yield None
        return
    with run_folder(out, name, overwrite) as folder:
        yield folder


@contextlib.contextmanager
def progress_bar(description: str, shown: bool = True):
    """A progress bar on the error stream (not in the way of --format json): yields the function a
    run reports its share done to (and, optionally, a new description), or None when not ``shown``
    or not on a terminal. The bar appears with the first report, not before (nor for a refusal)."""
    if not (shown and error_console.is_terminal):
        yield None
        return
    from rich.progress import BarColumn, Progress, TaskProgressColumn, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn("{task.description}"), BarColumn(), TaskProgressColumn(), TimeElapsedColumn(),
                   console=error_console, transient=True)
    task = bar.add_task(description, total=1.0)

    def report(share, new_description: Optional[str] = None):
        bar.start()
        bar.update(task, completed=float(np.max(share)),
                   **({"description": new_description} if new_description else {}))
    try:
        yield report
    finally:
        bar.stop()


def fmt(value, scale: float = 0.0) -> str:
    """Six significant digits; round-off below 1e-10 of the column's largest value prints as 0."""
    if isinstance(value, (float, np.floating)):
        return "0" if abs(value) <= 1e-10 * scale else f"{value:.6g}"
    return str(value)


def rich_table(title: str, header: list[str], rows: list[list]) -> Table:
    table = Table(title=escape(title), title_justify="left")
    for i, column in enumerate(header):
        numeric = bool(rows) and isinstance(rows[0][i], (int, float, np.number))
        table.add_column(escape(column), justify="right" if numeric else "left")
    scales = [max((abs(r[i]) for r in rows if isinstance(r[i], (float, np.floating))), default=0.0)
              for i in range(len(header))]
    for row in rows:
        table.add_row(*(escape(fmt(v, scale)) for v, scale in zip(row, scales)))
    return table


def csv_text(header: list[str], rows: list[list]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([[fmt(v) for v in row] for row in rows])
    return buffer.getvalue()


def json_text(record) -> str:
    """Strict JSON (no NaN or Infinity: a figure that cannot be given is left out before)."""
    return json.dumps(record, indent=2, default=str, allow_nan=False)


def print_json(record) -> None:
    sys.stdout.write(json_text(record) + "\n")


def versions() -> dict[str, str]:
    import jax

    return {"enginelab": __version__, "jax": jax.__version__}


def save_result(run, path: Path, provenance: dict) -> Path:
    """The whole Result of a command's run, with what made it (the command's inputs and the
    versions) in its provenance, to ``path`` (``Result.load`` reads it back)."""
    run.replace(provenance={**run.provenance, **provenance, "versions": versions()}).save(path)
    return path


def engine_preset(name: str, config: Path | None, sets: list[str] | None):
    """(the engine preset ``name``, its parameters with the config file's and the ``--set``
    overrides on top)."""
    from .. import presets
    from ..params import load_mapping, parse_overrides

    chosen = presets.load(name)
    overrides = {**(load_mapping(config) if config else {}), **parse_overrides(sets or [])}
    return chosen, chosen.system.params_from_dict(overrides, base=chosen.params)


def quantity_option(text: str, si_unit: str, option: str, example: str) -> float:
    """The SI value of an option's quantity, which must carry its unit (``2000rpm``, ``0.6bar``,
    ``-25deg``): a bare number is refused rather than read as SI, where ``2000`` would be rad/s."""
    from ..units import parse_quantity

    try:
        float(text)
    except ValueError:
        pass
    else:
        raise ParameterError(Problem(option, text, f"needs its unit, e.g. '{example}'"))
    try:
        return parse_quantity(text, si_unit)
    except ValueError as error:
        raise ParameterError(Problem(option, text, f"{error} (e.g. '{example}')")) from None


def print_csv(header: list[str], rows: list[list]) -> None:
    """CSV on standard output as it is, never wrapped to the terminal's width."""
    sys.stdout.write(csv_text(header, rows))
