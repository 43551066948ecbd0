"""Driveline: gearbox, final drive and torque converter.

Gearbox, Luo et al. eq. 5-6: T_i - J dN_i/dt = T_o / i_g and N_i = N_o i_g, here with the gear's
losses as an efficiency η on the power that flows through it (T_o = η i_g (T_i - J dN_i/dt) when the
engine drives, T_o = i_g (T_i - J dN_i/dt) / η when the wheels drive the engine). A final drive is
the same with its own ratio.

Torque converter, steady characteristics (not Luo's: Eriksson & Nielsen, Modeling and Control of
Engines and Drivelines, 2014, section 14.8): the pump absorbs T_P = C(ν) ω_P², C the capacity factor
over the speed ratio ν = ω_T/ω_P, and the turbine gives T_T = μ(ν) T_P, μ the torque ratio.

Torque converter, dynamic. Luo et al. eq. 3-4 are the laws of motion of the pump and the turbine
with their fluid:

    M_DP = M_HP + ρ F_Py dQ/dt + (J_P + J_Py) dω_P/dt                          (3)
    M_DT = M_HT - ρ F_Ty dQ/dt - (J_T + J_Ty) dω_T/dt                          (4)

M_D the dynamic torques on the pump and turbine shafts, M_H the hydraulic torques, Q the
circulation flow, F_Py and F_Ty shape factors of the flow channels, J_P, J_T the wheels' and J_Py,
J_Ty their fluid's inertias (the seed's text loses the sign before eq. 4's inertia term; minus, a
turbine's torque on its shaft less what accelerates it, is the reading here). What is implemented:

- the flow terms ±ρ F dQ/dt as printed;
- not the inertia terms: they multiply the shafts' own accelerations, so J_P + J_Py belongs to the
  engine's inertia and J_T + J_Ty to the gearbox input's, which carry them;
- M_HP, M_HT and Q, for which Luo gives no law, by assumption: M_HP = ρ R² ω_P Q (Euler's
  turbomachine equation for the pump, the swirl at its inlet neglected; R its outlet radius),
  M_HT = μ(ν) M_HP (the steady torque ratio), and Q following its steady value
  Q_ss = C(ν) ω_P/(ρ R²) with a time constant τ_Q, so that M_HP settles to the steady C(ν) ω_P².

Shifts of an automatic gearbox, clutch to clutch: in the torque phase the input stays locked to
one gear while the torque passes from the off-going gear's clutch to the on-coming one's; in the
inertia phase one clutch slips and brings the input's speed from one gear's to the other's
(Kulkarni, Shim & Zhang, Shift dynamics and control of dual-clutch transmissions, Mechanism and
Machine Theory 42, 2007, section 3). Which comes first depends on the power's direction: an
upshift under drive hands the torque over first, a downshift under drive changes the speed first.

"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .interpolation import curve, curve_of, linear_pieces

#: highest pump speed the converter's steady point is looked for below, rad/s above the turbine's
PUMP_SEARCH_RAD_S = 2000.0


def gearbox_input_speed_rad_s(output_speed_rad_s, ratio):
    """N_i = N_o i_g (Luo eq. 6)."""
    return output_speed_rad_s * ratio


def gearbox_output_torque_nm(input_torque_nm, input_acceleration_rad_s2, ratio, efficiency_frac, inertia_kg_m2):
    """T_o = i_g (T_i - J dN_i/dt) (Luo eq. 5) times η when power flows to the output, divided by η
    when it flows back (a coasting vehicle turning the engine)."""
    return with_efficiency_nm(ratio * (input_torque_nm - inertia_kg_m2 * input_acceleration_rad_s2), efficiency_frac)


def gearbox_input_torque_nm(output_torque_nm, output_acceleration_rad_s2, ratio, efficiency_frac,
                            inertia_kg_m2):
    """Luo eq. 5 worked back: the input torque for an output torque T_o at the output's
    acceleration, with the input side's inertia J reflected to the output (J i², as the forward
    vehicle carries it in its inertial mass) and the efficiency on the power's way:
    T_i = T/(i η) when power flows to the output, T η/i when back, T = T_o + J i² dN_o/dt."""
    through = output_torque_nm + inertia_kg_m2 * ratio ** 2 * output_acceleration_rad_s2
    return jnp.where(through >= 0.0, through / (ratio * efficiency_frac), through * efficiency_frac / ratio)


def with_efficiency_nm(through_torque_nm, efficiency_frac):
    """A loss-free gearbox's output torque with the efficiency η on the power's direction: times η
    when power flows to the output, divided by η when it flows back."""
    return jnp.where(through_torque_nm >= 0.0, through_torque_nm * efficiency_frac, through_torque_nm / efficiency_frac)


def converter_speed_ratio(pump_speed_rad_s, turbine_speed_rad_s):
    """ν = ω_T / ω_P, the pump's speed held at least 1 rad/s (an engine at rest)."""
    return turbine_speed_rad_s / jnp.maximum(pump_speed_rad_s, 1.0)


