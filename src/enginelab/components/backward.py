"""The parts of a vehicle worked backwards, for the quasi-static mode: driven by a speed trace, each
part takes what the part after it needs and says what it needs of the part before it (FASTSim's
method, Brooker et al., NREL/CP-5400-63623, 2015). The body asks the wheels' torque for the trace's
mean speed and acceleration on each interval, the gearbox (Luo et al. eq. 5-6) the input's speed and
torque, the torque converter (its steady point) or the dry clutch the engine's speed and load, and
the mapped engine gives what it can, and its fuel; what it cannot give or take back goes back down
the same way to the wheels, where a surplus goes to the brakes. The shift schedule (and the
converter's lock-up, or the dry clutch) is the controller's, updated at the end of each interval.

Each part reads only its own parameters, those of the forward part of its name (``body``, ``gearbox``
…), so that one parameter set serves both modes. The equations are those of
:mod:`enginelab.physics` (``road_load``, ``driveline``, ``engine_map``, ``shifting``)."""

from __future__ import annotations

from typing import ClassVar

import jax.numpy as jnp

from ..core.component import Component
from ..physics import driveline, engine_map, road_load, shifting
from .clutch import FrictionClutchParams
from .crankshaft import CrankshaftParams
from .gearbox import Gearbox, GearboxParams
from .mapped_engine import EfficiencyCurveEngine, FuelMapEngine
from .powertrain_control import AutomatedManualControlParams, PowertrainControlParams
from .torque_converter import TorqueConverterParams
from .vehicle_body import VehicleBody, VehicleBodyParams

#: needed torque beyond the engine's full-load torque by more than this is a missed trace
MISSED_TORQUE_NM = 1e-9


class BackwardVehicleBody(Component):
    """On an interval of the trace at mean speed v and acceleration a: the wheels' torque for the
    vehicle and its wheels, ((M + J_w/r²) a + F_road) r (:func:`~enginelab.physics.road_load.trace_wheel_torque_nm`,
    the grade the cycle's plus the route's at the interval's middle ``distance_m``), the wheels' speed
    v/r and acceleration a/r; with the driveline's inertia reflected to the wheels, the brakes'
    force: what the driveline's ``drive_torque_nm`` gives beyond the whole need."""

    Params = VehicleBodyParams
    inputs = ("speed_m_s", "acceleration_m_s2", "grade_frac", "distance_m", "reflected_inertia_kg_m2",
              "drive_torque_nm")
    outputs = ("wheel_speed_rad_s", "wheel_acceleration_rad_s2", "wheel_torque_nm", "road_load_force_n",
               "rotating_inertia_kg_m2", "brake_force_n")
    _trace = ("speed_m_s", "acceleration_m_s2", "grade_frac", "distance_m")
    feedthrough = {"wheel_speed_rad_s": ("speed_m_s",), "wheel_acceleration_rad_s2": ("acceleration_m_s2",),
                   "wheel_torque_nm": _trace, "road_load_force_n": _trace,
                   "rotating_inertia_kg_m2": ("reflected_inertia_kg_m2",),
                   "brake_force_n": (*_trace, "reflected_inertia_kg_m2", "drive_torque_nm")}
    input_bounds = {"speed_m_s": {"ge": 0.0}, "grade_frac": {"ge": -0.5, "le": 0.5}}

    def output(self, time_s, x, u, p):
        grade = VehicleBody.grade_frac(u["distance_m"], u["grade_frac"], p)
        road = road_load.road_load_force_n(u["speed_m_s"], p.mass_kg, p.rolling_resistance_ratio,
                                           p.drag_coefficient_ratio, p.frontal_area_m2, p.air_density_kg_m3, grade)
        rotating = p.wheel_inertia_kg_m2 + u["reflected_inertia_kg_m2"]
        need = road_load.trace_wheel_torque_nm(u["acceleration_m_s2"], road, p.mass_kg, rotating, p.wheel_radius_m)
        return {"wheel_speed_rad_s": u["speed_m_s"] / p.wheel_radius_m,
                "wheel_acceleration_rad_s2": u["acceleration_m_s2"] / p.wheel_radius_m,
                "wheel_torque_nm": road_load.trace_wheel_torque_nm(u["acceleration_m_s2"], road, p.mass_kg,
                                                                   p.wheel_inertia_kg_m2, p.wheel_radius_m),
                "road_load_force_n": road, "rotating_inertia_kg_m2": rotating,
                "brake_force_n": jnp.maximum(u["drive_torque_nm"] - need, 0.0) / p.wheel_radius_m}


