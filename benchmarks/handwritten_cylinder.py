"""The crank-angle single-zone cylinder of :mod:`enginelab.components.cylinder_cycle`, transcribed to numba: the
baselines' best form of its right-hand side (per radian of crank angle), and a hand-written fixed
RK4 loop, the limit row. Only a premixed (SI) cylinder with a single Wiebe function and no pin
offset. The limit row's error against the reference equals enginelab's at the same steps (3.3e-5 at
1 °CA): the two are one model (Woschni as Heywood eq. 12.19 with the motored temperature carried as
the 14th state, the start of combustion latched from it at the ignition angle)."""

from __future__ import annotations

import math

import numba
import numpy as np

from enginelab.components import cylinder_cycle as cc
from enginelab.physics import fuels, gas

T_REF = gas.REFERENCE_TEMPERATURE_K
FOUR_PI = 4.0 * math.pi
C2_CLOSED, C2_OPEN, C3 = 2.28, 6.18, 3.24e-3

# the parameter vector
(BORE, RADIUS, ROD, RATIO, IN_D, IN_N, IN_LIFT, IN_OPEN, IN_CLOSE, EX_D, EX_N, EX_LIFT, EX_OPEN, EX_CLOSE, CD,
 LAMINAR, T_HEAD, T_PISTON, T_LINER, HEAT, SHARE, START, DURATION, SHAPE, COMPLETE, DURATION_SCALE, T_ACT,
 DELAY_RATIO, SPEED, P_IN, T_IN, P_EX, T_EX, IGNITION, LAMBDA, LHV, AFR, R_FRESH, R_BURNED, T_MID_FRESH,
 T_MID_BURNED, IVC, EVO) = range(43)
COUNT = 43


def parameters(model: cc.CylinderModel, p: cc.CylinderParams, c: cc.CycleConditions):
    """(parameter vector, fresh gas coefficients [2, 7], burned gas coefficients [2, 7])."""
    assert model.premixed and len(p.wiebe_share_frac) == 1 and p.pin_offset_m == 0.0, "not transcribed"
    fresh, burned = model.gases()
    fuel = fuels.fuel(model.fuel)
    v = np.zeros(COUNT)
    scale = float(cc.duration_scale_ratio(p, c))
    for index, value in ((BORE, p.bore_m), (RADIUS, p.stroke_m / 2), (ROD, p.rod_length_m),
                         (RATIO, p.compression_ratio), (IN_D, p.intake_valve_diameter_m),
                         (IN_N, p.intake_valve_count), (IN_LIFT, p.intake_max_lift_m),
                         (IN_OPEN, p.intake_opens_rad), (IN_CLOSE, p.intake_closes_rad),
                         (EX_D, p.exhaust_valve_diameter_m), (EX_N, p.exhaust_valve_count),
                         (EX_LIFT, p.exhaust_max_lift_m), (EX_OPEN, p.exhaust_opens_rad),
                         (EX_CLOSE, p.exhaust_closes_rad), (CD, p.valve_discharge_coefficient_ratio),
                         (LAMINAR, p.valve_laminar_pressure_ratio), (T_HEAD, p.head_temperature_k),
                         (T_PISTON, p.piston_temperature_k), (T_LINER, p.liner_temperature_k),
                         (HEAT, p.heat_transfer_ratio), (SHARE, p.wiebe_share_frac[0]), (START, p.wiebe_start_rad[0]),
                         (DURATION, p.wiebe_duration_rad[0]), (SHAPE, p.wiebe_shape_ratio[0]),
                         (COMPLETE, p.wiebe_completeness_ratio), (DURATION_SCALE, scale),
                         (T_ACT, p.ignition_activation_temperature_k), (DELAY_RATIO, p.ignition_delay_ratio),
                         (SPEED, c.speed_rad_s), (P_IN, c.intake_pressure_pa), (T_IN, c.intake_temperature_k),
                         (P_EX, c.exhaust_pressure_pa), (T_EX, c.exhaust_temperature_k), (IGNITION, c.ignition_rad),
                         (LAMBDA, c.lambda_ratio), (LHV, fuel.lower_heating_value_j_kg),
                         (AFR, fuel.stoichiometric_afr_ratio), (R_FRESH, float(fresh.gas_constant_j_kgk)),
                         (R_BURNED, float(burned.gas_constant_j_kgk)), (T_MID_FRESH, fresh.t_mid_k),
                         (T_MID_BURNED, burned.t_mid_k), (IVC, float(cc.in_cycle_rad(p.intake_closes_rad))),
                         (EVO, float(cc.in_cycle_rad(p.exhaust_opens_rad)))):
        v[index] = value
    coefficients = [np.stack([np.asarray(g.coefficients_low), np.asarray(g.coefficients_high)])
                    for g in (fresh, burned)]
    return v, coefficients[0], coefficients[1]


