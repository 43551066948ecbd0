"""Heat-release analysis of a cylinder-pressure trace: the inverse problem of the crank-angle cylinder.

From the pressure p(α) of one cycle and the cylinder's volume V(α):

- the apparent (net) heat-release rate of a single zone, dQ/dα = κ/(κ-1) p dV/dα + 1/(κ-1) V dp/dα
  (Heywood 1988 section 9.2.2; the first law with the wall heat and crevices left in), with κ a
  constant, κ(T) of air at the gas's mean temperature T = pV/(mR), κ(T, x) of the burning
  charge, its burned share x following the heat released, or (from the trace alone) κ going from
  the compression's polytropic exponent to the late expansion's as the charge burns;
- the mass fraction burned of Rassweiler & Withers (SAE 380139): the pressure rise of each step
  beyond the polytropic one, Δp_c = p_{i+1} - p_i (V_i/V_{i+1})^n, referred to one volume and
  summed;
- checks of the trace: the polytropic exponent of its compression, the pegging offset (the constant
  that makes a piezoelectric sensor's relative trace an absolute one, p + Δ = C V^-n on the
  compression) and the TDC offset (the shift of the crank-angle scale that makes the late
  compression release no heat);
- Wiebe parameters fitted to a burn profile (optimistix's Levenberg-Marquardt), the test that the
  analysis recovers the burn a simulated trace was made with.

Pressure derivatives are central differences of the sampled trace (the data have no other).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..physics import combustion, gas


def apparent_heat_release_rate_j_rad(angles_rad, pressure_pa, volume_m3, heat_capacity_ratio):
    """dQ/dα = κ/(κ-1) p dV/dα + 1/(κ-1) V dp/dα on the samples (central differences; κ a number
    or one per sample)."""
    kappa = heat_capacity_ratio
    pressure_slope = jnp.gradient(pressure_pa, angles_rad)
    volume_slope = jnp.gradient(volume_m3, angles_rad)
    return kappa / (kappa - 1.0) * pressure_pa * volume_slope + volume_m3 * pressure_slope / (kappa - 1.0)


def mean_temperature_k(pressure_pa, volume_m3, mass_kg, gas_constant_j_kgk):
    """The zone's mean temperature T = pV/(mR) (Kiencke & Nielsen eq. 2.1)."""
    return pressure_pa * volume_m3 / (mass_kg * gas_constant_j_kgk)


def temperature_heat_capacity_ratio(pressure_pa, volume_m3, mass_kg, charge: gas.IdealGas | None = None):
    """κ(T) of the charge (air by default) at the mean temperature of each sample."""
    charge = charge or gas.air()
    temperature = mean_temperature_k(pressure_pa, volume_m3, mass_kg, charge.gas_constant_j_kgk)
    return gas.heat_capacity_ratio(charge, jnp.clip(temperature, charge.t_min_k, charge.t_max_k))


def burning_heat_capacity_ratio(pressure_pa, volume_m3, mass_kg, burned_gas_frac, fresh: gas.IdealGas,
                                burned: gas.IdealGas):
    """κ(T, x) of a charge whose mass share x is burned gas (eq. 2.28's mass-weighted c_p and c_v), at
    its mean temperature T = pV/(m R(x)): the κ model of Gatowski et al. (SAE 841359), whose κ falls
    as the charge burns and heats."""
    from ..physics import single_zone

    share = jnp.clip(burned_gas_frac, 0.0, 1.0)
    temperature = mean_temperature_k(pressure_pa, volume_m3, mass_kg,
                                     single_zone.mixture_gas_constant_j_kgk(fresh, burned, share))
    low, high = max(fresh.t_min_k, burned.t_min_k), min(fresh.t_max_k, burned.t_max_k)
    return single_zone.mixture_heat_capacity_ratio(fresh, burned, share, jnp.clip(temperature, low, high))


def cumulative_j(angles_rad, rate_per_rad):
    """∫ rate dα from the first sample, by the trapezoidal rule (along the last axis)."""
    steps = 0.5 * (rate_per_rad[..., 1:] + rate_per_rad[..., :-1]) * jnp.diff(angles_rad)
    return jnp.concatenate([jnp.zeros_like(rate_per_rad[..., :1]), jnp.cumsum(steps, axis=-1)], axis=-1)


