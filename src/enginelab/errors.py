"""Exceptions of enginelab. Each message names the field, the value and what is allowed."""

from __future__ import annotations

import difflib
from dataclasses import dataclass


class EngineLabError(Exception):
    """Base class of every enginelab error."""


@dataclass(frozen=True)
class Problem:
    """One invalid entry: the dotted key path, the value given and what is allowed."""

    path: str
    value: object
    allowed: str

    def __str__(self) -> str:
        return f"{self.path} = {self.value!r}: {self.allowed}"


class ParameterError(EngineLabError, ValueError):
    """Invalid parameters; carries every problem found, not just the first."""

    def __init__(self, problems: list[Problem] | Problem):
        self.problems = [problems] if isinstance(problems, Problem) else list(problems)
        lines = [str(p) for p in self.problems]
        head = "invalid parameter" if len(lines) == 1 else f"{len(lines)} invalid parameters"
        super().__init__(head + ":\n  " + "\n  ".join(lines))


def _did_you_mean(word: str, known: list[str]) -> str:
    close = difflib.get_close_matches(word, known, n=3, cutoff=0.5)
    return f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""


def unknown_key(path: str, value: object, known: list[str]) -> Problem:
    """A Problem for a key that does not exist, with a did-you-mean suggestion."""
    hint = _did_you_mean(path.rsplit(".", 1)[-1], known)
    return Problem(path, value, f"unknown key; {hint}known keys: {', '.join(known)}")


def unknown_choice(path: str, value: str, choices: list[str]) -> Problem:
    """A Problem for a value outside a list of names (a cycle, a fuel), with a did-you-mean."""
    return Problem(path, value, f"unknown {path}; {_did_you_mean(str(value), choices)}one of: {', '.join(choices)}")


class DataError(EngineLabError, ValueError):
    """A data file (parameter set, table, drive cycle) is missing, malformed or out of range."""


class SimulationError(EngineLabError, RuntimeError):
    """A computation failed: names the state (or quantity) and where it went wrong."""

    def __init__(self, quantity: str, where: str, detail: str, point: float | None = None):
        #: ``point``: where, as a number (the time in s, or a run's crank angle from its start in rad)
        self.quantity, self.where, self.detail, self.point = quantity, where, detail, point
        super().__init__(f"{quantity} {detail} at {where}")


class WiringError(EngineLabError, ValueError):
    """A System is wired wrongly: an unknown or unconnected signal, a unit mismatch, an algebraic loop."""
