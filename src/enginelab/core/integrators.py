"""One step of a simulation: fixed-step Runge-Kutta (with located events) or an adaptive diffrax solve.

A step goes from t to t + Δt with the external inputs linear in between. ``derivative(t, x, u, d)``
gives the rates of the continuous state vector x for discrete states d; ``conditions(t, x, u, d)``
the events' conditions (name -> number), and ``effects(t, x, u, d)`` each event's new (x, d)
(name -> (x, d)), all from one evaluation of the system's signals.

- Fixed steps (:data:`METHODS`): an explicit Runge-Kutta step. If an event's condition changed sign
  in its direction over the step, the crossing is located by bisection (optimistix), to 1e-12 s, on
  the cubic Hermite interpolant of the states and rates at the step's ends (exact for motion up to
  third order in time, otherwise to O(Δt⁴)); the method steps to the event, just past the crossing
  (by twice the tolerance, so that the step goes on from beyond it), the effects apply there, and
  the step is finished from that point, where the next crossing is looked for, up to
  ``max_events`` in one step. Events crossed in one step thus apply in time order; those crossed at
  the same time (within the tolerance) apply together, in the order the system declares them, each
  on the states the one before left (:func:`apply_events`). A condition that a discrete update
  switches (between two steps) is an event at the update (:func:`switched_by_update`).
  Within a mode the rates must be smooth: a mode (slipping or locked, a clutch's direction of slip)
  is a discrete state that events switch, not a sign taken of a state inside ``rhs``.
- Adaptive steps (:data:`ADAPTIVE`): diffrax's error-controlled solvers (explicit Runge-Kutta pairs,
  and ESDIRK methods for stiff models) over the step, with diffrax's located events (Newton on the
  dense output, optimistix) on one condition, the earliest of the events': after the effects the
  solve resumes from just past the event, up to ``max_events`` times within one step. Events
  crossed at the same time (within the tolerance) apply together, in the system's order.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp

#: Fixed-step explicit Runge-Kutta methods as Butcher tableaux (nodes c, matrix a, weights b):
#: Simulink's ode1, ode2 and ode4.
METHODS = {
    "euler": ((0.0,), ((),), (1.0,)),
    "heun": ((0.0, 1.0), ((), (1.0,)), (0.5, 0.5)),
    "rk4": ((0.0, 0.5, 0.5, 1.0), ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)), (1 / 6, 1 / 3, 1 / 3, 1 / 6)),
}
#: Adaptive methods of diffrax: explicit pairs (Tsit5, Dopri5, Dopri8, Bosh3) and, for stiff
#: models, implicit ESDIRK pairs (Kvaerno3, Kvaerno5).
ADAPTIVE = {"tsit5": "Tsit5", "dopri5": "Dopri5", "dopri8": "Dopri8", "bosh3": "Bosh3", "kvaerno3": "Kvaerno3",
            "kvaerno5": "Kvaerno5"}  # name -> diffrax solver
EVENT_TIME_TOLERANCE_S = 1e-12


def _blend(inputs, next_inputs, fraction):
    return jax.tree.map(lambda a, b: a + fraction * (b - a), inputs, next_inputs)


def _inputs_between(inputs, next_inputs, time_s, step_s):
    """The inputs at any time t of the step from ``time_s``: linear from ``inputs`` to ``next_inputs``."""
    return lambda t: _blend(inputs, next_inputs, (t - time_s) / step_s)


def runge_kutta_step(method: str, derivative, time_s, x, discrete, inputs, next_inputs, step_s):
    """One step of an explicit Runge-Kutta method of :data:`METHODS` for ``x' = derivative(t, x, u, d)``
    on a state vector; the inputs go linearly from ``inputs`` to ``next_inputs`` over the step."""
    return _runge_kutta(method, derivative, time_s, x, discrete, inputs, next_inputs, step_s)[0]


def _runge_kutta(method: str, derivative, time_s, x, discrete, inputs, next_inputs, step_s):
    """:func:`runge_kutta_step` and the rate at its start (its first stage's)."""
    nodes, matrix, weights = METHODS[method]
    rates = []
    for c, row in zip(nodes, matrix):
        u = _blend(inputs, next_inputs, c) if c else inputs
        stage = x + step_s * sum(a * k for a, k in zip(row, rates) if a) if any(row) else x
        rates.append(derivative(time_s + c * step_s, stage, u, discrete))
    return x + step_s * sum(b * k for b, k in zip(weights, rates)), rates[0]


def _crossed(before, after, direction: str):
    """Whether a condition went from ``before`` to ``after`` across zero in ``direction``. A condition
    that starts at zero (just reset by an event) crosses when it leaves zero in that direction."""
    rising, falling = (before <= 0.0) & (after > 0.0), (before >= 0.0) & (after < 0.0)
    return {"rising": rising, "falling": falling, "either": rising | falling}[direction]


def _crossings(before: dict, after: dict, events: dict[str, str]) -> dict:
    """Each event's crossing between ``before`` and ``after`` (name -> boolean)."""
    return {name: _crossed(before[name], after[name], way) for name, way in events.items()}


def crossed_any(before: dict, after: dict, events: dict[str, str]):
    """Whether any event's condition crossed zero in its direction between ``before`` and ``after``."""
    return jnp.any(jnp.stack(list(_crossings(before, after, events).values())))


def apply_events(effects, events: dict[str, str], time_s, x, discrete, inputs, hits: dict):
    """The effects of the events that ``hits`` marks (name -> boolean), applied at ``time_s`` one
    after another in the order of ``events``, each on the states the one before left: the new (x,
    d). ``effects(t, x, u, d)`` gives every event's (x, d) from one evaluation of the signals; it is
    evaluated once for each event that happens (an event whose crossing an earlier one's effect
    undoes is still applied: both crossed)."""
    names = list(events)
    flags = jnp.stack([jnp.asarray(hits[name]) for name in names])

    def one(index, carry):
        y, d = carry

        def hit():
            effect = effects(time_s, y, inputs, d)
            return jax.tree.map(lambda *options: jnp.stack(options)[index], *(effect[name] for name in names))
        return jax.lax.cond(flags[index], hit, lambda: (y, d))
    if len(names) == 1:
        return one(0, (x, discrete))
    return jax.lax.fori_loop(0, len(names), one, (x, discrete))  # static bounds: a scan, reverse-differentiable


def switched_by_update(conditions, effects, events: dict[str, str], time_s, before, after, inputs, apply: bool,
                       before_values: dict | None = None):
    """The events whose conditions a discrete update made cross (``before`` and ``after`` are the
    (x, d) on either side of the update at ``time_s``; ``before_values`` the conditions at ``before``
    where the step has them): with ``apply``, their effects on ``after`` (:func:`apply_events`); and
    whether any crossed. (A sampled controller's command can switch a condition between two steps,
    where no step would see it cross.)"""
    if before_values is None:
        before_values = conditions(time_s, before[0], inputs, before[1])
    crossed = _crossings(before_values, conditions(time_s, after[0], inputs, after[1]), events)
    if apply:
        after = apply_events(effects, events, time_s, *after, inputs, crossed)
    return after, jnp.any(jnp.stack(list(crossed.values())))


def fixed_step(method: str, derivative, conditions, effects, events: dict[str, str], time_s, x, discrete, inputs,
               next_inputs, step_s, max_events: int):
    """A Runge-Kutta step that locates the events crossed in it, up to ``max_events`` (see the module
    docstring). It is a loop of sub-steps, each one Runge-Kutta step from its start to its target:
    to the step's end, where a crossing makes the located event the next target, or to an event,
    where its effect applies and the end is the next target. (One Runge-Kutta step in the loop
    keeps the compiled program small: compiling a vehicle took 64 s with three of them.) Gives the
    states, the discrete states and the events' conditions at the step's end."""
    import optimistix as optx

    end_s, inputs_at = time_s + step_s, _inputs_between(inputs, next_inputs, time_s, step_s)
    to_end, to_event, done = 0, 1, 2

    def crossings(before, after):
        return _crossings(before, after, events)

    def locate(start, y, d, rate, y_end, before, after):
        """The time of the earliest crossing between ``start`` and the end, and the events that
        happen there (name -> boolean); ``rate`` is the states' at ``start``."""
        crossed, span = crossings(before, after), end_s - start
        # the states between ``start`` and the end as a cubic Hermite interpolant of the states and
        # their rates at both ends (exact for motion of up to third order in time)
        rate_end = derivative(end_s, y_end, next_inputs, d)

        def ahead(h):  # each crossed event's condition, positive before its crossing and negative after it
            s = h / span
            between = ((1 + 2 * s) * (1 - s) ** 2 * y + s * (1 - s) ** 2 * span * rate
                       + s * s * (3 - 2 * s) * y_end + s * s * (s - 1) * span * rate_end)
            values = conditions(start + h, between, inputs_at(start + h), d)
            return {name: jnp.where(crossed[name], -values[name] * jnp.sign(after[name]), 1.0) for name in events}

        def residual(h, _):  # zero at the earliest crossing (mid-way if none: a batch member under vmap)
            earliest = functools.reduce(jnp.minimum, ahead(h).values())
            return jnp.where(jnp.any(jnp.stack(list(crossed.values()))), earliest, 0.5 * span - h)
        # the residual falls through zero (flip=True): no bracket check, whose host callback would keep
        # the compiled run out of the persistent cache
        solver = optx.Bisection(rtol=0.0, atol=EVENT_TIME_TOLERANCE_S, flip=True)
        h = optx.root_find(residual, solver, 0.5 * span,  # from just after a reset at ``start``
                           options={"lower": EVENT_TIME_TOLERANCE_S, "upper": span}, throw=False).value
        # the event happens just past the crossing (by twice the tolerance), so that the step goes on
        # from beyond it; with it every other event crossed by then, and the crossed one whose
        # condition is furthest past zero (a condition that jumps, as at an input's switch, may not
        # have reached zero at the located time: it is still the one crossed)
        h = jnp.minimum(h + 2.0 * EVENT_TIME_TOLERANCE_S, span)
        values = ahead(h)
        first = jnp.argmin(jnp.stack([jnp.where(crossed[name], values[name], jnp.inf) for name in events]))
        return start + h, {name: crossed[name] & ((values[name] <= 0.0) | (first == index))
                           for index, name in enumerate(events)}

    def sub_step(carry):
        phase, start, y, d, target, before, hits, count = carry
        reached, rate = _runge_kutta(method, derivative, start, y, d, inputs_at(start), inputs_at(target),
                                     target - start)

        def at_end():  # a crossing located, or the step done
            after = conditions(end_s, reached, next_inputs, d)

            def located():
                event_s, happening = locate(start, y, d, rate, reached, before, after)
                return to_event, start, y, d, event_s, before, happening, count
            return jax.lax.cond(jnp.any(jnp.stack(list(crossings(before, after).values()))) & (count < max_events),
                                located, lambda: (done, end_s, reached, d, end_s, after, hits, count))

        def at_event():  # the events' effects, then on to the end
            y_new, d_new = apply_events(effects, events, target, reached, d, inputs_at(target), hits)
            return (to_end, target, y_new, d_new, end_s, conditions(target, y_new, inputs_at(target), d_new), hits,
                    count + 1)
        return jax.lax.cond(phase == to_event, at_event, at_end)

    start = jnp.asarray(time_s, dtype=float)
    carry = (jnp.asarray(to_end), start, x, discrete, end_s, conditions(time_s, x, inputs, discrete),
             {name: jnp.asarray(False) for name in events}, jnp.asarray(0))
    # each event takes two sub-steps (to the end, where it is located, and to it), the last one to the end
    carry = jax.lax.fori_loop(0, 2 * max_events + 1,
                              lambda _, c: jax.lax.cond(c[0] == done, lambda: c, lambda: sub_step(c)), carry)
    return carry[2], carry[3], carry[5]


def adaptive_step(method: str, derivative, conditions, effects, events: dict[str, str], time_s, x, discrete, inputs,
                  next_inputs, step_s, rtol: float, atol: float, max_events: int, forward_mode: bool = False):
    """The step from ``time_s`` to ``time_s + step_s`` by a diffrax solver of :data:`ADAPTIVE` (see
    the module docstring); ``forward_mode``: differentiable by ``jax.jvp`` (diffrax's
    ``ForwardMode``) instead of in reverse mode (its default, recursive checkpointing)."""
    import diffrax
    import optimistix as optx

    solver = getattr(diffrax, ADAPTIVE[method])()
    adjoint = diffrax.ForwardMode() if forward_mode else diffrax.RecursiveCheckpointAdjoint()
    end_s, inputs_at = time_s + step_s, _inputs_between(inputs, next_inputs, time_s, step_s)
    term = diffrax.ODETerm(lambda t, y, d: derivative(t, y, inputs_at(t), d))

    def solve(carry):
        start, y0, d = carry
        event = None
        if events:  # one condition, the earliest of the events: each oriented to fall through zero at
            # its crossing, among those armed at the start (on the side they cross from). (diffrax
            # locates several events crossed in one of its steps together, at a time that is none of
            # theirs; this locates the first, and the others apply with it only if crossed by then.)
            before = conditions(start, y0, inputs_at(start), d)
            signs = {name: {"falling": 1.0, "rising": -1.0}.get(way, jnp.where(before[name] < 0.0, -1.0, 1.0))
                     for name, way in events.items()}
            armed = {name: signs[name] * before[name] > 0.0 for name in events}

            def earliest(t, y, args, **_):
                values = conditions(t, y, inputs_at(t), args)
                first = functools.reduce(jnp.minimum, [jnp.where(armed[name], signs[name] * values[name], jnp.inf)
                                                       for name in events])
                return jnp.where(jnp.isfinite(first), first, 1.0)
            # bisection within diffrax's step (which brackets the crossing): robust where a crossing is
            # nearly a tangency (a dead point at an event's position), where Newton stalls; flip: it
            # falls through zero (no bracket check, whose host callback would keep the compiled run
            # out of the persistent cache)
            event = diffrax.Event(earliest, root_finder=optx.Bisection(rtol=0.0, atol=EVENT_TIME_TOLERANCE_S,
                                                                       flip=True), direction=False)
        # throw=False: a failed solve (too many steps) gives NaN states, which the run reports as a
        # divergence, instead of a host callback that would keep the run out of the persistent cache
        solution = diffrax.diffeqsolve(term, solver, start, end_s, step_s, y0, args=d, event=event,
                                       stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol),
                                       saveat=diffrax.SaveAt(t1=True), throw=False,
                                       adjoint=adjoint)
        # a failed solve gives NaN states; a bisection that ran out of steps has its interval at the
        # time's resolution already (its other test, |condition| < atol, fails where the condition
        # is steep: a speed's at a dead point), so its event stands
        bisected = solution.result == diffrax.RESULTS.promote(optx.RESULTS.nonlinear_max_steps_reached)
        okay = diffrax.is_okay(solution.result) | bisected
        stop, y = solution.ts[-1], jnp.where(okay, solution.ys[-1], jnp.nan)
        if events:  # the events crossed by then apply, just past the crossing (an Euler step of twice
            # the tolerance), so that the next solve starts beyond it; with them the one located
            happened = jnp.asarray(solution.event_mask)
            nudge = jnp.where(happened, jnp.minimum(2.0 * EVENT_TIME_TOLERANCE_S, end_s - stop), 0.0)
            y, stop = y + nudge * derivative(stop, y, inputs_at(stop), d), stop + nudge
            after = conditions(stop, y, inputs_at(stop), d)
            ahead = jnp.stack([jnp.where(armed[name], signs[name] * after[name], jnp.inf) for name in events])
            located = jnp.argmin(ahead)
            y, d = apply_events(effects, events, stop, y, d, inputs_at(stop),
                                {name: happened & ((ahead[i] <= 0.0) | (located == i))
                                 for i, name in enumerate(events)})
        return stop, y, d

    # one solve in the compiled program, run again after each event (static bounds: reverse-differentiable)
    carry = jax.lax.fori_loop(0, 1 + (max_events if events else 0),
                              lambda _, c: jax.lax.cond((c[0] < end_s) & jnp.isfinite(c[1]).all(), solve,
                                                        lambda c: c, c),  # a diverged state is not solved on
                              (jnp.asarray(time_s, dtype=float), x, discrete))
    return carry[1], carry[2]
