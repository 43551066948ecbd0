"""Speed control of an engine preset from its exact linearisation: the throttle-to-speed plant,
a PI and an H-infinity mixed-sensitivity controller (Arifin et al. build their engine's
state-space model for this, eq. 109-142), and closed-loop runs of the designed controller on
the nonlinear engine with the electronic throttle's limits.

The plant is the engine trimmed at a speed and load (:func:`~enginelab.analysis.operating_point.trim`,
the pedal free), linearised there, reduced to its minimal part from the pedal to the speed
(python-control's ``minreal``), and put in series with the throttle's position lag.

The H-infinity design minimises ‖[W_1 S; W_2 K S]‖_∞ (``control.mixsyn``: S the sensitivity, K
the controller) with W_1 = (s/M + ω_b)/(s + ω_b A), sensitivity below 1/A at low frequency (an
almost-integral action) and peaking at most M, and W_2 = k_u (s/ω_a + 1)/(s/(10 ω_a) + 1), the
throttle's effort weighted more above its own bandwidth ω_a = 1/τ. At the optimal γ the Riccati
solution is nearly singular and the controller has a pole near -1e9 rad/s (cng-4hf1: -5.9e8),
which no fixed-step run can follow. That mode is residualised (its state held where its inputs
set it, keeping the steady-state gain): the loop is then unchanged to 1e-6 below 1e4 rad/s.
Instead, or as well, the controller may be designed for a suboptimal γ (SLICOT SB10AD's
suboptimal mode, through slycot), whose poles are all slow. Balanced truncation of the
controller alone does not serve: it weighs the controller's states without the plant's gain
(about 1000 rad/s per rad), and on cng-4hf1 a fourth-order truncation of the fifth-order
suboptimal controller left a phase margin of 13° where the full one has 86°.
"""

from __future__ import annotations

import dataclasses
import warnings

import control
import numpy as np
from slycot import sb10ad

from ..analysis.operating_point import LinearModel, OperatingPoint, linearize, trim
from ..components.controllers import SpeedController, SpeedControllerParams, ThrottleActuator, ThrottleActuatorParams
from ..components.crankshaft import Crankshaft
from ..core.system import System, SystemParams
from ..errors import ParameterError, Problem, unknown_choice
from ..presets import Preset

#: H-infinity performance weight W_1: largest sensitivity M and low-frequency sensitivity A
PEAK_SENSITIVITY_RATIO, LOW_FREQUENCY_SENSITIVITY_RATIO = 2.0, 1e-3
#: H-infinity effort weight W_2: its gain k_u on the throttle (rad per rad/s of weighted error)
EFFORT_WEIGHT_RATIO = 0.05


@dataclasses.dataclass(frozen=True)
class SpeedPlant:
    """The engine's speed loop at an operating point: the linear model of the whole engine, and its
    minimal parts from the pedal (with the throttle's lag) and from the load to the speed."""

    model: LinearModel
    throttle: object  # control.StateSpace: pedal angle (rad) -> speed (rad/s), with the throttle's lag
    load: object  # control.StateSpace: load torque (N·m) -> speed (rad/s)
    pedal: str
    load_input: str
    speed: str
    actuator: ThrottleActuatorParams

    @property
    def operating_point(self) -> OperatingPoint:
        return self.model.operating_point


@dataclasses.dataclass(frozen=True)
class SpeedControllerDesign:
    """A designed controller from the speed error (rad/s) to the throttle command's change from its
    operating value (rad), its anti-windup gain L and what its design found (``notes``)."""

    name: str
    controller: object  # control.StateSpace
    antiwindup_gain_per_s: np.ndarray
    notes: dict

    def params(self, operating_command_rad: float) -> SpeedControllerParams:
        """The controller's parameters, its command ``operating_command_rad`` at zero error."""
        k = self.controller
        return SpeedControllerParams(
            state_matrix_per_s=_table(k.A), error_gain_ratio=_table(k.B[:, 0]), output_gain_ratio=_table(k.C[0]),
            feedthrough_s=float(k.D[0, 0]), antiwindup_gain_per_s=_table(self.antiwindup_gain_per_s),
            operating_command_rad=float(operating_command_rad), initial_state_rad=(0.0,) * k.nstates)

    def loop(self, plant: SpeedPlant, sample_period_s: float | None = None):
        """The open loop K G (python-control), broken at the plant's input; with a sample period the
        sampled loop the ECU runs, K and G each by their zero-order-hold equivalents (the speed
        error sampled and held, the command held: what the sampled SpeedController does)."""
        if sample_period_s is None:
            return control.series(self.controller, plant.throttle)
        return control.series(control.c2d(self.controller, sample_period_s, "zoh"),
                              control.c2d(plant.throttle, sample_period_s, "zoh"))