def rassweiler_withers_burned_frac(pressure_pa, volume_m3, polytropic_exponent, reference_volume_m3):
    """Mass fraction burned at each sample: Σ Δp_c V_i/V_ref, Δp_c = p_{i+1} - p_i (V_i/V_{i+1})^n,
    normalised by its final value (Rassweiler & Withers 1938)."""
    rise = pressure_pa[1:] - pressure_pa[:-1] * (volume_m3[:-1] / volume_m3[1:]) ** polytropic_exponent
    referred = jnp.concatenate([jnp.zeros(1), jnp.cumsum(rise * volume_m3[:-1] / reference_volume_m3)])
    return referred / referred[-1]


def polytropic_exponent(pressure_pa, volume_m3, mask):
    """The n of p V^n = const fitted (least squares on log p against log V) where ``mask`` holds."""
    x, y = jnp.log(volume_m3), jnp.log(pressure_pa)
    weight = jnp.asarray(mask, float)
    count = weight.sum()
    mean_x, mean_y = (weight * x).sum() / count, (weight * y).sum() / count
    slope = (weight * (x - mean_x) * (y - mean_y)).sum() / (weight * (x - mean_x) ** 2).sum()
    return -slope


def pegging_offset_pa(pressure_pa, volume_m3, exponent, mask):
    """The offset Δ that makes p + Δ = C V^-n on the samples where ``mask`` holds (least squares):
    what a relative (piezoelectric) trace needs added to be absolute."""
    weight = jnp.asarray(mask, float)
    basis = jnp.stack([volume_m3 ** -exponent, -jnp.ones_like(volume_m3)], axis=-1) * weight[:, None]
    solution, *_ = jnp.linalg.lstsq(basis, pressure_pa * weight)
    return solution[1]


#: how far a TDC offset is looked for, either way (3 °CA)
TDC_SEARCH_RAD = 0.05235987755982988


def tdc_offset_rad(angles_rad, pressure_pa, volume_of_angle, heat_capacity_ratio, window_rad,
                   search_rad=TDC_SEARCH_RAD):
    """The shift δ of the trace's crank-angle scale (its TDC lies at δ on it) that makes the
    compression in ``window_rad`` (late compression, before ignition) release the least heat:
    δ minimising Σ (dQ/dα)² there, found in ±``search_rad`` (scipy's bounded Brent). A motored
    compression's heat loss biases it by a fraction of a degree (the thermodynamic loss angle)."""
    from scipy.optimize import minimize_scalar

    inside = np.asarray((angles_rad >= window_rad[0]) & (angles_rad <= window_rad[1]))

    @jax.jit
    def released(shift):
        rate = apparent_heat_release_rate_j_rad(angles_rad, pressure_pa, volume_of_angle(angles_rad - shift),
                                                heat_capacity_ratio)
        return jnp.sum(jnp.where(inside, rate, 0.0) ** 2)
    found = minimize_scalar(lambda s: float(released(s)), bounds=(-search_rad, search_rad), method="bounded",
                            options={"xatol": 1e-7})
    return float(found.x)


def fit_wiebe(angles_rad, burned_frac, start_rad, duration_rad, shape, completeness=combustion.COMPLETENESS_999):
    """(start, duration, shape) of the Wiebe function closest to a burn profile (least squares on
    the samples, Levenberg-Marquardt from the guess given), the completeness factor held."""
    import optimistix as optx

    def residuals(x, _):
        return combustion.wiebe_burned_frac(angles_rad, x[0], x[1], x[2], completeness) - burned_frac
    guess = jnp.array([start_rad, duration_rad, shape], dtype=float)
    solution = optx.least_squares(residuals, optx.LevenbergMarquardt(rtol=1e-12, atol=1e-14), guess, max_steps=400)
    return tuple(float(v) for v in solution.value)


#: the crank angles a trace's heat release is analysed over: -60° to 120° after firing TDC
ANALYSED_WINDOW_RAD = (-1.0471975511965976, 2.0943951023931953)
#: the window of the compression a trace's polytropic exponent, pegging and TDC are checked on
COMPRESSION_WINDOW_RAD = (-1.7453292519943295, -0.6981317007977318)  # -100° to -40° before firing TDC


#: the window of the late expansion (after the burn, before the exhaust valve opens) whose
#: polytropic exponent the default κ goes to: 90° to 120° after firing TDC
EXPANSION_WINDOW_RAD = (1.5707963267948966, 2.0943951023931953)
#: passes of the κ models that follow the burn: κ from the heat released so far, the heat from κ
KAPPA_PASSES = 3


