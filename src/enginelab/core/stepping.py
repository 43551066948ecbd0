"""One step of a Simulation's system on the vector it carries: the integrator's step (fixed, with
located events, or adaptive), then the components' updates, the stop events and the switches an
update makes; what depends on the parameters alone is prepared before the loop."""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp

from .integrators import ADAPTIVE, METHODS, adaptive_step, crossed_any, fixed_step, runge_kutta_step, switched_by_update
from .preparation import prepared
from .results import STOP, STOP_TIME, STOPS_LEFT, fired_count


class Stepping:
    """The steps of one compiled run of ``simulation``: ``inputs`` (one value per step, or constant),
    ``batch`` (the batch's axes, () for one run), ``first`` (the index of the run's first step: a
    segment's offset) and ``forward_mode`` (adaptive solves differentiable by ``jax.jvp``)."""

    def __init__(self, simulation, inputs, batch: tuple[int, ...], first, forward_mode: bool = False):
        self.simulation, self.system, self.inputs, self.batch = simulation, simulation.system, inputs, batch
        self.first, self.forward_mode = first, forward_mode
        self.angle = simulation._crank_speed is not None
        self.count = simulation._states.size

    def named(self, x, discrete) -> dict:
        return {**self.simulation._states.unpack(x), **discrete}

    def time_of(self, point, states):
        """The time at a point: the point itself, or in crank angle the time state."""
        return states["time_s"] if self.angle else point

    def inputs_at(self, index, given=None) -> dict:
        """The inputs at step ``index``: a constant, or its value there (held after the last step)."""
        values = {}
        for name, v in (self.inputs if given is None else given).items():
            shape = self.system.shapes.get(name, ())
            v = v[jnp.minimum(index, len(v) - 1)] if jnp.ndim(v) > len(shape) else v
            values[name] = v.reshape(*shape, *(1,) * len(self.batch)) if shape else v  # batch axes after its own
        return values

    def running(self, discrete):
        """Whether no stop event has ended the run (which then holds its states)."""
        return discrete[STOP] == 0.0 if self.simulation._stops else True

    def derivative(self, params, point, x, u, discrete):
        """The states' rates as one vector; in crank angle dx/dα = (dx/dt) / ω and dt/dα = 1 / ω, the
        vector of time rates divided at once (a division of each rate before packing costs a kernel
        each)."""
        simulation, system = self.simulation, self.system
        states = self.named(x, discrete)
        t = self.time_of(point, states)
        rates = system.rhs(t, states, u, params)
        if not self.angle:
            vector = simulation._states.pack(rates, self.batch)
        else:
            speed = {**states, **system.output(t, states, u, params)}[simulation._crank_speed]
            vector = simulation._states.pack({**rates, "time_s": jnp.ones_like(speed)}, self.batch) / speed
        return jnp.where(self.running(discrete), vector, 0.0) if simulation._stops else vector

    def conditions(self, params, point, x, u, discrete):
        """Every event's condition; a run that has ended holds each at 1, so that none crosses again."""
        states = self.named(x, discrete)
        values = self.system.event_conditions(self.time_of(point, states), states, u, params)
        if not self.simulation._stops:
            return values
        return {k: jnp.where(self.running(discrete), v, 1.0) for k, v in values.items()}

    def effects(self, params, point, x, u, discrete):
        """Every event's effect, (vector, discrete states): it counts the event's firing, and a stop
        event also ends the run at its time."""
        simulation = self.simulation
        states = simulation._states.unpack(x)
        t = self.time_of(point, states)
        out = self.system.on_events(t, states, discrete, u, params)
        for index, name in enumerate(simulation._stops):
            new_x, new_d = out[name]
            left = discrete[STOPS_LEFT] - (1.0 if name == simulation._stop_at else 0.0)
            ends = self.running(discrete) & ((left <= 0.0) | (name != simulation._stop_at))
            out[name] = (new_x, {**new_d, STOPS_LEFT: left, STOP: jnp.where(ends, index + 1.0, discrete[STOP]),
                                 STOP_TIME: jnp.where(ends, t, discrete[STOP_TIME])})
        return {event: (simulation._states.pack({**states, **new_x}, self.batch),
                         {**new_d, fired_count(event): discrete[fired_count(event)] + 1.0})
                for event, (new_x, new_d) in out.items()}

    def advance(self, params, t, x, discrete, u, u_next, located):
        """The integrator's step: ((states, discrete), whether an event was crossed and not located,
        the events' conditions at its end where the step has them, else None)."""
        simulation, events = self.simulation, self.system.events
        dt = simulation.step_s
        derivative, conditions, effects = (functools.partial(f, params) for f in
                                           (self.derivative, self.conditions, self.effects))
        if simulation.method in ADAPTIVE:
            return adaptive_step(simulation.method, derivative, conditions, effects, events, t, x, discrete, u,
                                 u_next, dt, **simulation._tolerances, forward_mode=self.forward_mode), False, None
        if located:
            *end, at_end = fixed_step(simulation.method, derivative, conditions, effects, events, t, x, discrete, u,
                                      u_next, dt, simulation._tolerances["max_events"])
            return tuple(end), False, at_end
        end = runge_kutta_step(simulation.method, derivative, t, x, discrete, u, u_next, dt)
        if not events:
            return (end, discrete), False, None
        at_end = conditions(t + dt, end, u_next, discrete)
        return (end, discrete), crossed_any(conditions(t, x, u, discrete), at_end, events), at_end

    def step(self, params, given, vector, index, located):
        """Step ``index`` of the run from the carried ``vector``: (the vector after it, crossed)."""
        simulation, system, count, dt = self.simulation, self.system, self.count, self.simulation.step_s
        t = (self.first + index) * dt
        u, u_next = self.inputs_at(index, given), self.inputs_at(index + 1, given)
        discrete = simulation._discrete.unpack(vector[count:])
        (x, discrete), crossed, at_end = self.advance(params, t, vector[:count], discrete, u, u_next, located)
        due = {name: (self.first + index + 1) % period == 0 for name, period in simulation._periods.items()
               if period > 1}
        before = (x, discrete)
        states = simulation._states.unpack(x)
        x, discrete = system.update(self.time_of(t + dt, states), states, discrete, u_next, params, due)
        if simulation._stops:  # an ended run holds its states
            x, discrete = jax.tree.map(functools.partial(jnp.where, self.running(before[1])), (x, discrete),
                                       (simulation._states.unpack(before[0]), before[1]))
        if system.events and simulation.method in METHODS:
            (x, discrete), switched = switched_by_update(
                functools.partial(self.conditions, params), functools.partial(self.effects, params), system.events,
                t + dt, before, (simulation._states.pack(x, self.batch), discrete), u_next, located, at_end)
            x, crossed = simulation._states.unpack(x), crossed | switched
        return simulation._carried.pack({**x, **discrete}, self.batch), crossed

    def function(self, params, initial, located: bool, differentiated: bool, given=None):
        """``step(vector, index)`` with ``params`` and the inputs ``given`` (default the run's), what
        depends on the parameters alone prepared now, outside the loop (with parameters compiled in
        XLA folds that itself). ``differentiated``: the prepared values are not bundled (a bundle's
        tangent is one array, which every step would carry), and reverse mode saves only each step's
        states and recomputes its intermediate values when it goes back (idle-4, 10 000 steps: a
        gradient 65-80 -> 23 forward runs)."""
        simulation, given = self.simulation, self.inputs if given is None else given
        if simulation.fixed_params is not None or not simulation._prepare:
            function = functools.partial(self.step, params, given, located=located)
        else:
            index = jax.ShapeDtypeStruct((), jnp.arange(1).dtype)
            function = prepared(lambda pu, vector, i: self.step(*pu, vector, i, located), (params, given), initial,
                                index, bundle=not differentiated)
        return jax.checkpoint(function, prevent_cse=False) if differentiated else function