class BackwardGearbox(Component):
    """The gear's ratio i sets the input's speed i ω_w (Luo eq. 6); the input torque is Luo eq. 5
    worked back (:func:`~enginelab.physics.driveline.gearbox_input_torque_nm`), the input's inertia
    and what is coupled to it (the engine's, with its clutch closed) reflected to the wheels, J i²;
    ``declutched_torque_nm`` is the same with nothing coupled. What the coupling delivers goes
    forward to the wheels (eq. 5, ``output_torque_nm``, and its power)."""

    Params = GearboxParams
    inputs = ("gear_count", "wheel_speed_rad_s", "wheel_acceleration_rad_s2", "wheel_torque_nm",
              "coupled_inertia_kg_m2", "delivered_torque_nm")
    outputs = ("overall_ratio", "input_speed_rad_s", "input_torque_nm", "declutched_torque_nm",
               "reflected_inertia_kg_m2", "output_torque_nm", "output_power_w")
    _need = ("gear_count", "wheel_acceleration_rad_s2", "wheel_torque_nm")
    feedthrough = {"overall_ratio": ("gear_count",), "input_speed_rad_s": ("gear_count", "wheel_speed_rad_s"),
                   "input_torque_nm": (*_need, "coupled_inertia_kg_m2"), "declutched_torque_nm": _need,
                   "reflected_inertia_kg_m2": ("gear_count", "coupled_inertia_kg_m2"),
                   "output_torque_nm": ("gear_count", "delivered_torque_nm"),
                   "output_power_w": ("gear_count", "delivered_torque_nm", "wheel_speed_rad_s")}

    def output(self, time_s, x, u, p):
        ratio = Gearbox.overall_ratio(u["gear_count"], p)

        def input_torque(coupled_inertia_kg_m2):
            return driveline.gearbox_input_torque_nm(u["wheel_torque_nm"], u["wheel_acceleration_rad_s2"], ratio,
                                                     p.efficiency_frac, p.input_inertia_kg_m2 + coupled_inertia_kg_m2)
        delivered = driveline.gearbox_output_torque_nm(u["delivered_torque_nm"], 0.0, ratio, p.efficiency_frac, 0.0)
        return {"overall_ratio": ratio,
                "input_speed_rad_s": driveline.gearbox_input_speed_rad_s(u["wheel_speed_rad_s"], ratio),
                "input_torque_nm": input_torque(u["coupled_inertia_kg_m2"]), "declutched_torque_nm": input_torque(0.0),
                "reflected_inertia_kg_m2": (p.input_inertia_kg_m2 + u["coupled_inertia_kg_m2"]) * ratio ** 2,
                "output_torque_nm": delivered, "output_power_w": delivered * u["wheel_speed_rad_s"]}


class BackwardCoupling(Component):
    """The part between the engine and the gearbox, worked back: from the gearbox input's speed and
    torque (``output_*``) and the controller's command, the engine's speed and load; closed, the
    engine's inertia turns with the gearbox input (``coupled_inertia_kg_m2``) and what the engine
    cannot give or take back (``engine_excess_torque_nm``, negative when short) reaches the wheels.
    Subclasses say how the engine's side is found (:meth:`_engine_side`)."""

    inputs = ("output_speed_rad_s", "output_torque_nm", "command_frac", "idle_speed_rad_s",
              "engine_inertia_kg_m2", "engine_excess_torque_nm")
    outputs = ("engine_speed_rad_s", "engine_load_torque_nm", "delivered_torque_nm", "coupled_inertia_kg_m2",
               "locked_frac", "slip_speed_rad_s", "output_power_w")
    _side: ClassVar[tuple[str, ...]] = ("output_speed_rad_s", "output_torque_nm", "command_frac", "idle_speed_rad_s")
    _mode: ClassVar[tuple[str, ...]] = ("command_frac",)

    def __init_subclass__(cls, **kwargs):
        cls.feedthrough = {"engine_speed_rad_s": cls._side, "engine_load_torque_nm": cls._side,
                           "slip_speed_rad_s": cls._side, "locked_frac": cls._mode,
                           "coupled_inertia_kg_m2": (*cls._mode, "engine_inertia_kg_m2"),
                           "delivered_torque_nm": (*cls._side, "engine_excess_torque_nm"),
                           "output_power_w": (*cls._side, "engine_excess_torque_nm")}
        super().__init_subclass__(**kwargs)

    def _locked(self, u):
        return u["command_frac"] > 0.5

    def _engine_side(self, u, p):
        """(engine speed, engine load, torque delivered to the gearbox, whether the engine's excess
        reaches the wheels) before the engine's excess."""
        raise NotImplementedError

    def output(self, time_s, x, u, p):
        engine_speed, load, delivered, rigid = self._engine_side(u, p)
        delivered = delivered + jnp.where(rigid, u["engine_excess_torque_nm"], 0.0)
        locked = self._locked(u)
        return {"engine_speed_rad_s": engine_speed, "engine_load_torque_nm": load, "delivered_torque_nm": delivered,
                "coupled_inertia_kg_m2": jnp.where(locked, u["engine_inertia_kg_m2"], 0.0),
                "locked_frac": jnp.where(locked, 1.0, 0.0), "slip_speed_rad_s": engine_speed - u["output_speed_rad_s"],
                "output_power_w": delivered * u["output_speed_rad_s"]}