@numba.njit(cache=True)
def _cp_h(a, t_mid, t):
    """(cp/R, h/R) of NASA-7 coefficients at T."""
    c = a[0] if t < t_mid else a[1]
    cp = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * c[4])))
    h = t * (c[0] + t * (c[1] / 2 + t * (c[2] / 3 + t * (c[3] / 4 + t * c[4] / 5)))) + c[5]
    return cp, h


@numba.njit(cache=True)
def _sensible(a, t_mid, r, t):
    """(cp, cv, h_s, u_s) at T, J/kg."""
    cp, h = _cp_h(a, t_mid, t)
    _, h_ref = _cp_h(a, t_mid, T_REF)
    h_s = r * (h - h_ref)
    return r * cp, r * cp - r, h_s, h_s - r * t


@numba.njit(cache=True)
def _psi(ratio, g):
    a = ratio ** (1.0 / g)
    return math.sqrt(2.0 * g / (g - 1.0) * a * (a - ratio))


@numba.njit(cache=True)
def _flow_function(ratio, g, laminar):
    critical = (2.0 / (g + 1.0)) ** (g / (g - 1.0))
    ratio = max(ratio, critical)
    if ratio <= laminar:
        return _psi(ratio, g)
    at_switch = _psi(laminar, g)
    a = laminar ** (1.0 / g)
    slope = g / (g - 1.0) * ((1.0 / g) * a / laminar * (2.0 * a - laminar) - a) / at_switch
    width = 1.0 - laminar
    secant, steep = at_switch / width, -slope
    s = 1.0 - ratio
    return s * (0.5 * (3.0 * secant - steep) + 0.5 * (steep - secant) * (s / width) ** 2)


@numba.njit(cache=True)
def _lift(angle, opens, closes, max_lift):
    duration = closes - opens
    phase = (angle - opens) % FOUR_PI
    return max_lift * math.sin(math.pi * phase / duration) ** 2 if phase < duration else 0.0


@numba.njit(cache=True)
def _geometry(angle, v):
    r, rod, bore = v[RADIUS], v[ROD], v[BORE]
    lateral = r * math.sin(angle)
    axial = math.sqrt(rod * rod - lateral * lateral)
    travel = rod + r - r * math.cos(angle) - axial
    slope = r * (math.sin(angle) + math.cos(angle) * lateral / axial)
    area = math.pi * bore * bore / 4.0
    clearance = area * 2.0 * r / (v[RATIO] - 1.0)
    return clearance + area * travel, area * slope, travel, area, clearance


