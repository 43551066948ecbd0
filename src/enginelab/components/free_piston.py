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

Every switch is a located event of an adaptive diffrax solve: the dead points (ẋ = 0), the ports
and model II's start of heat release and end of fuel (positions), the compressor's valves
(pressures) and the mechanical limits. Derivatives are forward-mode (jvp, jacfwd): the run is a
loop of event-located segments, which reverse mode cannot differentiate. A cycle runs from one
inner dead point to the next. Everything the report leaves to its predecessor ME-230 (which we do
not have) is an assumption, marked as such in :class:`FreePistonParams` and
``docs/models/free-piston.md``.
"""

from __future__ import annotations

import dataclasses
import functools

import diffrax
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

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


#: the continuous states, then the integrals a cycle's figures are made of (reset at each IDP)
STATES = ("position_m", "speed_m_s", "receiver_mass_kg", "receiver_energy_j")
INTEGRALS = ("diesel_work_j", "open_port_work_j", "compressor_work_j", "bounce_work_j", "negative_bounce_work_j",
             "friction_work_j", "delivered_kg", "turbine_kg", "turbine_temperature_kg_k", "gas_energy_j",
             "receiver_pressure_pa_s")
_Y = {name: i for i, name in enumerate(STATES + INTEGRALS)}

# the diesel cylinder's next located event
NONE, TRAP, HEAT_START, FUEL_OUT, PORTS_OPEN = range(5)
# the compressor's valves
CLOSED, DELIVERING, INDUCTING = range(3)
# why a run stopped before its cycles were done
RUNNING, INNER_LIMIT, OUTER_LIMIT, STALLED = range(4)
FAILURES = {INNER_LIMIT: "the pistons hit the inner mechanical limit",
            OUTER_LIMIT: "the pistons hit the outer mechanical limit",
            STALLED: "the pistons stopped (no dead point within a segment's time limit)"}
NO_GAS_EXCHANGE = "the pistons turned before the exhaust ports (ODP short of x_d4): no gas exchange"

#: a segment (between two events) longer than this has stalled
SEGMENT_LIMIT_S = 0.2
#: events a cycle may have at most (it has 7 or 8)
SEGMENTS_PER_CYCLE = 24


@dataclasses.dataclass(frozen=True)
class FreePistonModel:
    """What the compiled run is made of: the combustion model (1 or 2, ME-240 §3.1) and the
    solver's tolerances."""

    combustion_model: int = 2
    relative_tolerance: float = 1e-8
    absolute_tolerance: float = 1e-10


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


def receiver_volume_m3(p: FreePistonParams, y, mode):
    """The receiver's volume, and the diesel cylinder's while its ports are open (one volume then)."""
    return p.receiver_volume_m3 + mode["ports_open"] * p.diesel_area_m2 * y[_Y["position_m"]]


def receiver_pressure_pa(p: FreePistonParams, y, mode):
    return (p.heat_capacity_ratio - 1.0) * y[_Y["receiver_energy_j"]] / receiver_volume_m3(p, y, mode)


def receiver_temperature_k(p: FreePistonParams, y):
    """T = U/(m c_v): the receiver's gas (with the cylinder's while the ports are open)."""
    return (p.heat_capacity_ratio - 1.0) * y[_Y["receiver_energy_j"]] / (y[_Y["receiver_mass_kg"]]
                                                                         * p.gas_constant_j_kgk)


def delivery_pressure_pa(p: FreePistonParams, y, mode):
    return (1.0 + p.delivery_valve_loss_frac) * receiver_pressure_pa(p, y, mode)


def induction_pressure_pa(p: FreePistonParams):
    return (1.0 - p.inlet_valve_loss_frac) * p.ambient_pressure_pa


def delivery_temperature_k(p: FreePistonParams, pressure_pa):
    """The delivered air's temperature: inducted at ambient temperature, compressed along the
    compression exponent (no mixing with the clearance gas, assumed)."""
    return fp.polytropic_temperature_k(p.ambient_temperature_k, pressure_pa / induction_pressure_pa(p),
                                       p.compressor_compression_exponent_ratio)


