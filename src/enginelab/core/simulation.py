"""Simulation: compile a System once, run it for many parameter sets and inputs.

The whole run is one ``jax.jit``-compiled ``lax.scan`` of fixed steps of an explicit Runge-Kutta
method: classical fourth order by default, Heun's second order or Euler's first (Simulink's ode4,
ode2, ode1) for models whose time constants are long against the step. External inputs are given
at the step times and interpolated linearly within a step (a step input therefore ramps over one
step). After a step the components' ``update`` runs (discrete states: sampling, events, mode
switches) — after every step, or every ``sample_period_s`` of the component (multi-rate control).
Parameters, initial states and inputs are arguments of the compiled function, so new values re-use
the compilation.

:meth:`Simulation.solve` is the pure function of a run: it works inside ``jax.jit``, ``grad``,
``jacfwd``, ``jvp`` and ``vmap`` and returns a :class:`Result` of JAX arrays; a run whose states stop
being finite fails there with ``equinox.error_if``, naming the state. :meth:`Simulation.run` is the
same run for concrete values, returning numpy arrays, and its
:class:`~enginelab.errors.SimulationError` names the first non-finite state and the time.
"""

from __future__ import annotations

import functools
import math
import numbers
from collections.abc import Callable, Iterable, Mapping

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import ParameterError, Problem, SimulationError, unknown_choice
from ..params import bounds_text, violates
from . import loops, recording
from .integrators import ADAPTIVE, METHODS
from .layout import Layout
from .results import STOP, STOP_STATES, STOP_TIME, STOPS_LEFT, Result, fired_count
from .stepping import Stepping
from .system import System, SystemParams

#: steps run in one block when a system has events: a block where an event was crossed is run again
#: from its first crossed chunk, with steps that locate it (midsize-6at through WLTC 3b: 32 steps
#: about 1.15 times faster than 256)
CHUNK_STEPS = 32
#: steps of one compiled call of ``run`` (whole blocks and recorded points): a longer run is made of
#: such segments, each from where the last ended, so that runs of any length share one compilation
#: (a call costs about 0.5 ms with the parameters as arguments: 10 000 steps of idle-4 in 3 segments
#: took 6.1 ms against 4.5 in one)
SEGMENT_STEPS = 16384
#: steps of a segment of ``run`` for a system that may end early (stop events): it goes no further
#: than the segment it ended in
STOP_SEGMENT_STEPS = 1024
#: what a traced run's error says of a state that stopped being finite (see :func:`diverged`)
DIVERGED = "diverged (not finite)"


def diverged(error: Exception) -> bool:
    """Whether an error a traced run (``solve``, under ``jit``) raised is its divergence: a state
    that stopped being finite, which a solver calling the run may take as a guess that fails. JAX
    raises it as a ValueError, or, from a program loaded from the compilation cache, as a runtime
    error wrapping the same message."""
    return isinstance(error, (ValueError, RuntimeError)) and DIVERGED in str(error)


#: the most steps one run may take, and the most memory its recorded signals may fill: a run
#: beyond either is refused before it allocates anything
MAX_STEPS = 100_000_000
MAX_RECORDED_BYTES = 4 * 2**30