@numba.njit(cache=True)
def _stream(area, v, p_port, t_port, b_port, p, t, b, fresh, burned):
    """(fresh, burned, enthalpy) per radian through a valve, positive inwards."""
    inward = p_port >= p
    b_up, t_up = (b_port, t_port) if inward else (b, t)
    cpa, _, ha, _ = _sensible(fresh, v[T_MID_FRESH], v[R_FRESH], t_up)
    cpb, _, hb, _ = _sensible(burned, v[T_MID_BURNED], v[R_BURNED], t_up)
    r_up = (1.0 - b_up) * v[R_FRESH] + b_up * v[R_BURNED]
    cp = (1.0 - b_up) * cpa + b_up * cpb
    kappa = cp / (cp - r_up)
    p_high, p_low = (p_port, p) if inward else (p, p_port)
    rate = v[CD] * area * p_high / math.sqrt(r_up * t_up) * _flow_function(p_low / p_high, kappa, v[LAMINAR])
    rate = (rate if inward else -rate) / v[SPEED]
    return (1.0 - b_up) * rate, b_up * rate, ((1.0 - b_up) * ha + b_up * hb) * rate


@numba.njit(cache=True)
def rhs(angle, x, latched, v, fresh, burned):
    """The 14 rates of :data:`enginelab.components.cylinder_cycle.STATES` per radian."""
    m_a, m_b, t = x[0], x[1], x[2]
    mass = m_a + m_b
    b = m_b / mass
    volume, dvolume, travel, area, clearance = _geometry(angle, v)
    pressure = mass * ((1.0 - b) * v[R_FRESH] + b * v[R_BURNED]) * t / volume
    speed = v[SPEED]
    in_area = v[IN_N] * math.pi * v[IN_D] * _lift(angle, v[IN_OPEN], v[IN_CLOSE], v[IN_LIFT])
    ex_area = v[EX_N] * math.pi * v[EX_D] * _lift(angle, v[EX_OPEN], v[EX_CLOSE], v[EX_LIFT])
    ia, ib, ih = _stream(in_area, v, v[P_IN], v[T_IN], 0.0, pressure, t, b, fresh, burned)
    ea, eb, eh = _stream(ex_area, v, v[P_EX], v[T_EX], 1.0, pressure, t, b, fresh, burned)
    start = latched[4]
    duration = v[DURATION] * v[DURATION_SCALE]
    u = max(angle - (start + v[START]), 0.0) / duration
    power = u ** v[SHAPE] if u > 0.0 else 0.0
    burn = v[SHARE] * v[COMPLETE] * (v[SHAPE] + 1.0) / duration * power * math.exp(-v[COMPLETE] * power * u)
    fuel = latched[0] / (1.0 + v[LAMBDA] * v[AFR]) * min(1.0, v[LAMBDA]) * burn
    burned_rate = (1.0 + v[AFR]) * fuel
    closed = v[IVC] <= angle < v[EVO]
    t_m = x[13]
    motored = latched[1] * latched[2] / volume * t_m / latched[3]
    mean_speed = 2.0 * v[RADIUS] * speed / math.pi
    c2 = C2_CLOSED if closed else C2_OPEN
    c3 = C3 if (closed and angle >= start) else 0.0
    displaced = area * 2.0 * v[RADIUS]
    w = c2 * mean_speed + c3 * displaced * latched[3] / (latched[1] * latched[2]) * (pressure - motored)
    h = v[HEAT] * 3.26 * v[BORE] ** -0.2 * (pressure / 1000.0) ** 0.8 * t ** -0.55 * max(w, 0.0) ** 0.8
    liner = math.pi * v[BORE] * (clearance / area + travel)
    wall = h * (area * (t - v[T_HEAD]) + area * (t - v[T_PISTON]) + liner * (t - v[T_LINER])) / speed
    heat = v[LHV] * fuel
    energy = heat - wall - pressure * dvolume + ih + eh
    fresh_rate, burned_total = ia + ea - burned_rate, ib + eb + burned_rate
    _, cva, _, ua = _sensible(fresh, v[T_MID_FRESH], v[R_FRESH], t)
    _, cvb, _, ub = _sensible(burned, v[T_MID_BURNED], v[R_BURNED], t)
    out = np.empty(14)
    out[0], out[1] = fresh_rate, burned_total
    out[2] = (energy - ua * fresh_rate - ub * burned_total) / (m_a * cva + m_b * cvb)
    outflow = max(-(ea + eb), 0.0)
    out[3], out[4], out[5], out[6], out[7] = pressure * dvolume, wall, heat, ih, eh
    out[8], out[9], out[10], out[11], out[12] = ia + ib, ea + eb, fuel, outflow * t, outflow
    out[13] = -(_charge_kappa(t_m, latched, v, fresh, burned) - 1.0) * t_m * dvolume / volume
    return out