def diesel_pressure_pa(p: FreePistonParams, y, mode):
    """The charge's pressure on its anchor's polytropic; after IDP (``burning``) held at the burn's
    pressure until the end of combustion at the anchor's volume V₇, then expanding (ME-240 Figures
    3-4): one closed form, so that a burn however short needs no event of its own."""
    volume_m3 = p.diesel_area_m2 * y[_Y["position_m"]]
    volume_m3 = jnp.where(mode["burning"] > 0.5, jnp.maximum(volume_m3, mode["diesel_volume_m3"]), volume_m3)
    closed = fp.polytropic_pressure_pa(mode["diesel_pressure_pa"], mode["diesel_volume_m3"], volume_m3,
                                       mode["diesel_exponent_ratio"])
    return jnp.where(mode["ports_open"] > 0.5, receiver_pressure_pa(p, y, mode), closed)


def compressor_pressure_pa(p: FreePistonParams, y, mode):
    exponent = jnp.where(mode["direction"] > 0.0, p.compressor_compression_exponent_ratio,
                         p.compressor_expansion_exponent_ratio)
    closed = fp.polytropic_pressure_pa(mode["compressor_pressure_pa"], mode["compressor_volume_m3"],
                                       compressor_volume_m3(p, y[_Y["position_m"]]), exponent)
    return jnp.select([mode["compressor"] == DELIVERING, mode["compressor"] == INDUCTING],
                      [delivery_pressure_pa(p, y, mode), induction_pressure_pa(p)], closed)