def _table(values) -> tuple:
    return tuple(map(float, values)) if np.ndim(values) == 1 else tuple(tuple(map(float, row)) for row in values)


def speed_plant(chosen: Preset, params: SystemParams, speed_rad_s: float, load_nm: float,
                actuator: ThrottleActuatorParams | None = None) -> SpeedPlant:
    """The speed loop of ``chosen`` trimmed at ``speed_rad_s`` and ``load_nm`` by its pedal (see
    the module docstring). Raises :class:`~enginelab.errors.SimulationError` where the engine
    cannot hold that speed at that load."""
    actuator = actuator or ThrottleActuatorParams()
    pedal, load, speed = chosen.inputs["pedal_angle_rad"], chosen.inputs["load_torque_nm"], chosen.signals["speed"]
    fixed = {**{k: v for k, v in chosen.operating_point.items() if k != pedal}, load: float(load_nm)}
    point = trim(chosen.system, params, {speed: float(speed_rad_s)}, [pedal], fixed,
                 guess={pedal: chosen.operating_point[pedal]})
    with warnings.catch_warnings():  # a kink (cng-4hf1's λ corner) leaves the speed loop's entries smooth
        warnings.simplefilter("ignore")
        model = linearize(chosen.system, params, point, [pedal, load], [speed])
    full = model.to_control()
    lag = control.tf([1.0], [float(actuator.time_constant_s), 1.0])
    throttle = control.minreal(control.ss(control.series(lag, full[0, 0])), tol=1e-9, verbose=False)
    return SpeedPlant(model, throttle, control.minreal(full[0, 1], tol=1e-9, verbose=False), pedal, load, speed,
                      actuator)


def _antiwindup(controller, tracking_time_s: float) -> np.ndarray:
    """L placing the poles of A - L C (the controller's while the throttle is held by a limit) at
    the controller's own, each slower than 1/T_t moved to -1/T_t (Åström & Murray section 11.3:
    for a PI controller, back-calculation with tracking time T_t). Ackermann's formula is applied in
    time scaled by the fastest pole: unscaled, the observability matrix of a ninth-order controller
    with poles at -350 1/s (si-2l's) spans 25 orders and looks rank-deficient."""
    poles = np.array([p if p.real < -1.0 / tracking_time_s else -1.0 / tracking_time_s + 0j
                      for p in controller.poles()])
    scale = float(np.max(np.abs(controller.poles()), initial=0.0)) or 1.0
    return scale * np.asarray(control.acker(controller.A.T / scale, controller.C.T,
                                            np.real_if_close(poles / scale))).ravel()