class BackwardTorqueConverter(BackwardCoupling):
    """Locked (``command_frac`` 1, the lock-up clutch), the engine turns with the gearbox input and
    carries its torque. Open, the converter is at its steady point (Eriksson & Nielsen section 14.8):
    the pump speed at which it gives the turbine's torque
    (:func:`~enginelab.physics.driveline.steady_pump_speed_rad_s`, by bisection), driving or driven by
    the wheels, the engine no slower than its idle speed (below that, the converter's torque at idle)."""

    Params = TorqueConverterParams

    def _engine_side(self, u, p):
        curves = (p.ratio_nodes_ratio, p.capacity_nm_s2, p.torque_ratio)
        turbine, torque, idle = u["output_speed_rad_s"], u["output_torque_nm"], u["idle_speed_rad_s"]
        _, idle_turbine_torque = driveline.converter_torques_nm(idle, turbine, *curves)
        locked = self._locked(u)
        # the engine no slower than its idle speed; the steady point is looked for only where needed
        pump_speed = driveline.steady_pump_speed_rad_s(turbine, torque, idle, *curves,
                                                       searched=(torque > idle_turbine_torque) & ~locked)
        pump_torque, turbine_torque = driveline.converter_torques_nm(pump_speed, turbine, *curves)
        return (jnp.where(locked, turbine, pump_speed), jnp.where(locked, torque, pump_torque),
                jnp.where(locked, torque, turbine_torque), locked)


class BackwardClutch(BackwardCoupling):
    """A dry clutch: open (``command_frac`` 0) it carries nothing and the engine idles; applied
    while ``launching_frac`` is 1 it slips, carrying the torque asked for with the engine at its idle
    speed; otherwise it is locked, the engine turning with the gearbox input. It closes at once (no
    apply time)."""

    Params = FrictionClutchParams
    inputs = (*BackwardCoupling.inputs, "launching_frac")
    _side = (*BackwardCoupling._side, "launching_frac")
    _mode = ("command_frac", "launching_frac")

    def _locked(self, u):
        return (u["command_frac"] > 0.5) & (u["launching_frac"] < 0.5)

    def _engine_side(self, u, p):
        opened = u["command_frac"] < 0.5
        carried = jnp.where(opened, 0.0, u["output_torque_nm"])
        return jnp.where(self._locked(u), u["output_speed_rad_s"], u["idle_speed_rad_s"]), carried, carried, ~opened


class BackwardCrankshaft(Component):
    """The engine's rotating inertia, for the parts that couple it to the wheels."""

    Params = CrankshaftParams
    outputs = ("inertia_kg_m2",)
    feedthrough = False

    def output(self, time_s, x, u, p):
        return {"inertia_kg_m2": p.inertia_kg_m2 + 0.0}


class BackwardEngine(Component):
    """A mapped engine asked for its load and accessories at a speed: it gives that torque held
    between its motoring and full-load curves, the pedal that asks for it, its fuel (the forward
    engine's: ``Forward``'s map or curve, and its fuel cut), the excess over what was asked (negative
    when short: a missed trace) and the powers of the energy audit."""

    Forward: ClassVar[type]
    inputs = ("speed_rad_s", "load_torque_nm")
    outputs = ("torque_nm", "fuel_flow_kg_s", "pedal_frac", "excess_torque_nm", "missed_frac", "accessory_power_w",
               "shaft_power_w", "idle_speed_rad_s")
    feedthrough = {name: ("speed_rad_s", "load_torque_nm") for name in outputs[:-1]}

    def __init__(self, name: str, sample_period_s: float | None = None):
        super().__init__(name, sample_period_s)
        self._forward = self.Forward(name)

    def output(self, time_s, x, u, p):
        speed = {"pedal_frac": 0.0, "speed_rad_s": u["speed_rad_s"]}
        full, motoring = self._forward.curves_nm(u["speed_rad_s"], p)
        accessory = self._forward.accessory_torque_nm(speed, p)
        needed = u["load_torque_nm"] + accessory
        torque = jnp.clip(needed, motoring, full)
        return {"torque_nm": torque,
                "fuel_flow_kg_s": self._forward.output(time_s, {"torque_nm": torque}, speed, p)["fuel_flow_kg_s"],
                "pedal_frac": engine_map.pedal_for_torque_frac(torque, full, motoring),
                "excess_torque_nm": torque - needed,
                "missed_frac": jnp.where(needed > torque + MISSED_TORQUE_NM, 1.0, 0.0),
                "accessory_power_w": accessory * u["speed_rad_s"],
                "shaft_power_w": (torque - accessory) * u["speed_rad_s"],
                "idle_speed_rad_s": p.idle_speed_rad_s + 0.0}


