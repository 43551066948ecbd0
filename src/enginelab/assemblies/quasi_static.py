"""Quasi-static (backward) vehicles: the powertrain worked back from the cycle's own speeds.

On each interval of the cycle's time grid (FASTSim's method, Brooker et al., NREL/CP-5400-63623,
2015) the vehicle is taken to follow the trace exactly: the mean speed and the speed's change give
the wheel torque (inertia of vehicle, wheels and driveline plus the road load, Arifin et al. eq.
93), the gearbox (Luo et al. eq. 5-6) the turbine's speed and torque, the torque converter's
steady characteristics (or its locked clutch) the engine's speed and torque, and the engine its
fuel (:mod:`enginelab.components.backward`). What the engine cannot give is reported as a missed
trace; what it cannot take back at its motoring torque goes to the brakes. The parts are named as
the forward vehicle's and read its parameters, so that one parameter set (and ``--set``) serves both
modes, which differ only in their dynamics; the shift schedule is the same function.

The System runs on :class:`~enginelab.core.simulation.Simulation` with Euler steps of the trace's
step, its external inputs (:data:`INPUTS`) one value per interval: the outputs at each step's start
are that interval's, and the controller's update at its end picks the next interval's gear.

Simplifications against the forward mode, each small on a drive cycle: the converter is at its
steady point (no slip dynamics), the engine's inertia counts only with the clutch (the lock-up
clutch, or the dry clutch) closed, and that clutch closes at once in its gears and speeds (no
apply time, no time after a shift, no torque interruption); a dry clutch slipping at launch has
the engine at its idle speed.
"""

from __future__ import annotations

from ..components.backward import (
    BackwardAutomatedManualControl,
    BackwardClutch,
    BackwardControl,
    BackwardCrankshaft,
    BackwardEfficiencyCurveEngine,
    BackwardFuelMapEngine,
    BackwardGearbox,
    BackwardTorqueConverter,
    BackwardVehicleBody,
)
from ..components.mapped_engine import EfficiencyCurveEngine, FuelMapEngine
from ..core.system import System, SystemParams
from ..errors import WiringError
from .vehicle import vehicle_coupling

#: the external inputs: each interval's mean speed, acceleration, the cycle's grade and the distance
#: at its middle (where the route's grade is read)
INPUTS = ("body.speed_m_s", "body.acceleration_m_s2", "body.grade_frac", "body.distance_m")
#: the backward engine of each forward mapped engine
_ENGINES = {FuelMapEngine: BackwardFuelMapEngine, EfficiencyCurveEngine: BackwardEfficiencyCurveEngine}
_CONNECTIONS = {
    "pcm.speed_m_s": "body.speed_m_s", "pcm.pedal_frac": "engine.pedal_frac",
    "body.reflected_inertia_kg_m2": "gearbox.reflected_inertia_kg_m2",
    "body.drive_torque_nm": "gearbox.output_torque_nm",
    "gearbox.gear_count": "pcm.gear_count", "gearbox.wheel_speed_rad_s": "body.wheel_speed_rad_s",
    "gearbox.wheel_acceleration_rad_s2": "body.wheel_acceleration_rad_s2",
    "gearbox.wheel_torque_nm": "body.wheel_torque_nm",
    "engine.speed_rad_s": "coupling.engine_speed_rad_s", "engine.load_torque_nm": "coupling.engine_load_torque_nm",
    "gearbox.coupled_inertia_kg_m2": "coupling.coupled_inertia_kg_m2",
    "gearbox.delivered_torque_nm": "coupling.delivered_torque_nm",
    "coupling.output_speed_rad_s": "gearbox.input_speed_rad_s", "coupling.output_torque_nm": "gearbox.input_torque_nm",
    "coupling.command_frac": "pcm.clutch_command_frac", "coupling.idle_speed_rad_s": "engine.idle_speed_rad_s",
    "coupling.engine_inertia_kg_m2": "crankshaft.inertia_kg_m2",
    "coupling.engine_excess_torque_nm": "engine.excess_torque_nm",
}
_CLUTCH = {"pcm.input_speed_rad_s": "gearbox.input_speed_rad_s",
           "pcm.declutched_torque_nm": "gearbox.declutched_torque_nm", "coupling.launching_frac": "pcm.launching_frac"}


def backward_vehicle(vehicle: System, step_s: float) -> System:
    """The backward System of a forward vehicle (:mod:`enginelab.assemblies.vehicle`) with a mapped
    engine, its controller updating every ``step_s`` (the trace's step); its parts have the forward
    parts' names and parameters (:func:`backward_params`)."""
    engine = type(vehicle.components["engine"])
    if engine not in _ENGINES:
        raise WiringError(f"a quasi-static vehicle needs a mapped engine ({', '.join(e.__name__ for e in _ENGINES)}), "
                          f"not {engine.__name__}")
    coupling = vehicle_coupling(vehicle)
    converter = coupling == "converter"
    parts = [(BackwardControl if converter else BackwardAutomatedManualControl)("pcm", sample_period_s=step_s),
             BackwardVehicleBody("body"), BackwardGearbox("gearbox"),
             (BackwardTorqueConverter if converter else BackwardClutch)(coupling), _ENGINES[engine]("engine"),
             BackwardCrankshaft("crankshaft")]
    connections = {**_CONNECTIONS, **({} if converter else _CLUTCH)}
    connections = {target.replace("coupling.", f"{coupling}."): source.replace("coupling.", f"{coupling}.")
                   for target, source in connections.items()}
    return System(parts, connections, inputs=INPUTS, name=f"backward-{vehicle.name}")


def backward_params(backward: System, params: SystemParams) -> SystemParams:
    """The forward vehicle's parameters that the backward System's parts read."""
    return {name: params[name] for name in backward.components}
