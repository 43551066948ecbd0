"""Engine-management functions (Kiencke & Nielsen section 3.2.2) as components."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ..core.component import Component
from ..params import Params, param, problems_where
from ..physics import fuel_film, gas_injection, injection
from ..physics.fuels import fuel
from .egr import EgrValve
from .fuel import InjectorsParams
from .gas import GasInjectorsParams, open_flow_kg_s

GASOLINE = fuel("gasoline")  # the defaults' fuel


class LambdaLoopParams(Params):
    """The closed λ loop shared by the liquid- and the gaseous-fuel controllers."""

    target_lambda_ratio: float = param(1.0, doc="λ the controller aims for", gt=0.3, lt=3.0)
    proportional_gain_ratio: float = param(0.3, doc="closed-loop λ: fuel correction per unit λ error (0: open "
                                           "loop)", ge=0.0)
    integral_time_s: float = param(0.3, doc="closed-loop λ: integral time T_i of the PI correction", gt=0.0)
    correction_limit_frac: float = param(0.25, doc="largest fuel correction either way", gt=0.0, lt=1.0)
    closed_loop_window_ratio: float = param(0.3, doc="λ control acts only while the measured λ is this close to "
                                            "the target (not after cut-off, not with a saturated sensor)", gt=0.0)


def _lambda_correction(measured, target, integral, p: LambdaLoopParams):
    """(error used by the loop, fuel correction factor) of the PI λ loop with its plausibility window."""
    raw_error = measured - target
    error = jnp.where(jnp.abs(raw_error) < p.closed_loop_window_ratio, raw_error, 0.0)  # open loop outside
    pi = p.proportional_gain_ratio * (error + integral / p.integral_time_s)
    return error, jnp.clip(1.0 + pi, 1.0 - p.correction_limit_frac, 1.0 + p.correction_limit_frac)


def _injection_time_s(command_kg_s, u, inj: InjectorsParams):
    """Injection time for a fuel flow command (Kiencke eq. 3.31-3.36 with the battery-voltage dead
    time); no injection for no fuel."""
    open_flow = injection.injector_flow_kg_s(inj.effective_area_m2, inj.fuel_density_kg_m3, inj.pressure_difference_pa)
    dead = injection.dead_time_s(u["battery_voltage_v"], inj.nominal_dead_time_s, inj.nominal_voltage_v)
    per_injection = command_kg_s / injection.injections_per_s(u["speed_rad_s"], inj.cylinder_count)
    return jnp.where(command_kg_s > 0.0, injection.injection_time_s(per_injection, open_flow, dead), 0.0)


class FeedforwardFuelControlParams(Params):
    target_lambda_ratio: float = param(1.0, doc="λ the injection aims for", gt=0.3, lt=3.0)
    stoichiometric_afr_ratio: float = param(GASOLINE.stoichiometric_afr_ratio, doc="L_st of the fuel (Kiencke eq. "
                                            "3.16; default gasoline's, data/fuels.yaml)", gt=0.0)
    injector: InjectorsParams = InjectorsParams()  # what the ECU believes about its injectors


class FeedforwardFuelControl(Component):
    """The injection-time calculation alone (Kiencke eq. 3.31-3.36): ṁ_f = ṁ_a/(L_st λ_target),
    t_inj = m_f/ṁ_open + Δt(U_B) — no λ feedback, no film compensation, no cut-off."""

    Params = FeedforwardFuelControlParams
    inputs = ("air_flow_kg_s", "speed_rad_s", "battery_voltage_v")
    outputs = ("injection_time_s", "commanded_flow_kg_s")

    def output(self, time_s, x, u, p):
        command = u["air_flow_kg_s"] / (p.stoichiometric_afr_ratio * p.target_lambda_ratio)
        return {"injection_time_s": _injection_time_s(command, u, p.injector), "commanded_flow_kg_s": command}


class FuelControlParams(LambdaLoopParams):
    stoichiometric_afr_ratio: float = param(GASOLINE.stoichiometric_afr_ratio, doc="L_st of the fuel (Kiencke eq. "
                                            "3.16; default gasoline's, data/fuels.yaml)", gt=0.0)
    injector: InjectorsParams = InjectorsParams()  # what the ECU believes about its injectors
    film_deposit_frac: float = param(0.3, doc="the ECU's estimate X̂ of the wall-film fraction", ge=0.0, lt=1.0)
    film_evaporation_time_s: float = param(0.25, doc="the ECU's estimate τ̂ of the film time constant", gt=0.0)
    film_compensation_frac: float = param(1.0, doc="share of the transient film compensation used (0: off)",
                                          ge=0.0, le=1.0)
    initial_film_estimate_kg: float = param(0.0, doc="the ECU's film estimate at t = 0", ge=0.0)
    speed_limit_rad_s: float = param(680.0, doc="fuel is cut above this speed (default about 6500 rpm)", gt=0.0)
    coasting_cutoff_speed_rad_s: float = param(160.0, doc="with the throttle closed, fuel is cut above this "
                                               "speed (coasting; about 1530 rpm)", gt=0.0)
    cutoff_hysteresis_rad_s: float = param(20.0, doc="fuel returns this far below a cut-off speed", ge=0.0)
    closed_throttle_angle_rad: float = param(0.1396, doc="throttle angles up to this count as closed (default 8°)",
                                             ge=0.0)
    warm_temperature_k: float = param(353.0, doc="coolant temperature from which no warm-up enrichment is "
                                      "needed (default 80 °C)", gt=0.0)
    cold_temperature_k: float = param(253.0, doc="coolant temperature of the full enrichment (default -20 °C)", gt=0.0)
    cold_enrichment_frac: float = param(0.3, doc="extra fuel at the cold temperature (0: no enrichment)", ge=0.0,
                                        lt=1.0)

    def check(self):
        return problems_where("cold_temperature_k", self.cold_temperature_k,
                              np.asarray(self.cold_temperature_k) >= np.asarray(self.warm_temperature_k),
                              "must be below warm_temperature_k = {limit:g} K", self.warm_temperature_k)


class FuelControl(Component):
    """Injection time from the air flow and the desired λ (eq. 3.31-3.36) with warm-up enrichment,
    a PI λ correction and x–τ transient fuel compensation:

        λ_t = λ_target/(1 + enrichment(ϑ_coolant)),  e = λ_measured - λ_t
        ṁ_f,desired = ṁ_a/(L_st λ_t) · (1 + k_p (e + ∫e dt/T_i))
        ṁ_inj = (ṁ_f,desired - m̂_film/τ̂)/(1 - X̂)  (compensation on), t_inj = m_f/ṁ_open + Δt(U_B)

    The film estimate m̂_film is the ECU's own copy of the x–τ model, driven by its commands. The λ
    loop acts only while the measured λ is plausible (within ``closed_loop_window_ratio`` of the
    target) and is held during fuel cut-off, so that neither winds it up.
    """

    Params = FuelControlParams
    states = ("film_estimate_kg", "lambda_error_integral_s")
    discrete_states = ("fuel_cut_frac",)
    inputs = ("air_flow_kg_s", "speed_rad_s", "battery_voltage_v", "measured_lambda_ratio", "throttle_angle_rad",
              "coolant_temperature_k")
    outputs = ("injection_time_s", "commanded_flow_kg_s", "correction_ratio", "fuel_cut_frac", "enrichment_frac")
    input_bounds = {"coolant_temperature_k": {"gt": 0.0}}

    def initial_state(self, p):
        return {"film_estimate_kg": p.initial_film_estimate_kg, "lambda_error_integral_s": 0.0}

    def initial_discrete_state(self, p):
        return {"fuel_cut_frac": 0.0}

    def update(self, time_s, x, d, u, p):
        """Fuel cut-off (section 3.2.2): above the speed limit, and when coasting (throttle closed
        above the coasting cut-off speed); fuel returns once the speed has fallen by the hysteresis
        (or the throttle opens)."""
        speed, closed = u["speed_rad_s"], u["throttle_angle_rad"] <= p.closed_throttle_angle_rad
        want_cut = (speed > p.speed_limit_rad_s) | (closed & (speed > p.coasting_cutoff_speed_rad_s))
        release = ((speed < p.speed_limit_rad_s - p.cutoff_hysteresis_rad_s)
                   & (~closed | (speed < p.coasting_cutoff_speed_rad_s - p.cutoff_hysteresis_rad_s)))
        cut = jnp.where(want_cut, 1.0, jnp.where(release, 0.0, d["fuel_cut_frac"]))
        return x, {"fuel_cut_frac": cut}

    def _enrichment(self, u, p):
        """Warm-up enrichment: extra fuel falling linearly from cold to warm coolant temperature."""
        coldness = (p.warm_temperature_k - u["coolant_temperature_k"]) / (p.warm_temperature_k - p.cold_temperature_k)
        return p.cold_enrichment_frac * jnp.clip(coldness, 0.0, 1.0)

    def _command(self, x, u, p):
        enrichment = self._enrichment(u, p)
        target = p.target_lambda_ratio / (1.0 + enrichment)
        error, correction = _lambda_correction(u["measured_lambda_ratio"], target, x["lambda_error_integral_s"], p)
        desired = u["air_flow_kg_s"] / (p.stoichiometric_afr_ratio * target) * correction
        compensated = fuel_film.compensated_injection_kg_s(desired, x["film_estimate_kg"], p.film_deposit_frac,
                                                           p.film_evaporation_time_s)
        command = jnp.maximum(p.film_compensation_frac * compensated + (1.0 - p.film_compensation_frac) * desired,
                              0.0)
        return error, correction, command * (1.0 - x["fuel_cut_frac"])

    def rhs(self, time_s, x, u, p):
        error, _, command = self._command(x, u, p)
        return {"film_estimate_kg": fuel_film.film_mass_rate_kg_s(command, x["film_estimate_kg"], p.film_deposit_frac,
                                                                  p.film_evaporation_time_s),
                "lambda_error_integral_s": error * (1.0 - x["fuel_cut_frac"])}  # held while the fuel is cut

    def output(self, time_s, x, u, p):
        _, correction, command = self._command(x, u, p)
        return {"injection_time_s": _injection_time_s(command, u, p.injector), "commanded_flow_kg_s": command,
                "correction_ratio": correction, "fuel_cut_frac": x["fuel_cut_frac"],
                "enrichment_frac": self._enrichment(u, p)}


class IdleSpeedControlParams(Params):
    idle_speed_rad_s: float = param(83.8, doc="idle speed set point (default 800 rpm)", gt=0.0)
    closed_angle_rad: float = param(0.1222, doc="throttle angle of the closed plate (default 7°)", ge=0.0)
    proportional_gain_s: float = param(0.004, doc="throttle opening per unit speed error (rad per rad/s; 0: off)",
                                       ge=0.0)
    integral_time_s: float = param(0.5, doc="integral time T_i of the PI idle controller", gt=0.0)
    max_opening_rad: float = param(0.1745, doc="largest idle opening beyond the closed angle (default 10°)", gt=0.0)
    initial_opening_rad: float = param(0.0, doc="idle opening at t = 0 (start at an operating point)", ge=0.0)
    spark_reserve_rad: float = param(0.0, doc="spark retard from MBT held while idling, the torque reserve "
                                     "(0: spark path off)", ge=0.0)
    spark_gain_s: float = param(0.0, doc="spark advance per unit speed error (rad per rad/s); the retard "
                                "stays within 0 … 2 × reserve", ge=0.0)
    overrun_opening_rad: float = param(0.0, doc="opening held on overrun (pedal released, well above idle speed): "
                                       "the dashpot air that keeps the manifold off a deep vacuum (0: off)", ge=0.0)
    overrun_speed_rad_s: float = param(160.0, doc="speed from which the overrun opening opens (default about "
                                       "1530 rpm)", ge=0.0)
    overrun_ramp_rad_s: float = param(50.0, doc="speed rise over which the overrun opening opens in full", gt=0.0)


class IdleSpeedControl(Component):
    """Idle-speed control (section 3.2.2) by two paths. Slow: the electronic throttle opens to
    max(pedal, closed + PI(ω_idle - ω)); the integrator runs only while the idle demand governs.
    Fast: while idling, the spark is retarded from MBT by a reserve, and advanced in proportion to a
    speed drop, σ_retard = clip(reserve - k_σ(ω_idle - ω), 0, 2 reserve) — a torque change within
    the next combustion, where the throttle acts only after the manifold has filled. Off idle the
    spark is at MBT. On overrun (pedal at its rest, the closed angle) the throttle holds at least
    the overrun opening, ramped in with the speed above ``overrun_speed_rad_s``: with the plate
    shut only the leakage feeds the manifold while the cylinders pump ṁ = η_v V_d (ω/4π) p_m/(R ϑ_m),
    so p_m falls as 1/ω to a few kPa, where a real engine's dashpot (or idle-air valve) holds it
    near 0.2-0.3 bar. Below the ramp, where fuel returns, the opening is gone and idle control
    takes over."""

    Params = IdleSpeedControlParams
    states = ("speed_error_integral_rad",)
    inputs = ("pedal_angle_rad", "speed_rad_s")
    outputs = ("throttle_angle_rad", "idle_opening_rad", "spark_retard_rad")
    input_bounds = {"pedal_angle_rad": {"ge": 0.0, "le": 1.5708}}  # 0-90°

    def initial_state(self, p):
        # the integral that holds initial_opening_rad at zero speed error
        integral = p.initial_opening_rad * p.integral_time_s / jnp.maximum(p.proportional_gain_s, 1e-300)
        return {"speed_error_integral_rad": jnp.where(p.proportional_gain_s > 0.0, integral, 0.0)}

    def _opening(self, x, u, p):
        error = p.idle_speed_rad_s - u["speed_rad_s"]
        demand = p.proportional_gain_s * (error + x["speed_error_integral_rad"] / p.integral_time_s)
        return error, jnp.clip(demand, 0.0, p.max_opening_rad)

    def rhs(self, time_s, x, u, p):
        error, opening = self._opening(x, u, p)
        governs = self._governs(opening, u, p)
        winding_up = ((opening >= p.max_opening_rad) & (error > 0.0)) | ((opening <= 0.0) & (error < 0.0))
        return {"speed_error_integral_rad": jnp.where(governs & ~winding_up, error, 0.0)}

    def _governs(self, opening, u, p):
        return u["pedal_angle_rad"] < p.closed_angle_rad + opening

    def _overrun_opening(self, u, p):
        ramp = jnp.clip((u["speed_rad_s"] - p.overrun_speed_rad_s) / p.overrun_ramp_rad_s, 0.0, 1.0)
        return jnp.where(u["pedal_angle_rad"] <= p.closed_angle_rad, p.overrun_opening_rad * ramp, 0.0)

    def output(self, time_s, x, u, p):
        error, opening = self._opening(x, u, p)
        retard = jnp.clip(p.spark_reserve_rad - p.spark_gain_s * error, 0.0, 2.0 * p.spark_reserve_rad)
        held = jnp.maximum(opening, self._overrun_opening(u, p))
        return {"throttle_angle_rad": jnp.maximum(u["pedal_angle_rad"], p.closed_angle_rad + held),
                "idle_opening_rad": opening,
                "spark_retard_rad": jnp.where(self._governs(opening, u, p), retard, 0.0)}


class GasControlParams(LambdaLoopParams):
    stoichiometric_afr_ratio: float = param(fuel("natural_gas").stoichiometric_afr_ratio,
                                            doc="L_SR of the gas (default natural gas's, data/fuels.yaml)", gt=0.0)
    injector: GasInjectorsParams = GasInjectorsParams()  # what the ECU believes about its gas injectors


class GasControl(Component):
    """Gas injection time for the desired λ (Arifin eq. 23 and 47, or the choked nozzle) with the
    PI λ loop: t_c = m_cng / ṁ_open(p_m) + Δt. A gas has no wall film."""

    Params = GasControlParams
    states = ("lambda_error_integral_s",)
    inputs = ("air_flow_kg_s", "speed_rad_s", "manifold_pressure_pa", "measured_lambda_ratio")
    outputs = ("injection_time_s", "correction_ratio")

    def initial_state(self, p):
        return {"lambda_error_integral_s": 0.0}

    def rhs(self, time_s, x, u, p):
        error, _ = _lambda_correction(u["measured_lambda_ratio"], p.target_lambda_ratio,
                                      x["lambda_error_integral_s"], p)
        return {"lambda_error_integral_s": error}

    def output(self, time_s, x, u, p):
        _, correction = _lambda_correction(u["measured_lambda_ratio"], p.target_lambda_ratio,
                                           x["lambda_error_integral_s"], p)
        inj = p.injector
        per_injection = correction * gas_injection.gas_per_injection_kg(
            u["air_flow_kg_s"], u["speed_rad_s"], inj.cylinder_count, p.target_lambda_ratio,
            p.stoichiometric_afr_ratio)
        open_flow = open_flow_kg_s(inj, u["manifold_pressure_pa"])
        return {"injection_time_s": injection.injection_time_s(per_injection, open_flow, inj.dead_time_s),
                "correction_ratio": correction}


class EgrAirEstimate(EgrValve):
    """The ECU's estimate of the fresh air in a charge diluted by EGR, from what it knows: its own
    model of its EGR valve (:class:`~enginelab.components.egr.EgrValve`'s orifice law with the
    ECU's calibration in its parameters) gives the recirculated flow ṁ̂_egr for its valve command at
    the measured manifold pressure and temperature. In steady running the manifold passes on what
    it receives, so that its EGR fraction is ṁ_egr/(ṁ_air + ṁ_egr) (the steady state of
    :func:`enginelab.physics.manifold.egr_fraction_rate`) and of the estimated charge ṁ̂_cyl the
    fresh air is ṁ̂_cyl - ṁ̂_egr. In transients the manifold's EGR fraction lags the valve; the λ
    loop takes out that error and the valve model's."""

    inputs = (*EgrValve.inputs, "charge_flow_kg_s")
    outputs = ("egr_flow_kg_s", "fresh_air_flow_kg_s")

    def output(self, time_s, x, u, p):
        egr = super().output(time_s, x, u, p)["mass_flow_kg_s"]
        return {"egr_flow_kg_s": egr, "fresh_air_flow_kg_s": jnp.maximum(u["charge_flow_kg_s"] - egr, 0.0)}