def _positive(path: str, value) -> list[Problem]:
    """A Problem unless ``value`` is a finite real number > 0."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (math.isfinite(value) and value > 0):
        return [Problem(path, value, "must be a finite number > 0")]
    return []


def _whole_multiple(path: str, value: float, step_s: float, of: str) -> tuple[int, list[Problem]]:
    """``value`` as a whole number of steps, or a Problem saying it is not one."""
    if problems := _positive(path, value):
        return 1, problems
    count = round(value / step_s)
    if count < 1 or not math.isclose(count * step_s, value, rel_tol=1e-9):
        return 1, [Problem(path, value, f"must be a whole multiple of {of} ({step_s:g})")]
    return count, []


class Simulation:
    """A System integrated with fixed steps of ``step_s`` (``method`` of :data:`METHODS`) for ``duration_s``.

    ``run(params, inputs)`` takes inputs as scalars (constant) or arrays of one value per step
    (``simulation.time_s`` gives the step times), and returns a :class:`Result` with every state
    and output at every ``output_step_s`` (default: every step) and at the end; ``record`` narrows
    the outputs to those named (the others are then not evaluated at all). ``output_step_s =
    duration_s`` keeps only the start and the end (a final-value run).

    By default the parameters are arguments of the compiled run, so any parameter set reuses one
    compilation (sweeps, calibration, gradients); what depends on the parameters alone is computed
    once per run, before the time loop (:mod:`enginelab.core.preparation`). ``fixed_params`` instead
    compiles one parameter set in as constants, for XLA to fold: a step is then somewhat faster
    still (1.1-1.5× on the presets, see BENCHMARKS.md), at the price of a compilation per set.
    ``prepare=False`` leaves the parameters' own arithmetic in the loop for XLA: a model whose step
    is one large expression runs faster so (the crank-angle cylinder: 1.4× faster, and it compiles
    in half the time), a model of many small components slower.

    ``stop_at`` names an event that ends the run (at its first occurrence, or at the n-th with the
    initial state ``simulation.stops_left_count`` = n: a number of cycles); a component's
    ``failures`` end it too. An ended run holds its states to the end of the recorded points
    (``run`` stops after the segment it ended in), and its Result says how it ended
    (``result.stopped``, ``result.failure``). ``forward_mode``: the adaptive solves of ``solve`` are
    differentiable by ``jax.jvp`` and ``jacfwd`` (diffrax's ``ForwardMode``) instead of by ``grad``.
    ``checked=False``: ``solve`` does not fail where a state stops being finite (its states turn NaN,
    for a caller that checks them itself); without that check's host callback, XLA's persistent
    cache keeps its compiled program, so another process does not compile it again.

    A component built with ``sample_period_s`` (a whole multiple of ``step_s``) has its ``update``
    applied only at the ends of its sample periods, t = k·T; with T = ``step_s`` that is every step.

    ``run`` goes in compiled segments of :data:`SEGMENT_STEPS` steps, each from where the last one
    ended: every run longer than one segment (of a system, step and output step) has the same
    compiled program, whatever its duration.
    """

    def __init__(self, system: System, step_s: float, duration_s: float, fixed_params: SystemParams | None = None,
                 method: str = "rk4", record: Iterable[str] | None = None, output_step_s: float | None = None,
                 rtol: float = 1e-6, atol: float = 1e-9, max_events: int = 2, prepare: bool = True,
                 stop_at: str | None = None, forward_mode: bool = False, checked: bool = True, *,
                 _crank_speed: str | None = None):
        step, duration = ("step_rad", "duration_rad") if _crank_speed else ("step_s", "duration_s")
        if problems := _positive(step, step_s):
            raise ParameterError(problems)
        if problems := _positive(duration, duration_s):
            raise ParameterError(problems)
        if duration_s / step_s > MAX_STEPS:
            raise ParameterError(Problem(duration, duration_s, f"would take {duration_s / step_s:.3g} steps of "
                                         f"{step_s:g}; a run takes at most {MAX_STEPS:.3g} (a longer step, or "
                                         "several shorter runs)"))
        _, problems = _whole_multiple(duration, duration_s, step_s, step)
        if problems:
            raise ParameterError(problems)
        if not isinstance(method, str) or method not in (*METHODS, *ADAPTIVE):
            raise ParameterError(unknown_choice("method", method, [*METHODS, *ADAPTIVE]))
        problems = [problem for name, value in (("rtol", rtol), ("atol", atol)) for problem in _positive(name, value)]
        if not (isinstance(max_events, int) and max_events >= 1):
            problems.append(Problem("max_events", max_events, "must be a whole number ≥ 1"))
        if isinstance(record, str):
            problems.append(Problem("record", record, "must be a list of output names, e.g. [" + repr(record) + "]"))
        if stop_at is not None and stop_at not in system.events:
            problems.append(unknown_choice("stop_at", stop_at, list(system.events)))
        if problems:
            raise ParameterError(problems)
        self.system, self.step_s, self.method = system, float(step_s), method
        self._tolerances = {"rtol": rtol, "atol": atol, "max_events": int(max_events)}
        self.steps = int(round(duration_s / step_s))
        self.time_s = np.arange(self.steps) * self.step_s
        self.fixed_params, self._prepare, self._checked_solve = fixed_params, bool(prepare), bool(checked)
        self._decimation, problems = (1, []) if output_step_s is None else _whole_multiple(
            "output_step_s", output_step_s, self.step_s, "step_s")
        if not problems and self.steps % self._decimation:
            problems = [Problem("output_step_s", output_step_s, f"must divide duration_s = {duration_s:g} s")]
        self._periods = {}
        for name, component in system.components.items():
            if component.sample_period_s is not None:
                self._periods[name], more = _whole_multiple(f"{name}.sample_period_s", component.sample_period_s,
                                                            self.step_s, "step_s")
                problems += more
        self._crank_speed = _crank_speed
        #: the events that end a run: ``stop_at`` (its last occurrence of STOPS_LEFT), then the failures
        self._stops = ((stop_at,) if stop_at else ()) + tuple(system.failures)
        self._stop_at = stop_at
        #: the Simulation's own discrete states: the stop states, and a count of each event's firings
        self._own_states = (STOP_STATES if self._stops else ()) + tuple(fired_count(e) for e in system.events)
        if _crank_speed is not None:
            if _crank_speed not in system.states + system.outputs:
                choices = list(dict.fromkeys(system.states + system.outputs))
                problems.append(unknown_choice("speed", _crank_speed, choices))
            problems += [Problem(f"{name}.sample_period_s", system.components[name].sample_period_s,
                                 "a run in crank angle updates after every step: build the component without a "
                                 "sample period") for name in self._periods]
        if problems:
            raise ParameterError(problems)
        #: the times of the recorded points: every ``output_step_s`` from 0 to the end
        self.output_time_s = np.arange(self.steps // self._decimation + 1) * self._decimation * self.step_s
        #: names of the recorded signals: every state, and the outputs in ``record`` (default: all)
        outputs = system.outputs if record is None else tuple(record)
        unknown = [name for name in outputs if name not in system.outputs]
        if unknown:
            raise ParameterError([unknown_choice("record", name, list(system.outputs)) for name in unknown])
        continuous = system.states + (("time_s",) if _crank_speed else ())  # in crank angle, time is a state
        self.signal_names = tuple(dict.fromkeys(continuous + system.discrete_states + self._own_states + outputs))
        size = self.output_time_s.size * sum(math.prod(system.shapes.get(name, ())) for name in self.signal_names) * 8
        if size > MAX_RECORDED_BYTES:
            raise ParameterError(Problem(duration, duration_s, f"would record {self.output_time_s.size:,} points of "
                                         f"{len(self.signal_names)} signals ({size / 2**30:.1f} GiB), more than the "
                                         f"{MAX_RECORDED_BYTES / 2**30:g} GiB a run may hold: a shorter run or a "
                                         "longer step; in Python also fewer points (output_step_s) or signals "
                                         "(record)"))
        self._states = Layout(continuous, system.shapes)
        self._discrete = Layout(system.discrete_states + self._own_states, system.shapes)
        self._carried = Layout(continuous + system.discrete_states + self._own_states, system.shapes)
        self._recorded = Layout(self.signal_names, system.shapes)
        self._metadata = {"integrator": self.method, "system": system.name,
                          **({"step_rad": self.step_s, "independent": "crank_angle_rad", "speed": _crank_speed}
                             if _crank_speed else {"step_s": self.step_s, "independent": "time_s"}),
                          **({"stops": tuple((name, system.failures.get(name)) for name in self._stops)}
                             if self._stops else {})}
        #: chunks (of recorded points) in a block; the steps of a segment of ``run``
        self._block_chunks = max(1, CHUNK_STEPS // self._decimation) if system.events and method in METHODS else 1
        unit = self._decimation * self._block_chunks
        # a run that may end early goes in shorter segments, and stops after the one it ended in
        longest = STOP_SEGMENT_STEPS if self._stops else SEGMENT_STEPS
        self._segment_steps = unit * -(-min(self.steps, longest) // unit)
        self._compiled = {False: self._compile(functools.partial(self._integrate, traced=False)),
                          True: self._compile(functools.partial(self._integrate, traced=True,
                                                                forward_mode=bool(forward_mode)))}
        self._segment_run = self._compile(lambda p, vector, inputs, offset: self._integrate(p, vector, inputs, False,
                                                                                            offset=offset))
        self._start_vector = self._compile(lambda p, initial_state: self._carried.pack(self._start(p, initial_state),
                                                                                        ()))
        self._mapped_runs: dict = {}
        self._sensitivity_runs: dict = {}

    def _function(self):
        """The run ``(params, initial_state, inputs) -> table`` of ``run_batch``; with ``fixed_params``
        it ignores its first argument and has the parameters as constants."""
        if self.fixed_params is None:
            return functools.partial(self._integrate, traced=False)
        return lambda _, *args: self._integrate(self.fixed_params, *args, traced=False)

    def _compile(self, function):
        """``function(params, *args)`` compiled; with ``fixed_params`` those are its constants and
        its first argument is ignored (the parameters are not even passed: nothing to flatten per
        call)."""
        if self.fixed_params is None:
            return jax.jit(function)
        compiled = jax.jit(functools.partial(function, self.fixed_params))
        return lambda _, *args: compiled(*args)

    def _start(self, params, initial_state) -> dict:
        """The states at the start: from the parameters, except those given in ``initial_state``."""
        system = self.system
        stops = {STOP: 0.0, STOP_TIME: 0.0, STOPS_LEFT: 1.0} if self._stops else {}
        fired = {fired_count(event): 0.0 for event in system.events}
        return {**system.initial_state(params), **system.initial_discrete_state(params), "time_s": 0.0, **stops,
                **fired, **initial_state}

    @classmethod
    def in_crank_angle(cls, system: System, step_rad: float, duration_rad: float, speed: str, **options):
        """A run with the crank angle α as the independent variable, for cycle-resolved models:
        dx/dα = (dx/dt)/ω with ω the signal ``speed`` (a state or an output, in rad/s), and the time
        a state, dt/dα = 1/ω. Steps, inputs (one value per step) and recorded points are in crank
        angle (``simulation.time_s`` then holds the steps' angles in rad); the Result's ``time_s`` is
        the time at each point and its signal ``crank_angle_rad`` the angle. ``options`` are those of
        the constructor (``output_step_s`` is then an angle step too)."""
        return cls(system, step_rad, duration_rad, _crank_speed=speed, **options)

    def _mapped(self, axes):
        """The compiled run mapped over a batch (``jax.vmap``) with these axes of (params, initial
        states, inputs); one compilation serves every batch of the same layout."""
        leaves, structure = jax.tree.flatten(axes, is_leaf=lambda a: a is None)
        key = (structure, tuple(leaves))
        if key not in self._mapped_runs:
            params_axes, initial_axes, input_axes = axes
            if self.fixed_params is not None:
                params_axes = None  # the parameters are constants of the run
            self._mapped_runs[key] = jax.jit(jax.vmap(self._function(),
                                                      in_axes=(params_axes, initial_axes, input_axes)))
        return self._mapped_runs[key]

    def _integrate(self, params, initial_state, inputs, traced: bool, forward_mode: bool = False, offset=None):
        """The compiled run. The initial states come from the parameters, except those given in
        ``initial_state``; with ``offset`` (a step's index) the run is the segment of :meth:`run` from
        that step, ``initial_state`` the carried vector there, the inputs the segment's (one value per
        step and one more), and it gives the table with the vector at its end. The scan carries one
        vector of all states and records only that; the outputs at the recorded points are then
        evaluated in one vectorised pass over the history.
        (XLA fuses a step on one vector into a few kernels; a step that builds many separate signals
        costs one kernel each, and on a CPU that launch overhead is the run time.)

        ``traced``: the run behind ``solve``, which the caller may transform. Its divergence check is
        compiled in (equinox); fixed steps without events are differentiated by their tangent-linear
        recurrence (:mod:`enginelab.core.tangent`); elsewhere JAX differentiates the step itself, whose
        prepared values are then not bundled: a bundle's tangent is one array, so a derivative by one
        parameter would carry a tangent of every prepared value through every step (grad 3-4 times
        dearer, measured). ``forward_mode``: the adaptive solves are differentiated by ``jax.jvp``
        (see :meth:`sensitivities`). The steps are :class:`~enginelab.core.stepping.Stepping`'s, the
        loop :func:`~enginelab.core.loops.history`, the table :func:`~enginelab.core.recording.table`."""
        system, count = self.system, self._states.size
        segment = offset is not None
        chunks = (self._segment_steps if segment else self.steps) // self._decimation
        if segment:
            initial, batch = initial_state, ()
        else:
            start = self._start(params, initial_state)
            batch = jnp.broadcast_shapes(self._carried.batch_shape(start),
                                         *(jnp.shape(v) for v in jax.tree.leaves(params)),
                                         *(jnp.shape(v)[1 + len(system.shapes.get(k, ())):] for k, v in inputs.items()
                                           if jnp.ndim(v) > len(system.shapes.get(k, ()))))  # (B,) in a batch
            initial = self._carried.pack(start, batch)
        stepping = Stepping(self, inputs, batch, offset if segment else 0, forward_mode)
        kept = loops.history(stepping, params, initial, chunks, traced)
        table = recording.table(stepping, params, kept)
        if traced and self._checked_solve:
            import equinox as eqx  # only here: importing it costs a command-line run 0.15 s

            finite = jnp.isfinite(table[:, :count]).all(axis=tuple(i for i in range(table.ndim) if i != 1))
            table = eqx.branched_error_if(table, ~finite.all(), jnp.argmin(finite),
                                          [f"state {name} {DIVERGED}" for name in self._states.names
                                           for _ in range(self._states.sizes[name])])
        return (table, kept[-1]) if segment else table

    def _result(self, points, signals: dict, **metadata) -> Result:
        """The Result over ``points``: the times, or in crank angle the time state (the angles become
        the signal ``crank_angle_rad``)."""
        metadata = {**self._metadata, **metadata}
        if self._crank_speed is None:
            return Result(points, signals, metadata)
        signals = dict(signals)
        return Result(signals.pop("time_s"), {"crank_angle_rad": points, **signals}, metadata)

    def _split(self, table) -> dict:
        """The signals of a table [(member,) point, signal entries]: views of it, each of shape
        [(member,) point, *its own shape]."""
        layout = self._recorded
        return {n: table[..., layout.offsets[n]] if not layout.shapes[n] else
                table[..., layout.offsets[n]:layout.offsets[n] + layout.sizes[n]].reshape(
                    *table.shape[:-1], *layout.shapes[n]) for n in layout.names}

    def _input_arrays(self, inputs: Mapping[str, object], xp=np) -> dict[str, object]:
        """Each external input as a constant (shape ()) or one value per step (``xp``: numpy for
        concrete runs, jax.numpy for traced ones)."""
        problems = [Problem(name, "missing", "external input of the system; give a value or an array")
                    for name in self.system.inputs if name not in inputs]
        problems += [Problem(name, value, f"not an external input; inputs are: {', '.join(self.system.inputs)}")
                     for name, value in inputs.items() if name not in self.system.inputs]
        arrays = {}
        for name in self.system.inputs:
            given = inputs.get(name, 0.0)
            if given is None or isinstance(given, (str, bool)):
                problems.append(Problem(name, given, "must be a number (SI units) or an array of one per step"))
                continue
            try:
                value = xp.asarray(given, dtype=float)
            except (TypeError, ValueError):
                problems.append(Problem(name, f"a {type(given).__name__}", "must be a number (SI units) or an array "
                                        "of one per step"))
                continue
            shape = self.system.shapes.get(name, ())
            if value.shape not in (shape, (self.steps, *shape)):
                problems.append(Problem(name, f"an array of shape {value.shape}",
                                        f"must have shape {shape} (a constant) or {(self.steps, *shape)} (one value "
                                        "per step); in run_batch also (B, 1) or (B, steps) per member"))
            elif xp is np and not np.isfinite(value).all():
                problems.append(Problem(name, float(value.flat[np.argmin(np.isfinite(value))]), "must be finite"))
            elif xp is np and name in self.system.input_bounds:
                bounds = self.system.input_bounds[name]
                bad = violates(value, bounds)
                if bad.any():
                    first = int(np.flatnonzero(bad)[0])
                    when = f" (at t = {first // max(1, math.prod(shape)) * self.step_s:g} s)" if value.ndim else ""
                    problems.append(Problem(name, float(value.flat[first]), bounds_text(bounds) + when))
                arrays[name] = value
            else:
                arrays[name] = value
        if problems:
            raise ParameterError(problems)
        return arrays

    def _initial_state(self, initial_state: Mapping[str, object] | None, xp=np,
                       batch: bool = False) -> dict[str, object]:
        """The initial states given, continuous or discrete (the others come from the parameters), as
        arrays of ``xp``; concrete values are checked (finite, of the state's shape, or (B,) per
        member of a batch). A run continues another from its final states."""
        known = self.system.states + self.system.discrete_states + self._own_states
        unknown = [k for k in (initial_state or {}) if k not in known]
        if unknown:
            raise ParameterError([unknown_choice("initial_state", k, list(known)) for k in unknown])
        values = {k: xp.asarray(v, dtype=float) for k, v in (initial_state or {}).items()}
        if xp is np:
            problems = []
            for name, value in values.items():
                shape = self.system.shapes.get(name, ())
                allowed = [shape, *(((value.shape[0],),) if batch and not shape and value.ndim == 1 else ())]
                if value.shape not in allowed:
                    problems.append(Problem(f"initial_state.{name}", f"an array of shape {value.shape}",
                                            f"must have the state's shape {shape}" +
                                            (" or (B,) per batch member" if batch and not shape else
                                             "; run_batch takes one value per member" if not batch else "")))
                elif not np.isfinite(value).all():
                    problems.append(Problem(f"initial_state.{name}", value.tolist(), "must be finite"))
            if problems:
                raise ParameterError(problems)
        return values

    def _params(self, params: SystemParams | None, batch: bool = False) -> SystemParams:
        """The parameter set of a run: every component's, and (unless ``batch``) numbers, not arrays."""
        if self.fixed_params is not None:
            if params is not None and params is not self.fixed_params:
                raise ParameterError(Problem("params", "given", "this Simulation was compiled for fixed_params; "
                                             "build one without fixed_params to vary the parameters"))
            return self.fixed_params
        if params is None:
            return self.system.default_params()
        if not isinstance(params, Mapping):
            raise ParameterError(Problem("params", f"a {type(params).__name__}", "must be a dict of component name "
                                         "-> its Params (start from system.default_params() or a preset's params)"))
        names = list(self.system.components)
        problems = [unknown_choice("params", k, names) for k in params if k not in self.system.components]
        problems += [Problem(f"params.{k}", f"{type(v).__module__}.{type(v).__qualname__}",
                             f"must be {wanted.__module__}.{wanted.__qualname__}")
                     for k, v in params.items() if k in self.system.components
                     and not isinstance(v, wanted := self.system.components[k].Params)]
        problems += [Problem(f"params.{k}", "missing", "a parameter set of every component (start from "
                             "system.default_params() or a preset's params)") for k in names if k not in params]
        if not batch and any(np.ndim(leaf) > 0 and not isinstance(leaf, jax.core.Tracer)
                             for leaf in jax.tree.leaves(params)):  # the key paths only when needed
            problems += [Problem(path, f"an array of shape {np.shape(leaf)}", "must be a number in a single run; "
                                 "run_batch takes arrays of one value per member")
                         for path, leaf in _leaves(params)
                         if np.ndim(leaf) > 0 and not isinstance(leaf, jax.core.Tracer)]
        if problems:
            raise ParameterError(problems)
        return params

    def solve(self, params: SystemParams | None = None, inputs: Mapping[str, object] | None = None,
              initial_state: Mapping[str, object] | None = None) -> Result:
        """The run as a pure JAX function of ``params``, ``inputs`` and ``initial_state``: it may be
        traced by ``jax.jit``, ``grad``, ``jacfwd``, ``jvp`` and ``vmap``, and its Result holds JAX
        arrays (index them: ``result["crankshaft.speed_rad_s"][-1]``). A state that stops being
        finite raises an ``equinox.EquinoxRuntimeError`` naming it."""
        params = self._params(params)
        table = self._compiled[True](params, self._initial_state(initial_state, jnp),
                                     self._input_arrays(inputs or {}, jnp))
        return self._result(jnp.asarray(self.output_time_s), self._split(table))

    def run(self, params: SystemParams | None = None, inputs: Mapping[str, object] | None = None,
            initial_state: Mapping[str, float] | None = None, progress: Callable[[float], object] | None = None
            ) -> Result:
        """The run for concrete values: a Result of numpy arrays; a state that stops being finite
        raises :class:`~enginelab.errors.SimulationError` with its name and the time. ``progress``,
        a function of the share of the run done (0-1), hears of each segment as it ends."""
        params, arrays = self._params(params), self._input_arrays(inputs or {})
        vector, length = self._start_vector(params, self._initial_state(initial_state)), self._segment_steps
        table = np.empty((self.output_time_s.size, self._recorded.size))
        for offset in range(0, self.steps, length):  # each input held after the run's last step
            held = np.minimum(np.arange(offset, offset + length + 1), self.steps - 1)
            rows, vector = self._segment_run(params, vector, {name: value[held] if value.ndim > len(
                self.system.shapes.get(name, ())) else value for name, value in arrays.items()}, offset)
            first = offset // self._decimation  # its first point is the last one's end
            rows = np.asarray(rows)[:table.shape[0] - first]
            table[first:first + len(rows)] = rows
            if progress is not None:
                progress(min((offset + length) / self.steps, 1.0))
            ended = self._stops and float(vector[self._carried.offsets[STOP]]) != 0.0
            if ended or not np.isfinite(np.asarray(vector[:self._states.size])).all():  # the points to this
                table = table[:first + len(rows)]  # segment's end: held after a stop, or past a divergence
                break
        return self._checked(table)

    def _checked(self, table) -> Result:
        """The Result of a concrete run's table, once its states are finite throughout and, in crank
        angle, its time advances with the angle (a :class:`SimulationError` says where not)."""
        signals, points = self._split(np.asarray(table)), self.output_time_s[:len(table)]
        _check_finite(signals, points, self.system.states, angle=self._crank_speed is not None)
        if self._crank_speed is not None:  # time must advance with the angle: ω > 0 throughout
            stopped = np.flatnonzero(~(np.diff(signals["time_s"]) > 0.0))
            if stopped.size:
                point = float(points[stopped[0]])
                raise SimulationError(f"speed {self._crank_speed}", f"{math.degrees(point):.6g}° of crank from the "
                                      "run's start", "fell to zero (a run in crank angle needs a turning shaft)", point)
        return self._result(points, signals)

    def sensitivities(self, params: SystemParams | None = None, inputs: Mapping[str, object] | None = None,
                      wrt: Iterable[str] = (), initial_state: Mapping[str, float] | None = None
                      ) -> tuple[Result, dict[str, dict[str, np.ndarray]]]:
        """The run and the derivatives of every recorded signal by each parameter named in ``wrt``
        (dotted paths, ``"crankshaft.inertia_kg_m2"``; a table's entry by its index,
        ``"air.map_speed_rad_s.0"``), by forward-mode differentiation: returns
        ``(result, derivatives)`` with ``derivatives[parameter][signal]`` an array over the recorded
        points (in the signal's unit per the parameter's unit).

        All k derivatives come from one compiled pass, the k tangents mapped (``jax.vmap``) over the
        run of :meth:`solve`: with fixed steps and no events that run's tangent-linear recurrence
        (:mod:`enginelab.core.tangent`; BENCHMARKS.md: 3 parameters of idle-4 for about 5-6 runs); with
        events or adaptive steps JAX's own rule, diffrax solving in its ``ForwardMode``."""
        if self.fixed_params is not None:
            raise ParameterError(Problem("wrt", list(wrt), "this Simulation has its parameters compiled in "
                                         "(fixed_params); build one without them to differentiate by them"))
        params, wrt = self._params(params), tuple(wrt)
        paths = [path.removeprefix("params.") for path, _ in _leaves(params)]
        problems = [unknown_choice("wrt", name, paths) for name in wrt if name not in paths]
        if not wrt or len(set(wrt)) < len(wrt):
            problems.append(Problem("wrt", list(wrt), "must name one or more distinct parameters"))
        if problems:
            raise ParameterError(problems)
        if wrt not in self._sensitivity_runs:
            self._sensitivity_runs[wrt] = jax.jit(functools.partial(self._derivatives,
                                                                    wrt=[paths.index(n) for n in wrt]))
        table, tangents = self._sensitivity_runs[wrt](params, self._initial_state(initial_state),
                                                      self._input_arrays(inputs or {}))
        derivatives = {name: self._split(np.asarray(tangent)) for name, tangent in zip(wrt, tangents)}
        return self._checked(table), derivatives

    def _derivatives(self, params, initial_state, inputs, wrt: list[int]):
        """(table, [d table / d parameter for each leaf index in ``wrt``]) of the run (see
        :meth:`sensitivities`)."""
        leaves, structure = jax.tree.flatten(params)
        values = [jnp.asarray(leaves[i], dtype=float) for i in wrt]

        def table(values):
            changed = list(leaves)
            for i, value in zip(wrt, values):
                changed[i] = value
            return self._integrate(jax.tree.unflatten(structure, changed), initial_state, inputs, traced=True,
                                   forward_mode=True)
        units = jnp.eye(len(wrt))  # tangent i moves parameter i
        primal, tangents = jax.vmap(lambda unit: jax.jvp(table, (values,), (list(unit),)), out_axes=(None, 0))(units)
        return primal, list(tangents)

    def run_batch(self, params: SystemParams | None = None, inputs: Mapping[str, object] | None = None,
                  initial_state: Mapping[str, object] | None = None) -> Result:
        """B runs in one compiled call. Every parameter, initial state and input is either shared by
        all members (a number; an input may also be one value per step, shape (steps,)) or given per
        member: a parameter or an initial state as an array of shape (B,), an input as shape (B, 1)
        (a constant each) or (B, steps). Signals come back with shape (B, points):
        ``result[name][i]`` is member i.

        With fixed steps and no events the batch is carried as the last axis of every state
        (``[states, B]``): each step then works on rows of B contiguous values, which XLA vectorises
        (BENCHMARKS.md gives the throughput). Components are written element-wise, so that this layout
        and single runs agree (the contract tests check every component). Adaptive steps and events,
        whose step sizes and event times differ between members, map the single run over the batch
        (``jax.vmap``) instead."""
        if self._crank_speed is not None:
            raise ParameterError(Problem("run_batch", "a run in crank angle", "batches run in time; map solve with "
                                         "jax.vmap for a batch in crank angle"))
        params, inputs = self._params(params, batch=True), dict(inputs or {})
        initial = self._initial_state(initial_state, batch=True)
        per_member = {name: np.asarray(v, dtype=float) for name, v in inputs.items()
                      if np.ndim(v) == 2 and not self.system.shapes.get(name)}  # array-valued inputs are shared
        size = _batch_size({**dict(_leaves(params)),
                            **{f"initial_state.{k}": v for k, v in initial.items()},
                            **{k: v[:, 0] for k, v in per_member.items()}})
        initial = {k: np.broadcast_to(v, (size,)) for k, v in initial.items()}
        arrays = self._input_arrays({**inputs, **{k: v.flat[0] for k, v in per_member.items()}})
        for name, value in per_member.items():
            if value.shape[1] not in (1, self.steps):
                raise ParameterError(Problem(name, f"an array of shape {value.shape}",
                                             f"must have shape ({size}, 1) or ({size}, {self.steps})"))
            bounds = self.system.input_bounds.get(name, {})
            if (bad := violates(value, bounds)).any():
                member, step = np.unravel_index(np.flatnonzero(bad)[0], value.shape)
                raise ParameterError(Problem(f"{name}[{member}]", float(value[member, step]),
                                             f"{bounds_text(bounds)} (at t = {step * self.step_s:g} s)"))
            arrays[name] = np.broadcast_to(value, (size, self.steps)).T  # the batch last, as in the states
        if self.method in METHODS and not self.system.events:
            table = np.moveaxis(np.asarray(self._compiled[False](params, initial, arrays)), -1, 0)
        else:
            axes = jax.tree.map(lambda v: 0 if np.ndim(v) else None, params), 0, {
                k: -1 if np.ndim(v) == 2 else None for k, v in arrays.items()}
            table = np.asarray(self._mapped(axes)(params, initial, arrays))
        signals = self._split(table)
        _check_finite(signals, self.output_time_s, self.system.states, batch=True)
        return Result(self.output_time_s, signals, {**self._metadata, "batch_size": size})


def _leaves(params: SystemParams) -> list[tuple[str, object]]:
    """(dotted key path, value) of every parameter: ``params.crankshaft.inertia_kg_m2``."""
    return [("params." + jax.tree_util.keystr(path, simple=True, separator="."), leaf)
            for path, leaf in jax.tree_util.tree_leaves_with_path(params)]


def _batch_size(values: Mapping[str, object]) -> int:
    """The common size B of the values given per member (arrays of shape (B,)); shared values are
    numbers."""
    sizes = {name: np.shape(v) for name, v in values.items() if np.ndim(v) > 0}
    if not sizes:
        raise ParameterError(Problem("params", "no array", "a batch needs at least one parameter, initial state or "
                                     "input given per member (an array of shape (B,))"))
    size = next(iter(sizes.values()))[0]
    problems = [Problem(name, f"an array of shape {shape}", f"must be a number or an array of shape ({size},), "
                        "one value per batch member") for name, shape in sizes.items() if shape != (size,)]
    if problems:
        raise ParameterError(problems)
    return size


def _check_finite(signals: dict[str, np.ndarray], time_s: np.ndarray, states: tuple[str, ...], batch: bool = False,
                  angle: bool = False):
    """A SimulationError for the first state that stops being finite (in the first such member of a
    batch, whose signals have a leading member axis), with the time (``angle``: the crank angle of
    a run in crank angle)."""
    first = None  # (member, state, point)
    for name in states:
        value = np.asarray(signals[name])
        finite = np.isfinite(value.reshape(value.shape[0] if batch else 1, len(time_s), -1)).all(axis=2)
        if not finite.all():
            member = int(np.argmin(finite.all(axis=1)))
            if first is None or member < first[0]:
                first = (member, name, int(np.argmin(finite[member])))
    if first is not None:
        member, name, index = first
        raise SimulationError(f"state {name}" + (f" (batch member {member})" if batch else ""),
                              f"{math.degrees(time_s[index]):.6g}° of crank from the run's start" if angle
                              else f"t = {time_s[index]:.6g} s", "diverged (not finite)", float(time_s[index]))