def blended_heat_capacity_ratio(angles_rad, pressure_pa, volume_m3, compression_exponent, expansion_exponent):
    """κ = n_c + x (n_e - n_c): the compression's polytropic exponent n_c before the burn, the late
    expansion's n_e after it, and between them as the share x of the heat released so far (from
    the κ of the pass before, n_c first). With κ the local polytropic exponent the compression and
    the late expansion release no heat: what their κ leaves out (κ falling with temperature and
    with the burned gas, the walls' heat) is lumped into the two exponents, which the trace alone
    gives (no mass, no gas properties)."""
    kappa = compression_exponent
    for _ in range(KAPPA_PASSES):
        heat = cumulative_j(angles_rad, apparent_heat_release_rate_j_rad(angles_rad, pressure_pa, volume_m3, kappa))
        share = jnp.clip((heat - heat[0]) / (jnp.max(heat) - heat[0]), 0.0, 1.0)
        kappa = compression_exponent + share * (expansion_exponent - compression_exponent)
    return kappa


def _burning_kappa(angles_rad, pressure_pa, volume_m3, mass_kg, fuel_name: str):
    """κ of :func:`burning_heat_capacity_ratio` with the burned gas the fuel burnt so far makes,
    (1 + L_st) Q(α)/H_u (its air with it), Q(α) the apparent heat from the κ of the pass before
    (air's κ(T) first)."""
    from ..physics import fuels

    burning = fuels.fuel(fuel_name)
    fresh, burned = gas.air(), fuels.burned_gas(fuel_name)
    kappa = temperature_heat_capacity_ratio(pressure_pa, volume_m3, mass_kg, fresh)
    for _ in range(KAPPA_PASSES):
        heat = cumulative_j(angles_rad, apparent_heat_release_rate_j_rad(angles_rad, pressure_pa, volume_m3, kappa))
        share = (1.0 + burning.stoichiometric_afr_ratio) * (heat - heat[0]) / burning.lower_heating_value_j_kg / mass_kg
        kappa = burning_heat_capacity_ratio(pressure_pa, volume_m3, mass_kg, share, fresh, burned)
    return kappa


def analyse(angles_rad, pressure_pa, volume_of_angle, heat_capacity_ratio=None, trapped_mass_kg=None,
            window_rad=ANALYSED_WINDOW_RAD, compression_rad=COMPRESSION_WINDOW_RAD,
            peg: bool = False, fuel: str | None = None, expansion_rad=EXPANSION_WINDOW_RAD) -> dict:
    """The analysis of one cycle's trace (increasing crank angles from firing TDC, pressures) of a
    cylinder whose volume is ``volume_of_angle(α)``, over ``window_rad`` (default -60° to 120°):

    - ``compression_exponent``, ``pegging_offset_pa`` and ``tdc_offset_rad`` from the compression in
      ``compression_rad``; with ``peg`` the offset is added to the trace before the rest;
    - the apparent heat-release rate and its integral with κ given, or, with ``trapped_mass_kg``,
      κ(T) of air at the mean temperature, or with ``fuel`` too, κ(T, x) of the burning charge
      (:func:`burning_heat_capacity_ratio`); by default κ going from the compression's exponent to
      that of the expansion in ``expansion_rad`` (default 90° to 120°, which must follow the burn's
      end) as the charge burns (:func:`blended_heat_capacity_ratio`);
    - the Rassweiler-Withers mass fraction burned with the compression's exponent;
    - the burn points of both (:data:`~enginelab.physics.combustion.BURN_POINT_FRACS`), the peak
      pressure and its angle.

    Gives a dict of figures (``expansion_exponent`` too: NaN with no samples there) and of the arrays
    over the window (``angles_rad``, ``pressure_pa``, ``volume_m3``, ``heat_release_rate_j_rad``,
    ``heat_released_j``, ``burned_frac``, ``rassweiler_withers_frac``)."""
    angles, pressure = np.asarray(angles_rad, float), np.asarray(pressure_pa, float)
    volume = np.asarray(volume_of_angle(angles))
    compression = (angles >= compression_rad[0]) & (angles <= compression_rad[1])
    exponent = float(polytropic_exponent(pressure, volume, compression))
    offset = float(pegging_offset_pa(pressure, volume, exponent, compression))
    if peg:
        pressure = pressure + offset
        exponent = float(polytropic_exponent(pressure, volume, compression))
    inside = (angles >= window_rad[0]) & (angles <= window_rad[1])
    expansion = (angles >= expansion_rad[0]) & (angles <= expansion_rad[1])
    used = inside | compression | expansion
    if not (pressure[used] > 0.0).all():
        from ..errors import ParameterError, Problem

        first = int(np.flatnonzero(used & ~(pressure > 0.0))[0])
        raise ParameterError(Problem(f"pressure at {np.degrees(angles[first]):g}°", float(pressure[first]),
                                     "must be above 0 (absolute; a relative trace needs its pegging offset: --peg)"))
    a, p, v = angles[inside], pressure[inside], volume[inside]
    expansion_exponent = float(polytropic_exponent(pressure, volume, expansion)) if expansion.sum() > 1 else np.nan
    if trapped_mass_kg is not None and fuel is not None:
        kappa = _burning_kappa(a, p, v, trapped_mass_kg, fuel)
    elif trapped_mass_kg is not None:
        kappa = temperature_heat_capacity_ratio(p, v, trapped_mass_kg)
    elif heat_capacity_ratio is None:
        if not np.isfinite(expansion_exponent):
            from ..errors import ParameterError, Problem

            raise ParameterError(Problem("expansion window", f"{np.degrees(expansion_rad[0]):g}° to "
                                         f"{np.degrees(expansion_rad[1]):g}°", "must hold samples of the trace "
                                         "(the default κ needs the late expansion's polytropic exponent)"))
        kappa = blended_heat_capacity_ratio(a, p, v, exponent, expansion_exponent)
    else:
        kappa = heat_capacity_ratio
    rate = apparent_heat_release_rate_j_rad(a, p, v, kappa)
    heat = cumulative_j(a, rate)
    burned = (heat - heat[0]) / (jnp.max(heat) - heat[0])
    weighed = rassweiler_withers_burned_frac(p, v, exponent, float(v.min()))
    figures = {"compression_exponent": exponent, "expansion_exponent": expansion_exponent,
               "pegging_offset_pa": offset,
               "tdc_offset_rad": tdc_offset_rad(angles, pressure, volume_of_angle, exponent, compression_rad),
               "heat_released_j": float(jnp.max(heat) - heat[0]),
               "peak_pressure_pa": float(p.max()), "peak_pressure_angle_rad": float(a[np.argmax(p)])}
    for level in combustion.BURN_POINT_FRACS:
        name = f"{level * 100:g}".replace(".", "_")
        figures[f"ca{name}_rad"] = float(combustion.burn_angle_rad(a, burned, level))
        figures[f"rassweiler_withers_ca{name}_rad"] = float(combustion.burn_angle_rad(a, weighed, level))
    arrays = {"angles_rad": a, "pressure_pa": p, "volume_m3": v, "heat_release_rate_j_rad": np.asarray(rate),
              "heat_released_j": np.asarray(heat - heat[0]), "burned_frac": np.asarray(burned),
              "rassweiler_withers_frac": np.asarray(weighed)}
    return {"figures": figures, "arrays": arrays}


