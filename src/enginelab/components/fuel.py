"""The fuel path of a port-injected engine: injectors, wall film, exhaust and λ sensor."""

from __future__ import annotations

import jax.numpy as jnp

from ..core.component import Component
from ..params import Params, param
from ..physics import fuel_film, injection, transport_delay


class InjectorsParams(Params):
    cylinder_count: float = param(4.0, doc="number of cylinders z (one injection each per cycle)", gt=0.0)
    effective_area_m2: float = param(1.4e-7, doc="effective flow area A_eff of one open injector (3 g/s at 3 bar)",
                                     gt=0.0)
    fuel_density_kg_m3: float = param(750.0, doc="fuel density ρ_f", gt=0.0)
    pressure_difference_pa: float = param(3.0e5, doc="rail minus manifold pressure Δp (regulated)", gt=0.0)
    nominal_dead_time_s: float = param(1.0e-3, doc="opening delay Δt at the nominal battery voltage", ge=0.0)
    nominal_voltage_v: float = param(14.0, doc="battery voltage of the nominal dead time", gt=0.0)


class Injectors(Component):
    """Fuel delivered for a commanded injection time: ṁ = ṁ_open (t_inj - Δt(U_B)) ω z/(4π)
    (Kiencke & Nielsen eq. 3.31-3.36)."""

    Params = InjectorsParams
    inputs = ("injection_time_s", "speed_rad_s", "battery_voltage_v")
    outputs = ("injected_flow_kg_s",)
    input_bounds = {"battery_voltage_v": {"gt": 0.0}}

    def output(self, time_s, x, u, p):
        open_flow = injection.injector_flow_kg_s(p.effective_area_m2, p.fuel_density_kg_m3, p.pressure_difference_pa)
        dead = injection.dead_time_s(u["battery_voltage_v"], p.nominal_dead_time_s, p.nominal_voltage_v)
        per_injection = injection.injected_fuel_kg(u["injection_time_s"], open_flow, dead)
        return {"injected_flow_kg_s": per_injection * injection.injections_per_s(u["speed_rad_s"], p.cylinder_count)}


class FuelFilmParams(Params):
    deposit_frac: float = param(0.3, doc="fraction X of the injected fuel that lands on the wall", ge=0.0, lt=1.0)
    evaporation_time_s: float = param(0.25, doc="evaporation time constant τ of the film", gt=0.0)
    initial_film_mass_kg: float = param(0.0, doc="film mass at t = 0", ge=0.0)


class FuelFilm(Component):
    """x–τ wall wetting (Aquino 1981): part of the fuel reaches the cylinder only through the film."""

    Params = FuelFilmParams
    states = ("film_mass_kg",)
    inputs = ("injected_flow_kg_s",)
    outputs = ("cylinder_fuel_flow_kg_s", "film_mass_kg")

    def initial_state(self, p):
        return {"film_mass_kg": p.initial_film_mass_kg}

    def rhs(self, time_s, x, u, p):
        return {"film_mass_kg": fuel_film.film_mass_rate_kg_s(u["injected_flow_kg_s"], x["film_mass_kg"],
                                                              p.deposit_frac, p.evaporation_time_s)}

    def output(self, time_s, x, u, p):
        flow = fuel_film.cylinder_fuel_flow_kg_s(u["injected_flow_kg_s"], x["film_mass_kg"], p.deposit_frac,
                                                 p.evaporation_time_s)
        return {"cylinder_fuel_flow_kg_s": flow, "film_mass_kg": x["film_mass_kg"]}


class LambdaSensorParams(Params):
    transport_delay_s: float = param(0.05, doc="gas transport time from the cylinders to the sensor", gt=0.0)
    sensor_time_s: float = param(0.1, doc="time constant of the sensor's first-order response", gt=0.0)
    initial_lambda_ratio: float = param(1.0, doc="λ seen by the sensor at t = 0", gt=0.0)
    max_lambda_ratio: float = param(4.0, doc="largest λ the sensor reads (it saturates in lean exhaust, e.g. "
                                    "during fuel cut-off)", gt=1.0)


class LambdaSensor(Component):
    """Exhaust transport delay (first-order Padé approximant, e^(-sT) ≈ (1 - sT/2)/(1 + sT/2)) followed
    by a first-order sensor: what a closed-loop λ controller sees of the cylinder λ."""

    Params = LambdaSensorParams
    states = ("transport_lambda_ratio", "measured_lambda_ratio")
    inputs = ("lambda_ratio",)
    outputs = ("measured_lambda_ratio",)
    feedthrough = False

    def initial_state(self, p):
        return {"transport_lambda_ratio": p.initial_lambda_ratio, "measured_lambda_ratio": p.initial_lambda_ratio}

    def rhs(self, time_s, x, u, p):
        seen = jnp.minimum(u["lambda_ratio"], p.max_lambda_ratio)
        delayed = transport_delay.pade_delayed(x["transport_lambda_ratio"], seen)
        return {"transport_lambda_ratio": transport_delay.pade_state_rate(x["transport_lambda_ratio"], seen,
                                                                          p.transport_delay_s),
                "measured_lambda_ratio": transport_delay.first_order_rate(x["measured_lambda_ratio"], delayed,
                                                                          p.sensor_time_s)}

    def output(self, time_s, x, u, p):
        return {"measured_lambda_ratio": x["measured_lambda_ratio"]}