def pi_design(plant: SpeedPlant, crossover_rad_s: float = 4.0, integral_time_s: float | None = None,
              sample_period_s: float | None = None) -> SpeedControllerDesign:
    """A PI controller K_p (1 + 1/(T_i s)) whose loop crosses 0 dB at ``crossover_rad_s``, its
    integral zero half of that below (T_i = 2/ω_c unless given). With ``sample_period_s`` it is
    designed in discrete time: K_p sets the crossover of the sampled loop, K_p (1 + T/(T_i (z - 1)))
    times the plant's zero-order-hold equivalent, which carries the hold's lag of half a period."""
    problems = [Problem(name, value, "must be a positive number") for name, value in
                (("crossover_rad_s", crossover_rad_s), ("integral_time_s", integral_time_s or 1.0),
                 ("sample_period_s", sample_period_s or 1.0)) if not (np.isfinite(value) and value > 0)]
    if sample_period_s is not None and crossover_rad_s * sample_period_s >= 1.0:
        problems.append(Problem("crossover_rad_s", crossover_rad_s, f"must be below 1/T = {1 / sample_period_s:g} "
                                "rad/s at a sample period T (a loop that fast is not sampled, it is broken)"))
    if problems:
        raise ParameterError(problems)
    ti = integral_time_s or 2.0 / crossover_rad_s
    if sample_period_s is None:
        w = 1j * crossover_rad_s
        kp = 1.0 / abs(plant.throttle(w) * (1.0 + 1.0 / (ti * w)))
    else:
        z = np.exp(1j * crossover_rad_s * sample_period_s)
        held = control.c2d(plant.throttle, sample_period_s, "zoh")
        kp = 1.0 / abs(held(z) * (1.0 + sample_period_s / (ti * (z - 1.0))))
    controller = control.ss([[0.0]], [[1.0]], [[kp / ti]], [[kp]])
    design = SpeedControllerDesign("PI", controller, _antiwindup(controller, ti), {
        "proportional_gain_s": kp, "integral_time_s": ti, "order": 1})
    return _with_margins(design, plant, sample_period_s)


def hinf_design(plant: SpeedPlant, bandwidth_rad_s: float = 4.0, gamma_factor: float | None = None,
                max_pole_rad_s: float = 1000.0, sample_period_s: float | None = None) -> SpeedControllerDesign:
    """The H-infinity mixed-sensitivity controller (see the module docstring) for a sensitivity
    bandwidth ``bandwidth_rad_s``: the optimal one, or with ``gamma_factor`` the suboptimal one at
    that factor above the optimal γ; either with its modes faster than ``max_pole_rad_s``
    residualised. Its notes give the optimal γ and the γ used, the orders and fastest poles before
    and after the residualisation, and how far apart their closed loops are (max |ΔT(jω)|). The
    design is continuous; with ``sample_period_s`` its margins are those of the sampled loop."""
    problems = hinf_problems(bandwidth_rad_s, gamma_factor, max_pole_rad_s, sample_period_s)
    if problems:
        raise ParameterError(problems)
    s = control.tf("s")
    w1 = (s / PEAK_SENSITIVITY_RATIO + bandwidth_rad_s) / (s + bandwidth_rad_s * LOW_FREQUENCY_SENSITIVITY_RATIO)
    actuator_rad_s = 1.0 / float(plant.actuator.time_constant_s)
    w2 = EFFORT_WEIGHT_RATIO * (s / actuator_rad_s + 1.0) / (s / (10.0 * actuator_rad_s) + 1.0)
    with warnings.catch_warnings():  # python-control's own use of its deprecated connect()
        warnings.simplefilter("ignore", FutureWarning)
        designed, _, (gamma, _) = control.mixsyn(plant.throttle, w1, w2)
        augmented = control.augw(plant.throttle, w1, w2)
    notes = {"optimal_gamma_ratio": float(gamma)}
    if gamma_factor is not None:  # the suboptimal controller for this γ
        gamma *= gamma_factor
        designed = control.ss(*sb10ad(augmented.nstates, augmented.ninputs, augmented.noutputs, 1, 1, gamma,
                                      augmented.A, augmented.B, augmented.C, augmented.D, job=4)[1:5])
    controller = _residualised(designed, max_pole_rad_s)
    notes.update({"gamma_ratio": float(gamma), "designed_order": designed.nstates,
                  "designed_fastest_pole_per_s": float(min(designed.poles().real)), "order": controller.nstates,
                  "fastest_pole_per_s": float(min(controller.poles().real)),
                  "reduction_error_ratio": _loop_difference(control.series(controller, plant.throttle),
                                                            control.series(designed, plant.throttle))})
    return _with_margins(SpeedControllerDesign("H-infinity", controller,
                                               _antiwindup(controller, 1.0 / bandwidth_rad_s), notes), plant,
                         sample_period_s)