_TRACE_QUANTITIES = {"crank_angle": "rad", "angle": "rad", "pressure": "Pa"}
#: the highest cylinder pressure a trace may hold (no engine reaches 500 bar; a kPa trace labelled
#: bar would)
MAX_TRACE_PRESSURE_PA = 500e5
_TRACE_UNITS = {"deg": "deg", "rad": "rad", "pa": "Pa", "kpa": "kPa", "mpa": "MPa", "bar": "bar", "mbar": "mbar"}


def read_trace(path) -> tuple[np.ndarray, np.ndarray]:
    """(crank angles, pressures) in SI from a CSV file with a crank-angle column (``crank_angle_deg``,
    ``angle [deg]``) and a pressure column (``pressure_pa``, ``pressure [bar]``), checked row by row:
    finite, the angles strictly increasing."""
    from pathlib import Path

    from ..errors import DataError, ParameterError, Problem
    from ..io.columns import not_finite, not_increasing, read_text_file, unit_columns

    path = Path(path)
    where = f"trace {path.name}"
    values = read_text_file(path, "trace", lambda handle: unit_columns(
        handle, where, _TRACE_QUANTITIES, ("pressure",), "crank_angle_deg, pressure_bar", _TRACE_UNITS))
    angle = values.get("crank_angle", values.get("angle"))
    if angle is None:
        raise DataError(f"{where}: needs a crank_angle column with its unit in the header (e.g. crank_angle_deg)")
    problems = not_finite(where, {"crank angle": angle, "pressure": values["pressure"]})
    if not problems:
        problems = not_increasing(where, "crank angle", np.degrees(angle), "°")  # in the degrees of a trace
    if not problems and angle.size < 10:
        raise DataError(f"{where}: needs at least 10 rows, has {angle.size}")
    if not problems and values["pressure"].max() > MAX_TRACE_PRESSURE_PA:
        problems = [Problem(f"{where} row {int(np.argmax(values['pressure'])) + 2}", float(values["pressure"].max()),
                            f"pressure above {MAX_TRACE_PRESSURE_PA / 1e5:g} bar: check the unit in the header")]
    if problems:
        raise ParameterError(problems)
    return angle, values["pressure"]
