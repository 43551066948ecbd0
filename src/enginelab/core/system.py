"""System: components wired together by dotted signal names.

``System([throttle, manifold, ...], connections={"manifold.inflow_kg_s": "throttle.mass_flow_kg_s"},
inputs=["throttle.angle_rad"])`` connects every component input either to another component's
output or to an external input of the system; an external input can also feed further component
inputs through ``connections`` (one battery voltage for the injectors and the ECU). Wiring is
checked when the system is built: unknown names, unconnected inputs and mismatched unit suffixes raise
:class:`~enginelab.errors.WiringError`, and so does an algebraic loop (a cycle of signals, each output
reading the next directly: see :attr:`Component.feedthrough`), naming the signals in the loop.

The parameters of a system are a dict of component name to that component's Params (a pytree);
:meth:`System.params_from_dict` builds them from a nested mapping or dotted keys, reporting every
problem with its full key path. A System is itself a Component: it has dotted states, inputs and
outputs, ``rhs``, ``output`` and ``update``.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping
from typing import Any

import jax
import jax.numpy as jnp

from ..errors import ParameterError, Problem, WiringError, unknown_choice
from ..units import unit_of
from .component import Component, Signals

SystemParams = dict[str, Any]  # component name -> Params
_NOT_YET = float("nan")  # the value of an input that is not computed yet when an output is evaluated


class System(Component):
    """A set of connected components; see the module docstring."""

    def __init__(self, components: Iterable[Component], connections: Mapping[str, str] | None = None,
                 inputs: Iterable[str] = (), name: str = "system"):
        super().__init__(name)
        self.components = {c.name: c for c in components}
        self.connections = dict(connections or {})
        self.inputs = tuple(inputs)
        self.states = tuple(f"{c.name}.{s}" for c in self.components.values() for s in c.states)
        self.discrete_states = tuple(f"{c.name}.{s}" for c in self.components.values() for s in c.discrete_states)
        self.outputs = tuple(f"{c.name}.{o}" for c in self.components.values() for o in c.outputs)
        self.events = {f"{c.name}.{e}": way for c in self.components.values() for e, way in c.events.items()}
        #: the events that end a run as failed (dotted name -> what it means)
        self.failures = {f"{c.name}.{e}": why for c in self.components.values() for e, why in c.failures.items()}
        #: the shape of every array-valued signal (dotted name); the others are scalars
        self.shapes = {f"{c.name}.{k}": tuple(v) for c in self.components.values() for k, v in c.shapes.items()}
        #: the allowed range of each bounded input (dotted name -> bounds, see Component.input_bounds)
        self.input_bounds = {f"{c.name}.{k}": dict(v) for c in self.components.values()
                             for k, v in c.input_bounds.items()}
        self._check_wiring()
        self.order = self._evaluation_order()

    # ---- wiring ----------------------------------------------------------------------------
    def _check_wiring(self):
        problems = []
        all_inputs = {f"{c.name}.{i}" for c in self.components.values() for i in c.inputs}
        for target, source in self.connections.items():
            if target not in all_inputs:
                problems.append(f"connection target {target!r} is not a component input")
            if source not in self.outputs and source not in self.inputs:
                problems.append(f"connection source {source!r} is neither a component output nor an external input")
            elif target in all_inputs and unit_of(target) != unit_of(source):
                problems.append(f"{source} [{unit_of(source)}] cannot feed {target} [{unit_of(target)}]")
            elif target in all_inputs and self.shapes.get(source, ()) != self.shapes.get(target, ()):
                problems.append(f"{source} of shape {self.shapes.get(source, ())} cannot feed {target} of shape "
                                f"{self.shapes.get(target, ())}")
        for name in self.inputs:
            if name not in all_inputs:
                problems.append(f"external input {name!r} is not a component input")
            elif name in self.connections:
                problems.append(f"{name!r} is both an external input and connected to {self.connections[name]!r}")
        unconnected = sorted(all_inputs - set(self.connections) - set(self.inputs))
        if unconnected:
            problems.append(f"unconnected inputs: {', '.join(unconnected)}")
        if problems:
            raise WiringError(f"system {self.name!r}: " + "; ".join(problems))

    def _evaluation_order(self) -> list[tuple[str, tuple[str, ...]]]:
        """(component, outputs) in an order where every input an output reads directly is computed
        first. A component's outputs come in one group where they can; a component whose state-only
        output closes a loop through its own input is evaluated in two groups."""
        def sources(signal: str) -> list[str]:
            name, output = signal.split(".", 1)
            component = self.components[name]
            wired = (self.connections.get(f"{name}.{i}") for i in component.direct_inputs()[output])
            return sorted(source for source in wired if source in self.outputs)
        order, done, visiting = [], set(), []

        def visit(signal):
            if signal in done:
                return
            if signal in visiting:
                loop = visiting[visiting.index(signal):] + [signal]
                raise WiringError(f"system {self.name!r} has an algebraic loop: {' -> '.join(loop)}")
            visiting.append(signal)
            for source in sources(signal):
                visit(source)
            visiting.pop()
            done.add(signal)
            order.append(signal)
        for signal in self.outputs:
            visit(signal)
        groups: list[tuple[str, tuple[str, ...]]] = []
        group_of: dict[str, int] = {}
        for signal in order:  # each output joins its component's last group if that comes after its sources
            name, output = signal.split(".", 1)
            after = max((group_of[source] for source in sources(signal)), default=-1)
            last = max((i for i, (n, _) in enumerate(groups) if n == name), default=-1)
            if last > after:
                groups[last] = (name, (*groups[last][1], output))
            else:
                groups.append((name, (output,)))
                last = len(groups) - 1
            group_of[signal] = last
        return groups

    def replaced(self, component: Component) -> System:
        """The same system with ``component`` in place of the one of its name (same wiring, inputs
        and name); its parameters must be of the same class."""
        if component.name not in self.components:
            raise WiringError(f"no component named {component.name!r} to replace; components: "
                              f"{', '.join(self.components)}")
        return System([component if c.name == component.name else c for c in self.components.values()],
                      self.connections, self.inputs, self.name)

    # ---- parameters --------------------------------------------------------------------------
    def default_params(self) -> SystemParams:
        return {name: c.Params() for name, c in self.components.items()}

    def params_from_dict(self, data: Mapping[str, Any], base: SystemParams | None = None) -> SystemParams:
        """Parameters from ``{"manifold": {"volume_m3": 2e-3}}`` or ``{"manifold.volume_m3": 2e-3}``,
        on top of ``base`` (defaults if None). All problems are reported at once, with key paths."""
        grouped: dict[str, dict[str, Any]] = {}
        problems = []
        for key, value in data.items():
            head, _, rest = key.partition(".")
            if head not in self.components:
                problems.append(unknown_choice("component", head, list(self.components)))
            elif rest:
                grouped.setdefault(head, {})[rest] = value
            elif isinstance(value, Mapping):
                grouped.setdefault(head, {}).update(value)
            else:
                problems.append(Problem(key, value, "must be a table of the component's parameters"))
        params = dict(base or self.default_params())
        for head, values in grouped.items():
            try:
                params[head] = type(params[head]).from_dict({**params[head].to_dict(), **values})
            except ParameterError as exc:
                problems += [Problem(f"{head}.{p.path}", p.value, p.allowed) for p in exc.problems]
        if problems:
            raise ParameterError(problems)
        return params

    # ---- the Component interface, on dotted names -------------------------------------------------
    def _local(self, signals: Signals, component: str) -> Signals:
        prefix = component + "."
        return {k[len(prefix):]: v for k, v in signals.items() if k.startswith(prefix)}

    def _inputs_of(self, name: str, values: Signals) -> Signals:
        component = self.components[name]
        return {i: values[self.connections.get(f"{name}.{i}", f"{name}.{i}")] for i in component.inputs}

    def initial_state(self, params: SystemParams) -> Signals:
        return {f"{n}.{k}": v for n, c in self.components.items() for k, v in c.initial_state(params[n]).items()}

    def initial_discrete_state(self, params: SystemParams) -> Signals:
        return {f"{n}.{k}": v for n, c in self.components.items()
                for k, v in c.initial_discrete_state(params[n]).items()}

    def output(self, time_s, states: Signals, inputs: Signals, params: SystemParams) -> Signals:
        """Every component output (dotted), evaluated in dependency order; ``states`` holds
        continuous and discrete states, ``inputs`` the external inputs."""
        values = dict(inputs)
        for name, wanted in self.order:
            component = self.components[name]
            # an input not computed yet is not read by the outputs wanted now: NaN shows it if it were
            inputs_now = {i: values.get(self.connections.get(f"{name}.{i}", f"{name}.{i}"), _NOT_YET)
                          for i in component.inputs}
            out = component.output(time_s, self._local(states, name), inputs_now, params[name])
            values.update({f"{name}.{k}": out[k] for k in wanted})
        return {k: values[k] for k in self.outputs}

    def _signals(self, time_s, states, inputs, params) -> Signals:
        return {**inputs, **self.output(time_s, states, inputs, params)}

    def rhs(self, time_s, states: Signals, inputs: Signals, params: SystemParams) -> Signals:
        values = self._signals(time_s, states, inputs, params)
        derivatives = {}
        for name, component in self.components.items():
            if component.states:
                d = component.rhs(time_s, self._local(states, name), self._inputs_of(name, values), params[name])
                derivatives.update({f"{name}.{k}": v for k, v in d.items()})
        return derivatives

    def update(self, time_s, states: Signals, discrete: Signals, inputs: Signals, params: SystemParams,
               due: Mapping[str, object] | None = None):
        """Every component's update; a component named in ``due`` (name -> boolean, e.g. "its
        sample period ends now") keeps its states where that is false."""
        if not self.discrete_states:
            return states, discrete
        values = self._signals(time_s, {**states, **discrete}, inputs, params)
        new_states, new_discrete = dict(states), dict(discrete)
        for name, component in self.components.items():
            if component.discrete_states:
                old_x, old_d = self._local(states, name), self._local(discrete, name)
                x, d = component.update(time_s, old_x, old_d, self._inputs_of(name, values), params[name])
                if due and name in due:
                    keep_unless_due = functools.partial(jax.tree.map, functools.partial(jnp.where, due[name]))
                    x, d = keep_unless_due(x, old_x), keep_unless_due(d, old_d)
                new_states.update({f"{name}.{k}": v for k, v in x.items()})
                new_discrete.update({f"{name}.{k}": v for k, v in d.items()})
        return new_states, new_discrete

    def event_conditions(self, time_s, states: Signals, inputs: Signals, params: SystemParams) -> Signals:
        """Every event's condition (dotted name -> number); ``states`` holds continuous and discrete states."""
        values = self._signals(time_s, states, inputs, params)
        conditions = {}
        for name, component in self.components.items():
            if component.events:
                c = component.event_conditions(time_s, self._local(states, name), self._inputs_of(name, values),
                                               params[name])
                conditions.update({f"{name}.{k}": v for k, v in c.items()})
        return conditions

    def on_events(self, time_s, states: Signals, discrete: Signals, inputs: Signals,
                  params: SystemParams) -> dict[str, tuple[Signals, Signals]]:
        """The effect of each (dotted) event, were it to happen now: new (continuous, discrete)
        states, from one evaluation of the signals."""
        values = self._signals(time_s, {**states, **discrete}, inputs, params)
        effects = {}
        for event in self.events:
            name, local = event.split(".", 1)
            x, d = self.components[name].on_event(local, time_s, self._local(states, name),
                                                  self._local(discrete, name), self._inputs_of(name, values),
                                                  params[name])
            effects[event] = ({**states, **{f"{name}.{k}": v for k, v in x.items()}},
                              {**discrete, **{f"{name}.{k}": v for k, v in d.items()}})
        return effects