def hinf_problems(bandwidth_rad_s: float = 4.0, gamma_factor: float | None = None,
                  max_pole_rad_s: float = 1000.0, sample_period_s: float | None = None) -> list[Problem]:
    """What is wrong with :func:`hinf_design`'s options (nothing: an empty list), to check them
    before the trim that comes first."""
    problems = [Problem(name, value, "must be a positive number") for name, value in
                (("bandwidth_rad_s", bandwidth_rad_s), ("max_pole_rad_s", max_pole_rad_s),
                 ("sample_period_s", sample_period_s or 1.0)) if not (np.isfinite(value) and value > 0)]
    if gamma_factor is not None and not (np.isfinite(gamma_factor) and gamma_factor > 1.0):
        problems.append(Problem("gamma_factor", gamma_factor, "must be above 1 (or none: the optimal γ)"))
    return problems


def _residualised(controller, max_pole_rad_s: float):
    """The controller with its modes faster than ``max_pole_rad_s`` residualised (their states
    held at the values their inputs set, which keeps the steady-state gain: python-control's
    ``modred`` on the modal form)."""
    modal, _ = control.canonical_form(controller, "modal")
    a, fast, i = modal.A, [], 0
    while i < modal.nstates:  # the modal form's blocks: 1 × 1 for a real pole, 2 × 2 for a complex pair
        pair = i + 1 < modal.nstates and np.isclose(a[i, i], a[i + 1, i + 1], rtol=1e-9, atol=0.0)
        size = 2 if pair and a[i + 1, i] != 0.0 else 1
        if np.max(np.abs(np.linalg.eigvals(a[i:i + size, i:i + size]))) > max_pole_rad_s:
            fast += list(range(i, i + size))
        i += size
    return control.modred(modal, fast, method="matchdc") if fast else modal


def _loop_difference(reduced, full) -> float:
    """max over frequency of |T_reduced - T_full| (complementary sensitivities of two loops): how
    far a reduced controller's closed loop is from the full one's."""
    frequencies = np.logspace(-3, 4, 800)
    t_reduced, t_full = (np.array([loop(1j * w) / (1.0 + loop(1j * w)) for w in frequencies]).ravel()
                         for loop in (reduced, full))
    return float(np.max(np.abs(t_reduced - t_full)))


def _with_margins(design: SpeedControllerDesign, plant: SpeedPlant,
                  sample_period_s: float | None = None) -> SpeedControllerDesign:
    """The design with its loop's (or its sampled loop's) gain margin, phase margin and crossover
    in its notes. (For a sampled loop of higher order python-control reads them off a frequency
    grid rather than its polynomial roots, and says so; that is expected here.)"""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "stability_margins: Falling back", UserWarning)
        gain, phase, _, crossover = control.margin(design.loop(plant, sample_period_s))
    return dataclasses.replace(design, notes={**design.notes, "gain_margin_ratio": float(gain),
                                              "phase_margin_deg": float(phase), "crossover_rad_s": float(crossover),
                                              "sample_period_s": sample_period_s})


def closed_loop(chosen: Preset, params: SystemParams, design: SpeedControllerDesign, plant: SpeedPlant,
                sample_period_s: float | None = None) -> tuple[System, SystemParams]:
    """The engine of ``chosen`` with ``design`` driving its pedal through an electronic throttle
    (:class:`~enginelab.components.controllers.ThrottleActuator`, the plant's), continuous or
    sampled every ``sample_period_s``: inputs ``speed_control.set_speed_rad_s`` and the engine's
    own but the pedal. The controller and the throttle start at the plant's operating point (run
    it from ``plant.operating_point.states``)."""
    engine = chosen.system
    command = plant.operating_point.inputs[plant.pedal]
    parts = [Crankshaft(name, stall=True) if isinstance(part, Crankshaft) else part
             for name, part in engine.components.items()]  # a stall stops the run's shaft, not reverses it
    parts += [SpeedController("speed_control", design.controller.nstates, sample_period_s),
              ThrottleActuator("throttle_actuator")]
    # what read the pedal (the idle control, an ECU's closed-throttle switch) reads the actuator
    connections = {**{target: "throttle_actuator.angle_rad" if source == plant.pedal else source
                      for target, source in engine.connections.items()}, plant.pedal: "throttle_actuator.angle_rad",
                   "speed_control.speed_rad_s": plant.speed,
                   "speed_control.limitation_rad": "throttle_actuator.limitation_rad",
                   "throttle_actuator.command_rad": "speed_control.command_rad"}
    inputs = [name for name in engine.inputs if name != plant.pedal] + ["speed_control.set_speed_rad_s"]
    system = System(parts, connections, inputs, name=f"{engine.name}-speed-control")
    actuator = dataclasses.replace(plant.actuator, initial_angle_rad=command)
    return system, {**params, "speed_control": design.params(command), "throttle_actuator": actuator}