def converter_torque_ratio(pump_speed_rad_s, turbine_speed_rad_s, ratio_nodes, torque_ratio_nodes):
    """μ(ν) while the pump drives (ν ≤ 1), 1 when the turbine does."""
    nu = converter_speed_ratio(pump_speed_rad_s, turbine_speed_rad_s)
    return jnp.where(nu <= 1.0, curve(nu, ratio_nodes, torque_ratio_nodes), 1.0)


def converter_torques_nm(pump_speed_rad_s, turbine_speed_rad_s, ratio_nodes, capacity_nodes_nm_s2,
                         torque_ratio_nodes):
    """(T_P, T_T) of a torque converter: T_P = C(ν) ω_P², T_T = μ(ν) T_P with ν = ω_T/ω_P ≤ 1
    (Eriksson & Nielsen section 14.8). When the turbine turns faster (ν > 1, the wheels driving the
    engine) the turbine works as the pump: T_P = T_T = -C(1/ν) ω_T², the coupling's torque ratio
    being 1. The curves are held at their ends; the converter carries nothing at rest."""
    return _converter_torques_nm(pump_speed_rad_s, turbine_speed_rad_s,
                                 linear_pieces(ratio_nodes, capacity_nodes_nm_s2),
                                 linear_pieces(ratio_nodes, torque_ratio_nodes))


def _converter_torques_nm(pump_speed_rad_s, turbine_speed_rad_s, capacity_pieces, torque_ratio_pieces):
    """:func:`converter_torques_nm` with its curves as :func:`~enginelab.physics.interpolation.linear_pieces`."""
    pump, turbine = jnp.maximum(pump_speed_rad_s, 0.0), jnp.maximum(turbine_speed_rad_s, 0.0)
    driving = pump >= turbine
    faster, slower = jnp.maximum(pump, turbine), jnp.minimum(pump, turbine)
    nu = slower / jnp.maximum(faster, 1e-9)
    magnitude = curve_of(nu, capacity_pieces) * faster ** 2
    pump_torque = jnp.where(driving, magnitude, -magnitude)
    return pump_torque, jnp.where(driving, curve_of(nu, torque_ratio_pieces), 1.0) * pump_torque