def _rates(p: FreePistonParams, y, mode):
    x, v = y[_Y["position_m"]], y[_Y["speed_m_s"]]
    gamma, cp = _gas(p)
    p_d, p_c = diesel_pressure_pa(p, y, mode), compressor_pressure_pa(p, y, mode)
    p_b, p_nb = bounce_pressure_pa(p, x), negative_bounce_pressure_pa(p, x)
    friction = fp.friction_force_n(v, p.coulomb_friction_n, p.viscous_friction_n_s_m, p.friction_speed_m_s)
    force = p_d * p.diesel_area_m2 + p_nb * p.negative_bounce_area_m2 - p_c * p.compressor_area_m2 \
        - p_b * p.bounce_area_m2 + friction
    delivery_k = delivery_temperature_k(p, p_c)
    delivered = jnp.where(mode["compressor"] == DELIVERING,
                          p_c * p.compressor_area_m2 * jnp.maximum(v, 0.0) / (p.gas_constant_j_kgk * delivery_k), 0.0)
    p_r, t_r = receiver_pressure_pa(p, y, mode), receiver_temperature_k(p, y)
    open_work_w = mode["ports_open"] * p_d * p.diesel_area_m2 * v  # the receiver's gas on the diesel pistons
    turbine = flow.orifice_mass_flow_kg_s(p.nozzle_area_m2, 1.0, p_r, t_r, p.ambient_pressure_pa,
                                          p.ambient_temperature_k, p.gas_constant_j_kgk, gamma)
    rates = {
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
    return jnp.stack([rates[name] for name in STATES + INTEGRALS])


def _conditions(p: FreePistonParams):
    """The event functions, each positive until its event and falling through zero at it (a
    function whose event is not pending this segment stays at 1)."""
    def dead_point(t, y, args, **kwargs):
        mode = args
        return mode["direction"] * y[_Y["speed_m_s"]]

    def diesel(t, y, args, **kwargs):
        mode = args
        gap = mode["direction"] * (mode["event_volume_m3"] - p.diesel_area_m2 * y[_Y["position_m"]])
        return jnp.where(mode["event"] == NONE, 1.0, gap / p.diesel_area_m2)

    def valve(t, y, args, **kwargs):
        mode = args
        closed = mode["compressor"] == CLOSED
        p_c = compressor_pressure_pa(p, y, mode)
        gap = jnp.where(mode["direction"] > 0.0, delivery_pressure_pa(p, y, mode) - p_c,
                        p_c - induction_pressure_pa(p))
        return jnp.where(closed, gap / p.ambient_pressure_pa, 1.0)

    def inner_limit(t, y, args, **kwargs):
        return y[_Y["position_m"]]

    def outer_limit(t, y, args, **kwargs):
        return p.stroke_limit_m - y[_Y["position_m"]]

    return dead_point, diesel, valve, inner_limit, outer_limit


def _segment(model: FreePistonModel, p: FreePistonParams, t0, y0, mode, dense: bool = False):
    """Integrate from t0 to the next event; returns its time, the state there and which event (with
    ``dense``, (which, the solution) to sample the segment from)."""
    tolerance = dict(rtol=model.relative_tolerance, atol=model.absolute_tolerance)
    solution = diffrax.diffeqsolve(
        diffrax.ODETerm(lambda t, y, mode: _rates(p, y, mode)), diffrax.Tsit5(), t0, t0 + SEGMENT_LIMIT_S, None, y0,
        args=mode, stepsize_controller=diffrax.PIDController(**tolerance, dtmin=1e-9),
        event=diffrax.Event(_conditions(p), root_finder=optx.Newton(rtol=1e-12, atol=1e-12), direction=False),
        saveat=diffrax.SaveAt(t1=True, dense=dense), adjoint=diffrax.ForwardMode(), max_steps=4096, throw=False)
    mask = jnp.stack([jnp.asarray(m) for m in solution.event_mask])
    which = jnp.where(jnp.any(mask), jnp.argmax(mask), -1)
    return solution.ts[-1], solution.ys[-1], (which, solution) if dense else which


#: the record of one cycle (inner dead point to inner dead point), as :func:`run_cycles` returns it
RECORD = INTEGRALS + ("idp_m", "odp_m", "period_s", "heat_j", "port_out_j", "port_in_j", "cylinder_energy_change_j",
                      "trapped_kg", "peak_pressure_pa", "ports_opened", "failure", "end_s")
#: ME-240's IDP at its best timing (§3.1.2, about 0.25 in from IML): model II's first x_d5 follows it
FIRST_IDP_GUESS_M = 0.25 * INCH_M


def fuel_heat_j(p: FreePistonParams):
    """m_f HV η: the heat a cycle's fuel gives the charge (ME-240 eq. 1)."""
    return p.fuel_per_cycle_kg * p.lower_heating_value_j_kg * p.diesel_eff


def _diesel_volume_m3(p: FreePistonParams, y):
    return p.diesel_area_m2 * y[_Y["position_m"]]


def _cylinder_energy_j(p: FreePistonParams, y, mode):
    """The diesel charge's internal energy p V/(γ - 1)."""
    return diesel_pressure_pa(p, y, mode) * _diesel_volume_m3(p, y) / (p.heat_capacity_ratio - 1.0)


def _anchor(mode, pressure_pa, volume_m3, exponent_ratio, event, event_volume_m3, **changes):
    return {**mode, "diesel_pressure_pa": pressure_pa, "diesel_volume_m3": volume_m3,
            "diesel_exponent_ratio": exponent_ratio, "event": jnp.asarray(event, float),
            "event_volume_m3": event_volume_m3, **changes}


def _ports_volume_m3(p: FreePistonParams):
    return p.diesel_area_m2 * p.exhaust_port_position_m


def _diesel_events(model: FreePistonModel, p: FreePistonParams):
    """What each of the diesel cylinder's located events does: (y, mode) -> (y, mode)."""
    gamma = p.heat_capacity_ratio
    ports_m3 = _ports_volume_m3(p)

    def none(y, mode):
        return y, mode

    def trap(y, mode):
        # the ports close: the cylinder holds receiver-pressure air at the delivered air's temperature
        # (scavenged with fresh air, not the receiver's mixture), the receiver the rest
        p_r = receiver_pressure_pa(p, y, mode)
        air_k = delivery_temperature_k(p, delivery_pressure_pa(p, y, mode))
        trapped_kg = p_r * ports_m3 / (p.gas_constant_j_kgk * air_k)
        charge_j = p_r * ports_m3 / (gamma - 1.0)
        y = y.at[_Y["receiver_mass_kg"]].add(-trapped_kg).at[_Y["receiver_energy_j"]].add(-charge_j)
        heat_starts = (model.combustion_model == 2) & (mode["next_heat_volume_m3"] < ports_m3)
        return y, _anchor(mode, p_r, ports_m3, gamma, jnp.where(heat_starts, HEAT_START, NONE),
                          mode["next_heat_volume_m3"], ports_open=0.0, trapped_kg=trapped_kg,
                          port_in_j=mode["port_in_j"] + charge_j)

    def heat_start(y, mode):
        # model II: from x_d5 the charge follows the combustion exponent until its fuel is burnt
        p5, v5 = diesel_pressure_pa(p, y, mode), _diesel_volume_m3(p, y)
        fuel_out_m3 = fp.polytropic_heat_volume_m3(p5, v5, fuel_heat_j(p), gamma, p.combustion_exponent_ratio)
        return y, _anchor(mode, p5, v5, p.combustion_exponent_ratio, FUEL_OUT, fuel_out_m3,
                          heat_start_pressure_pa=p5, heat_start_volume_m3=v5)

    def fuel_out(y, mode):
        return y, _anchor(mode, diesel_pressure_pa(p, y, mode), _diesel_volume_m3(p, y), gamma, NONE, 0.0)

    def ports_open(y, mode):
        # blow-down: the charge joins the receiver's gas, the cylinder its volume
        out_j = _cylinder_energy_j(p, y, mode)
        y = y.at[_Y["receiver_mass_kg"]].add(mode["trapped_kg"]).at[_Y["receiver_energy_j"]].add(out_j)
        return y, _anchor(mode, mode["diesel_pressure_pa"], mode["diesel_volume_m3"], mode["diesel_exponent_ratio"],
                          NONE, 0.0, ports_open=1.0, ports_opened=1.0, burning=0.0,
                          port_out_j=mode["port_out_j"] + out_j)

    return none, trap, heat_start, fuel_out, ports_open


def _outer_dead_point(p: FreePistonParams, y, mode):
    """The stroke turns inward: the compressor closes (delivery ends), the ports, if open, close next."""
    x = y[_Y["position_m"]]
    compressor = {"compressor": jnp.asarray(CLOSED, float),
                  "compressor_pressure_pa": compressor_pressure_pa(p, y, mode),
                  "compressor_volume_m3": compressor_volume_m3(p, x)}
    opened = mode["ports_open"] > 0.5
    # ports that never opened leave the burnt charge to be compressed again: a failed cycle, recorded
    diesel = _anchor(mode, diesel_pressure_pa(p, y, mode), _diesel_volume_m3(p, y), p.heat_capacity_ratio,
                     NONE, 0.0, burning=0.0)
    diesel = jax.tree.map(lambda kept, anew: jnp.where(opened, kept, anew), mode, diesel)
    event = jnp.where(opened, TRAP, diesel["event"])
    return y, {**diesel, **compressor, "event": event, "event_volume_m3": _ports_volume_m3(p),
               "direction": jnp.asarray(-1.0), "odp_m": x}


def _valve_opens(p: FreePistonParams, y, mode):
    return y, {**mode, "compressor": jnp.where(mode["direction"] > 0.0, DELIVERING, INDUCTING).astype(float)}


def _failure(code):
    def stop(y, mode):
        return y, {**mode, "failure": jnp.asarray(code, float)}
    return stop


def _after_event(model: FreePistonModel, p: FreePistonParams, which, y, mode):
    """What the event ``which`` (an index of :func:`_conditions`, -1 for none) does to (y, mode).
    An inner dead point only marks the mode (``at_idp``): :func:`_inner_dead_point` does the rest."""
    diesel_events = _diesel_events(model, p)

    def dead_point(y, mode):
        return jax.lax.cond(mode["direction"] > 0.0, _outer_dead_point,
                            lambda p, y, mode: (y, {**mode, "at_idp": jnp.asarray(1.0)}), p, y, mode)

    def diesel(y, mode):
        return jax.lax.switch(mode["event"].astype(int), diesel_events, y, mode)

    branches = (dead_point, diesel, functools.partial(_valve_opens, p), _failure(INNER_LIMIT),
                _failure(OUTER_LIMIT), _failure(STALLED))
    return jax.lax.switch(jnp.where(which < 0, len(branches) - 1, which), branches, y, mode)


def _to_inner_dead_point(model: FreePistonModel, p: FreePistonParams, t, y, mode):
    """Events from here to the next inner dead point (or to a failure)."""

    def running(carry):
        t, y, mode, count = carry
        return (mode["at_idp"] < 0.5) & (mode["failure"] == RUNNING)

    def step(carry):
        t, y, mode, count = carry
        t, y, which = _segment(model, p, t, y, mode)
        y, mode = _after_event(model, p, which, y, mode)
        mode = {**mode, "failure": jnp.where((count + 1 >= SEGMENTS_PER_CYCLE) & (mode["at_idp"] < 0.5)
                                             & (mode["failure"] == RUNNING), STALLED, mode["failure"])}
        return t, y, mode, count + 1

    t, y, mode, _ = jax.lax.while_loop(running, step, (t, y, mode, 0))
    return t, y, mode


def _inner_dead_point(model: FreePistonModel, p: FreePistonParams, t, y, mode):
    """The cycle ends: its record, then the next begins with the burn at IDP (model I, or the rest
    of model II's fuel), the compressor closed and the integrals reset."""
    gamma = p.heat_capacity_ratio
    x, v6 = y[_Y["position_m"]], _diesel_volume_m3(p, y)
    heat_j = fuel_heat_j(p)
    started = mode["heat_start_volume_m3"] > 0.0
    before_j = jnp.where(started, jnp.minimum(heat_j, fp.polytropic_heat_j(
        mode["heat_start_pressure_pa"], jnp.where(started, mode["heat_start_volume_m3"], v6), v6, gamma,
        p.combustion_exponent_ratio)), 0.0)
    energy_j = _cylinder_energy_j(p, y, mode)
    record = {**{name: y[_Y[name]] for name in INTEGRALS}, "idp_m": x, "odp_m": mode["odp_m"],
              "period_s": t - mode["cycle_start_s"], "heat_j": mode["heat_j"] + before_j,
              "port_out_j": mode["port_out_j"], "port_in_j": mode["port_in_j"],
              "cylinder_energy_change_j": energy_j - mode["cylinder_energy_j"], "trapped_kg": mode["trapped_kg"],
              "peak_pressure_pa": mode["peak_pressure_pa"], "ports_opened": mode["ports_opened"],
              "failure": mode["failure"], "end_s": t}
    burn_pa, end_m3 = fp.constant_volume_then_pressure_burn(diesel_pressure_pa(p, y, mode), v6, heat_j - before_j,
                                                            p.peak_pressure_pa, gamma)
    moved = jnp.abs(x - mode["idp_reference_m"]) > p.timing_dead_band_m
    reference_m = jnp.where(moved, x, mode["idp_reference_m"])
    mode = _anchor(mode, burn_pa, end_m3, gamma, PORTS_OPEN, _ports_volume_m3(p), burning=jnp.asarray(1.0),
                   compressor=jnp.asarray(CLOSED, float), compressor_pressure_pa=compressor_pressure_pa(p, y, mode),
                   compressor_volume_m3=compressor_volume_m3(p, x), direction=jnp.asarray(1.0),
                   at_idp=jnp.asarray(0.0), cycle_start_s=t, heat_j=heat_j - before_j, port_out_j=0.0, port_in_j=0.0,
                   cylinder_energy_j=energy_j, heat_start_pressure_pa=0.0, heat_start_volume_m3=0.0,
                   idp_reference_m=reference_m,
                   next_heat_volume_m3=p.diesel_area_m2 * (reference_m + p.heat_release_advance_m),
                   peak_pressure_pa=burn_pa, ports_opened=0.0)
    y = y.at[len(STATES):].set(0.0)
    return y, mode, record


def start(p: FreePistonParams, position_m, receiver_pressure_pa, receiver_temperature_k):
    """At rest at ``position_m`` (outside the ports), bounce charged, the compressor at ambient, the
    receiver at the given state: the air start of ME-240 §3.4."""
    gamma = p.heat_capacity_ratio
    volume_m3 = p.receiver_volume_m3 + p.diesel_area_m2 * position_m  # the cylinder's ports are open
    y = jnp.zeros(len(STATES) + len(INTEGRALS)).at[:len(STATES)].set(jnp.stack([
        jnp.asarray(position_m, float), 0.0, receiver_pressure_pa * volume_m3 / (p.gas_constant_j_kgk
                                                                                  * receiver_temperature_k),
        receiver_pressure_pa * volume_m3 / (gamma - 1.0)]))
    zero = jnp.asarray(0.0)
    mode = {"direction": jnp.asarray(-1.0), "diesel_pressure_pa": jnp.asarray(receiver_pressure_pa, float),
            "diesel_volume_m3": _ports_volume_m3(p), "diesel_exponent_ratio": jnp.asarray(gamma, float),
            "ports_open": jnp.asarray(1.0), "event": jnp.asarray(float(TRAP)), "event_volume_m3": _ports_volume_m3(p),
            "compressor": jnp.asarray(float(CLOSED)), "compressor_pressure_pa": jnp.asarray(p.ambient_pressure_pa),
            "compressor_volume_m3": compressor_volume_m3(p, jnp.asarray(position_m, float)),
            "trapped_kg": zero, "heat_start_pressure_pa": zero, "heat_start_volume_m3": zero,
            "idp_reference_m": jnp.asarray(FIRST_IDP_GUESS_M),
            "next_heat_volume_m3": p.diesel_area_m2 * (FIRST_IDP_GUESS_M + p.heat_release_advance_m),
            "heat_j": zero, "port_out_j": zero, "port_in_j": zero, "cylinder_energy_j": zero,
            "odp_m": jnp.asarray(position_m, float), "peak_pressure_pa": zero, "ports_opened": jnp.asarray(1.0),
            "failure": jnp.asarray(float(RUNNING)), "at_idp": zero, "cycle_start_s": zero, "burning": zero}
    return y, jax.tree.map(lambda v: jnp.asarray(v, float), mode)


def run_cycles(model: FreePistonModel, p: FreePistonParams, y, mode, cycles: int, t=0.0):
    """``cycles`` cycles from (y, mode); returns the final (t, y, mode) and each cycle's record
    (arrays of length ``cycles``; NaN from a failure on). The first call from :func:`start` ends
    at the first inner dead point: its record is the start's, not a cycle's."""
    def cycle(carry, _):
        def run(carry):
            t, y, mode = carry
            t, y, mode = _to_inner_dead_point(model, p, t, y, mode)
            y, mode_next, record = _inner_dead_point(model, p, t, y, mode)
            mode_next = {**mode_next, "failure": mode["failure"]}
            return (t, y, mode_next), record

        def skip(carry):
            return carry, {name: jnp.asarray(jnp.nan) for name in RECORD}

        carry, record = jax.lax.cond(carry[2]["failure"] == RUNNING, run, skip, carry)
        failed = record["failure"] != RUNNING
        return carry, {name: jnp.where(failed & (name != "failure"), jnp.nan, value) for name, value in record.items()}

    (t, y, mode), records = jax.lax.scan(cycle, (jnp.asarray(t, float), y, mode), None, length=cycles)
    return t, y, mode, records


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
#: where a run starts: at rest at this share of the stroke limit, the receiver at ambient temperature
#: and the delivery pressure ratio of ME-240 Table 2 (46 psia over 14.70 psia)
START_POSITION_FRAC = 0.88
START_PRESSURE_RATIO = 46.0 / 14.70


def as_arrays(p: FreePistonParams) -> FreePistonParams:
    """``p`` with every value a float64 array: Python floats and NumPy scalars then share one
    compiled program (JAX traces a Python float as weakly typed)."""
    return jax.tree.map(lambda v: np.asarray(v, float), p)


@functools.cache
def _compiled(model: FreePistonModel, cycles: int):
    return jax.jit(lambda p, y, mode: run_cycles(model, p, y, mode, cycles))


def settled_cycle(p: FreePistonParams, figures: dict) -> int | None:
    """The first cycle (0-based) from which running is steady to the end, or None."""
    scale = {"idp_m": p.stroke_limit_m, "odp_m": p.stroke_limit_m}
    steady = None
    count = len(figures["idp_m"])
    for k in range(count - 1, SETTLING_WINDOW - 1, -1):
        window = slice(k - SETTLING_WINDOW, k + 1)
        change = [np.ptp(figures[name][window]) / scale.get(name, abs(figures[name][k]))
                  for name in SETTLING_FIGURES]
        if not np.all(np.isfinite(change)) or max(change) >= SETTLED_CHANGE_RATIO:
            break
        steady = k - SETTLING_WINDOW
    return steady


@dataclasses.dataclass(frozen=True)
class FreePistonRun:
    """A run of ``cycles`` cycles from the air start: each cycle's figures (numpy arrays, SI), the
    cycle from which it ran steadily (None if it did not settle), and the failure that ended it
    early (None if none) with its time and position."""

    params: FreePistonParams
    model: FreePistonModel
    figures: dict
    settled_from: int | None
    failure: str | None
    end_time_s: float
    end_position_m: float
    end: tuple

    @property
    def last(self) -> dict:
        """The figures of the last cycle completed."""
        done = np.flatnonzero(np.isfinite(self.figures["idp_m"]))
        return {name: float(values[done[-1]]) for name, values in self.figures.items()} if len(done) else {}


def simulate(p: FreePistonParams, model: FreePistonModel = FreePistonModel(), cycles: int = 100,
             start_receiver_pressure_pa: float | None = None) -> FreePistonRun:
    """Run the gasifier ``cycles`` cycles (after the start's first inward stroke) from rest at
    :data:`START_POSITION_FRAC` of the stroke, the receiver at ambient temperature and, unless given,
    :data:`START_PRESSURE_RATIO` × ambient pressure (ME-240 §3.4's runs)."""
    if start_receiver_pressure_pa is None:
        start_receiver_pressure_pa = START_PRESSURE_RATIO * p.ambient_pressure_pa
    y, mode = start(p, START_POSITION_FRAC * p.stroke_limit_m, start_receiver_pressure_pa, p.ambient_temperature_k)
    t, y, mode, records = _compiled(model, cycles + 1)(as_arrays(p), y, mode)
    figures = {name: np.asarray(values)[1:] for name, values in cycle_figures(p, records).items()}
    code = int(mode["failure"])
    failure = FAILURES.get(code)
    if failure is None and np.asarray(records["ports_opened"])[-1] < 0.5:
        failure = NO_GAS_EXCHANGE
    return FreePistonRun(p, model, figures, None if failure else settled_cycle(p, figures), failure, float(t),
                         float(y[_Y["position_m"]]), (t, y, mode))


def chamber_signals(p: FreePistonParams, y, mode) -> dict:
    """The pistons' motion and each chamber's pressure and volume at state (y, mode)."""
    x = y[_Y["position_m"]]
    return {"position_m": x, "speed_m_s": y[_Y["speed_m_s"]],
            "diesel_pressure_pa": diesel_pressure_pa(p, y, mode), "diesel_volume_m3": p.diesel_area_m2 * x,
            "compressor_pressure_pa": compressor_pressure_pa(p, y, mode),
            "compressor_volume_m3": compressor_volume_m3(p, x),
            "bounce_pressure_pa": bounce_pressure_pa(p, x),
            "bounce_volume_m3": p.bounce_volume_m3 - p.bounce_area_m2 * x,
            "negative_bounce_pressure_pa": negative_bounce_pressure_pa(p, x),
            "negative_bounce_volume_m3": p.negative_bounce_volume_m3 + p.negative_bounce_area_m2 * x,
            "receiver_pressure_pa": receiver_pressure_pa(p, y, mode)}


#: points a traced segment is sampled at
TRACE_POINTS = 64


@functools.cache
def _tracer(model: FreePistonModel):
    """Compiled pieces of :func:`trace_cycle`: one segment sampled densely, and an event's effect."""
    def segment(p, t0, y0, mode):
        t1, y1, (which, solution) = _segment(model, p, t0, y0, mode, dense=True)
        times = jnp.linspace(t0, t1, TRACE_POINTS)
        states = jax.vmap(solution.evaluate)(times)
        return t1, y1, which, times, jax.vmap(lambda y: chamber_signals(p, y, mode))(states)

    def after(p, which, y, mode):
        return _after_event(model, p, which, y, mode)
    return jax.jit(segment), jax.jit(after)


def trace_cycle(run: FreePistonRun) -> dict:
    """The cycle after a run's last, sampled along each segment between its events: the time from
    its inner dead point and :func:`chamber_signals`, as numpy arrays."""
    if run.failure is not None:
        raise ValueError(f"a run that failed ({run.failure}) has no cycle to trace")
    segment, after = _tracer(run.model)
    t, y, mode = run.end
    start_s, pieces = float(t), []
    for _ in range(SEGMENTS_PER_CYCLE):
        t, y, which, times, signals = segment(run.params, t, y, mode)
        pieces.append({"time_s": np.asarray(times) - start_s, **{k: np.asarray(v) for k, v in signals.items()}})
        y, mode = after(run.params, which, y, mode)
        if float(mode["at_idp"]) > 0.5 or float(mode["failure"]) != RUNNING:
            break
    return {name: np.concatenate([piece[name] for piece in pieces]) for name in pieces[0]}