@dataclasses.dataclass(frozen=True)
class SpeedTest:
    """The closed-loop test run: from the operating point, a small set-speed step (the linear
    range), a load step (the truck-load disturbance), then a large set-speed step that drives the
    throttle into its limits; each entry a change from the operating point's value, at its time."""

    step_time_s: float = 1.0
    step_rad_s: float = 100.0 * np.pi / 30.0  # +100 rpm
    load_time_s: float = 4.0
    load_step_nm: float = 40.0
    large_step_time_s: float = 7.0
    large_step_rad_s: float = 1000.0 * np.pi / 30.0  # +1000 rpm more
    duration_s: float = 10.0
    step_s: float = 2e-3
    output_step_s: float = 0.01
    #: a trace is settled once it stays within this share of its step's size
    settled_frac: float = 0.02

    def inputs(self, time_s: np.ndarray, point: OperatingPoint, plant: SpeedPlant) -> dict[str, np.ndarray]:
        """The set speed and load torque at each of ``time_s``."""
        speed, load = point.states[plant.speed], point.inputs[plant.load_input]
        set_speed = speed + self.step_rad_s * (time_s >= self.step_time_s) + \
            self.large_step_rad_s * (time_s >= self.large_step_time_s)
        return {"speed_control.set_speed_rad_s": set_speed,
                plant.load_input: load + self.load_step_nm * (time_s >= self.load_time_s)}

    def windows(self) -> dict[str, tuple[float, float]]:
        """Each part of the test that the run reaches: (its start, its end)."""
        parts = {"step": (self.step_time_s, self.load_time_s), "load": (self.load_time_s, self.large_step_time_s),
                 "large_step": (self.large_step_time_s, self.duration_s)}
        return {name: part for name, part in parts.items() if part[0] < min(part[1], self.duration_s)}


def speed_test_metrics(time_s: np.ndarray, speed_rad_s: np.ndarray, set_speed_rad_s: np.ndarray,
                       limitation_rad: np.ndarray, test: SpeedTest) -> dict[str, float]:
    """Per part of the test: the overshoot (share of a set-speed step) or the largest speed drop
    (rad/s, after the load step), the time to settle within ``test.settled_frac`` of the step (or
    of the drop; NaN when it does not within its part), and the share of the part's time the
    throttle spent at a limit. ``speed_rad_s`` may carry a batch as a first axis."""
    speed, target = np.atleast_2d(speed_rad_s), np.atleast_2d(set_speed_rad_s)
    limited = np.atleast_2d(np.abs(limitation_rad) > 1e-6)
    metrics = {}
    for part, (start, end) in test.windows().items():
        inside = (time_s >= start) & (time_s < end)
        before = np.searchsorted(time_s, start) - 1
        error = speed[:, inside] - target[:, inside]
        if part == "load":
            size = np.max(-error, axis=1)
            metrics["load_drop_rad_s"] = size
        else:
            size = target[:, inside][:, -1] - target[:, before]
            beyond = np.max(error * np.sign(size)[:, None], axis=1)  # past the new set speed, either way
            metrics[f"{part}_overshoot_frac"] = np.maximum(beyond / np.abs(size), 0.0)
        outside = np.abs(error) > test.settled_frac * np.abs(size)[:, None]
        last = np.where(outside.any(axis=1), time_s[inside][::-1][np.argmax(outside[:, ::-1], axis=1)], start)
        metrics[f"{part}_settling_s"] = np.where(outside[:, -1], np.nan, last - start)
        metrics[f"{part}_limited_frac"] = limited[:, inside].mean(axis=1)
    squeeze = np.ndim(speed_rad_s) == 1
    return {k: float(v[0]) if squeeze else v for k, v in metrics.items()}


