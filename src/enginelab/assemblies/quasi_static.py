"""Quasi-static (backward) mode: the powertrain worked back from the cycle's own speeds.

On each interval of the cycle's time grid (FASTSim's method, Brooker et al., NREL/CP-5400-63623,
2015) the vehicle is taken to follow the trace exactly: the mean speed and the speed's change give
the wheel force (inertia of vehicle, wheels and driveline plus the road load, Arifin et al. eq.
93), the gearbox (Luo et al. eq. 5-6) the turbine's speed and torque, the torque converter's
steady characteristics (or its locked clutch) the engine's speed and torque, and the engine its
fuel. The same parameters, component functions and shift schedule serve the forward mode, so the
two modes differ only in their dynamics. What the engine cannot give is reported as a missed
trace; what it cannot take back at its motoring torque goes to the brakes.

Simplifications against the forward mode, each small on a drive cycle: the converter is at its
steady point (no slip dynamics), the engine's inertia counts only with the clutch (the lock-up
clutch, or the dry clutch) closed, and that clutch closes at once in its gears and speeds (no
apply time, no time after a shift, no torque interruption); a dry clutch slipping at launch has
the engine at its idle speed.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import optimistix as optx

from ..components.gearbox import Gearbox
from ..components.vehicle_body import VehicleBody
from ..core.system import System, SystemParams
from ..physics import driveline, road_load, shifting
from .vehicle import vehicle_coupling

#: highest engine speed the converter's steady point is looked for below, rad/s above the turbine's
_PUMP_SEARCH_RAD_S = 2000.0


def _pump_speed_rad_s(turbine_speed_rad_s, turbine_torque_nm, lowest_rad_s, p):
    """The pump speed at which the converter gives ``turbine_torque_nm`` at this turbine speed, by
    bisection (optimistix) between ``lowest_rad_s`` and ω_T + 2000 rad/s: μ(ν) C(ν) ω_P² = T_T with
    ν = ω_T/ω_P when the pump drives (T_T > 0), the reversed flow's -C(ω_P/ω_T) ω_T² when the wheels
    drive the engine (T_T < 0); T_T rises with ω_P throughout."""
    def residual(pump, _):
        _, turbine_torque = driveline.converter_torques_nm(pump, turbine_speed_rad_s, p.ratio_nodes_ratio,
                                                           p.capacity_nm_s2, p.torque_ratio)
        return turbine_torque - turbine_torque_nm
    # the residual rises through zero (flip=False): no bracket check, whose host callback would keep
    # the compiled run out of the persistent cache; a torque outside the bracket gives its end
    solver = optx.Bisection(rtol=0.0, atol=1e-9, flip=False)
    return optx.root_find(residual, solver, turbine_speed_rad_s, throw=False,
                          options={"lower": lowest_rad_s, "upper": turbine_speed_rad_s + _PUMP_SEARCH_RAD_S}).value


def _interval(system: System, params: SystemParams, gear_count, speed_m_s, acceleration_m_s2, grade_frac):
    """Everything on each interval (arrays of them) at its mean speed, in this gear."""
    body, engine, shaft = params["body"], params["engine"], params["crankshaft"]
    gearbox, pcm = params["gearbox"], params["pcm"]
    ratio = Gearbox.overall_ratio(gear_count, gearbox)
    input_speed = driveline.gearbox_input_speed_rad_s(speed_m_s / body.wheel_radius_m, ratio)
    road = road_load.road_load_force_n(speed_m_s, body.mass_kg, body.rolling_resistance_ratio,
                                       body.drag_coefficient_ratio, body.frontal_area_m2, body.air_density_kg_m3,
                                       grade_frac)

    def rotating_inertia_kg_m2(with_engine):
        """The rotating parts' inertia reflected to the wheels: the wheels', the gearbox input's and
        the engine's where it turns with the wheels."""
        return body.wheel_inertia_kg_m2 + (gearbox.input_inertia_kg_m2
                                           + jnp.where(with_engine, shaft.inertia_kg_m2, 0.0)) * ratio ** 2

    def inertial_mass_kg(with_engine):
        """The vehicle's mass with its rotating parts."""
        return body.mass_kg + rotating_inertia_kg_m2(with_engine) / body.wheel_radius_m ** 2

    def input_torque_nm(with_engine):
        """The wheels' torque for the trace and the gearbox's input torque for it (eq. 5 inverted,
        the efficiency on the power's way)."""
        wheel_torque = (inertial_mass_kg(with_engine) * acceleration_m_s2 + road) * body.wheel_radius_m
        return wheel_torque, jnp.where(wheel_torque >= 0.0, wheel_torque / (ratio * gearbox.efficiency_frac),
                                       wheel_torque * gearbox.efficiency_frac / ratio)
    idle = engine.idle_speed_rad_s
    if vehicle_coupling(system) == "converter":
        converter = params["converter"]
        locked = (gear_count >= pcm.lockup_gear_count) & (speed_m_s > pcm.lockup_speed_m_s)
        wheel_torque, input_torque = input_torque_nm(locked)
        # unlocked: the converter's steady point (driving, or driven by the wheels), the engine no
        # slower than its idle speed
        _, idle_turbine_torque = driveline.converter_torques_nm(idle, input_speed, converter.ratio_nodes_ratio,
                                                                converter.capacity_nm_s2, converter.torque_ratio)
        steady_pump = jax.vmap(_pump_speed_rad_s, (0, 0, None, None))(input_speed, input_torque, idle, converter)
        pump_speed = jnp.where(input_torque > idle_turbine_torque, steady_pump, idle)
        pump_torque, turbine_torque = driveline.converter_torques_nm(pump_speed, input_speed,
                                                                     converter.ratio_nodes_ratio,
                                                                     converter.capacity_nm_s2, converter.torque_ratio)
        engine_speed = jnp.where(locked, input_speed, pump_speed)
        load = jnp.where(locked, input_torque, pump_torque)
        delivered = jnp.where(locked, input_torque, turbine_torque)  # at the gearbox input
        rigid = locked  # the engine's shortfall or excess reaches the wheels
    else:  # a dry clutch: slipping below the launch speed with the engine idling, open without drive
        _, free_input_torque = input_torque_nm(False)
        drive = (free_input_torque > 0.0) & (speed_m_s > 0.0)  # at rest the brakes hold the car
        slipping = input_speed < pcm.launch_speed_rad_s
        opened = (slipping | (pcm.sailing_frac > 0.5)) & ~drive
        locked = ~slipping & ~opened
        wheel_torque, input_torque = input_torque_nm(locked)
        engine_speed = jnp.where(locked, input_speed, idle)
        load = delivered = jnp.where(opened, 0.0, input_torque)
        rigid = ~opened
    model = system.components["engine"]
    u = {"pedal_frac": 0.0, "speed_rad_s": engine_speed}
    curves = model.output(0.0, {"torque_nm": 0.0}, u, engine)
    accessory = model.accessory_torque_nm(u, engine)
    needed = load + accessory
    torque = jnp.clip(needed, curves["motoring_torque_nm"], curves["full_load_torque_nm"])
    delivered = delivered + jnp.where(rigid, torque - needed, 0.0)  # what the engine could not give or take back
    out_torque = driveline.gearbox_output_torque_nm(delivered, 0.0, ratio, gearbox.efficiency_frac, 0.0)
    pedal = (torque - curves["motoring_torque_nm"]) / (curves["full_load_torque_nm"] - curves["motoring_torque_nm"])
    return {"engine_speed_rad_s": engine_speed, "engine_torque_nm": torque,
            "fuel_flow_kg_s": model.output(0.0, {"torque_nm": torque}, u, engine)["fuel_flow_kg_s"],
            "brake_force_n": jnp.maximum(out_torque - wheel_torque, 0.0) / body.wheel_radius_m,
            "road_load_force_n": road, "wheel_torque_nm": wheel_torque, "overall_ratio": ratio,
            "locked_frac": jnp.where(locked, 1.0, 0.0), "missed_frac": jnp.where(needed > torque + 1e-9, 1.0, 0.0),
            "pedal_frac": pedal, "slip_speed_rad_s": engine_speed - input_speed,
            # the powers of the energy audit (enginelab.analysis.drives.energy_audit)
            "accessory_power_w": accessory * engine_speed,
            "coupling_input_power_w": (torque - accessory) * engine_speed,
            "coupling_output_power_w": delivered * input_speed,
            "wheel_power_w": out_torque * speed_m_s / body.wheel_radius_m,
            "rotating_inertia_kg_m2": rotating_inertia_kg_m2(locked)}


