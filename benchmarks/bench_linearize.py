"""Exact linearisation by automatic differentiation against python-control's finite differences.

si-2l (eight states, full ECU, a wall film of 7.5e-5 kg) at its steady state at 1500 rpm, and
cng-4hf1 (six states) at 1500 rpm and 150 N·m. enginelab's candidate is its compiled
``jacfwd`` of the rates (A and B together, one call). The baseline is ``control.linearize`` (forward
differences with its fixed absolute step of 1e-6) on a NonlinearIOSystem whose right-hand side is
the best there is: for si-2l the numba transcription of ``handwritten_si2l.py``, for cng-4hf1
(which has none) enginelab's own rates compiled with ``jax.jit``.

Each is scored against a tight reference: central differences of the same rates with a step of
1e-3 of each variable's size, extrapolated twice (Richardson, error of order h⁶, about 1e-11 of
the largest entry of its row here). A complex step would be tighter, but the models' clips and
minima are not defined for complex numbers. Errors are per entry, relative to the largest
entry of its row (so that a round-off value beside a large one does not count as a 100 % error).
Columns on a kink (si-2l and cng-4hf1 sit at λ = 1, the corner of min(fuel, air / L_st)) have
no derivative to score; :func:`enginelab.analysis.operating_point.linearize` reports them with both
one-sided columns, and they are left out here.
"""

from __future__ import annotations

import warnings

import control
import jax
import jax.numpy as jnp
import numpy as np
from bench_engine import _alternate

from enginelab import presets
from enginelab.analysis.operating_point import _evaluated, linearize, trim

import handwritten_si2l
from harness import Measurement

REPEATS = 30
SPEED_RAD_S = 1500 * np.pi / 30


def _trimmed(name: str, free: str, fixed: dict, overrides: dict | None = None):
    """(preset, its parameters with ``overrides``, the steady state at 1500 rpm with ``free`` moved)."""
    engine = presets.load(name)
    params = engine.system.params_from_dict(overrides or {}, base=engine.params)
    others = {k: v for k, v in engine.operating_point.items() if k != free}
    point = trim(engine.system, params, {engine.signals["speed"]: SPEED_RAD_S}, [free],
                 {**others, **fixed}, guess={free: engine.operating_point[free]})
    return engine, params, point


def _reference(rates, z0: np.ndarray) -> np.ndarray:
    """∂rates/∂z by central differences at steps h, h/2, h/4 (h = 1e-3 of each variable's size)
    extrapolated twice (Richardson)."""
    size = np.where(np.abs(z0) > 0, np.abs(z0), 1.0)
    columns = []
    for j in range(z0.size):
        def central(h, j=j):
            step = np.zeros_like(z0)
            step[j] = h
            return (rates(z0 + step) - rates(z0 - step)) / (2 * h)
        h = 1e-3 * size[j]
        d1, d2, d4 = central(h), central(h / 2), central(h / 4)
        r1, r2 = (4 * d2 - d1) / 3, (4 * d4 - d2) / 3
        columns.append((16 * r2 - r1) / 15)
    return np.stack(columns, axis=1)


def _error(jacobian: np.ndarray, reference: np.ndarray, smooth: np.ndarray) -> float:
    """Largest |entry - reference| over the smooth columns, relative to the largest reference
    entry of its row."""
    scale = np.max(np.abs(reference[:, smooth]), axis=1, keepdims=True)
    scale = np.where(scale > 0, scale, 1.0)
    return float(np.max(np.abs(jacobian[:, smooth] - reference[:, smooth]) / scale))


def _rates(engine, params, point):
    """The rates as a function of z = (states, inputs), inputs in the preset's order."""
    names, inputs = engine.system.states, list(engine.operating_point)

    def rates(z):
        x, u = z[:len(names)], z[len(names):]
        return _evaluated(engine.system, params, dict(zip(names, x)), point.discrete,
                          {**point.inputs, **dict(zip(inputs, u))})[0]
    z0 = np.array([point.states[n] for n in names] + [point.inputs[n] for n in inputs])
    return rates, z0


