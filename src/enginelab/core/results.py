"""The one result of every run: named signals over time, a table with a row per cycle, the key
figures, what could not be given and why, warnings, an energy audit, how the run settled, and what
made it."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math

import jax
import numpy as np

from ..errors import DataError, ParameterError, Problem, unknown_choice
from ..io import atomic_write
from ..units import unit_of
from .settling import Settling

#: the discrete states a Simulation with stop events adds: which stop ended the run (0: none yet; k:
#: the k-th of ``stop_at`` and the system's failures), when, and the occurrences of ``stop_at`` left
#: before the run ends (1 unless an initial state says more)
STOP, STOP_TIME, STOPS_LEFT = "simulation.stop_count", "simulation.stop_time_s", "simulation.stops_left_count"
STOP_STATES = (STOP, STOP_TIME, STOPS_LEFT)
#: the start of the discrete state that counts an event's firings (one per event of the system)
FIRED = "simulation.events."


def fired_count(event: str) -> str:
    """The name of the discrete state (and signal) that counts the firings of ``event`` (dotted)."""
    return f"{FIRED}{event}_count"


@dataclasses.dataclass(frozen=True)
class Failure:
    """Why a run ended early: the event (dotted name), what it means and when it happened."""

    event: str
    reason: str
    time_s: float

    def __str__(self) -> str:
        return f"{self.reason} (event {self.event} at t = {self.time_s:.6g} s)"


@dataclasses.dataclass(frozen=True)
class Result:
    """One run of any model family (or a batch of runs).

    - ``time_s`` and ``signals``: each signal by dotted name, over the points' times (a crank-angle
      run has its angle as the signal ``crank_angle_rad``);
    - ``metadata``: how the Simulation computed it (integrator, step, the stop events);
    - ``cycles``: one row per cycle (a free piston's dead points; a CA50 loop's ignition, CA50 and
      IMEP), by column;
    - ``kpis``: the key figures (SI; None where a figure has no meaning), and ``absent``: a figure
      that cannot be given, with why;
    - ``warnings``: what went wrong in words (a missed trace, a cycle that did not repeat itself);
    - ``audit``: where the energy went, by term (J), ``unaccounted_j`` its residual;
    - ``settling``: how the run settled before its figures were taken, None if it was not asked to;
    - ``provenance``: what made it (preset, overrides, scenario, versions).

    A Result is a JAX pytree (the time, the signals, the cycles, the key figures and the audit are
    its leaves), so a traced run returns one of JAX arrays through ``jit``, ``grad`` and ``vmap``."""

    time_s: np.ndarray
    signals: dict[str, np.ndarray]
    metadata: dict
    cycles: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)
    kpis: dict[str, float | None] = dataclasses.field(default_factory=dict)
    absent: dict[str, str] = dataclasses.field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    audit: dict[str, float] = dataclasses.field(default_factory=dict)
    settling: Settling | None = None
    provenance: dict = dataclasses.field(default_factory=dict)

    def replace(self, **changes) -> Result:
        """This Result with the fields named changed (its figures added to a Simulation's run)."""
        return dataclasses.replace(self, **changes)

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.signals:
            raise KeyError(unknown_choice("signal", name, sorted(self.signals)).allowed)
        return self.signals[name]

    @property
    def names(self) -> list[str]:
        return list(self.signals)

    def _stop(self) -> tuple[str, str | None, float] | None:
        """The stop event that ended a single run (name, its failure's meaning or None, time), or None."""
        if STOP not in self.signals:
            return None
        if self._members() is not None:
            raise ValueError("a batch's members end each their own way: ask result.member(i)")
        code = int(np.asarray(self.signals[STOP])[-1])
        if not code:
            return None
        name, reason = self.metadata["stops"][code - 1]
        return name, reason, float(np.asarray(self.signals[STOP_TIME])[-1])

    @property
    def events(self) -> dict[str, int | np.ndarray]:
        """How often each event of the system fired in the run, by its dotted name (per member for
        a batch); :meth:`event_times` says when."""
        axis = len(self._dims()) - 1  # the points' axis
        last = {name[len(FIRED):-len("_count")]: np.take(np.asarray(v), -1, axis=axis)
                for name, v in self.signals.items() if name.startswith(FIRED)}
        return {name: int(v) if v.ndim == 0 else v.astype(int) for name, v in last.items()}

    def event_times(self, event: str) -> np.ndarray:
        """The times of a single run's recorded points at which ``event`` had fired once more than
        at the point before (each firing, to the resolution of the recorded points)."""
        if event not in self.events:
            raise ParameterError(unknown_choice("event", event, sorted(self.events)))
        if self._members() is not None:
            raise ValueError("a batch's members fire each their own way: ask result.member(i)")
        count = np.asarray(self.signals[fired_count(event)])
        return np.asarray(self.time_s)[1:][np.diff(count) > 0.0]

    @property
    def failure(self) -> Failure | None:
        """The failure that ended the run early (a failure event of a component), or None."""
        stop = self._stop()
        return Failure(*stop) if stop is not None and stop[1] is not None else None

    @property
    def stopped(self) -> bool:
        """Whether the run ended at the Simulation's ``stop_at`` event (not by a failure)."""
        stop = self._stop()
        return stop is not None and stop[1] is None

    def final(self) -> dict[str, float | np.ndarray]:
        """Every signal's last value: a number, or an array (one per batch member, or an array-valued
        signal's entries)."""
        axis = len(self._dims()) - 1  # the points' axis
        return {k: _number(np.take(np.asarray(v), -1, axis=axis)) for k, v in self.signals.items()}

    def mean_over_last(self, duration_s: float) -> dict[str, float | np.ndarray]:
        """Every signal averaged over the last ``duration_s`` (steady values of a rippling run), per
        batch member for a batch."""
        time_s = self._common_times()
        window = time_s >= time_s[-1] - duration_s
        axis = len(self._dims()) - 1
        return {k: _number(np.compress(window, np.asarray(v), axis=axis).mean(axis=axis))
                for k, v in self.signals.items()}

    def member(self, index: int) -> Result:
        """One member of a batch as a single run's Result."""
        members = self._members()
        if members is None or not -members <= index < members:
            raise IndexError(f"member {index} of a Result with {members or 'no'} batch members")
        time_s = np.asarray(self.time_s)
        return Result(time_s[index] if time_s.ndim == 2 else time_s,
                      {k: np.asarray(v)[index] for k, v in self.signals.items()},
                      {k: v for k, v in self.metadata.items() if k != "batch_size"}, provenance=self.provenance)

    def _members(self) -> int | None:
        """The number of batch members, None for a single run. A Result of ``run_batch`` says it in
        its metadata; one of ``jax.vmap`` over ``solve`` has a time axis per member."""
        if self.metadata.get("batch_size"):
            return self.metadata["batch_size"]
        return np.shape(self.time_s)[0] if np.ndim(self.time_s) == 2 else None

    def _member_axis(self) -> bool:
        return self._members() is not None

    def _member_times(self) -> np.ndarray:
        """The times of every member's points, [members, points]."""
        time_s = np.asarray(self.time_s)
        return time_s if time_s.ndim == 2 else np.broadcast_to(time_s, (self._members(), time_s.size))

    def _common_times(self) -> np.ndarray:
        """The points' times, shared by all members of a batch (not so for runs in crank angle)."""
        time_s = np.asarray(self.time_s)
        if time_s.ndim == 2:
            if not np.all(time_s == time_s[:1]):
                raise ValueError("the members' points fall at different times (a batch of runs in crank angle): "
                                 "use to_pandas or to_csv, which give each member's times")
            return time_s[0]
        return time_s

    def _dims(self) -> tuple[str, ...]:
        return ("member", "time_s") if self._member_axis() else ("time_s",)

    def columns(self) -> dict[str, np.ndarray]:
        """Every signal as columns over the points (a batch's members one after the other): an
        array-valued signal gives one column per entry, ``name[i]`` (``name[i,j]`` for two axes)."""
        leading, out = len(self._dims()), {}
        for name, value in self.signals.items():
            value = np.asarray(value)
            if value.ndim == leading:
                out[name] = value.reshape(-1)
                continue
            entries = value.reshape(-1, *value.shape[leading:])
            for index in np.ndindex(*value.shape[leading:]):
                out[f"{name}[{','.join(map(str, index))}]"] = entries[(slice(None), *index)]
        return out

    def to_pandas(self, table: str = "signals"):
        """A ``pandas.DataFrame`` of :meth:`columns` (SI, named with their suffix), indexed by
        ``time_s`` (a batch's by (``member``, ``time_s``)); with ``table="cycles"``, the per-cycle
        table, indexed by ``cycle`` (from 1)."""
        import pandas as pd

        if table not in ("signals", "cycles"):
            raise ParameterError(unknown_choice("table", table, ["signals", "cycles"]))
        if table == "cycles":
            rows = len(next(iter(self.cycles.values()), ()))
            return pd.DataFrame({k: np.asarray(v) for k, v in self.cycles.items()},
                                index=pd.RangeIndex(1, rows + 1, name="cycle"))
        if not self._member_axis():
            return pd.DataFrame(self.columns(), index=pd.Index(np.asarray(self.time_s), name="time_s"))
        return pd.DataFrame(self.columns(), index=pd.MultiIndex.from_arrays(list(self._index().values()),
                                                                            names=["member", "time_s"]))

    def _index(self) -> dict[str, np.ndarray]:
        """The columns that index a batch's rows: ``member`` and ``time_s``."""
        times = self._member_times()
        return {"member": np.repeat(np.arange(times.shape[0]), times.shape[1]), "time_s": times.reshape(-1)}

    def to_xarray(self):
        """An ``xarray.Dataset`` over ``time_s`` (and ``member`` for a batch; an array-valued signal has
        its own axes ``name.axis0``, …); every variable carries its unit in ``attrs["units"]``, the
        run's metadata in the dataset's attrs."""
        import xarray as xr

        dims = self._dims()
        variables = {k: xr.Variable((*dims, *(f"{k}.axis{i}" for i in range(np.ndim(v) - len(dims)))), np.asarray(v),
                                    {"units": unit_of(k)}) for k, v in self.signals.items()}
        return xr.Dataset(variables, coords={"time_s": ("time_s", self._common_times(), {"units": "s"})},
                          attrs={k: v for k, v in self.metadata.items() if isinstance(v, (str, int, float))})

    def to_parquet(self, path) -> None:
        """All signals as a Parquet table (the columns of :meth:`to_pandas`), written atomically."""
        buffer = io.BytesIO()
        self.to_pandas().reset_index().to_parquet(buffer, index=False)
        atomic_write(path, buffer.getvalue())

    def to_csv(self, path) -> None:
        """All signals, one column each (SI units, named with their suffix; a batch's members one after
        the other, with a ``member`` column), written atomically."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        columns = self.columns()
        index = self._index() if self._member_axis() else {"time_s": np.asarray(self.time_s)}
        writer.writerow([*index, *columns])
        writer.writerows(np.column_stack([*index.values(), *columns.values()]).tolist())
        atomic_write(path, buffer.getvalue())


    def plot(self, names, path, title: str = "") -> None:
        """The signals ``names`` over time, one panel each labelled with its unit, written to ``path``
        (PNG, atomically)."""
        from .plots import time_series

        names = [names] if isinstance(names, str) else list(names)
        if not names:
            raise ParameterError(Problem("names", names, "must name at least one signal"))
        unknown = [name for name in names if name not in self.signals]
        if unknown:
            raise ParameterError([unknown_choice("signal", name, sorted(self.signals)) for name in unknown])
        time_series(self, [(f"{name} [{unit_of(name)}]", name, 1.0) for name in names], path, title)

    def save(self, path) -> None:
        """The whole Result in one NumPy ``.npz`` file (arrays as they are, the rest as JSON: the
        parameter sets of its provenance as their dictionaries, a settling's change that was not
        measured as None), written atomically; :meth:`load` reads it back equal. A key figure or
        audit term that is not finite is refused: what a run cannot give belongs in ``absent``."""
        arrays = {"time_s": np.asarray(self.time_s), **{f"signals/{k}": np.asarray(v) for k, v in self.signals.items()},
                  **{f"cycles/{k}": np.asarray(v) for k, v in self.cycles.items()}}
        settling = None if self.settling is None else {
            **dataclasses.asdict(self.settling),
            "change": {k: float(v) if np.isfinite(v) else None for k, v in self.settling.change.items()}}
        rest = {"metadata": self.metadata, "kpis": _finite(self.kpis, "kpis"), "absent": self.absent,
                "warnings": list(self.warnings), "audit": _finite(self.audit, "audit"), "provenance": self.provenance,
                "settling": settling}
        try:
            text = json.dumps(rest, allow_nan=False, default=_plain_value)
        except ValueError as error:
            raise ValueError(f"a Result's metadata and provenance must be finite to be saved: {error}") from None
        buffer = io.BytesIO()
        np.savez(buffer, **arrays, rest=np.array(text))
        atomic_write(path, buffer.getvalue())

    @classmethod
    def load(cls, path) -> Result:
        """A Result from a file :meth:`save` wrote (a DataError for any other file)."""
        try:
            data = np.load(path, allow_pickle=False)
        except (ValueError, OSError) as error:
            raise DataError(f"{path}: not a Result that Result.save wrote ({error})") from None
        if not isinstance(data, np.lib.npyio.NpzFile) or "rest" not in data.files:
            raise DataError(f"{path}: not a Result that Result.save wrote (it has no 'rest' entry)")
        with data:
            rest = json.loads(str(data["rest"]))
            part = {prefix: {k.removeprefix(f"{prefix}/"): data[k] for k in data.files if k.startswith(f"{prefix}/")}
                    for prefix in ("signals", "cycles")}
            settling = rest.pop("settling")
            if settling is not None:
                settling["change"] = {k: math.inf if v is None else v for k, v in settling["change"].items()}
            return cls(data["time_s"], part["signals"], rest.pop("metadata"), part["cycles"],
                       warnings=tuple(rest.pop("warnings")),
                       settling=None if settling is None else Settling(**settling), **rest)


def _number(value: np.ndarray) -> float | np.ndarray:
    return float(value) if np.ndim(value) == 0 else value


def _finite(figures: dict, part: str) -> dict:
    """Figures as JSON holds them (None as null, an array as a list); one that is not finite is
    refused, naming it."""
    plain = {}
    for name, value in figures.items():
        values = None if value is None else np.asarray(value, dtype=float)
        if values is not None and not np.all(np.isfinite(values)):
            raise ValueError(f"the Result's {part}[{name!r}] = {value!r} is not finite: a figure a run cannot give "
                             "belongs in absent, with the reason")
        plain[name] = None if values is None else values.tolist()
    return plain


def _plain_value(value):
    """A value of a Result's provenance or metadata that JSON does not know, as one it does."""
    if hasattr(value, "to_dict"):  # a parameter set
        return value.to_dict()
    if dataclasses.is_dataclass(value):
        return dataclasses.asdict(value)
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    raise TypeError(f"a Result cannot save {type(value).__name__} {value!r}")


_LEAVES = ("time_s", "signals", "cycles", "kpis", "audit")
_AUX = ("metadata", "absent", "warnings", "settling", "provenance")
jax.tree_util.register_pytree_node(
    Result, lambda r: (tuple(getattr(r, k) for k in _LEAVES), tuple(_frozen(getattr(r, k)) for k in _AUX)),
    lambda aux, leaves: Result(**dict(zip(_LEAVES, leaves)), **{k: _thawed(k, v) for k, v in zip(_AUX, aux)}))


def _frozen(value):
    return tuple(value.items()) if isinstance(value, dict) else value


def _thawed(name: str, value):
    return dict(value) if name in ("metadata", "absent", "provenance") else value
