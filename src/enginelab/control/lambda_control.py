"""The λ control loop with the exhaust's transport delay, and its gain and phase margins against
the delay, with the delay exact and as Padé approximants.

The loop, broken at the measured λ: the ECU's PI correction c = 1 + K_p (e + ∫e / T_i), with
e = λ_measured - λ_target (:class:`~enginelab.components.ecu.LambdaLoopParams`), meters the fuel
to the air it estimates times c, so λ = λ_0 / c and a change of c moves λ by -k = -λ_0/c (the
plant gain; k = λ_target where the air estimate is right). The exhaust then carries λ to the
sensor in a transport time T, and the sensor follows with the lag τ
(:class:`~enginelab.components.fuel.LambdaSensorParams`):

    L(s) = K_p (1 + 1/(T_i s)) k e^(-sT) / (τ s + 1)

(Kiencke & Nielsen section 3.2.2 for the λ loop; Guzzella & Onder (2010) ch. 3 for its delay
and sensor). The delay has no finite state: the engine's sensor replaces it by the first-order
Padé approximant, and ``control.pade`` gives any order. The exact delay changes only the phase,
by -ωT, so its margins follow from the frequency response by one-dimensional root finding:
the gain crossover does not move with T, and the phase margin falls linearly with it until the
loop goes unstable at the delay margin T_max = φ_m(0) / ω_c.
"""

from __future__ import annotations

import dataclasses
import warnings

import control
import numpy as np
from scipy.optimize import brentq

from ..analysis.operating_point import OperatingPoint, linearize
from ..components.ecu import LambdaLoopParams
from ..components.fuel import LambdaSensorParams
from ..core.system import SystemParams
from ..errors import ParameterError, Problem
from ..params import problems_where
from ..presets import Preset