def _case(engine, params, point, baseline_rates, label: str, baseline_label: str, film: str | None = None,
          matrix: bool = True):
    """The whole Jacobian's error and time (``matrix``) and, with ``film``, the speed's entry for
    the film mass."""
    names, inputs = engine.system.states, list(engine.operating_point)
    rates, z0 = _rates(engine, params, point)
    x0, u0 = z0[:len(names)], z0[len(names):]
    jacobian = jax.jit(jax.jacfwd(rates))
    ours = np.asarray(jacobian(jnp.asarray(z0)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = linearize(engine.system, params, point, inputs, [engine.signals["speed"]])
    smooth = np.array([name not in model.kinks for name in (*names, *inputs)])
    io = control.nlsys(lambda t, x, u, p: baseline_rates(x, u), None, states=len(names), inputs=len(inputs),
                       outputs=len(names))
    linearized = control.linearize(io, x0, u0)
    theirs = np.hstack([linearized.A, linearized.B])
    reference = _reference(lambda z: np.asarray(baseline_rates(z[:len(names)], z[len(names):])), z0)
    ours_s, theirs_s = _alternate(lambda: np.asarray(jacobian(z0)), lambda: control.linearize(io, x0, u0), REPEATS)
    kinked = f" (columns on a kink left out: {', '.join(model.kinks)})" if model.kinks else ""
    rows = [] if not matrix else [Measurement(
        f"{label}: A and B ({len(names)}×{len(names) + len(inputs)}), one Jacobian",
        f"jit(jacfwd) {ours_s * 1e3:.3f} ms, error {_error(ours, reference, smooth):.1e}",
        f"control.linearize ({baseline_label}) {theirs_s * 1e3:.3f} ms, error {_error(theirs, reference, smooth):.1e}"
        + kinked, theirs_s / ours_s)]
    if film:
        speed, j = names.index(engine.signals["speed"]), names.index(film)
        step = f"its step of 1e-6 kg is {1e-6 / point.states[film]:.1%} of the film"
        if film in model.kinks:  # no derivative: the two sides, and the side a forward step sees
            below, above = (side[speed] for side in model.kinks[film])
            rows.append(Measurement(
                f"{label}: A[speed, film mass] (film {point.states[film]:.2e} kg), on the λ corner",
                f"reported as a kink: {below:.4g} below, {above:.4g} above (jacfwd alone: {ours[speed, j]:.4g})",
                f"control.linearize {theirs[speed, j]:.4g}, the side above, unannounced ({step}); ratio: it over "
                "that side's slope", theirs[speed, j] / above))
        else:
            rows.append(Measurement(
                f"{label}: A[speed, film mass] (film {point.states[film]:.2e} kg)",
                f"jacfwd {ours[speed, j]:.4g}, reference {reference[speed, j]:.4g}",
                f"control.linearize {theirs[speed, j]:.4g} ({step}); ratio: it over the reference",
                theirs[speed, j] / reference[speed, j]))
    return rows


def _batch(engine, params, point, baseline_rates, points: int = 100) -> Measurement:
    """Jacobians at ``points`` states about the operating point (±1 % each, seeded), one vmapped
    call against a loop of control.linearize."""
    names, inputs = engine.system.states, list(engine.operating_point)
    rates, z0 = _rates(engine, params, point)
    rng = np.random.default_rng(11)
    zs = z0 * (1 + 0.01 * rng.uniform(-1, 1, (points, z0.size)))
    jacobians = jax.jit(jax.vmap(jax.jacfwd(rates)))
    jacobians(jnp.asarray(zs)).block_until_ready()
    io = control.nlsys(lambda t, x, u, p: baseline_rates(x, u), None, states=len(names), inputs=len(inputs),
                       outputs=len(names))
    ours_s, theirs_s = _alternate(lambda: np.asarray(jacobians(zs)),
                                  lambda: [control.linearize(io, z[:len(names)], z[len(names):]) for z in zs], 5)
    return Measurement(f"si-2l: A and B at {points} states about the operating point, one vmapped call",
                       f"jit(vmap(jacfwd)) {ours_s * 1e3:.2f} ms ({ours_s / points * 1e6:.1f} µs a Jacobian)",
                       f"a loop of control.linearize (numba rhs), {theirs_s * 1e3:.1f} ms", theirs_s / ours_s)


def run() -> list[Measurement]:
    rows = []
    for target in (0.95, 1.0):  # rich, off the λ corner; and on it, where the preset's loop holds λ
        si, params, point = _trimmed("si-2l", "crankshaft.load_torque_nm", {}, {"ecu.target_lambda_ratio": target})
        p = handwritten_si2l.parameters(params)
        cut = float(point.discrete["ecu.fuel_cut_frac"])
        order = [list(si.operating_point).index(n) for n in handwritten_si2l.INPUT_NAMES]

        def numba_rates(x, u, order=order, cut=cut, p=p):
            return handwritten_si2l.rhs(0.0, np.asarray(x, float), *(float(u[i]) for i in order), cut, p)
        # on the corner, smooth columns near it are not (a central difference straddles it): the
        # whole Jacobian is scored off it only
        rows += _case(si, params, point, numba_rates, f"si-2l at 1500 rpm, λ {target:g}", "numba rhs",
                      film="film.film_mass_kg", matrix=target != 1.0)
        if target != 1.0:
            rows.append(_batch(si, params, point, numba_rates))
    cng, params, point = _trimmed("cng-4hf1", "idle.pedal_angle_rad", {"crankshaft.load_torque_nm": 150.0})
    rates, _ = _rates(cng, params, point)
    n = len(cng.system.states)
    compiled = jax.jit(lambda x, u: rates(jnp.concatenate([x, u])))

    def jax_rates(x, u):
        return np.asarray(compiled(jnp.asarray(x, float), jnp.asarray(u, float)))
    assert n == len(point.states)
    return rows + _case(cng, params, point, jax_rates, "cng-4hf1 at 1500 rpm and 150 N·m", "jit-compiled JAX rhs")


if __name__ == "__main__":
    for m in run():
        print(m)