def steady_pump_speed_rad_s(turbine_speed_rad_s, turbine_torque_nm, lowest_rad_s, ratio_nodes,
                            capacity_nodes_nm_s2, torque_ratio_nodes, searched=True):
    """The pump speed at which a converter's steady characteristics (:func:`converter_torques_nm`,
    Eriksson & Nielsen section 14.8) give ``turbine_torque_nm`` at this turbine speed: μ(ν) C(ν) ω_P²
    = T_T with ν = ω_T/ω_P when the pump drives (T_T > 0), the reversed flow's -C(ω_P/ω_T) ω_T² when
    the wheels drive the engine (T_T < 0). T_T rises with ω_P throughout, so the root is found by
    bisection (optimistix) between ``lowest_rad_s`` and ω_T + :data:`PUMP_SEARCH_RAD_S`, to 1e-9
    rad/s; a torque outside that bracket gives its end. Where ``searched`` is false the search is
    skipped and ``lowest_rad_s`` returned (a single run then pays for the searches it needs only).
    Element-wise over arrays."""
    import optimistix as optx  # only here: importing it costs a command-line run that needs no converter

    pieces = linear_pieces(ratio_nodes, capacity_nodes_nm_s2), linear_pieces(ratio_nodes, torque_ratio_nodes)
    leaves, structure = jax.tree.flatten(pieces)

    def search(turbine, torque, lowest, *leaves):
        def residual(pump, _):
            return _converter_torques_nm(pump, turbine, *jax.tree.unflatten(structure, leaves))[1] - torque
        # the residual rises through zero (flip=False): no bracket check, whose host callback would
        # keep the compiled run out of the persistent cache
        solver = optx.Bisection(rtol=0.0, atol=1e-9, flip=False)
        return optx.root_find(residual, solver, turbine, throw=False,
                              options={"lower": lowest, "upper": turbine + PUMP_SEARCH_RAD_S}).value

    def one(turbine, torque, lowest, wanted, *leaves):  # one point, its curves too (a batch may vary them)
        return jax.lax.cond(wanted, search, lambda *_: lowest + 0.0 * turbine, turbine, torque, lowest, *leaves)
    return jnp.vectorize(one)(turbine_speed_rad_s, turbine_torque_nm, lowest_rad_s, searched, *leaves)


def handover_ratio(from_ratio, to_ratio, handed_over_frac):
    """The torque ratio of a gearbox in its torque phase, T_o/T_i = i_from + f (i_to - i_from),
    with a share f of the input torque carried by the on-coming gear's clutch (slipping, or
    locked with the off-going one slipping) and the rest by the off-going gear's."""
    return from_ratio + handed_over_frac * (to_ratio - from_ratio)


def inertia_phase_torques_nm(input_torque_nm, inertia_kg_m2, input_acceleration_rad_s2, from_ratio, to_ratio):
    """(T_c, T_o) in the inertia phase: the slipping clutch carries T_c = T_i - J dN_i/dt, so that
    the input's speed changes at the rate asked for (Luo eq. 5 for the free input shaft), and
    T_o = i T_c. A clutch between two gears' speeds can only pass torque from the faster side to
    the slower: T_c ≥ 0 goes through the gear of the smaller ratio, T_c < 0 through the larger."""
    clutch = input_torque_nm - inertia_kg_m2 * input_acceleration_rad_s2
    ratio = jnp.where(clutch >= 0.0, jnp.minimum(from_ratio, to_ratio), jnp.maximum(from_ratio, to_ratio))
    return clutch, ratio * clutch


def circulation_rate_m3_s2(flow_m3_s, pump_torque_nm, pump_speed_rad_s, turbine_speed_rad_s, density_kg_m3,
                           radius_m, time_constant_s):
    """dQ/dt = (Q_ss - Q) / τ_Q with Q_ss = M_P / (ρ R² ω) from the steady torque M_P of
    :func:`converter_torques_nm`, ω the faster of pump and turbine (the turbine pumps when the
    wheels drive the engine, and the flow then runs the other way)."""
    steady = pump_torque_nm / (density_kg_m3 * radius_m ** 2 * _driving_speed_rad_s(pump_speed_rad_s,
                                                                                  turbine_speed_rad_s))
    return (steady - flow_m3_s) / time_constant_s


def circulation_torque_nm(flow_m3_s, pump_speed_rad_s, turbine_speed_rad_s, density_kg_m3, radius_m):
    """M_H = ρ R² ω Q: the hydraulic torque that the circulation Q carries (Euler's equation)."""
    return density_kg_m3 * radius_m ** 2 * _driving_speed_rad_s(pump_speed_rad_s, turbine_speed_rad_s) * flow_m3_s


def _driving_speed_rad_s(pump_speed_rad_s, turbine_speed_rad_s):
    return jnp.maximum(jnp.maximum(pump_speed_rad_s, turbine_speed_rad_s), 1.0)
