"""The outward-compressing free-piston gasifier of NRC ME-240 (Swiderski, Rueter & Gagné 1973).

Two opposed piston assemblies, held mirror-symmetric by their synchronising mechanism, are one
mass m on one coordinate x (each piston's travel from the inner mechanical limit, IML). The gas
forces (ME-240 Table 1's areas, both pistons together) and friction (eq. 9) move it:

    m ẍ = p_d A_d + p_nb A_nb - p_c A_c - p_b A_b + F_f

- diesel cylinder, volume A_d x: the charge trapped when the exhaust ports close at x_d4 at the
  receiver's pressure and the delivered air's temperature, compressed adiabatically, burnt by
  combustion model I (eq. 1-4) or II (eq. 5-8, heat release from x_d5 = IDP + Δx₅ before inner
  dead point), expanded adiabatically until the ports open, then blown down and scavenged into the
  receiver (its pressure on the pistons while the ports are open);
- compressor cylinders (volume V_c0 - A_c x): polytropic compression and re-expansion (Table 2's
  exponents), delivery at (1 + λ_d) p_r, induction at (1 - λ_i) p_amb and T_amb; a share FLEAK of
  the delivery reaches the receiver (the rest leaks away);
- bounce (V_b0 - A_b x) and negative bounce (V_nb0 + A_nb x): closed polytropic gas springs;
- gas receiver: a filling-and-emptying volume (mass and energy), emptied by a turbine nozzle of
  fixed effective area into ambient.

The gasifier is one :class:`FreePiston` component run by the core's :class:`Simulation` (Tsit5):
every switch is a located event of its adaptive solve — the dead points (ẋ = 0), the ports and
model II's start of heat release and end of fuel (positions), the compressor's valves
(pressures) — and the mechanical limits, a stall and a stroke that misses the ports are its
failures, which end the run with a typed :class:`~enginelab.core.results.Failure`. A cycle runs
from one inner dead point to the next; each is latched there (``last_*``) and :func:`simulate`
reads the cycles from the recorded points. Derivatives through ``solve`` are tested in forward
mode (``forward_mode=True``: jvp, jacfwd). Everything the report leaves to its predecessor ME-230 (which we do
not have) is an assumption, marked as such in :class:`FreePistonParams` and
``docs/models/free-piston.md``.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import jax
import jax.numpy as jnp
import numpy as np

from ..core.component import Component
from ..core.results import Result
from ..core.settling import Settling, settled_from
from ..core.simulation import Simulation
from ..core.system import System
from ..errors import ParameterError, Problem, SimulationError
from ..params import Params, param, problems_where
from ..physics import flow
from ..physics import free_piston as fp
from ..physics.fuels import fuel as fuel_named
from ..units import FOOT_M, INCH_M, POUND_FORCE_N, POUND_MASS_KG, PSI_PA

SQUARE_INCH_M2 = INCH_M**2
CUBIC_INCH_M3 = INCH_M**3
CUBIC_FOOT_M3 = FOOT_M**3


class FreePistonParams(Params):
    """The ME-240 gasifier: Table 1's engine data and Table 2's standard values (converted from the
    report's inches, pounds and psi), and the inputs the report leaves to ME-230, marked
    [assumed]. Areas, volumes, mass and friction are both assemblies' totals."""

    stroke_limit_m: float = param(5.20 * INCH_M, doc="each piston's travel between the mechanical limits "
                                  "(Table 1: 5.20 in)", gt=0.0)
    piston_mass_kg: float = param(58.0 * POUND_MASS_KG, doc="both piston assemblies (Table 1: 58 lbm)", gt=0.0)
    compressor_area_m2: float = param(127.60 * SQUARE_INCH_M2, doc="compressor pistons (Table 1: 127.60 in²)",
                                      gt=0.0)
    diesel_area_m2: float = param(19.24 * SQUARE_INCH_M2, doc="diesel pistons, the 'double area' A_d "
                                  "(Table 1: 19.24 in²)", gt=0.0)
    negative_bounce_area_m2: float = param(123.31 * SQUARE_INCH_M2, doc="negative bounce pistons, the "
                                           "compressor pistons' inner faces (Table 1: 123.31 in²)", gt=0.0)
    bounce_area_m2: float = param(15.04 * SQUARE_INCH_M2, doc="bounce pistons (Table 1: 15.04 in²)", gt=0.0)
    compressor_volume_m3: float = param(746.90 * CUBIC_INCH_M3, doc="compressor cylinders at IML "
                                        "(Table 1: 746.90 in³)", gt=0.0)
    negative_bounce_volume_m3: float = param(181.45 * CUBIC_INCH_M3, doc="negative bounce cylinders at IML "
                                             "(Table 1: 181.45 in³)", gt=0.0)
    bounce_volume_m3: float = param(90.86 * CUBIC_INCH_M3, doc="bounce cylinders at IML (Table 1: 90.86 in³)",
                                    gt=0.0)
    receiver_volume_m3: float = param(2.0 * CUBIC_FOOT_M3, doc="gas receiver (§3.4: 2.0 ft³ for simulation, "
                                      "4.70 ft³ on the engine, the same equilibrium)", gt=0.0)
    ambient_pressure_pa: float = param(14.70 * PSI_PA, doc="ambient pressure (Table 2: 14.70 psia)", gt=0.0)
    ambient_temperature_k: float = param(288.0, doc="ambient temperature (Table 2: 288 K)", gt=0.0)
    diesel_eff: float = param(0.75, doc="diesel efficiency η: the share of the fuel's heat the charge gets, for "
                              "combustion, heat loss and blow-by over the cycle (Table 2: 0.75)", gt=0.0, le=1.0)
    leakage_frac: float = param(0.77, doc="leakage factor FLEAK: the share of the compressor's delivery that "
                                "reaches the engine, the rest lost [assumed reading] (Table 2: 0.77)", gt=0.0, le=1.0)
    compressor_compression_exponent_ratio: float = param(1.27, doc="compressor's polytropic exponent, "
                                                         "compression (Table 2: 1.27)", gt=1.0)
    compressor_expansion_exponent_ratio: float = param(1.27, doc="compressor's polytropic exponent, "
                                                       "re-expansion (Table 2: 1.27)", gt=1.0)
    combustion_exponent_ratio: float = param(2.5, doc="model II's combustion exponent n_c (Table 2: 2.50)", gt=1.0)
    heat_release_advance_m: float = param(0.10 * INCH_M, doc="model II's start of heat release Δx₅ before inner "
                                          "dead point (Table 2: 0.10 in)", ge=0.0)
    bounce_reference_pressure_pa: float = param(60.0 * PSI_PA, doc="bounce pressure at IML [assumed position] "
                                                "(Table 2: 60 psia)", gt=0.0)
    delivery_valve_loss_frac: float = param(0.15, doc="compressor delivery valve loss λ_d: delivery at (1 + λ_d) "
                                            "× receiver pressure (Table 2: 15 %)", ge=0.0)
    inlet_valve_loss_frac: float = param(0.05, doc="compressor inlet valve loss λ_i: induction at (1 - λ_i) × "
                                         "ambient (Table 2: 5 %)", ge=0.0, lt=1.0)
    coulomb_friction_n: float = param(160.0 * POUND_FORCE_N, doc="Coulomb friction F_c (Table 2: 160 lbf)", ge=0.0)
    viscous_friction_n_s_m: float = param(0.1 * POUND_FORCE_N / INCH_M, doc="viscous friction c (Table 2's "
                                          "'30 lbf·s/in' read as 0.1 lbf·s/in, its 30 lbf at 300 in/s being the "
                                          "report's one-sixth of all friction)", ge=0.0)
    fuel_per_cycle_kg: float = param(0.05e-3, doc="fuel injected per cycle m_f [assumed: with the nozzle, "
                                     "the report's standard delivery pressure of 46 psia]", ge=0.0)
    nozzle_area_m2: float = param(3.0e-4, doc="turbine nozzle's effective area C_d A_t, the gasifier's load "
                                  "[assumed]", gt=0.0)
    exhaust_port_position_m: float = param(3.75 * INCH_M, doc="piston travel x_d4 at which the exhaust ports "
                                           "open and close [assumed]", gt=0.0)
    peak_pressure_pa: float = param(3500.0 * PSI_PA, doc="model I's preset peak pressure P₆ [assumed]", gt=0.0)
    gas_constant_j_kgk: float = param(287.05, doc="working gas's R (air) [assumed for all chambers]", gt=0.0)
    heat_capacity_ratio: float = param(1.35, doc="working gas's γ, a mean over the cycle [assumed for all "
                                       "chambers]", gt=1.0)
    bounce_exponent_ratio: float = param(1.35, doc="polytropic exponent of the bounce and negative bounce "
                                         "springs [assumed]", gt=1.0)
    negative_bounce_pressure_ratio: float = param(1.0, doc="negative bounce pressure at IML over ambient "
                                                  "[assumed: a sealed chamber charged to ambient]", gt=0.0)
    lower_heating_value_j_kg: float = param(fuel_named("diesel").lower_heating_value_j_kg,
                                            doc="fuel's lower heating value HV (the fuel table's diesel)", gt=0.0)
    timing_dead_band_m: float = param(0.003 * INCH_M, doc="model II: x_d5 follows IDP only when IDP moves by "
                                      "more (§3.1.2: 0.003 in)", ge=0.0)
    friction_speed_m_s: float = param(0.05, doc="speed over which Coulomb friction's sign is regularised",
                                      gt=0.0)

    def check(self):
        """The chambers keep a volume over the whole stroke, the ports and model II's heat release lie
        within it, and model II's exponent exceeds γ (or its heat would be negative)."""
        stroke = self.stroke_limit_m
        problems = []
        for chamber in ("compressor", "bounce"):
            volume, area = getattr(self, f"{chamber}_volume_m3"), getattr(self, f"{chamber}_area_m2")
            problems += problems_where("stroke_limit_m", stroke, volume - area * stroke <= 0.0,
                                       f"must leave the {chamber} cylinders a volume (their {chamber}_volume_m3 / "
                                       f"{chamber}_area_m2 allows up to {{limit:g}} m)", volume / area)
        problems += problems_where("exhaust_port_position_m", self.exhaust_port_position_m,
                                   self.exhaust_port_position_m >= stroke,
                                   "must lie inside the stroke (stroke_limit_m = {limit:g} m)", stroke)
        problems += problems_where("heat_release_advance_m", self.heat_release_advance_m,
                                   self.heat_release_advance_m >= 0.5 * self.exhaust_port_position_m,
                                   "must be less than half the port position x_d4 ({limit:g} m): heat release "
                                   "starts near inner dead point", 0.5 * self.exhaust_port_position_m)
        problems += problems_where("combustion_exponent_ratio", self.combustion_exponent_ratio,
                                   self.combustion_exponent_ratio <= self.heat_capacity_ratio,
                                   "must exceed the gas's heat_capacity_ratio ({limit:g}): a smaller exponent "
                                   "takes no heat", self.heat_capacity_ratio)
        return problems


#: the continuous states: the pistons' motion and the receiver's gas, then the integrals a cycle's
#: figures are made of (reset at each inner dead point)
STATES = ("position_m", "speed_m_s", "receiver_mass_kg", "receiver_energy_j")
INTEGRALS = ("diesel_work_j", "open_port_work_j", "compressor_work_j", "bounce_work_j", "negative_bounce_work_j",
             "friction_work_j", "delivered_kg", "turbine_kg", "turbine_temperature_kg_k", "gas_energy_j",
             "receiver_pressure_pa_s")
#: the discrete states: the stroke's direction; the diesel charge's anchor (the state its polytropic
#: runs from) and its next located event; the compressor's valves and anchor; what the cycle so far
#: has gathered; the cycles completed
MODE = ("direction_ratio", "anchor_pressure_pa", "anchor_volume_m3", "anchor_exponent_ratio", "ports_open_frac",
        "diesel_event_count", "event_volume_m3", "compressor_valve_count", "compressor_anchor_pressure_pa",
        "compressor_anchor_volume_m3", "trapped_kg", "heat_start_pressure_pa", "heat_start_volume_m3",
        "idp_reference_m", "next_heat_volume_m3", "heat_j", "port_out_j", "port_in_j", "cylinder_energy_j",
        "outer_dead_point_m", "cycle_peak_pressure_pa", "ports_opened_frac", "burning_frac", "cycle_start_s",
        "last_dead_point_s", "cycles_count")
#: the record of one cycle (inner dead point to inner dead point), latched at its end as ``last_<name>``
RECORD = INTEGRALS + ("idp_m", "odp_m", "period_s", "heat_j", "port_out_j", "port_in_j", "cylinder_energy_change_j",
                      "trapped_kg", "peak_pressure_pa", "ports_opened_frac", "idp_time_s")
LAST = tuple(f"last_{name}" for name in RECORD)

# the diesel cylinder's next located event
NONE, TRAP, HEAT_START, FUEL_OUT, PORTS_OPEN = range(5)
# the compressor's valves
CLOSED, DELIVERING, INDUCTING = range(3)
#: a half cycle (dead point to dead point) longer than this has stalled
STALL_S = 0.2
NO_GAS_EXCHANGE = "the pistons turned before the exhaust ports (ODP short of x_d4): no gas exchange"


def _gas(p: FreePistonParams):
    gamma = p.heat_capacity_ratio
    return gamma, p.gas_constant_j_kgk * gamma / (gamma - 1.0)


def compressor_volume_m3(p: FreePistonParams, x):
    return p.compressor_volume_m3 - p.compressor_area_m2 * x


def bounce_pressure_pa(p: FreePistonParams, x):
    """The bounce spring (p = P_bref at IML, the reference position assumed)."""
    return fp.polytropic_pressure_pa(p.bounce_reference_pressure_pa, p.bounce_volume_m3,
                                     p.bounce_volume_m3 - p.bounce_area_m2 * x, p.bounce_exponent_ratio)


def negative_bounce_pressure_pa(p: FreePistonParams, x):
    """The negative bounce spring, enlarged on the outward stroke (its volume grows by A_nb x)."""
    return fp.polytropic_pressure_pa(p.negative_bounce_pressure_ratio * p.ambient_pressure_pa,
                                     p.negative_bounce_volume_m3, p.negative_bounce_volume_m3
                                     + p.negative_bounce_area_m2 * x, p.bounce_exponent_ratio)


def receiver_volume_m3(p: FreePistonParams, s):
    """The receiver's volume, and the diesel cylinder's while its ports are open (one volume then);
    ``s`` holds the component's states, continuous and discrete."""
    return p.receiver_volume_m3 + s["ports_open_frac"] * p.diesel_area_m2 * s["position_m"]


def receiver_pressure_pa(p: FreePistonParams, s):
    return (p.heat_capacity_ratio - 1.0) * s["receiver_energy_j"] / receiver_volume_m3(p, s)


def receiver_temperature_k(p: FreePistonParams, s):
    """T = U/(m c_v): the receiver's gas (with the cylinder's while the ports are open)."""
    return (p.heat_capacity_ratio - 1.0) * s["receiver_energy_j"] / (s["receiver_mass_kg"] * p.gas_constant_j_kgk)


def delivery_pressure_pa(p: FreePistonParams, s):
    return (1.0 + p.delivery_valve_loss_frac) * receiver_pressure_pa(p, s)


def induction_pressure_pa(p: FreePistonParams):
    return (1.0 - p.inlet_valve_loss_frac) * p.ambient_pressure_pa


def delivery_temperature_k(p: FreePistonParams, pressure_pa):
    """The delivered air's temperature: inducted at ambient temperature, compressed along the
    compression exponent (no mixing with the clearance gas, assumed)."""
    return fp.polytropic_temperature_k(p.ambient_temperature_k, pressure_pa / induction_pressure_pa(p),
                                       p.compressor_compression_exponent_ratio)


def diesel_volume_m3(p: FreePistonParams, s):
    return p.diesel_area_m2 * s["position_m"]


def diesel_pressure_pa(p: FreePistonParams, s):
    """The charge's pressure on its anchor's polytropic; after IDP (``burning``) held at the burn's
    pressure until the end of combustion at the anchor's volume V₇, then expanding (ME-240 Figures
    3-4): one closed form, so that a burn however short needs no event of its own."""
    volume_m3 = diesel_volume_m3(p, s)
    volume_m3 = jnp.where(s["burning_frac"] > 0.5, jnp.maximum(volume_m3, s["anchor_volume_m3"]), volume_m3)
    closed = fp.polytropic_pressure_pa(s["anchor_pressure_pa"], s["anchor_volume_m3"], volume_m3,
                                       s["anchor_exponent_ratio"])
    return jnp.where(s["ports_open_frac"] > 0.5, receiver_pressure_pa(p, s), closed)


def compressor_pressure_pa(p: FreePistonParams, s):
    exponent = jnp.where(s["direction_ratio"] > 0.0, p.compressor_compression_exponent_ratio,
                         p.compressor_expansion_exponent_ratio)
    closed = fp.polytropic_pressure_pa(s["compressor_anchor_pressure_pa"], s["compressor_anchor_volume_m3"],
                                       compressor_volume_m3(p, s["position_m"]), exponent)
    valve = s["compressor_valve_count"]
    return jnp.select([valve == DELIVERING, valve == INDUCTING], [delivery_pressure_pa(p, s),
                                                                 induction_pressure_pa(p)], closed)


def _rates(p: FreePistonParams, s) -> dict:
    """ME-240's equation of motion and the receiver's filling and emptying, with the integrals."""
    x, v = s["position_m"], s["speed_m_s"]
    gamma, cp = _gas(p)
    p_d, p_c = diesel_pressure_pa(p, s), compressor_pressure_pa(p, s)
    p_b, p_nb = bounce_pressure_pa(p, x), negative_bounce_pressure_pa(p, x)
    friction = fp.friction_force_n(v, p.coulomb_friction_n, p.viscous_friction_n_s_m, p.friction_speed_m_s)
    force = p_d * p.diesel_area_m2 + p_nb * p.negative_bounce_area_m2 - p_c * p.compressor_area_m2 \
        - p_b * p.bounce_area_m2 + friction
    delivery_k = delivery_temperature_k(p, p_c)
    delivered = jnp.where(s["compressor_valve_count"] == DELIVERING,
                          p_c * p.compressor_area_m2 * jnp.maximum(v, 0.0) / (p.gas_constant_j_kgk * delivery_k), 0.0)
    p_r, t_r = receiver_pressure_pa(p, s), receiver_temperature_k(p, s)
    open_work_w = s["ports_open_frac"] * p_d * p.diesel_area_m2 * v  # the receiver's gas on the diesel pistons
    turbine = flow.orifice_mass_flow_kg_s(p.nozzle_area_m2, 1.0, p_r, t_r, p.ambient_pressure_pa,
                                          p.ambient_temperature_k, p.gas_constant_j_kgk, gamma)
    return {
        "position_m": v,
        "speed_m_s": force / p.piston_mass_kg,
        "receiver_mass_kg": p.leakage_frac * delivered - turbine,
        "receiver_energy_j": cp * (p.leakage_frac * delivered * delivery_k - turbine * t_r) - open_work_w,
        "diesel_work_j": p_d * p.diesel_area_m2 * v,
        "open_port_work_j": open_work_w,
        "compressor_work_j": p_c * p.compressor_area_m2 * v,
        "bounce_work_j": p_b * p.bounce_area_m2 * v,
        "negative_bounce_work_j": p_nb * p.negative_bounce_area_m2 * v,
        "friction_work_j": -friction * v,
        "delivered_kg": delivered,
        "turbine_kg": turbine,
        "turbine_temperature_kg_k": turbine * t_r,
        "gas_energy_j": fp.gas_power_w(turbine, t_r, p_r, p.ambient_pressure_pa, gamma, p.gas_constant_j_kgk),
        "receiver_pressure_pa_s": p_r,
    }


def fuel_heat_j(p: FreePistonParams):
    """m_f HV η: the heat a cycle's fuel gives the charge (ME-240 eq. 1)."""
    return p.fuel_per_cycle_kg * p.lower_heating_value_j_kg * p.diesel_eff


def _cylinder_energy_j(p: FreePistonParams, s):
    """The diesel charge's internal energy p V/(γ - 1)."""
    return diesel_pressure_pa(p, s) * diesel_volume_m3(p, s) / (p.heat_capacity_ratio - 1.0)


def _anchor(s, pressure_pa, volume_m3, exponent_ratio, event, event_volume_m3, **changes):
    return {**s, "anchor_pressure_pa": pressure_pa, "anchor_volume_m3": volume_m3,
            "anchor_exponent_ratio": exponent_ratio, "diesel_event_count": event, "event_volume_m3": event_volume_m3,
            **changes}


def _ports_volume_m3(p: FreePistonParams):
    return p.diesel_area_m2 * p.exhaust_port_position_m


def _diesel_events(combustion_model: int, p: FreePistonParams):
    """What each of the diesel cylinder's located events does to the states."""
    gamma = p.heat_capacity_ratio
    ports_m3 = _ports_volume_m3(p)

    def floats(event):  # every branch gives the same types
        return lambda s: {k: jnp.asarray(v, float) for k, v in event(s).items()}

    def none(s):
        return s

    def trap(s):
        # the ports close: the cylinder holds receiver-pressure air at the delivered air's temperature
        # (scavenged with fresh air, not the receiver's mixture), the receiver the rest
        p_r = receiver_pressure_pa(p, s)
        air_k = delivery_temperature_k(p, delivery_pressure_pa(p, s))
        trapped_kg = p_r * ports_m3 / (p.gas_constant_j_kgk * air_k)
        charge_j = p_r * ports_m3 / (gamma - 1.0)
        s = {**s, "receiver_mass_kg": s["receiver_mass_kg"] - trapped_kg,
             "receiver_energy_j": s["receiver_energy_j"] - charge_j}
        # without advance, heat release would start at the dead point itself (a tangency): all of it
        # is released there, as model I does
        heat_starts = (combustion_model == 2) & (p.heat_release_advance_m > 0.0) & (s["next_heat_volume_m3"] < ports_m3)
        return _anchor(s, p_r, ports_m3, gamma, jnp.where(heat_starts, HEAT_START, NONE), s["next_heat_volume_m3"],
                       ports_open_frac=0.0, trapped_kg=trapped_kg, port_in_j=s["port_in_j"] + charge_j)

    def heat_start(s):
        # model II: from x_d5 the charge follows the combustion exponent until its fuel is burnt
        p5, v5 = diesel_pressure_pa(p, s), diesel_volume_m3(p, s)
        fuel_out_m3 = fp.polytropic_heat_volume_m3(p5, v5, fuel_heat_j(p), gamma, p.combustion_exponent_ratio)
        return _anchor(s, p5, v5, p.combustion_exponent_ratio, FUEL_OUT, fuel_out_m3, heat_start_pressure_pa=p5,
                       heat_start_volume_m3=v5)

    def fuel_out(s):
        return _anchor(s, diesel_pressure_pa(p, s), diesel_volume_m3(p, s), gamma, NONE, 0.0)

    def ports_open(s):
        # blow-down: the charge joins the receiver's gas, the cylinder its volume
        out_j = _cylinder_energy_j(p, s)
        s = {**s, "receiver_mass_kg": s["receiver_mass_kg"] + s["trapped_kg"],
             "receiver_energy_j": s["receiver_energy_j"] + out_j}
        return _anchor(s, s["anchor_pressure_pa"], s["anchor_volume_m3"], s["anchor_exponent_ratio"], NONE, 0.0,
                       ports_open_frac=1.0, ports_opened_frac=1.0, burning_frac=0.0,
                       port_out_j=s["port_out_j"] + out_j)

    return tuple(map(floats, (none, trap, heat_start, fuel_out, ports_open)))


def _outer_dead_point(p: FreePistonParams, time_s, s):
    """The stroke turns inward: the compressor closes (delivery ends), the ports, if open, close next."""
    x = s["position_m"]
    compressor = {"compressor_valve_count": CLOSED, "compressor_anchor_pressure_pa": compressor_pressure_pa(p, s),
                  "compressor_anchor_volume_m3": compressor_volume_m3(p, x)}
    opened = s["ports_open_frac"] > 0.5
    # ports that never opened leave the burnt charge to be compressed again (a failure: no gas exchange)
    diesel = _anchor(s, diesel_pressure_pa(p, s), diesel_volume_m3(p, s), p.heat_capacity_ratio, NONE, 0.0,
                     burning_frac=0.0)
    diesel = {name: jnp.where(opened, s[name], value) for name, value in diesel.items()}
    return {**diesel, **compressor, "diesel_event_count": jnp.where(opened, TRAP, diesel["diesel_event_count"]),
            "event_volume_m3": _ports_volume_m3(p), "direction_ratio": -1.0, "outer_dead_point_m": x,
            "last_dead_point_s": time_s}


def _inner_dead_point(p: FreePistonParams, time_s, s):
    """The cycle ends: its record (as ``last_*``), then the next begins with the burn at IDP (model
    I, or the rest of model II's fuel), the compressor closed and the integrals reset."""
    gamma = p.heat_capacity_ratio
    x, v6 = s["position_m"], diesel_volume_m3(p, s)
    heat_j = fuel_heat_j(p)
    started = s["heat_start_volume_m3"] > 0.0
    before_j = jnp.where(started, jnp.minimum(heat_j, fp.polytropic_heat_j(
        s["heat_start_pressure_pa"], jnp.where(started, s["heat_start_volume_m3"], v6), v6, gamma,
        p.combustion_exponent_ratio)), 0.0)
    energy_j = _cylinder_energy_j(p, s)
    record = {**{name: s[name] for name in INTEGRALS}, "idp_m": x, "odp_m": s["outer_dead_point_m"],
              "period_s": time_s - s["cycle_start_s"], "heat_j": s["heat_j"] + before_j,
              "port_out_j": s["port_out_j"], "port_in_j": s["port_in_j"],
              "cylinder_energy_change_j": energy_j - s["cylinder_energy_j"], "trapped_kg": s["trapped_kg"],
              "peak_pressure_pa": s["cycle_peak_pressure_pa"], "ports_opened_frac": s["ports_opened_frac"],
              "idp_time_s": time_s}
    burn_pa, end_m3 = fp.constant_volume_then_pressure_burn(diesel_pressure_pa(p, s), v6, heat_j - before_j,
                                                            p.peak_pressure_pa, gamma)
    moved = jnp.abs(x - s["idp_reference_m"]) > p.timing_dead_band_m
    reference_m = jnp.where(moved, x, s["idp_reference_m"])
    s = _anchor(s, burn_pa, end_m3, gamma, PORTS_OPEN, _ports_volume_m3(p), burning_frac=1.0,
                compressor_valve_count=CLOSED, compressor_anchor_pressure_pa=compressor_pressure_pa(p, s),
                compressor_anchor_volume_m3=compressor_volume_m3(p, x), direction_ratio=1.0, cycle_start_s=time_s,
                heat_j=heat_j - before_j, port_out_j=0.0, port_in_j=0.0, cylinder_energy_j=energy_j,
                heat_start_pressure_pa=0.0, heat_start_volume_m3=0.0, idp_reference_m=reference_m,
                next_heat_volume_m3=p.diesel_area_m2 * (reference_m + p.heat_release_advance_m),
                cycle_peak_pressure_pa=burn_pa, ports_opened_frac=0.0, last_dead_point_s=time_s,
                cycles_count=s["cycles_count"] + 1.0)
    return {**s, **{name: 0.0 for name in INTEGRALS}, **{f"last_{name}": value for name, value in record.items()}}


#: ME-240's IDP at its best timing (§3.1.2, about 0.25 in from IML): model II's first x_d5 follows it
FIRST_IDP_GUESS_M = 0.25 * INCH_M
#: where a run starts: at rest at this share of the stroke limit, the receiver at ambient temperature
#: and the delivery pressure ratio of ME-240 Table 2 (46 psia over 14.70 psia)
START_POSITION_FRAC = 0.88
START_PRESSURE_RATIO = 46.0 / 14.70


def start_state(p: FreePistonParams, position_m, receiver_pressure_pa, receiver_temperature_k) -> dict:
    """Every state (continuous and discrete) at rest at ``position_m`` (outside the ports), bounce
    charged, the compressor at ambient, the receiver at the given state: the air start of ME-240
    §3.4."""
    gamma = p.heat_capacity_ratio
    volume_m3 = p.receiver_volume_m3 + p.diesel_area_m2 * position_m  # the cylinder's ports are open
    s = {name: 0.0 for name in STATES + INTEGRALS + MODE + LAST}
    s.update(position_m=position_m, receiver_mass_kg=receiver_pressure_pa * volume_m3
             / (p.gas_constant_j_kgk * receiver_temperature_k), receiver_energy_j=receiver_pressure_pa * volume_m3
             / (gamma - 1.0), direction_ratio=-1.0, anchor_pressure_pa=receiver_pressure_pa,
             anchor_volume_m3=_ports_volume_m3(p), anchor_exponent_ratio=gamma, ports_open_frac=1.0,
             diesel_event_count=TRAP, event_volume_m3=_ports_volume_m3(p), compressor_valve_count=CLOSED,
             compressor_anchor_pressure_pa=p.ambient_pressure_pa,
             compressor_anchor_volume_m3=compressor_volume_m3(p, position_m), idp_reference_m=FIRST_IDP_GUESS_M,
             next_heat_volume_m3=p.diesel_area_m2 * (FIRST_IDP_GUESS_M + p.heat_release_advance_m),
             outer_dead_point_m=position_m, ports_opened_frac=1.0)
    return {name: jnp.asarray(value, float) for name, value in s.items()}


class FreePiston(Component):
    """The ME-240 gasifier as one component (see the module docstring): the pistons' motion and
    the receiver as continuous states, the chambers' anchors and valves as discrete states that
    its located events switch, and each cycle's record latched at its inner dead point (``last_*``,
    with ``cycles_count`` the cycles ended). Built with ``combustion_model`` 1 or 2 (ME-240 §3.1)."""

    Params = FreePistonParams
    states = STATES + INTEGRALS
    discrete_states = MODE + LAST
    outputs = ("diesel_pressure_pa", "diesel_volume_m3", "compressor_pressure_pa", "compressor_volume_m3",
               "bounce_pressure_pa", "bounce_volume_m3", "negative_bounce_pressure_pa", "negative_bounce_volume_m3",
               "receiver_pressure_pa")
    feedthrough = False
    events = {"outer_dead_point": "falling", "inner_dead_point": "falling", "diesel_event": "falling",
              "compressor_valve": "falling", "inner_limit": "falling", "outer_limit": "falling", "stall": "falling",
              "no_gas_exchange": "falling"}
    failures = {"inner_limit": "the pistons hit the inner mechanical limit",
                "outer_limit": "the pistons hit the outer mechanical limit",
                "stall": f"the pistons stopped (no dead point within {STALL_S:g} s)",
                "no_gas_exchange": NO_GAS_EXCHANGE}

    def __init__(self, name: str, combustion_model: int = 2):
        super().__init__(name)
        if combustion_model not in (1, 2):
            raise ParameterError(Problem("combustion_model", combustion_model, "must be 1 or 2 (ME-240 §3.1)"))
        self.combustion_model = combustion_model

    def initial_state(self, params):
        s = _air_start(params)
        return {name: s[name] for name in self.states}

    def initial_discrete_state(self, params):
        s = _air_start(params)
        return {name: s[name] for name in self.discrete_states}

    def rhs(self, time_s, states, inputs, params):
        return _rates(params, states)

    def output(self, time_s, states, inputs, params):
        x = states["position_m"]
        return {"diesel_pressure_pa": diesel_pressure_pa(params, states),
            "diesel_volume_m3": diesel_volume_m3(params, states),
            "compressor_pressure_pa": compressor_pressure_pa(params, states),
            "compressor_volume_m3": compressor_volume_m3(params, x),
            "bounce_pressure_pa": bounce_pressure_pa(params, x),
            "bounce_volume_m3": params.bounce_volume_m3 - params.bounce_area_m2 * x,
            "negative_bounce_pressure_pa": negative_bounce_pressure_pa(params, x),
            "negative_bounce_volume_m3": params.negative_bounce_volume_m3 + params.negative_bounce_area_m2 * x,
            "receiver_pressure_pa": receiver_pressure_pa(params, states)}

    def event_conditions(self, time_s, states, inputs, params):
        """Each falls through zero at its event; one not pending now stays at 1."""
        p, s = params, states
        x, v, outward = s["position_m"], s["speed_m_s"], s["direction_ratio"] > 0.0
        gap = s["direction_ratio"] * (s["event_volume_m3"] - diesel_volume_m3(p, s)) / p.diesel_area_m2
        p_c = compressor_pressure_pa(p, s)
        valve_gap = jnp.where(outward, delivery_pressure_pa(p, s) - p_c, p_c - induction_pressure_pa(p))
        return {"outer_dead_point": jnp.where(outward, v, 1.0), "inner_dead_point": jnp.where(outward, 1.0, -v),
                "diesel_event": jnp.where(s["diesel_event_count"] == NONE, 1.0, gap),
                "compressor_valve": jnp.where(s["compressor_valve_count"] == CLOSED,
                                              valve_gap / p.ambient_pressure_pa, 1.0),
                "inner_limit": x, "outer_limit": p.stroke_limit_m - x,
                "stall": s["last_dead_point_s"] + STALL_S - time_s,
                "no_gas_exchange": jnp.where(outward & (s["ports_opened_frac"] < 0.5), v, 1.0)}

    def on_event(self, name, time_s, states, discrete, inputs, params):
        s = {**states, **discrete}
        if name == "outer_dead_point":
            s = {**s, **_outer_dead_point(params, time_s, s)}
        elif name == "inner_dead_point":
            s = _inner_dead_point(params, time_s, s)
        elif name == "diesel_event":
            s = jax.lax.switch(s["diesel_event_count"].astype(int), _diesel_events(self.combustion_model, params), s)
        elif name == "compressor_valve":
            s = {**s, "compressor_valve_count": jnp.where(s["direction_ratio"] > 0.0, DELIVERING, INDUCTING)}
        s = {k: jnp.asarray(v, float) for k, v in s.items()}  # failures change nothing: the run ends there
        return {k: s[k] for k in states}, {k: s[k] for k in discrete}


def _air_start(p: FreePistonParams) -> dict:
    return start_state(p, START_POSITION_FRAC * p.stroke_limit_m, START_PRESSURE_RATIO * p.ambient_pressure_pa,
                       p.ambient_temperature_k)


def cycle_figures(p: FreePistonParams, record) -> dict:
    """A cycle's figures (ME-240 Table 2's outputs and the energy audit) from its record; works on
    one record or on arrays of them, under jit and forward-mode AD.

    The audits: the diesel charge's first law, heat = its work + the energy it hands the receiver
    (blown-down charge less the trapped one, less the receiver gas's work on the pistons while the
    ports are open) + its change of energy between the inner dead points; and the pistons', whose
    kinetic energy is zero at both inner dead points, so that the chambers' work is friction's."""
    period_s = record["period_s"]
    gas_power_w = record["gas_energy_j"] / period_s
    fuel_flow_kg_s = p.fuel_per_cycle_kg / period_s
    exhaust_j = record["port_out_j"] - record["port_in_j"] - record["open_port_work_j"]
    diesel_residual_j = record["heat_j"] - record["diesel_work_j"] - exhaust_j - record["cylinder_energy_change_j"]
    mechanical_residual_j = (record["diesel_work_j"] + record["negative_bounce_work_j"] - record["compressor_work_j"]
                             - record["bounce_work_j"] - record["friction_work_j"])
    return {
        "idp_m": record["idp_m"],
        "odp_m": record["odp_m"],
        "frequency_per_s": 1.0 / period_s,
        "gas_power_w": gas_power_w,
        "specific_fuel_consumption_kg_j": fuel_flow_kg_s / gas_power_w,
        "delivery_temperature_k": record["turbine_temperature_kg_k"] / record["turbine_kg"],
        "mass_flow_kg_s": record["turbine_kg"] / period_s,
        "fuel_flow_kg_s": fuel_flow_kg_s,
        "receiver_pressure_pa": record["receiver_pressure_pa_s"] / period_s,
        "peak_pressure_pa": record["peak_pressure_pa"],
        "trapped_air_kg": record["trapped_kg"],
        "compressor_delivery_kg": record["delivered_kg"],
        "gasifier_eff": gas_power_w / (fuel_flow_kg_s * p.lower_heating_value_j_kg),
        "friction_power_w": record["friction_work_j"] / period_s,
        "diesel_energy_residual_frac": diesel_residual_j / record["heat_j"],
        "mechanical_energy_residual_frac": mechanical_residual_j / record["diesel_work_j"],
    }


#: the figures ME-240 Table 2 reports, in its order
TABLE_FIGURES = ("idp_m", "odp_m", "gas_power_w", "frequency_per_s", "specific_fuel_consumption_kg_j",
                 "delivery_temperature_k", "mass_flow_kg_s", "fuel_flow_kg_s")
#: running is steady when, over the last :data:`SETTLING_WINDOW` cycles, each of these changes by less
#: than :data:`SETTLED_CHANGE_RATIO` of its value (IDP and ODP of the stroke limit)
SETTLING_FIGURES = ("idp_m", "odp_m", "receiver_pressure_pa", "frequency_per_s")
SETTLED_CHANGE_RATIO = 1e-3
SETTLING_WINDOW = 5

def as_arrays(p: FreePistonParams) -> FreePistonParams:
    """``p`` with every value a float64 array: Python floats and NumPy scalars then share one
    compiled program (JAX traces a Python float as weakly typed)."""
    return jax.tree.map(lambda v: np.asarray(v, float), p)


def settled_cycle(p: FreePistonParams, figures: dict) -> int | None:
    """The first cycle (0-based) from which running is steady to the end, or None (the core's rule,
    :func:`~enginelab.core.settling.settled_from`, over windows of :data:`SETTLING_WINDOW` + 1 cycles)."""
    return settled_from({name: figures[name] for name in SETTLING_FIGURES}, SETTLED_CHANGE_RATIO, SETTLING_WINDOW + 1,
                        {"idp_m": p.stroke_limit_m, "odp_m": p.stroke_limit_m})


@dataclasses.dataclass(frozen=True)
class FreePistonModel:
    """How a run is computed: the combustion model (1 or 2, ME-240 §3.1) and the adaptive solver's
    tolerances."""

    combustion_model: int = 2
    relative_tolerance: float = 1e-8
    absolute_tolerance: float = 1e-10


#: the adaptive solve's output step (each a Tsit5 solve with its located events); a cycle takes
#: about 29 ms
OUTPUT_STEP_S = 5e-3
#: the output step of a traced cycle
TRACE_STEP_S = 2.5e-5
#: events one output step may hold (a cycle has 7-8, two or three of them close about IDP)
MAX_EVENTS = 6
#: a cycle takes at most this long (two half cycles, each stopped by the stall limit)
LONGEST_CYCLE_S = 2.0 * STALL_S


@functools.cache
def simulation(model: FreePistonModel, cycles: int, step_s: float = OUTPUT_STEP_S,
               forward_mode: bool = False) -> Simulation:
    """The gasifier (component ``piston``) run in the core until ``cycles`` inner dead points, or a
    failure: one Simulation (and compiled program) per power of two of cycles. Its states are
    recorded every ``step_s`` (and its outputs too unless that is :data:`OUTPUT_STEP_S`);
    ``forward_mode``: ``solve`` differentiable by ``jacfwd`` (see :class:`Simulation`)."""
    bucket = 2 ** max(0, math.ceil(math.log2(max(cycles, 1))))
    system = System([FreePiston("piston", model.combustion_model)], name="free-piston")
    return Simulation(system, step_s, step_s * math.ceil(bucket * LONGEST_CYCLE_S / step_s), method="tsit5",
                      rtol=model.relative_tolerance, atol=model.absolute_tolerance, max_events=MAX_EVENTS,
                      record=() if step_s == OUTPUT_STEP_S else None, stop_at="piston.inner_dead_point",
                      forward_mode=forward_mode)


def cycle_records(result) -> dict:
    """Each completed cycle's record (RECORD names, numpy arrays, the start's partial cycle first)
    from a run's recorded points: the ``last_*`` values where ``cycles_count`` rose."""
    count = np.asarray(result["piston.cycles_count"])
    rises = np.flatnonzero(np.diff(count) > 0) + 1
    if np.any(np.diff(count) > 1):
        raise SimulationError("piston.cycles_count", f"t = {result.time_s[np.argmax(np.diff(count) > 1)]:.6g} s",
                              "rose by more than one between two recorded points (a shorter output step)")
    return {name: np.asarray(result[f"piston.last_{name}"])[rises] for name in RECORD}


def end_state(run: Result) -> dict:
    """The piston's states at the end of a run (local names: an IDP, the next cycle begun)."""
    return {name.removeprefix("piston."): value for name, value in run.final().items() if name.startswith("piston.")}


def simulate(p: FreePistonParams, model: FreePistonModel = FreePistonModel(), cycles: int = 100,
             start_receiver_pressure_pa: float | None = None) -> Result:
    """Run the gasifier ``cycles`` cycles (after the start's first inward stroke) from rest at
    :data:`START_POSITION_FRAC` of the stroke, the receiver at ambient temperature and, unless given,
    :data:`START_PRESSURE_RATIO` × ambient pressure (ME-240 §3.4's runs). Its Result holds each
    cycle's figures (:func:`cycle_figures`) as its per-cycle table, the last cycle's as its key
    figures, the limit that ended it early as its failure, the cycle after which it ran steadily
    (:func:`settled_cycle`) as its settling, and the parameters and model in its provenance."""
    initial = {}
    if start_receiver_pressure_pa is not None:
        initial = start_state(p, START_POSITION_FRAC * p.stroke_limit_m, start_receiver_pressure_pa,
                              p.ambient_temperature_k)
    result = simulation(model, cycles + 1).run({"piston": as_arrays(p)}, initial_state={
        **{f"piston.{name}": value for name, value in initial.items()}, "simulation.stops_left_count": cycles + 1})
    records = {name: values[1:] for name, values in cycle_records(result).items()}  # the start's is no cycle
    figures = {name: np.asarray(values) for name, values in cycle_figures(p, records).items()}
    failure = result.failure
    steady = None if failure else settled_cycle(p, figures)
    done = np.flatnonzero(np.isfinite(figures["idp_m"]))
    last = {name: float(values[done[-1]]) for name, values in figures.items()} if len(done) else {}
    absent = {} if last else dict.fromkeys(figures, f"no cycle completed: {failure}")
    warnings = () if failure or steady is not None else (
        "running has not settled: the dead points, receiver pressure or frequency still change (run more cycles)",)
    return result.replace(cycles=figures, kpis=last, absent=absent, warnings=warnings,
                          settling=Settling(steady is not None, after_cycles=steady),
                          provenance={"params": p, "model": model})


def made_by(run: Result) -> tuple[FreePistonParams, FreePistonModel]:
    """The parameters and the model of a run of :func:`simulate`, from its provenance (as objects,
    or as the dictionaries a saved and loaded Result holds)."""
    params, model = run.provenance["params"], run.provenance["model"]
    return (params if isinstance(params, FreePistonParams) else FreePistonParams.from_dict(params),
            model if isinstance(model, FreePistonModel) else FreePistonModel(**model))


def trace_cycle(run: Result) -> dict:
    """The cycle after a run's last (a run of :func:`simulate`), sampled every :data:`TRACE_STEP_S`:
    the time from its inner dead point, the pistons' motion and each chamber's pressure and
    volume, as numpy arrays."""
    if run.failure is not None:
        raise ValueError(f"a run that failed ({run.failure}) has no cycle to trace")
    restarted = ("cycle_start_s", "last_dead_point_s")  # the trace's time starts at its IDP
    params, model = made_by(run)
    result = simulation(model, 1, TRACE_STEP_S).run({"piston": as_arrays(params)}, initial_state={
        f"piston.{name}": value for name, value in end_state(run).items() if name not in restarted})
    within = result.time_s <= result.final()["simulation.stop_time_s"]
    names = ("position_m", "speed_m_s", *FreePiston.outputs)
    return {"time_s": result.time_s[within], **{name: np.asarray(result[f"piston.{name}"])[within] for name in names}}