class BackwardFuelMapEngine(BackwardEngine):
    Params = FuelMapEngine.Params
    Forward = FuelMapEngine


class BackwardEfficiencyCurveEngine(BackwardEngine):
    Params = EfficiencyCurveEngine.Params
    Forward = EfficiencyCurveEngine


class BackwardControl(Component):
    """The shift schedule (:func:`~enginelab.physics.shifting.scheduled_gear_count`) at the end of
    each interval of ``sample_period_s`` (the trace's step): the next interval's gear from this
    interval's mean speed and pedal in the present gear, no sooner than ``gear_time_s`` after the
    last shift. The interval's means come from their integrals over it (``travelled_m``,
    ``pedal_time_s``, emptied at each update). The lock-up clutch is closed in the schedule's gears
    and speeds (``clutch_command_frac``), at once."""

    Params = PowertrainControlParams
    states = ("travelled_m", "pedal_time_s")
    discrete_states = ("gear_count", "since_shift_s")
    inputs = ("speed_m_s", "pedal_frac")
    outputs = ("gear_count", "clutch_command_frac")
    feedthrough = {"clutch_command_frac": ("speed_m_s",)}

    def __init__(self, name: str, sample_period_s: float = 1.0):
        super().__init__(name, sample_period_s)

    def initial_state(self, p):
        return {"travelled_m": 0.0, "pedal_time_s": 0.0}

    def initial_discrete_state(self, p):
        return {"gear_count": p.initial_gear_count, "since_shift_s": p.gear_time_s}

    def _command_frac(self, x, u, p):
        applied = (x["gear_count"] >= p.lockup_gear_count) & (u["speed_m_s"] > p.lockup_speed_m_s)
        return jnp.where(applied, 1.0, 0.0)

    def output(self, time_s, x, u, p):
        return {"gear_count": x["gear_count"], "clutch_command_frac": self._command_frac(x, u, p)}

    def rhs(self, time_s, x, u, p):
        return {"travelled_m": u["speed_m_s"], "pedal_time_s": u["pedal_frac"]}

    def update(self, time_s, x, d, u, p):
        period = self.sample_period_s
        scheduled = shifting.scheduled_gear_count(d["gear_count"], x["travelled_m"] / period,
                                                  x["pedal_time_s"] / period, p.upshift_light_m_s,
                                                  p.upshift_full_m_s, p.hysteresis_m_s)
        gear = jnp.where(d["since_shift_s"] >= p.gear_time_s, scheduled, d["gear_count"])
        since = jnp.where(gear != d["gear_count"], 0.0, d["since_shift_s"] + period)
        return {name: 0.0 * value for name, value in x.items()}, {"gear_count": gear, "since_shift_s": since}


class BackwardAutomatedManualControl(BackwardControl):
    """The shift schedule of :class:`BackwardControl` with a dry clutch: open where the wheels ask
    for no drive (the engine's inertia left out) with the gearbox input below the launch speed, or
    with sailing, or at rest; applied otherwise, slipping at launch below the launch speed
    (``launching_frac``)."""

    Params = AutomatedManualControlParams
    inputs = (*BackwardControl.inputs, "input_speed_rad_s", "declutched_torque_nm")
    outputs = (*BackwardControl.outputs, "launching_frac")
    feedthrough = {"clutch_command_frac": ("speed_m_s", "input_speed_rad_s", "declutched_torque_nm"),
                   "launching_frac": ("input_speed_rad_s",)}

    def _launching(self, u, p):
        return u["input_speed_rad_s"] < p.launch_speed_rad_s

    def _command_frac(self, x, u, p):
        drive = (u["declutched_torque_nm"] > 0.0) & (u["speed_m_s"] > 0.0)  # at rest the brakes hold the car
        opened = (self._launching(u, p) | (p.sailing_frac > 0.5)) & ~drive
        return jnp.where(opened, 0.0, 1.0)

    def output(self, time_s, x, u, p):
        return {**super().output(time_s, x, u, p), "launching_frac": jnp.where(self._launching(u, p), 1.0, 0.0)}