@dataclasses.dataclass(frozen=True)
class LambdaLoop:
    """The λ loop's controller, plant gain k = -dλ/dc and sensor (see the module docstring)."""

    controller: LambdaLoopParams = LambdaLoopParams()
    sensor: LambdaSensorParams = LambdaSensorParams()
    plant_gain_ratio: float = 1.0

    @classmethod
    def of_engine(cls, chosen: Preset, params: SystemParams, point: OperatingPoint) -> LambdaLoop:
        """The loop of an engine preset with a closed λ loop (its ``ecu`` and ``lambda_sensor``) at
        an operating point, its plant gain k = -(∂λ/∂I)/(∂c/∂I) from the exact linearisation (I the
        loop's integral): the engine's own, backflow and all. It is the λ change at once, with the
        states held: where the fuel also passes a wall film (si-2l), the film's delayed share is not
        in the loop, so the loop is exact for a gas engine (cng-4hf1) and approximate for those."""
        problems = cls.engine_problems(chosen, params)
        if problems:
            raise ParameterError(problems)
        with warnings.catch_warnings():  # a kink (the λ corner) is in the torque, not in these entries
            warnings.simplefilter("ignore")
            model = linearize(chosen.system, params, point, [], ["combustion.lambda_ratio", "ecu.correction_ratio"])
        integral = model.state_names.index("ecu.lambda_error_integral_s")
        controller = LambdaLoopParams(**{f: getattr(params["ecu"], f) for f in LambdaLoopParams.field_names()})
        return cls(controller, params["lambda_sensor"], float(-model.C[0, integral] / model.C[1, integral]))

    @staticmethod
    def engine_problems(chosen: Preset, params: SystemParams) -> list[Problem]:
        """Why ``chosen`` has no λ loop to study (nothing: an empty list), to check before a trim."""
        if "lambda_sensor" in params and isinstance(params.get("ecu"), LambdaLoopParams):
            return []
        return [Problem("preset", chosen.name, "must have a closed λ loop (an ecu with a λ correction and a "
                        "lambda_sensor), as cng-4hf1 and si-2l")]

    def open_loop(self, delay_s: float | None = None, pade_order: int = 1):
        """L(s) with the delay (default the sensor's) as a Padé approximant of ``pade_order``
        (python-control ``TransferFunction``)."""
        delay = self.sensor.transport_delay_s if delay_s is None else delay_s
        kp, ti = self.controller.proportional_gain_ratio, self.controller.integral_time_s
        pi = control.tf([kp * ti, kp], [ti, 0.0])
        lag = control.tf([self.plant_gain_ratio], [self.sensor.sensor_time_s, 1.0])
        return pi * lag * control.tf(*control.pade(delay, pade_order))

    def response(self, frequency_rad_s, delay_s: float | None = None) -> np.ndarray:
        """L(jω) with the delay exact."""
        delay = self.sensor.transport_delay_s if delay_s is None else delay_s
        s = 1j * np.asarray(frequency_rad_s, float)
        kp, ti = self.controller.proportional_gain_ratio, self.controller.integral_time_s
        lag = self.plant_gain_ratio / (self.sensor.sensor_time_s * s + 1)
        return kp * (1 + 1 / (ti * s)) * lag * np.exp(-s * delay)

    def crossover_rad_s(self) -> float:
        """ω_c where |L(jω)| = 1 (the same for every delay)."""
        return _root(lambda w: np.log(abs(self.response(w, 0.0))))

    def margins(self, delay_s: float | None = None, pade_order: int | None = None) -> dict[str, float]:
        """Gain margin (ratio), phase margin (°), gain crossover and phase crossover (rad/s) of the
        loop, the delay exact (``pade_order`` None) or as a Padé approximant; a gain margin is
        infinite where the phase never reaches -180°."""
        if pade_order is not None:
            gain, phase, phase_crossover, crossover = control.margin(self.open_loop(delay_s, pade_order))
            return {"gain_margin_ratio": float(gain), "phase_margin_deg": float(phase),
                    "crossover_rad_s": float(crossover), "phase_crossover_rad_s": float(phase_crossover)}
        crossover = self.crossover_rad_s()
        phase = self._phase_rad(crossover, delay_s)
        try:
            phase_crossover = _root(lambda w: self._phase_rad(w, delay_s) + np.pi)
            gain = 1.0 / abs(self.response(phase_crossover, delay_s))
        except ValueError:  # the phase stays above -180° (no delay)
            phase_crossover, gain = np.nan, np.inf
        return {"gain_margin_ratio": float(gain), "phase_margin_deg": float(np.degrees(np.pi + phase)),
                "crossover_rad_s": crossover, "phase_crossover_rad_s": float(phase_crossover)}

    def delay_margin_s(self) -> float:
        """The delay at which the loop goes unstable, T_max = φ_m(0) / ω_c."""
        return float(np.radians(self.margins(0.0)["phase_margin_deg"]) / self.crossover_rad_s())

    def _phase_rad(self, frequency_rad_s, delay_s):
        """∠L(jω), unwrapped: the delay's -ωT added to the continuous phase of the rest."""
        delay = self.sensor.transport_delay_s if delay_s is None else delay_s
        return float(np.angle(self.response(frequency_rad_s, 0.0)) - frequency_rad_s * delay)


def _root(function, low_rad_s: float = 1e-4, high_rad_s: float = 1e5) -> float:
    """The lowest frequency where ``function`` changes sign, on a logarithmic scan then by Brent's
    method (ValueError where it does not)."""
    grid = np.geomspace(low_rad_s, high_rad_s, 2000)
    values = np.array([function(w) for w in grid])
    change = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    if change.size == 0:
        raise ValueError("no sign change")
    return float(brentq(function, grid[change[0]], grid[change[0] + 1], xtol=1e-14, rtol=1e-14))


def margins_against_delay(loop: LambdaLoop, delays_s, pade_orders=(1, 2, 3, 5)) -> dict[str, dict[str, np.ndarray]]:
    """The margins of :meth:`LambdaLoop.margins` at each of ``delays_s``: ``"exact"`` and
    ``"pade N"`` for each order -> figure -> one value per delay."""
    delays = np.asarray(delays_s, float)
    problems = problems_where("delays_s", delays, ~(np.isfinite(delays) & (delays > 0)), "must be positive")
    problems += [Problem("pade_orders", order, "must be a whole number from 1 to 10") for order in pade_orders
                 if int(order) != order or not 1 <= order <= 10]
    if problems:
        raise ParameterError(problems)
    rows = {"exact": [loop.margins(delay) for delay in delays]}
    rows |= {f"pade {order}": [loop.margins(delay, int(order)) for delay in delays] for order in pade_orders}
    return {name: {key: np.array([m[key] for m in margins]) for key in margins[0]} for name, margins in rows.items()}
