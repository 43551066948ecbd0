"""A crank-angle-resolved single-zone cylinder over the full four-stroke cycle.

One cylinder between an intake and an exhaust port, resolved in crank angle α (0 at firing top
dead centre, the cycle from -360° to 360°): the component :class:`Cylinder`, driven by a crank
angle and speed, run by the core's :class:`~enginelab.core.simulation.Simulation` in crank angle
(fixed Runge-Kutta steps, :func:`integrate`):

- crank-slider volume (:mod:`.physics.kinematics`, Kiencke & Nielsen eq. 3.3);
- intake and exhaust valves as compressible orifices (Arifin eq. 8-11) whose effective area is
  C_D π D L(α), the lift L = L_max sin²(π (α - α_open)/(α_close - α_open)) while open;
- the single-zone first law of fresh charge and burned gas (:mod:`.physics.single_zone`) with
  temperature-dependent properties (NASA polynomials, or constant ones for validation);
- Woschni's wall heat transfer (:mod:`.physics.heat_transfer`) to head, piston and liner, each at
  its own temperature, the reference state latched at inlet valve closing (IVC);
- a Wiebe burn (single, double or triple, Luo et al. eq. 1-2) that starts an ignition delay
  (Kiencke & Nielsen eq. 3.20, at the motored pressure and temperature of the ignition angle) after
  the spark or the start of injection, its durations scaled with speed by the flame-speed law of
  Figure 3.8. A premixed (SI) charge burns the fuel trapped at IVC (as much as its air can burn);
  a CI engine burns the fuel injected per cycle.

The ports are reservoirs at fixed states: gas the cylinder pushes back into the intake returns as
fresh charge at the intake's state (the assumption of Cantera's ``ic_engine`` example too).

Several cycles run from residual gas at exhaust conditions at -360° (:func:`run_cycles`, on a
dynamometer that holds the speed); the last one is the result, and whether its start state
repeated that of the cycle before says if the run settled.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import jax
import jax.numpy as jnp
import numpy as np

from ..core import settling
from ..core.component import Component
from ..core.periodic import periodic_steady_state
from ..core.results import Result
from ..core.simulation import Simulation
from ..core.system import System
from ..params import Params, param, problems_where
from ..physics import combustion, gas, heat_transfer, kinematics, single_zone, torque
from ..physics.four_stroke import CYCLE_ANGLE_RAD
from ..physics.fuels import burned_gas
from ..physics.fuels import fuel as fuel_named
from .dynamometer import Dynamometer, DynamometerParams

#: the cycle's first angle: gas-exchange top dead centre, 360° before firing TDC
CYCLE_START_RAD = -CYCLE_ANGLE_RAD / 2.0
#: a run has settled when the mass and temperature at its last cycle's start differ from the cycle
#: before's by less than this, relative
SETTLED_CHANGE_RATIO = 1e-3
#: the periodic cycle is found to this change of its scaled start state from one cycle to the next
PERIODIC_TOLERANCE = 1e-5
#: how far inside the closed part of the cycle (after IVC, before EVO) an ignition is kept when it
#: is found or controlled, rad (about 3°)
IGNITION_MARGIN_RAD = 0.05
#: angles closer than this are one (the crank angle is integrated, and rounds)
ANGLE_TOLERANCE_RAD = 1e-9


def _deg(value):
    return math.radians(value)


class CylinderParams(Params):
    """Geometry, valves, walls and burn of one cylinder. The defaults are an illustrative 2.0 L
    four-cylinder SI engine's cylinder (bore 86 mm, stroke 86 mm, ε 10): typical values, not a
    measured engine."""

    bore_m: float = param(0.086, doc="cylinder bore B", gt=0.0)
    stroke_m: float = param(0.086, doc="stroke, twice the crank radius (with a pin offset the piston travels a "
                            "little more)", gt=0.0)
    rod_length_m: float = param(0.1435, doc="connecting-rod length l, centre to centre", gt=0.0)
    compression_ratio: float = param(10.0, doc="geometric compression ratio ε", gt=1.0)
    pin_offset_m: float = param(0.0, doc="piston-pin offset e from the crank axis")
    intake_valve_diameter_m: float = param(0.033, doc="intake valve (inner seat) diameter", gt=0.0)
    intake_valve_count: float = param(2.0, doc="intake valves per cylinder", ge=1.0)
    intake_max_lift_m: float = param(0.009, doc="intake valve's maximum lift (0: always closed)", ge=0.0)
    intake_opens_rad: float = param(_deg(-372.0), doc="intake valve opening (IVO), from firing TDC")
    intake_closes_rad: float = param(_deg(-132.0), doc="intake valve closing (IVC), from firing TDC")
    exhaust_valve_diameter_m: float = param(0.028, doc="exhaust valve (inner seat) diameter", gt=0.0)
    exhaust_valve_count: float = param(2.0, doc="exhaust valves per cylinder", ge=1.0)
    exhaust_max_lift_m: float = param(0.008, doc="exhaust valve's maximum lift (0: always closed)", ge=0.0)
    exhaust_opens_rad: float = param(_deg(132.0), doc="exhaust valve opening (EVO), from firing TDC")
    exhaust_closes_rad: float = param(_deg(372.0), doc="exhaust valve closing (EVC), from firing TDC")
    valve_discharge_coefficient_ratio: float = param(0.6, doc="discharge coefficient C_D on the curtain area π D L",
                                                     gt=0.0, le=1.0)
    valve_laminar_pressure_ratio: float = param(0.9, doc="pressure ratio above which valve flow is continued "
                                                "linearly to zero (the flow's slope at equal pressures, kept finite "
                                                "so that 1 °CA steps stay stable)", gt=0.5, lt=1.0, tunable=False)
    head_temperature_k: float = param(500.0, doc="cylinder-head wall temperature (illustrative)", gt=0.0)
    piston_temperature_k: float = param(550.0, doc="piston-crown temperature (illustrative)", gt=0.0)
    liner_temperature_k: float = param(420.0, doc="liner temperature (illustrative)", gt=0.0)
    heat_transfer_ratio: float = param(1.0, doc="factor on Woschni's coefficient (0: adiabatic)", ge=0.0)
    wiebe_share_frac: tuple = param((1.0,), doc="share of the fuel each Wiebe function burns", ge=0.0, le=1.0)
    wiebe_start_rad: tuple = param((0.0,), doc="each Wiebe function's start after the start of combustion")
    wiebe_duration_rad: tuple = param((_deg(50.0),), doc="each Wiebe function's duration at the reference speed",
                                      gt=0.0)
    wiebe_shape_ratio: tuple = param((2.0,), doc="each Wiebe function's shape exponent m", ge=0.0)
    wiebe_completeness_ratio: float = param(combustion.COMPLETENESS_999, doc="Wiebe's a: 1 - e^-a burnt at the end "
                                            "of a duration (6.908: 99.9 %)", gt=0.0)
    reference_speed_rad_s: float = param(2000 * math.pi / 30, doc="speed at which the Wiebe durations hold", gt=0.0)
    burning_velocity_m_s: float = param(1.0, doc="flame's burning velocity v_l (Kiencke & Nielsen 3.1.5: about "
                                        "1 m/s; 0: durations constant in crank angle)", ge=0.0)
    transport_ratio: float = param(2.0, doc="flame transport velocity over mean piston speed, k of v = v_l + k S̄_p "
                                   "(illustrative)", ge=0.0)
    ignition_activation_temperature_k: float = param(combustion.KIENCKE_ACTIVATION_TEMPERATURE_K,
                                                     doc="T_a of the ignition delay τ = 0.44 ms e^(T_a/T) "
                                                     "(p/1 bar)^-1.19", ge=0.0)
    friction_constant_pa: float = param(0.97e5, doc="friction mep's constant c_0 (default: Barnes-Moss, Heywood "
                                        "1988 ch. 13)", ge=0.0)
    friction_linear_pa: float = param(0.15e5, doc="friction mep per 1000 rpm, c_1", ge=0.0)
    friction_quadratic_pa: float = param(0.05e5, doc="friction mep per (1000 rpm)², c_2", ge=0.0)
    friction_peak_pressure_ratio: float = param(0.0, doc="friction mep per unit of peak pressure, Chen & Flynn's "
                                                "B (0 for the Barnes-Moss SI form)", ge=0.0)
    oscillating_mass_kg: float = param(0.55, doc="reciprocating mass per cylinder: piston, rings, pin and the "
                                       "rod's share (illustrative)", ge=0.0)
    ignition_delay_ratio: float = param(1.0, doc="factor on the correlation's ignition delay (0: the burn starts at "
                                        "the ignition angle)", ge=0.0)

    def check(self):
        """Valve timings within one cycle, the Wiebe tables of one length, the rod longer than the
        crank and the offset."""
        problems = []
        count = len(self.wiebe_share_frac)
        for name in ("wiebe_start_rad", "wiebe_duration_rad", "wiebe_shape_ratio"):
            if len(getattr(self, name)) != count:
                problems += problems_where(name, len(getattr(self, name)), True,
                                           f"must have one entry per Wiebe function ({count}, as wiebe_share_frac)")
        problems += problems_where("wiebe_share_frac", sum(self.wiebe_share_frac), sum(self.wiebe_share_frac) > 1.0,
                                   "must add up to at most 1 (the fuel burnt)")
        problems += problems_where("rod_length_m", self.rod_length_m,
                                   self.rod_length_m <= self.stroke_m / 2.0 + abs(self.pin_offset_m),
                                   "must exceed the crank radius plus the pin offset ({limit:g} m)",
                                   self.stroke_m / 2.0 + abs(self.pin_offset_m))
        for valve in ("intake", "exhaust"):
            opens, closes = getattr(self, f"{valve}_opens_rad"), getattr(self, f"{valve}_closes_rad")
            problems += problems_where(f"{valve}_closes_rad", closes,
                                       np.logical_or(closes <= opens, closes - opens >= CYCLE_ANGLE_RAD),
                                       "must follow the opening within one cycle (720°)")
        return problems


class CycleConditions(Params):
    """The operating point of a cycle: speed, port states, and what the engine is given."""

    speed_rad_s: float = param(2000 * math.pi / 30, doc="engine speed ω", gt=0.0)
    intake_pressure_pa: float = param(1.0e5, doc="intake port pressure", gt=0.0)
    intake_temperature_k: float = param(300.0, doc="intake port temperature", gt=0.0)
    exhaust_pressure_pa: float = param(1.05e5, doc="exhaust port pressure", gt=0.0)
    exhaust_temperature_k: float = param(900.0, doc="exhaust port temperature (of gas flowing back)", gt=0.0)
    ambient_pressure_pa: float = param(1.0e5, doc="pressure under the piston p_0 (crankcase)", gt=0.0)
    ignition_rad: float = param(_deg(-25.0), doc="spark (SI) or start of injection (CI), from firing TDC")
    lambda_ratio: float = param(1.0, doc="air-fuel equivalence ratio λ of a premixed (SI) charge", gt=0.0)
    fuel_per_cycle_kg: float = param(0.0, doc="fuel injected per cycle (CI)", ge=0.0)
    burn_delay_rad: float = param(0.0, doc="this cycle's burn starting later than its Wiebe starts say "
                                  "(cycle-to-cycle variation)")
    burn_duration_ratio: float = param(1.0, doc="this cycle's burn lasting this factor of its Wiebe durations "
                                       "(cycle-to-cycle variation)", gt=0.0)


@dataclasses.dataclass(frozen=True)
class CylinderModel:
    """What a cylinder burns and how its gas is described: the fuel (by name), premixed (SI) or
    injected (CI), and the gases: air and the fuel's burned gas with temperature-dependent
    properties, or, with ``constant_heat_capacity_ratio`` κ, both the air standard's constant-property
    gas (to validate against the ideal cycles' closed forms)."""

    fuel: str = "gasoline"
    premixed: bool = True
    constant_heat_capacity_ratio: float | None = None

    def gases(self) -> tuple[gas.IdealGas, gas.IdealGas]:
        """(fresh charge, burned gas)."""
        return _gases(self)


@functools.cache
def _gases(model: CylinderModel) -> tuple[gas.IdealGas, gas.IdealGas]:
    with jax.ensure_compile_time_eval():  # concrete arrays, kept from one trace to the next
        if model.constant_heat_capacity_ratio is not None:
            standard = gas.constant_property_gas(model.constant_heat_capacity_ratio)
            return standard, standard
        return gas.air(), burned_gas(model.fuel)


#: the integrated states, in the order of the state vector
STATES = ("fresh_kg", "burned_kg", "temperature_k", "work_j", "wall_heat_j", "fuel_heat_j", "intake_enthalpy_j",
          "exhaust_enthalpy_j", "intake_mass_kg", "exhaust_mass_kg", "fuel_burned_kg", "outflow_temperature_kg_k",
          "outflow_kg", "motored_temperature_k")
#: the states that are integrals over the run (work, heats, flows), not the gas's state
INTEGRALS = STATES[3:-1]
#: the states that carry over from one cycle to the next: the gas's (the integrals restart; the
#: motored temperature and the latched values follow the cylinder until IVC)
CARRIED = ("fresh_kg", "burned_kg", "temperature_k")
#: values latched at inlet valve closing: the fresh charge trapped and Woschni's reference state;
#: and, latched at the ignition angle, the start of combustion that follows from the motored state
#: there (:func:`start_of_combustion_rad`)
LATCHED = ("trapped_fresh_kg", "ivc_pressure_pa", "ivc_volume_m3", "ivc_temperature_k", "start_of_combustion_rad")
_S = {name: i for i, name in enumerate(STATES)}
_L = {name: i for i, name in enumerate(LATCHED)}


def _valve_lift_m(angle_rad, opens_rad, closes_rad, max_lift_m):
    """L_max sin²(π φ/Δ) for φ = (α - α_open) mod 720° inside the opening Δ, 0 outside."""
    duration = closes_rad - opens_rad
    phase = jnp.mod(angle_rad - opens_rad, CYCLE_ANGLE_RAD)
    return jnp.where(phase < duration, max_lift_m * jnp.sin(jnp.pi * phase / duration) ** 2, 0.0)


def in_cycle_rad(angle_rad):
    """The angle moved into the cycle's window [-360°, 360°)."""
    return jnp.mod(angle_rad - CYCLE_START_RAD, CYCLE_ANGLE_RAD) + CYCLE_START_RAD


def _geometry(p: CylinderParams):
    radius = p.stroke_m / 2.0
    return dict(bore_m=p.bore_m, crank_radius_m=radius, rod_length_m=p.rod_length_m, pin_offset_m=p.pin_offset_m)


def displaced_volume_m3(p: CylinderParams):
    """V_h = A_p × the piston's travel from TDC to BDC."""
    g = _geometry(p)
    return kinematics.piston_area_m2(p.bore_m) * kinematics.stroke_m(g["crank_radius_m"], g["rod_length_m"],
                                                                        g["pin_offset_m"])


def volume_m3(angle_rad, p: CylinderParams):
    """The cylinder's volume at crank angle α (Kiencke & Nielsen eq. 3.3)."""
    g = _geometry(p)
    return kinematics.cylinder_volume_m3(angle_rad, g["bore_m"], g["crank_radius_m"], g["rod_length_m"],
                                         p.compression_ratio, g["pin_offset_m"])


def motored_charge(model: CylinderModel, latched):
    """(fresh, burned, burned share) of the charge latched at IVC: its burned share is what of the
    trapped mass m = p V/(R_b T) + m_a (1 - R_a/R_b) (eq. 2.1) is not fresh."""
    fresh, burned = model.gases()
    pressure, volume, temperature = (latched[_L[name]] for name in ("ivc_pressure_pa", "ivc_volume_m3",
                                                                    "ivc_temperature_k"))
    fresh_kg = latched[_L["trapped_fresh_kg"]]
    burned_kg = (pressure * volume / temperature - fresh_kg * fresh.gas_constant_j_kgk) / burned.gas_constant_j_kgk
    return fresh, burned, jnp.clip(burned_kg / (fresh_kg + burned_kg), 0.0, 1.0)


def motored_state(model: CylinderModel, volume_m3, latched):
    """(p_m, T_m) in closed form: the charge latched at IVC (:func:`motored_charge`) compressed
    isentropically to ``volume_m3`` with its temperature-dependent properties (a Newton solve,
    :func:`~enginelab.physics.heat_transfer.motored_state`): the pressure and temperature of the
    closed, adiabatic cylinder unfired. The cylinder itself carries T_m as its state
    ``motored_temperature_k`` (:func:`motored_pressure_pa`), which agrees with this to its
    integration's error; this form serves what looks ahead from IVC (the ignition solve of
    :mod:`~enginelab.analysis.cylinder_maps`)."""
    return heat_transfer.motored_state(volume_m3, latched[_L["ivc_pressure_pa"]], latched[_L["ivc_volume_m3"]],
                                       latched[_L["ivc_temperature_k"]],
                                       single_zone.mixture_gas(*motored_charge(model, latched)))


def motored_pressure_pa(volume_m3, x, latched):
    """Woschni's p_m from the cylinder's state: the charge latched at IVC at the motored
    temperature T_m it carries (state ``motored_temperature_k``, integrated along the isentrope
    from IVC, :func:`~enginelab.physics.heat_transfer.motored_temperature_rate_k_rad`), p_m = m R T_m/V."""
    return heat_transfer.motored_pressure_pa(x[_S["motored_temperature_k"]], volume_m3, latched[_L["ivc_pressure_pa"]],
                                             latched[_L["ivc_volume_m3"]], latched[_L["ivc_temperature_k"]])


def _start_after_delay_rad(p: CylinderParams, c: CycleConditions, pressure_pa, temperature_k):
    delay = p.ignition_delay_ratio * combustion.ignition_delay_s(temperature_k, pressure_pa,
                                                                 p.ignition_activation_temperature_k)
    return c.ignition_rad + combustion.delay_angle_rad(delay, c.speed_rad_s)


def start_of_combustion_rad(model: CylinderModel, p: CylinderParams, c: CycleConditions, latched):
    """The ignition angle plus ω τ_id, τ_id (eq. 3.20) at the motored state of the ignition angle,
    foreseen from the state latched at IVC in closed form (:func:`motored_state`). A run latches the
    same from its own motored state as it reaches the ignition angle (:func:`_latch`)."""
    pressure, temperature = motored_state(model, volume_m3(c.ignition_rad, p), latched)
    return _start_after_delay_rad(p, c, pressure, temperature)


def _start_from_motored_rad(model: CylinderModel, p: CylinderParams, c: CycleConditions, volume, x, latched):
    """:func:`start_of_combustion_rad` from the motored temperature T_m the cylinder carries at
    ``volume`` (the ignition angle's, or a step before it), carried on to the ignition angle's
    volume without iteration (:func:`~enginelab.physics.heat_transfer.motored_temperature_at_volume_k`)."""
    ignition_volume = volume_m3(c.ignition_rad, p)
    fresh, burned, share = motored_charge(model, latched)
    temperature = heat_transfer.motored_temperature_at_volume_k(
        x[_S["motored_temperature_k"]], volume, ignition_volume,
        lambda t: single_zone.mixture_heat_capacity_ratio(fresh, burned, share, t))
    pressure = heat_transfer.motored_pressure_pa(temperature, ignition_volume, latched[_L["ivc_pressure_pa"]],
                                                 latched[_L["ivc_volume_m3"]], latched[_L["ivc_temperature_k"]])
    return _start_after_delay_rad(p, c, pressure, temperature)


def duration_scale_ratio(p: CylinderParams, c: CycleConditions):
    """Δα(ω)/Δα(ω_ref) of the flame-speed law (Figure 3.8); 1 with no burning velocity."""
    def duration(speed):
        return combustion.burn_duration_rad(speed, p.stroke_m, 1.0, p.burning_velocity_m_s, p.transport_ratio)
    return duration(c.speed_rad_s) / duration(p.reference_speed_rad_s)


def signals(model: CylinderModel, p: CylinderParams, c: CycleConditions, angle_rad, x, latched) -> dict:
    """Everything about the cylinder at crank angle α in state x with the IVC values ``latched``:
    its pressure, volume, flows and heat rates, and the rates of the states (``rates``)."""
    fresh, burned = model.gases()
    fuel = fuel_named(model.fuel)
    g = _geometry(p)
    speed = c.speed_rad_s
    fresh_kg, burned_kg, temperature = x[_S["fresh_kg"]], x[_S["burned_kg"]], x[_S["temperature_k"]]
    mass = fresh_kg + burned_kg
    burned_frac = burned_kg / mass
    volume = volume_m3(angle_rad, p)
    volume_slope = kinematics.cylinder_volume_slope_m3_rad(angle_rad, g["bore_m"], g["crank_radius_m"],
                                                           g["rod_length_m"], g["pin_offset_m"])
    pressure = mass * single_zone.mixture_gas_constant_j_kgk(fresh, burned, burned_frac) * temperature / volume

    def valve(prefix, port_pressure, port_temperature, port_burned_frac):
        lift = _valve_lift_m(angle_rad, getattr(p, f"{prefix}_opens_rad"), getattr(p, f"{prefix}_closes_rad"),
                             getattr(p, f"{prefix}_max_lift_m"))
        area = getattr(p, f"{prefix}_valve_count") * jnp.pi * getattr(p, f"{prefix}_valve_diameter_m") * lift
        return single_zone.valve_stream(area, p.valve_discharge_coefficient_ratio, port_pressure, port_temperature,
                                        port_burned_frac, pressure, temperature, burned_frac, fresh, burned, speed,
                                        p.valve_laminar_pressure_ratio)
    intake = valve("intake", c.intake_pressure_pa, c.intake_temperature_k, 0.0)
    exhaust = valve("exhaust", c.exhaust_pressure_pa, c.exhaust_temperature_k, 1.0)

    start = latched[_L["start_of_combustion_rad"]]
    scale = duration_scale_ratio(p, c) * c.burn_duration_ratio
    burn_rate = combustion.multi_wiebe_burn_rate_per_rad(
        angle_rad, p.wiebe_share_frac, tuple(start + c.burn_delay_rad + s for s in p.wiebe_start_rad),
        tuple(d * scale for d in p.wiebe_duration_rad), p.wiebe_shape_ratio, p.wiebe_completeness_ratio)
    fuel_kg = burnable_fuel_kg(model, c, latched[_L["trapped_fresh_kg"]])
    burn = single_zone.burn_stream(fuel_kg * burn_rate, fuel.lower_heating_value_j_kg, fuel.stoichiometric_afr_ratio,
                                   model.premixed)

    # closed from IVC to EVO (to within the angles' rounding: a step that ends at IVC closes there)
    closed = ((angle_rad >= in_cycle_rad(p.intake_closes_rad) - ANGLE_TOLERANCE_RAD)
              & (angle_rad < in_cycle_rad(p.exhaust_opens_rad) - ANGLE_TOLERANCE_RAD))
    motored = motored_pressure_pa(volume, x, latched)
    velocity = heat_transfer.woschni_velocity_m_s(
        kinematics.mean_piston_speed_m_s(p.stroke_m, speed), pressure, motored, displaced_volume_m3(p),
        latched[_L["ivc_temperature_k"]], latched[_L["ivc_pressure_pa"]], latched[_L["ivc_volume_m3"]],
        jnp.where(closed, heat_transfer.WOSCHNI_C1_CLOSED, heat_transfer.WOSCHNI_C1_GAS_EXCHANGE),
        jnp.where(closed & (angle_rad >= start), heat_transfer.WOSCHNI_C2_COMBUSTION, 0.0))
    coefficient = p.heat_transfer_ratio * heat_transfer.woschni_coefficient_w_m2k(p.bore_m, pressure, temperature,
                                                                                  velocity)
    travel = kinematics.piston_travel_m(angle_rad, g["crank_radius_m"], g["rod_length_m"], g["pin_offset_m"])
    area = kinematics.piston_area_m2(p.bore_m)
    liner = heat_transfer.chamber_surface_m2(p.bore_m, travel, kinematics.clearance_volume_m3(
        displaced_volume_m3(p), p.compression_ratio)) - 2.0 * area
    wall_heat = sum(heat_transfer.wall_heat_flow_w(coefficient, surface, temperature, wall) for surface, wall in (
        (area, p.head_temperature_k), (area, p.piston_temperature_k), (liner, p.liner_temperature_k))) / speed

    energy = burn.energy_j_rad - wall_heat - pressure * volume_slope + intake.energy_j_rad + exhaust.energy_j_rad
    fresh_rate = intake.fresh_kg_rad + exhaust.fresh_kg_rad + burn.fresh_kg_rad
    burned_rate = intake.burned_kg_rad + exhaust.burned_kg_rad + burn.burned_kg_rad
    exhaust_flow = exhaust.fresh_kg_rad + exhaust.burned_kg_rad
    outflow = jnp.maximum(-exhaust_flow, 0.0)
    rates = {
        "fresh_kg": fresh_rate, "burned_kg": burned_rate,
        "temperature_k": single_zone.temperature_rate_k_rad(fresh_kg, burned_kg, temperature, fresh, burned, energy,
                                                            fresh_rate, burned_rate),
        "work_j": pressure * volume_slope, "wall_heat_j": wall_heat, "fuel_heat_j": burn.energy_j_rad,
        "intake_enthalpy_j": intake.energy_j_rad, "exhaust_enthalpy_j": exhaust.energy_j_rad,
        "intake_mass_kg": intake.fresh_kg_rad + intake.burned_kg_rad, "exhaust_mass_kg": exhaust_flow,
        "fuel_burned_kg": fuel_kg * burn_rate, "outflow_temperature_kg_k": outflow * temperature,
        "outflow_kg": outflow,
        # along the charge's isentrope from IVC (reset to the gas's temperature at every step up to
        # IVC, :func:`_latch`), so that p_m needs no iteration
        "motored_temperature_k": heat_transfer.motored_temperature_rate_k_rad(
            x[_S["motored_temperature_k"]], volume, volume_slope,
            single_zone.mixture_heat_capacity_ratio(*motored_charge(model, latched), x[_S["motored_temperature_k"]]))}
    return {"pressure_pa": pressure, "volume_m3": volume, "temperature_k": temperature, "mass_kg": mass,
            "burned_mass_frac": burned_frac, "burn_rate_per_rad": burn_rate, "start_of_combustion_rad": start,
            "fuel_heat_rate_j_rad": burn.energy_j_rad, "wall_heat_rate_j_rad": wall_heat,
            "intake_flow_kg_rad": intake.fresh_kg_rad + intake.burned_kg_rad, "exhaust_flow_kg_rad": exhaust_flow,
            "heat_transfer_coefficient_w_m2k": coefficient,
            "rates": rates}


def _rate_vector(rates: dict):
    return jnp.stack([rates[name] for name in STATES])


def _latch(model: CylinderModel, p: CylinderParams, c: CycleConditions, angle_rad, x, latched):
    """(states, latched values) after a step to α. After the cycle's start and until IVC the IVC
    values follow the cylinder, and so does its motored temperature T_m (which from IVC on follows
    the charge's isentrope); from IVC on they hold, to the cycle's end (α in the cycle's window: its
    end, 360°, is the next one's start, where they still hold). The start of combustion follows the
    motored state foreseen at the ignition angle until the step that reaches it (so that the step
    across it has it from a step before at most), and holds from there."""
    fresh, burned = model.gases()
    mass = x[_S["fresh_kg"]] + x[_S["burned_kg"]]
    volume = volume_m3(angle_rad, p)
    frac = x[_S["burned_kg"]] / mass
    pressure = mass * single_zone.mixture_gas_constant_j_kgk(fresh, burned, frac) * x[_S["temperature_k"]] / volume
    now = jnp.stack(jnp.broadcast_arrays(x[_S["fresh_kg"]], pressure, volume, x[_S["temperature_k"]],
                                         latched[_L["start_of_combustion_rad"]]))
    begun = angle_rad > CYCLE_START_RAD + ANGLE_TOLERANCE_RAD
    follows = begun & (angle_rad <= in_cycle_rad(p.intake_closes_rad) + ANGLE_TOLERANCE_RAD)
    latched = jnp.where(follows, now, latched)
    x = x.at[_S["motored_temperature_k"]].set(jnp.where(follows, x[_S["temperature_k"]],
                                                        x[_S["motored_temperature_k"]]))
    foresees = begun & (angle_rad <= c.ignition_rad + ANGLE_TOLERANCE_RAD)
    start = _start_from_motored_rad(model, p, c, volume, x, latched)
    return x, latched.at[_L["start_of_combustion_rad"]].set(
        jnp.where(foresees, start, latched[_L["start_of_combustion_rad"]]))


def trapped_fuel_kg(model: CylinderModel, c: CycleConditions, fresh_kg):
    """The fuel in the cylinder's cycle: a premixed charge's share 1/(1 + λ L_st) of the fresh
    charge trapped (eq. 3.15), or the fuel a CI engine injects."""
    stoichiometric = fuel_named(model.fuel).stoichiometric_afr_ratio
    return fresh_kg / (1.0 + c.lambda_ratio * stoichiometric) if model.premixed else c.fuel_per_cycle_kg


def burnable_fuel_kg(model: CylinderModel, c: CycleConditions, fresh_kg):
    """The fuel that burns: as much as the trapped air can burn (a rich premixed charge burns the
    share λ of its fuel; an injected charge at most the trapped air over L_st)."""
    stoichiometric = fuel_named(model.fuel).stoichiometric_afr_ratio
    if model.premixed:
        return trapped_fuel_kg(model, c, fresh_kg) * jnp.minimum(1.0, c.lambda_ratio)
    return jnp.minimum(c.fuel_per_cycle_kg, fresh_kg / stoichiometric)


def initial_state(model: CylinderModel, p: CylinderParams, c: CycleConditions):
    """(states, latched values) at -360°: residual burned gas filling the clearance volume at the
    exhaust port's state."""
    _, burned = model.gases()
    clearance = kinematics.clearance_volume_m3(displaced_volume_m3(p), p.compression_ratio)
    residual = gas.mass_kg(burned, c.exhaust_pressure_pa, c.exhaust_temperature_k, clearance)
    x = jnp.zeros(len(STATES)).at[_S["burned_kg"]].set(residual)
    x = x.at[_S["temperature_k"]].set(c.exhaust_temperature_k).at[_S["motored_temperature_k"]].set(
        c.exhaust_temperature_k)
    latched = jnp.stack([0.0, c.intake_pressure_pa, volume_m3(-jnp.pi, p), c.intake_temperature_k, 0.0])
    return x, latched.at[_L["start_of_combustion_rad"]].set(start_of_combustion_rad(model, p, c, latched))


#: the operating point's fields, which are the cylinder's inputs
CONDITIONS = ("speed_rad_s", "intake_pressure_pa", "intake_temperature_k", "exhaust_pressure_pa",
              "exhaust_temperature_k", "ambient_pressure_pa", "ignition_rad", "lambda_ratio", "fuel_per_cycle_kg",
              "burn_delay_rad", "burn_duration_ratio")
#: the signals of :func:`signals` a cylinder outputs (its temperature is a state)
OUTPUTS = ("pressure_pa", "volume_m3", "mass_kg", "burned_mass_frac", "burn_rate_per_rad", "fuel_heat_rate_j_rad",
           "wall_heat_rate_j_rad", "intake_flow_kg_rad", "exhaust_flow_kg_rad", "heat_transfer_coefficient_w_m2k")


def _conditions(inputs) -> CycleConditions:
    """The inputs read as the operating point (rebuilt as JAX rebuilds a pytree: not validated,
    since the values may be traced)."""
    return jax.tree.unflatten(jax.tree.structure(CycleConditions()), [inputs[name] for name in CONDITIONS])


class Cylinder(Component):
    """The crank-angle cylinder of the module docstring as a component: the states of
    :data:`STATES` (their time derivatives, ω times the rates per radian of :func:`signals`), the
    values latched at IVC as discrete states (:data:`LATCHED`, updated after every step), and as
    inputs the crank angle (any turn: the cycle's window is taken), the speed and the rest of the
    operating point (:class:`CycleConditions`). Its outputs are those of :data:`OUTPUTS` and the
    gas torque on the crank (Kiencke & Nielsen eq. 3.8). ``model`` says what it burns and how its
    gas is described. It starts at -360° with residual gas at the default operating point's exhaust
    state (:func:`initial_state` gives the start of any other).

    Built with ``firing_order`` (cylinders numbered 1..Z, ``(1, 3, 4, 2)``), it is the engine's Z
    cylinders as one component: every state, discrete state and output has one entry per cylinder,
    cylinder j at crank angle α where the first is at α - φ_j (:func:`~enginelab.physics.kinematics.
    firing_offsets_rad`, Kiencke & Nielsen eq. 3.9), all of them starting at the same state, and
    ``engine_torque_nm`` is their gas torques' sum (eq. 3.10)."""

    Params = CylinderParams
    states = STATES
    discrete_states = LATCHED
    inputs = ("crank_angle_rad", *CONDITIONS)
    outputs = (*OUTPUTS, "gas_torque_nm", "engine_torque_nm")

    def __init__(self, name: str, model: CylinderModel = CylinderModel(), firing_order: tuple[int, ...] = (1,)):
        super().__init__(name)
        self.model = model
        self.offsets_rad = tuple(kinematics.firing_offsets_rad(firing_order, CYCLE_ANGLE_RAD).tolist())
        if len(self.offsets_rad) > 1:
            per_cylinder = (len(self.offsets_rad),)
            self.shapes = {name: per_cylinder for name in (*STATES, *LATCHED, *OUTPUTS, "gas_torque_nm")}

    def _each(self, function, *values):
        """``function(offset, *values)`` for each cylinder: the values' entries (dicts of arrays
        whose first axis is the cylinder's) mapped over, or the values themselves for one cylinder."""
        if len(self.offsets_rad) == 1:
            return function(self.offsets_rad[0], *values)
        return jax.vmap(function)(jnp.asarray(self.offsets_rad), *values)

    def _start(self, p: CylinderParams):
        x, latched = initial_state(self.model, p, CycleConditions())
        start = ({**dict(zip(STATES, x)), **dict(zip(LATCHED, latched))} if len(self.offsets_rad) == 1 else
                 {name: jnp.full(len(self.offsets_rad), value) for name, value in
                  (*zip(STATES, x), *zip(LATCHED, latched))})
        return start

    def initial_state(self, p: CylinderParams):
        start = self._start(p)
        return {name: start[name] for name in STATES}

    def initial_discrete_state(self, p: CylinderParams):
        start = self._start(p)
        return {name: start[name] for name in LATCHED}

    def _signals(self, x, u, p):
        c = _conditions(u)

        def one(offset, x):
            angle = in_cycle_rad(u["crank_angle_rad"] - offset)
            values = signals(self.model, p, c, angle, jnp.stack([x[name] for name in STATES]),
                             jnp.stack([x[name] for name in LATCHED]))
            g = _geometry(p)
            torque = kinematics.gas_torque_nm(values["pressure_pa"], u["ambient_pressure_pa"], angle, g["bore_m"],
                                              g["crank_radius_m"], g["rod_length_m"], g["pin_offset_m"])
            return {**values, "gas_torque_nm": torque}
        return self._each(one, {name: x[name] for name in (*STATES, *LATCHED)})

    def rhs(self, time_s, x, u, p):
        rates = self._signals(x, u, p)["rates"]
        return {name: rates[name] * u["speed_rad_s"] for name in STATES}

    def output(self, time_s, x, u, p):
        values = self._signals(x, u, p)
        return {**{name: values[name] for name in (*OUTPUTS, "gas_torque_nm")},
                "engine_torque_nm": jnp.sum(values["gas_torque_nm"], axis=0) if len(self.offsets_rad) > 1
                else values["gas_torque_nm"]}

    def update(self, time_s, x, d, u, p):
        c = _conditions(u)

        def one(offset, x, d):
            states, latched = _latch(self.model, p, c, in_cycle_rad(u["crank_angle_rad"] - offset),
                                     jnp.stack([x[name] for name in STATES]), jnp.stack([d[name] for name in LATCHED]))
            return dict(zip(STATES, states)), dict(zip(LATCHED, latched))
        return self._each(one, x, d)


@functools.cache
def bench(model: CylinderModel, steps: int, steps_per_cycle: int = 720, method: str = "rk4",
          every_step: bool = True) -> Simulation:
    """The cylinder on a dynamometer (``shaft``, which holds the speed and turns the crank), run
    in crank angle for ``steps`` steps of 720°/``steps_per_cycle``, recording its states at every
    step (``every_step=False``: at the start and the end only); one compiled program for each
    (model, steps, step, method, recording). Its ``solve`` is unchecked (a diverging run's states
    turn NaN: :func:`simulate` and the maps check theirs), so that the persistent cache keeps its
    programs: a command's periodic cycle is not compiled again in the next process."""
    system = System([Dynamometer("shaft", angle=True), Cylinder("cylinder", model)],
                    connections={"cylinder.crank_angle_rad": "shaft.crank_angle_rad",
                                 "cylinder.speed_rad_s": "shaft.speed_rad_s"},
                    inputs=["shaft.set_speed_rad_s", *(f"cylinder.{name}" for name in CONDITIONS[1:])])
    step = CYCLE_ANGLE_RAD / steps_per_cycle
    # one large expression a step: XLA runs it faster with the parameters' arithmetic left in place
    return Simulation.in_crank_angle(system, step, steps * step, speed="shaft.speed_rad_s", method=method, record=[],
                                     prepare=False, output_step_s=None if every_step else steps * step, checked=False)


def integrate(model: CylinderModel, p: CylinderParams, c: CycleConditions, state, latched, start_rad, steps: int,
              steps_per_cycle: int = 720, method: str = "rk4"):
    """``steps`` fixed steps (``method`` of :data:`~enginelab.core.integrators.METHODS`) of
    720°/``steps_per_cycle`` from ``state`` and ``latched`` at crank angle ``start_rad``, through
    the core's run (:func:`bench`; under ``jit``, ``vmap`` and ``grad``): the angles, the states at
    every angle [points, states] and the latched values there [points, latched]."""
    inputs, start = inputs_and_start(c, state, latched, start_rad)
    result = bench(model, steps, steps_per_cycle, method).solve({"shaft": DynamometerParams(), "cylinder": p}, inputs,
                                                                start)
    return result["crank_angle_rad"] + start_rad, _stacked(result, STATES), _stacked(result, LATCHED)


def charged_state(model: CylinderModel, p: CylinderParams, c: CycleConditions, pressure_pa, temperature_k,
                  angle_rad):
    """(states, latched values) of a cylinder filled with fresh charge at ``pressure_pa`` and
    ``temperature_k`` at crank angle α: the start of a closed cylinder's run (:func:`integrate`)."""
    fresh, _ = model.gases()
    volume = volume_m3(angle_rad, p)
    x = jnp.zeros(len(STATES)).at[_S["fresh_kg"]].set(gas.mass_kg(fresh, pressure_pa, temperature_k, volume))
    latched = jnp.stack([x[_S["fresh_kg"]], pressure_pa, volume, temperature_k, 0.0])
    return (x.at[_S["temperature_k"]].set(temperature_k).at[_S["motored_temperature_k"]].set(temperature_k),
            latched.at[_L["start_of_combustion_rad"]].set(start_of_combustion_rad(model, p, c, latched)))


@functools.partial(jax.jit, static_argnames=("model", "cycles", "steps_per_cycle", "method"))
def run_cycles(model: CylinderModel, p: CylinderParams, c: CycleConditions, cycles: int = 4,
               steps_per_cycle: int = 720, method: str = "rk4", start=None):
    """``cycles`` cycles from ``start`` (states and latched values at -360°; default
    :func:`initial_state`), each of ``steps_per_cycle`` fixed steps (720: 1 °CA), each cycle
    starting where the one before ended (its integrals carried on), in one run of
    :func:`integrate`: (angles of the last cycle's points, its states there [points, states], its
    latched values there, the states at the start of every cycle and at the end of the last
    [cycles + 1, states])."""
    start = initial_state(model, p, c) if start is None else start
    _, history, latches = integrate(model, p, c, *start, CYCLE_START_RAD, cycles * steps_per_cycle, steps_per_cycle,
                                    method)
    return _last_cycle(history, latches, steps_per_cycle)


@functools.partial(jax.jit, static_argnames=("model", "steps_per_cycle", "method"))
def periodic_start(model: CylinderModel, p: CylinderParams, c: CycleConditions, steps_per_cycle: int = 720,
                   method: str = "rk4", guess=None, trim=None):
    """(states, latched values) at -360° of the periodic cycle at the operating point, and the
    solve's :class:`~enginelab.core.periodic.PeriodicSteadyState` (whether it converged; a trim's
    value): :func:`~enginelab.core.periodic.periodic_steady_state` on the states of
    :data:`CARRIED`, from ``guess`` or :func:`initial_state`, to :data:`PERIODIC_TOLERANCE`, with
    ``trim`` (a :class:`~enginelab.core.periodic.Trim` of the cylinder's inputs, moved after each
    cycle by its update from the cycle's Result, recorded at every step) where given; the
    integrals start at zero. Traceable (``jit``, ``vmap``, ``jacfwd``).

    Found by repeating the cycle until it repeats itself: the cycle map contracts by about 40× a
    cycle (its largest Floquet multiplier is 0.025 on the default SI point), so a repeated cycle
    removes more of the error than its cost buys in a chord step, whose Jacobian takes three
    tangent cycles (20 points in one batch: 0.12 s to 1e-6 this way, 0.42 s by the chord method
    to 1e-10, 0.11 s for the fixed four cycles this replaced)."""
    x, latched = initial_state(model, p, c) if guess is None else guess
    x = x.at[jnp.asarray([_S[name] for name in INTEGRALS])].set(0.0)
    inputs, start = inputs_and_start(c, x, latched, CYCLE_START_RAD)
    mass = x[_S["fresh_kg"]] + x[_S["burned_kg"]]
    scale = {"cylinder.fresh_kg": mass, "cylinder.burned_kg": mass, "cylinder.temperature_k": x[_S["temperature_k"]]}
    found = periodic_steady_state(bench(model, steps_per_cycle, steps_per_cycle, method, every_step=trim is not None),
                                  [f"cylinder.{name}" for name in CARRIED],
                                  {"shaft": DynamometerParams(), "cylinder": p}, start, inputs, scale, trim,
                                  method="fixed-point", tolerance=PERIODIC_TOLERANCE)
    x = x.at[jnp.asarray([_S[name] for name in CARRIED])].set(jnp.stack([found.start[f"cylinder.{name}"]
                                                                          for name in CARRIED]))
    return (x.at[_S["motored_temperature_k"]].set(x[_S["temperature_k"]]), latched), found


def recorded_cycle(result, steps_per_cycle: int = 720):
    """What :func:`run_cycles` gives, from the Result of a run of :func:`bench` from -360° recorded
    at every step: the last cycle's angles, states and latched values, and the states at the start
    of every cycle and at the end."""
    return _last_cycle(_stacked(result, STATES), _stacked(result, LATCHED), steps_per_cycle)


def _last_cycle(history, latches, steps_per_cycle: int):
    """Of a run's states and latched values at every step from -360°: the last cycle's angles, its
    states and latched values there, and the states at the start of every cycle and at the end."""
    last = slice(-(steps_per_cycle + 1), None)
    angles = CYCLE_START_RAD + CYCLE_ANGLE_RAD / steps_per_cycle * jnp.arange(steps_per_cycle + 1)
    return angles, history[last], latches[last], history[::steps_per_cycle]


def pressure_pa(model: CylinderModel, p: CylinderParams, angle_rad, x):
    """The cylinder's pressure p = m R T / V in state x at crank angle α (eq. 2.1)."""
    fresh, burned = model.gases()
    mass = x[_S["fresh_kg"]] + x[_S["burned_kg"]]
    frac = x[_S["burned_kg"]] / mass
    return mass * single_zone.mixture_gas_constant_j_kgk(fresh, burned, frac) * x[_S["temperature_k"]] / volume_m3(
        angle_rad, p)


def _internal_energy_j(model: CylinderModel, x):
    fresh, burned = model.gases()
    t = x[_S["temperature_k"]]
    return (x[_S["fresh_kg"]] * gas.sensible_internal_energy_j_kg(fresh, t)
            + x[_S["burned_kg"]] * gas.sensible_internal_energy_j_kg(burned, t))


def burn_angle_rad(angles, history, level_frac):
    """The angle at which a cycle's burn (its states ``history`` at ``angles``) has burnt
    ``level_frac`` of the fuel it burns (CA50: 0.5; :func:`~enginelab.physics.combustion.burn_angle_rad`)."""
    return combustion.burn_angle_rad(angles, history[:, _S["fuel_burned_kg"]] - history[0, _S["fuel_burned_kg"]],
                                     level_frac)


def cycle_kpis(model: CylinderModel, p: CylinderParams, c: CycleConditions, angles, history, latches, starts) -> dict:
    """The figures of the last cycle of :func:`run_cycles` (jit- and vmap-able): gross and net IMEP
    (∮p dV / V_h over compression and expansion, and over the whole cycle), PMEP (their difference),
    friction mep in Chen & Flynn's form (c_0 + c_1 N' + c_2 N'² + B p_max, N' = N/1000 rpm: the
    Barnes-Moss correlation with B = 0, Heywood 1988 ch. 13), BMEP (net IMEP less friction), brake
    efficiency and BSFC (NaN without brake work),
    indicated efficiency (net work over the fuel's heat, eq. 3.13), combustion efficiency, peak
    pressure and its angle, the largest dp/dα and its angle, wall heat, trapped mass and residual
    fraction at IVC, volumetric efficiency (fresh air inducted over ρ_intake V_h), the
    mass-averaged exhaust temperature, the first-law residual over the cycle (relative to the fuel
    heat) and the change of the start state from the cycle before (settled below
    :data:`SETTLED_CHANGE_RATIO`)."""
    fresh, _ = model.gases()
    fuel = fuel_named(model.fuel)
    displaced = displaced_volume_m3(p)
    total = history[-1] - history[0]
    work = history[:, _S["work_j"]]
    gross = jnp.interp(jnp.pi, angles, work) - jnp.interp(-jnp.pi, angles, work)
    rates = jax.vmap(lambda a, x, latched: _rate_vector(signals(model, p, c, a, x, latched)["rates"]))(
        angles, history, latches)
    pressure, slope = jax.vmap(lambda a, x, r: jax.jvp(lambda a, x: pressure_pa(model, p, a, x), (a, x),
                                                       (jnp.ones_like(a), r)))(angles, history, rates)
    peak, steepest = jnp.argmax(pressure), jnp.argmax(slope)
    inducted = total[_S["intake_mass_kg"]]
    stoichiometric = fuel.stoichiometric_afr_ratio
    # the fuel of the charge trapped at IVC (gas flowing back into the intake returns as fresh charge)
    trapped_fresh = latches[-1, _L["trapped_fresh_kg"]]
    fuel_kg = trapped_fuel_kg(model, c, trapped_fresh)
    if model.premixed:
        air_kg = inducted * c.lambda_ratio * stoichiometric / (1.0 + c.lambda_ratio * stoichiometric)
        trapped_lambda = c.lambda_ratio
    else:
        air_kg = inducted
        trapped_lambda = jnp.where(fuel_kg > 0.0, trapped_fresh / (jnp.where(fuel_kg > 0.0, fuel_kg, 1.0)
                                                                   * stoichiometric), jnp.inf)
    fuel_heat = fuel_kg * fuel.lower_heating_value_j_kg
    ivc = in_cycle_rad(p.intake_closes_rad)
    trapped = jnp.interp(ivc, angles, history[:, _S["fresh_kg"]] + history[:, _S["burned_kg"]])
    residual = jnp.interp(ivc, angles, history[:, _S["burned_kg"]]) / trapped
    energy_in = (total[_S["fuel_heat_j"]] - total[_S["wall_heat_j"]] - total[_S["work_j"]]
                 + total[_S["intake_enthalpy_j"]] + total[_S["exhaust_enthalpy_j"]])
    starts = starts[-2:]  # the cylinder's mass, burned mass and temperature at the last two cycles' starts
    mass = starts[:, _S["fresh_kg"]] + starts[:, _S["burned_kg"]]
    change = jnp.max(jnp.stack(list(settling.change_ratio(  # the burned mass against the whole (none when motored)
        {"mass_kg": mass, "burned_kg": starts[:, _S["burned_kg"]], "temperature_k": starts[:, _S["temperature_k"]]},
        {"burned_kg": jnp.abs(mass[-1])}).values())))
    friction = (torque.friction_mep_pa(c.speed_rad_s, p.friction_constant_pa, p.friction_linear_pa,
                                       p.friction_quadratic_pa) + p.friction_peak_pressure_ratio * pressure[peak])
    brake = total[_S["work_j"]] / displaced - friction
    burn_points = {f"ca{round(level * 100)}_rad": burn_angle_rad(angles, history, level) for level in (0.1, 0.5, 0.9)}
    return {**burn_points,
        "gross_imep_pa": gross / displaced, "net_imep_pa": total[_S["work_j"]] / displaced,
        "fmep_pa": friction, "bmep_pa": brake, "brake_eff": brake * displaced / fuel_heat,
        # fuel per brake work: none where the engine gives no work (a motored or idling cylinder)
        "bsfc_kg_j": jnp.where(brake > 0.0, fuel_kg / jnp.where(brake > 0.0, brake * displaced, 1.0), jnp.nan),
        "pmep_pa": (gross - total[_S["work_j"]]) / displaced,
        "indicated_eff": total[_S["work_j"]] / fuel_heat,
        "gross_indicated_eff": gross / fuel_heat,
        "combustion_eff": total[_S["fuel_burned_kg"]] / fuel_kg,
        "fuel_per_cycle_kg": fuel_kg, "air_per_cycle_kg": air_kg, "trapped_lambda_ratio": trapped_lambda,
        "peak_pressure_pa": pressure[peak], "peak_pressure_angle_rad": angles[peak],
        "max_pressure_rise_pa_rad": slope[steepest], "max_pressure_rise_angle_rad": angles[steepest],
        "wall_heat_j": total[_S["wall_heat_j"]], "work_j": total[_S["work_j"]], "fuel_heat_j": fuel_heat,
        "trapped_mass_kg": trapped, "residual_gas_frac": residual,
        "volumetric_eff": air_kg / (gas.mass_kg(fresh, c.intake_pressure_pa, c.intake_temperature_k, displaced)),
        "exhaust_temperature_k": total[_S["outflow_temperature_kg_k"]] / total[_S["outflow_kg"]],
        "first_law_residual_frac": (_internal_energy_j(model, history[-1]) - _internal_energy_j(model, history[0])
                                    - energy_in) / fuel_heat,
        "cycle_change_ratio": change,
        "start_of_combustion_rad": latches[-1, _L["start_of_combustion_rad"]],
    }


#: the figures that place a burn, which a motored cycle does not have
BURN_FIGURES = ("ca10_rad", "ca50_rad", "ca90_rad", "start_of_combustion_rad")


def inputs_and_start(c: CycleConditions, state, latched, start_rad) -> tuple[dict, dict]:
    """The external inputs of :func:`bench`'s system at the operating point, and its states at the
    start: the cylinder's, and the crank angle."""
    inputs = {"shaft.set_speed_rad_s": c.speed_rad_s,
              **{f"cylinder.{name}": getattr(c, name) for name in CONDITIONS[1:]}}
    start = {"shaft.crank_angle_rad": start_rad, **{f"cylinder.{name}": state[i] for i, name in enumerate(STATES)},
             **{f"cylinder.{name}": latched[i] for i, name in enumerate(LATCHED)}}
    return inputs, start


def _stacked(result, names, xp=jnp):
    return xp.stack([result[f"cylinder.{name}"] for name in names], axis=-1)


@functools.partial(jax.jit, static_argnums=(0, 4))
def _figures(model: CylinderModel, p: CylinderParams, c: CycleConditions, history, steps_per_cycle: int):
    """The last cycle's angles, traces (:func:`signals`) and figures (:func:`cycle_kpis`) from the
    states and latched values at every step of a run from -360° ([points, states + latched])."""
    angles, states, latches, starts = _last_cycle(history[:, :len(STATES)], history[:, len(STATES):],
                                                  steps_per_cycle)
    traces = jax.vmap(lambda a, x, held: signals(model, p, c, a, x, held))(angles, states, latches)
    traces.pop("rates")
    return angles, traces, cycle_kpis(model, p, c, angles, states, latches, starts)


def condition_problems(p: CylinderParams, c: CycleConditions) -> list:
    """What of the operating point does not fit the cylinder: the ignition must come after IVC
    and before EVO (a burn with the valves open is not this model's)."""
    ivc, evo = (float(in_cycle_rad(p.intake_closes_rad)), float(in_cycle_rad(p.exhaust_opens_rad)))
    return problems_where("ignition_rad", c.ignition_rad, (c.ignition_rad <= ivc) | (c.ignition_rad >= evo),
                          f"must lie between inlet valve closing ({math.degrees(ivc):g}°) and exhaust valve opening "
                          f"({math.degrees(evo):g}°), in radians from firing TDC")


def simulate(model: CylinderModel, p: CylinderParams, c: CycleConditions, cycles: int | None = None,
             steps_per_cycle: int = 720) -> Result:
    """The periodic cycle at the operating point (:func:`periodic_start`), at
    ``steps_per_cycle`` steps a cycle (720: 1 °CA); with ``cycles``, instead the last of that many
    cycles run from :func:`initial_state` (the engine's first cycles). Its Result holds the cycle's
    traces (:func:`signals`, over ``crank_angle_rad`` and the time from the cycle's start), its
    figures (:func:`cycle_kpis`; one that the cycle does not define, BSFC without brake work,
    absent), whether its start state repeats itself to :data:`SETTLED_CHANGE_RATIO`, and warnings
    (a rich charge, a cycle that has not settled). Raises ParameterError for an operating point that does not fit
    (:func:`condition_problems`), SimulationError for a run that diverges."""
    from ..errors import ParameterError, SimulationError

    if problems := condition_problems(p, c):
        raise ParameterError(problems)
    start = initial_state(model, p, c)
    if not cycles:
        periodic = periodic_start(model, p, c, steps_per_cycle)[0]
        if all(np.all(np.isfinite(np.asarray(part))) for part in periodic):
            start = periodic  # else the guess diverged: the run of one cycle from it says where
    inputs, start = inputs_and_start(c, *start, CYCLE_START_RAD)
    try:
        result = bench(model, (cycles or 1) * steps_per_cycle, steps_per_cycle).run(
            {"shaft": DynamometerParams(), "cylinder": p}, inputs, start)
    except SimulationError as error:  # where in its cycles the run diverged
        cycle, angle = divmod(error.point, CYCLE_ANGLE_RAD)
        raise SimulationError(error.quantity, f"α = {math.degrees(angle + CYCLE_START_RAD):g}° of cycle "
                              f"{int(cycle) + 1}", error.detail, error.point) from None
    history = _stacked(result, (*STATES, *LATCHED), np)
    angles, traces, kpis = _figures(model, p, c, history, steps_per_cycle)
    traces = {k: np.asarray(v) for k, v in traces.items()}
    for name in ("pressure_pa", "temperature_k", "mass_kg"):
        bad = ~(np.isfinite(traces[name]) & (traces[name] > 0.0))
        if bad.any():
            where = f"α = {math.degrees(float(angles[np.argmax(bad)])):g}° of the last cycle"
            raise SimulationError(f"the cylinder's {name}", where, "diverged (not finite or not positive)")
    kpis = {k: float(v) for k, v in kpis.items()}
    absent = {k: "the cycle gives no brake work" if k == "bsfc_kg_j" else "not defined for this cycle (no fuel burnt)"
              for k, v in kpis.items() if not math.isfinite(v)}
    if not kpis["fuel_per_cycle_kg"] > 0.0:  # a motored cycle: no burn to place
        absent |= dict.fromkeys(BURN_FIGURES, "no fuel burnt (a motored cycle)")
    change = kpis["cycle_change_ratio"]
    warnings = []
    if kpis["trapped_lambda_ratio"] < 1.0:
        warnings.append(f"the charge is rich (λ = {kpis['trapped_lambda_ratio']:.2f}): its air burns "
                        f"{100 * kpis['combustion_eff']:.0f} % of the fuel")
    if not change < SETTLED_CHANGE_RATIO:
        warnings.append(f"the cycle has not settled: its start state still changes by {change:.2g} from one cycle "
                        "to the next")
    angles = np.asarray(angles)
    return Result((angles - angles[0]) / c.speed_rad_s, {"crank_angle_rad": angles, **traces},
                  {"steps_per_cycle": steps_per_cycle, "cycles": cycles or "periodic"},
                  kpis={k: None if k in absent else v for k, v in kpis.items()}, absent=absent,
                  warnings=tuple(warnings),
                  settling=settling.Settling(change < SETTLED_CHANGE_RATIO, change={"cycle_change_ratio": change}))


def engine_torques_nm(angles_rad, cylinder_pressure_pa, p: CylinderParams, ambient_pressure_pa, offsets_rad,
                      speed_rad_s):
    """The gas and inertia torques of each cylinder of an engine whose cylinders run the same
    cycle, phased by ``offsets_rad`` (:func:`~enginelab.physics.kinematics.firing_offsets_rad`):
    cylinder j at crank angle α is where the first was at α - φ_j (Kiencke & Nielsen eq. 3.9); the
    gas torque eq. 3.8, the oscillating mass's at constant speed (Arifin eq. 84). ([cylinders,
    points], [cylinders, points]); the gas torques' mean over the cycle is the sum of the
    cylinders' means (eq. 3.10), the inertia torques' zero."""
    g = _geometry(p)
    shifted = jnp.stack([in_cycle_rad(angles_rad - offset) for offset in np.asarray(offsets_rad)])
    pressure = jnp.interp(shifted, angles_rad, cylinder_pressure_pa, period=CYCLE_ANGLE_RAD)
    crank = (g["crank_radius_m"], g["rod_length_m"], g["pin_offset_m"])
    return (kinematics.gas_torque_nm(pressure, ambient_pressure_pa, shifted, g["bore_m"], *crank),
            kinematics.inertia_torque_nm(shifted, speed_rad_s, p.oscillating_mass_kg, *crank))


def torque_orders(angles_rad, torque_nm, count: int = 8):
    """The amplitudes of a torque over one cycle (equally spaced samples, the last the first's
    repeat) at the orders of engine speed 0.5, 1, 1.5 … (the cycle's harmonics, two revolutions
    long): (orders, amplitudes), the ``count`` first; the mean (order 0) is left out."""
    samples = jnp.asarray(torque_nm)[..., :-1]
    spectrum = jnp.fft.rfft(samples, axis=-1)
    amplitudes = 2.0 * jnp.abs(spectrum[..., 1:count + 1]) / samples.shape[-1]
    return 0.5 * jnp.arange(1, count + 1), amplitudes