def _stalls(result) -> np.ndarray:
    """When each run's engine stalled (NaN where it did not)."""
    stalled = np.atleast_2d(result["crankshaft.stalled_frac"])[:, -1] > 0.5
    return np.where(stalled, np.atleast_2d(result["crankshaft.stall_time_s"])[:, -1], np.nan)


#: the parameters a robustness study varies, each by ±20 %: volumetric efficiency, inertia and
#: manifold volume (three levels each, 27 engines)
ROBUSTNESS_PARAMETERS = ("air.peak_volumetric_eff", "crankshaft.inertia_kg_m2", "manifold.volume_m3")
ROBUSTNESS_LEVELS = (0.8, 1.0, 1.2)


def speed_test(chosen: Preset, params: SystemParams, design: SpeedControllerDesign, plant: SpeedPlant,
               test: SpeedTest | None = None, sample_period_s: float | None = None, variations=None):
    """The closed loop of :func:`closed_loop` run through ``test`` on the nonlinear engine, from the
    plant's operating point: (Result, with the set speed and the load recorded too; metrics of
    :func:`speed_test_metrics`). With ``variations``
    (dotted parameter -> factors, one per member) the engines of a batch, each of its parameters
    scaled so, run in one compiled call (:meth:`~enginelab.core.simulation.Simulation.run_batch`); the
    metrics then hold one value per member. ``stall_time_s`` is when the engine stalled (NaN: it
    did not; the metrics of a run that stalled describe a stall, not a control)."""
    from ..core.results import Result
    from ..core.simulation import Simulation

    test = test or SpeedTest()
    system, loop_params = closed_loop(chosen, params, design, plant, sample_period_s)
    simulation = Simulation(system, test.step_s, test.duration_s, output_step_s=test.output_step_s,
                            record=["speed_control.command_rad", "throttle_actuator.limitation_rad"])
    varied = test.inputs(simulation.time_s, plant.operating_point, plant)
    held = {k: v for k, v in plant.operating_point.inputs.items() if k in system.inputs and k not in varied}
    inputs, start = {**held, **varied}, plant.operating_point.states
    if variations:
        for name, factors in variations.items():
            loop_params = _scaled(loop_params, name, np.asarray(factors, float))
        result = simulation.run_batch(loop_params, inputs, initial_state=start)
    else:
        result = simulation.run(loop_params, inputs, initial_state=start)
    shape = np.shape(result[plant.speed])  # the inputs recorded too, for each member of a batch
    recorded = {name: np.broadcast_to(np.interp(result.time_s, simulation.time_s, value), shape)
                for name, value in varied.items()}
    result = Result(result.time_s, {**result.signals, **recorded}, result.metadata)
    metrics = speed_test_metrics(result.time_s, result[plant.speed], recorded["speed_control.set_speed_rad_s"],
                                 result["throttle_actuator.limitation_rad"], test)
    stalls = _stalls(result)
    return result, {**metrics, "stall_time_s": stalls if variations else float(stalls[0])}


def _scaled(params: SystemParams, dotted: str, factors: np.ndarray) -> SystemParams:
    """The parameters with the one at ``dotted`` (component.field) multiplied by ``factors``."""
    component, _, field = dotted.partition(".")
    values = params.get(component)
    if values is None or field not in values.field_names():
        known = [f"{name}.{f}" for name, group in params.items() for f in group.field_names()]
        raise ParameterError(unknown_choice("variations", dotted, known))
    return {**params, component: dataclasses.replace(values, **{field: getattr(values, field) * factors})}


def robustness_variations(levels=ROBUSTNESS_LEVELS, names=ROBUSTNESS_PARAMETERS) -> dict[str, np.ndarray]:
    """Every combination of ``levels`` of each parameter in ``names``: name -> factors."""
    grid = np.meshgrid(*[np.asarray(levels, float)] * len(names), indexing="ij")
    return {name: factors.ravel() for name, factors in zip(names, grid)}
