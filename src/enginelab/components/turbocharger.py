"""Turbocharger parts and the diesel fuel command of a mean-value turbo-diesel engine."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import diesel_fueling, flow, manifold, turbocharger
from ..physics.fuels import fuel

DIESEL = fuel("diesel")  # the defaults' fuel


class CompressorParams(Params):
    ambient_pressure_pa: float = param(1.0e5, doc="compressor inlet pressure", gt=0.0)
    ambient_temperature_k: float = param(298.0, doc="compressor inlet temperature", gt=0.0)
    cp_j_kgk: float = param(1005.0, doc="cp of air", gt=0.0)
    heat_capacity_ratio: float = param(1.4, doc="κ of air", gt=1.0, tunable=False)
    compressor_eff: float = param(0.75, doc="isentropic efficiency η_c", gt=0.0, le=1.0)
    wheel_radius_m: float = param(0.04, doc="impeller tip radius r", gt=0.0)
    head_coefficient_ratio: float = param(1.0, doc="ψ: zero-flow head is ψ (ω r)²/2", gt=0.0)
    reference_flow_kg_s: float = param(0.71, doc="largest flow ṁ_ref at the reference speed", gt=0.0)
    reference_speed_rad_s: float = param(11250.0, doc="reference shaft speed ω_ref", gt=0.0)


class Compressor(Component):
    """Flow, outlet temperature and power from the shaft speed and the boost pressure ratio."""

    Params = CompressorParams
    inputs = ("shaft_speed_rad_s", "boost_pressure_pa")
    outputs = ("mass_flow_kg_s", "power_w", "outlet_temperature_k", "pressure_ratio")

    def output(self, time_s, x, u, p):
        ratio = u["boost_pressure_pa"] / p.ambient_pressure_pa
        mass_flow = turbocharger.compressor_flow_kg_s(ratio, u["shaft_speed_rad_s"], p.ambient_temperature_k,
                                                      p.cp_j_kgk, p.heat_capacity_ratio, p.wheel_radius_m,
                                                      p.head_coefficient_ratio, p.reference_flow_kg_s,
                                                      p.reference_speed_rad_s)
        outlet = turbocharger.compressor_outlet_temperature_k(ratio, p.ambient_temperature_k, p.heat_capacity_ratio,
                                                              p.compressor_eff)
        return {"mass_flow_kg_s": mass_flow, "power_w": mass_flow * p.cp_j_kgk * (outlet - p.ambient_temperature_k),
                "outlet_temperature_k": outlet, "pressure_ratio": ratio}


class IntercoolerParams(Params):
    effectiveness_eff: float = param(0.7, doc="effectiveness ε: the share of the largest temperature drop",
                                     ge=0.0, le=1.0)
    coolant_temperature_k: float = param(298.0, doc="temperature of the cooling air or water", gt=0.0)


class Intercooler(Component):
    """Charge-air cooler: ϑ_out = ϑ_in - ε (ϑ_in - ϑ_coolant); its pressure drop is neglected."""

    Params = IntercoolerParams
    inputs = ("inlet_temperature_k",)
    outputs = ("outlet_temperature_k",)

    def output(self, time_s, x, u, p):
        return {"outlet_temperature_k": turbocharger.intercooler_outlet_temperature_k(
            u["inlet_temperature_k"], p.coolant_temperature_k, p.effectiveness_eff)}


class ExhaustManifoldParams(Params):
    volume_m3: float = param(8.0e-3, doc="exhaust manifold volume", gt=0.0)
    gas_constant_j_kgk: float = param(287.0, doc="R of the exhaust gas", gt=0.0)
    cp_j_kgk: float = param(1150.0, doc="cp of the exhaust gas", gt=0.0)
    exhaust_energy_frac: float = param(0.35, doc="share of the fuel energy that leaves as exhaust enthalpy",
                                       gt=0.0, lt=1.0)
    lower_heating_value_j_kg: float = param(DIESEL.lower_heating_value_j_kg, doc="fuel lower heating value "
                                            "(default diesel's, data/fuels.yaml)", gt=0.0)
    thermal_time_s: float = param(0.3, doc="time constant of the exhaust temperature", gt=0.0)
    initial_pressure_pa: float = param(1.1e5, doc="exhaust pressure at t = 0", gt=0.0)
    initial_temperature_k: float = param(600.0, doc="exhaust temperature at t = 0", gt=0.0)


class ExhaustManifold(Component):
    """Filling and emptying of the exhaust manifold at the exhaust temperature, which follows its
    quasi-steady value ϑ_im + f_ex ṁ_f H_l/((ṁ_a + ṁ_f) cp) with a first-order lag; the pressure
    rate carries the temperature's change, so the mass pV/(Rϑ) changes by the net inflow alone
    (:func:`~enginelab.physics.manifold.pressure_rate_pa_s`)."""

    Params = ExhaustManifoldParams
    states = ("pressure_pa", "temperature_k")
    inputs = ("air_flow_kg_s", "fuel_flow_kg_s", "outflow_kg_s", "intake_temperature_k")
    outputs = ("pressure_pa", "temperature_k")
    feedthrough = False

    def initial_state(self, p):
        return {"pressure_pa": p.initial_pressure_pa, "temperature_k": p.initial_temperature_k}

    def rhs(self, time_s, x, u, p):
        target = turbocharger.exhaust_temperature_k(u["intake_temperature_k"], u["air_flow_kg_s"], u["fuel_flow_kg_s"],
                                                    p.lower_heating_value_j_kg, p.exhaust_energy_frac, p.cp_j_kgk)
        temperature_rate = (target - x["temperature_k"]) / p.thermal_time_s
        return {"pressure_pa": manifold.pressure_rate_pa_s((u["air_flow_kg_s"], u["fuel_flow_kg_s"]), u["outflow_kg_s"],
                                                           x["pressure_pa"], x["temperature_k"], temperature_rate,
                                                           p.volume_m3, p.gas_constant_j_kgk),
                "temperature_k": temperature_rate}

    def output(self, time_s, x, u, p):
        return {"pressure_pa": x["pressure_pa"], "temperature_k": x["temperature_k"]}


class TurbineParams(Params):
    effective_area_m2: float = param(2.0e-3, doc="effective flow area of the turbine", gt=0.0)
    wastegate_area_m2: float = param(0.0, doc="open area of the wastegate, in parallel (0: closed)", ge=0.0)
    ambient_pressure_pa: float = param(1.0e5, doc="pressure after the turbine", gt=0.0)
    gas_constant_j_kgk: float = param(287.0, doc="R of the exhaust gas", gt=0.0)
    cp_j_kgk: float = param(1150.0, doc="cp of the exhaust gas", gt=0.0)
    heat_capacity_ratio: float = param(1.35, doc="κ of the exhaust gas", gt=1.0, tunable=False)
    turbine_eff: float = param(0.7, doc="turbine efficiency η_t (including the mechanical losses)", gt=0.0, le=1.0)


class Turbine(Component):
    """Turbine and wastegate as orifices to ambient; only the turbine flow does work."""

    Params = TurbineParams
    inputs = ("exhaust_pressure_pa", "exhaust_temperature_k")
    outputs = ("mass_flow_kg_s", "power_w")

    def output(self, time_s, x, u, p):
        def through(area):
            return flow.orifice_mass_flow_kg_s(area, 1.0, u["exhaust_pressure_pa"], u["exhaust_temperature_k"],
                                               p.ambient_pressure_pa, u["exhaust_temperature_k"],
                                               p.gas_constant_j_kgk, p.heat_capacity_ratio)
        turbine_flow = through(p.effective_area_m2)
        expansion = jnp.maximum(u["exhaust_pressure_pa"] / p.ambient_pressure_pa, 1.0)
        power = turbocharger.turbine_power_w(jnp.maximum(turbine_flow, 0.0), u["exhaust_temperature_k"], expansion,
                                             p.cp_j_kgk, p.heat_capacity_ratio, p.turbine_eff)
        return {"mass_flow_kg_s": turbine_flow + through(p.wastegate_area_m2), "power_w": power}


class TurboShaftParams(Params):
    inertia_kg_m2: float = param(0.00085, doc="rotor inertia J (Luo et al.: 0.00085 kg·m² original, 0.0005 reduced)",
                                 gt=0.0)
    initial_speed_rad_s: float = param(3000.0, doc="shaft speed at t = 0", ge=0.0)


class TurboShaft(Component):
    """J dω/dt = (P_t - P_c)/ω: the rotor inertia sets the turbo lag."""

    Params = TurboShaftParams
    states = ("speed_rad_s",)
    inputs = ("turbine_power_w", "compressor_power_w")
    outputs = ("speed_rad_s",)
    feedthrough = False

    def initial_state(self, p):
        return {"speed_rad_s": p.initial_speed_rad_s}

    def rhs(self, time_s, x, u, p):
        return {"speed_rad_s": turbocharger.shaft_speed_rate_rad_s2(u["turbine_power_w"], u["compressor_power_w"],
                                                                    x["speed_rad_s"], p.inertia_kg_m2)}

    def output(self, time_s, x, u, p):
        return {"speed_rad_s": x["speed_rad_s"]}


class DieselFuelingParams(Params):
    full_load_fuel_kg: float = param(0.5e-3, doc="fuel per engine cycle at full pedal", gt=0.0)
    smoke_limit_lambda_ratio: float = param(1.3, doc="smallest λ the fuel limiter allows", gt=1.0)
    stoichiometric_afr_ratio: float = param(DIESEL.stoichiometric_afr_ratio, doc="L_st of the fuel (default "
                                            "diesel's, data/fuels.yaml)", gt=0.0)
    rated_speed_rad_s: float = param(219.9, doc="speed from which the governor takes fuel away (default 2100 rpm)",
                                     gt=0.0)
    high_idle_speed_rad_s: float = param(240.9, doc="speed at which the governor has cut all fuel (default 2300 rpm)",
                                         gt=0.0)


class DieselFueling(Component):
    """Fuel per cycle = pedal share of the full-load fuel, times a droop governor that falls from 1
    at the rated speed to 0 at high idle, limited to λ ≥ λ_smoke by the air flow (the smoke limiter
    that makes a turbo-diesel wait for its boost)."""

    Params = DieselFuelingParams
    inputs = ("pedal_frac", "speed_rad_s", "air_flow_kg_s")
    outputs = ("fuel_flow_kg_s", "smoke_limited_frac")
    input_bounds = {"pedal_frac": {"ge": 0.0, "le": 1.0}}

    def output(self, time_s, x, u, p):
        governor = diesel_fueling.droop_governor_frac(u["speed_rad_s"], p.rated_speed_rad_s, p.high_idle_speed_rad_s)
        demanded = diesel_fueling.demanded_fuel_flow_kg_s(u["pedal_frac"], p.full_load_fuel_kg, u["speed_rad_s"],
                                                          governor)
        allowed = diesel_fueling.smoke_limited_fuel_flow_kg_s(u["air_flow_kg_s"], p.stoichiometric_afr_ratio,
                                                              p.smoke_limit_lambda_ratio)
        return {"fuel_flow_kg_s": jnp.minimum(demanded, allowed),
                "smoke_limited_frac": jnp.where(allowed < demanded, 1.0, 0.0)}