def run(system: System, params: SystemParams, time_s, speed_m_s, grade_frac):
    """The quasi-static run over a cycle given at ``time_s`` (speeds and grades there): a dict of
    arrays, one value per interval (its mean speed ``speed_m_s``, its ``gear_count`` and every
    quantity of :func:`_interval`), with the interval's ``duration_s``. Every interval is worked out
    in every gear at once (vectorised); a scan then follows the shift schedule through them. Pure:
    works under ``jit`` and ``vmap`` (over parameter sets)."""
    time_s, speed_m_s, grade_frac = (jnp.asarray(a, dtype=float) for a in (time_s, speed_m_s, grade_frac))
    duration = jnp.diff(time_s)
    mean_speed, acceleration = 0.5 * (speed_m_s[1:] + speed_m_s[:-1]), jnp.diff(speed_m_s) / duration
    # the route's grade where the interval is driven, at the distance of its middle
    driven = mean_speed * duration
    grade = VehicleBody.grade_frac(jnp.cumsum(driven) - 0.5 * driven, 0.5 * (grade_frac[1:] + grade_frac[:-1]),
                                   params["body"])
    pcm = params["pcm"]
    gears = jnp.arange(1.0, len(params["gearbox"].gear_ratio) + 1.0)
    in_gear = jax.vmap(lambda gear: _interval(system, params, gear, mean_speed, acceleration, grade))
    table = jax.tree.map(lambda v: jnp.broadcast_to(v.reshape(len(gears), -1), (len(gears), len(duration))),
                         in_gear(gears))  # [gear, interval]

    def step(carry, xs):
        gear, since = carry
        speed, pedals, dt = xs
        pedal = jnp.sum(jnp.where(gears == gear, pedals, 0.0))
        scheduled = shifting.scheduled_gear_count(gear, speed, pedal, pcm.upshift_light_m_s, pcm.upshift_full_m_s,
                                                  pcm.hysteresis_m_s)
        new_gear = jnp.where(since >= pcm.gear_time_s, scheduled, gear)
        return (new_gear, jnp.where(new_gear != gear, 0.0, since + dt)), gear
    start = (jnp.asarray(pcm.initial_gear_count, dtype=float), jnp.asarray(pcm.gear_time_s, dtype=float))
    _, gear = jax.lax.scan(step, start, (mean_speed, table["pedal_frac"].T, duration))
    chosen = jax.tree.map(lambda values: jnp.take_along_axis(values, gear.astype(int)[None] - 1, 0)[0], table)
    return {**chosen, "gear_count": gear, "speed_m_s": mean_speed, "duration_s": duration, "time_s": time_s[1:]}