@numba.njit(cache=True)
def _charge_kappa(t, latched, v, fresh, burned):
    """κ(T) of the charge latched at IVC (its burned share from m = p V/(R_b T) + m_a (1 - R_a/R_b))."""
    burned_kg = (latched[1] * latched[2] / latched[3] - latched[0] * v[R_FRESH]) / v[R_BURNED]
    b = min(max(burned_kg / (latched[0] + burned_kg), 0.0), 1.0)
    cpa, _, _, _ = _sensible(fresh, v[T_MID_FRESH], v[R_FRESH], t)
    cpb, _, _, _ = _sensible(burned, v[T_MID_BURNED], v[R_BURNED], t)
    cp = (1.0 - b) * cpa + b * cpb
    return cp / (cp - ((1.0 - b) * v[R_FRESH] + b * v[R_BURNED]))


@numba.njit(cache=True)
def start_of_combustion(t_m, volume, latched, v, fresh, burned):
    """The ignition angle plus ω τ_id at the motored state of the ignition angle, T_m carried on
    from ``volume`` by one trapezoidal step along the isentrope (as enginelab's)."""
    target = _geometry(v[IGNITION], v)[0]
    log_ratio = math.log(target / volume)
    first = 1.0 - _charge_kappa(t_m, latched, v, fresh, burned)
    guess = t_m * math.exp(first * log_ratio)
    t_ign = t_m * math.exp(0.5 * (first + 1.0 - _charge_kappa(guess, latched, v, fresh, burned)) * log_ratio)
    p_ign = latched[1] * latched[2] / target * t_ign / latched[3]
    delay = v[DELAY_RATIO] * 0.44e-3 * math.exp(v[T_ACT] / t_ign) * (p_ign / 1e5) ** -1.19
    return v[IGNITION] + v[SPEED] * delay


@numba.njit(cache=True)
def latch(angle, x, latched, v, fresh, burned):
    """(states, latched values) after a step (as enginelab's ``_latch``): the IVC values and the
    motored temperature followed until IVC, held (and integrated) after; the start of combustion
    foreseen from the motored temperature until the ignition angle, held after."""
    volume = _geometry(angle, v)[0]
    out = latched.copy()
    if angle <= v[IVC]:
        mass = x[0] + x[1]
        b = x[1] / mass
        out[0] = x[0]
        out[1] = mass * ((1.0 - b) * v[R_FRESH] + b * v[R_BURNED]) * x[2] / volume
        out[2], out[3] = volume, x[2]
        x = x.copy()
        x[13] = x[2]
    if angle <= v[IGNITION]:
        out[4] = start_of_combustion(x[13], volume, out, v, fresh, burned)
    return x, out


@numba.njit(cache=True)
def rk4_cycle(x, latched, start, steps, v, fresh, burned):
    """One cycle of ``steps`` fixed RK4 steps from ``start``, the latch updated after each step:
    the states at every step's end [steps + 1, 14] and the latched values at the end."""
    h = FOUR_PI / steps
    history = np.empty((steps + 1, 14))
    history[0] = x
    for i in range(steps):
        a = start + i * h
        k1 = rhs(a, x, latched, v, fresh, burned)
        k2 = rhs(a + h / 2, x + h / 2 * k1, latched, v, fresh, burned)
        k3 = rhs(a + h / 2, x + h / 2 * k2, latched, v, fresh, burned)
        k4 = rhs(a + h, x + h * k3, latched, v, fresh, burned)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        x, latched = latch(a + h, x, latched, v, fresh, burned)
        history[i + 1] = x
    return history, latched
