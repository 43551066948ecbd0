"""Component: one model part with named states, inputs and outputs.

A component adds no physics: its methods call functions of :mod:`enginelab.physics` and wire
them to named signals. Everything it needs comes in as arguments (time, states, inputs,
parameters), so one component object serves every parameter set and every run.

Names are local ("pressure_pa"); inside a :class:`~enginelab.core.system.System` they become dotted
("manifold.pressure_pa"). Every name carries a unit suffix (see :mod:`enginelab.units`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

from ..errors import WiringError
from ..params import Params
from ..units import unit_of

Signals = dict[str, object]  # name -> scalar (jax.Array); a pytree
#: an event's direction -> diffrax's (True: upcrossing, False: downcrossing, None: both)
EVENT_DIRECTIONS = {"rising": True, "falling": False, "either": None}


class Component:
    """Base class. Subclasses set ``Params`` and the name tuples and override what they use.

    ``states`` are integrated in time (``rhs`` gives their derivatives); ``discrete_states`` change
    only in ``update``, which runs between integration steps (sampling, counters, mode switches)
    and may also reset continuous states; it runs after every step, or every ``sample_period_s``
    (an ECU task at 10 ms) when the component is built with one.

    ``events`` are zero crossings the integrator locates in time (a stall, a clutch locking, a
    dead point): name -> direction ("rising", "falling" or "either"). ``event_conditions`` gives
    each event's condition, a number whose crossing of zero in that direction is the event, and
    ``on_event`` its effect on the states (a reset, a mode switch) at the located time.
    ``failures`` names the events that end a run as failed (a mechanical limit hit, a stall) with
    what each means: the run holds its states from there and its Result reports the failure.

    ``shapes`` gives the shape of each array-valued state, discrete state, input or output (one
    value per cylinder: ``{"pressure_pa": (4,)}``); the others are scalars. A component whose shapes
    depend on its construction (a number of cylinders) sets ``self.shapes`` in ``__init__``.

    ``input_bounds`` gives the range of an input that the outside world may set (a pedal between 0
    and 1, a battery voltage above 0): input name -> bounds as :func:`~enginelab.params.param`
    takes them (``{"ge": 0.0, "le": 1.0}``). A run refuses an external input outside them.

    ``feedthrough`` says which inputs ``output`` reads directly (Simulink's direct feedthrough),
    which fixes the order in which a System evaluates outputs: True, every output may read every
    input; False, the outputs read states only; or a mapping of output name to the inputs it reads
    (outputs left out read none). An output that reads no input can close a loop.
    """

    Params: ClassVar[type[Params]]
    states: ClassVar[tuple[str, ...]] = ()
    discrete_states: ClassVar[tuple[str, ...]] = ()
    inputs: ClassVar[tuple[str, ...]] = ()
    outputs: ClassVar[tuple[str, ...]] = ()
    feedthrough: ClassVar[bool | Mapping[str, tuple[str, ...]]] = True
    events: ClassVar[Mapping[str, str]] = {}
    failures: ClassVar[Mapping[str, str]] = {}
    shapes: ClassVar[Mapping[str, tuple[int, ...]]] = {}
    input_bounds: ClassVar[Mapping[str, Mapping[str, float]]] = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for kind in ("states", "discrete_states", "inputs", "outputs"):
            for name in getattr(cls, kind):
                try:
                    unit_of(name)
                except ValueError as exc:
                    raise WiringError(f"{cls.__name__}.{kind}: {exc}") from None
        named = {*cls.states, *cls.discrete_states, *cls.inputs, *cls.outputs}
        if set(cls.shapes) - named:
            raise WiringError(f"{cls.__name__}.shapes: {', '.join(sorted(set(cls.shapes) - named))} not among its "
                              "states, inputs and outputs")
        wrong = {name: way for name, way in cls.events.items() if way not in EVENT_DIRECTIONS}
        if wrong:
            raise WiringError(f"{cls.__name__}.events: {wrong} must be one of {', '.join(EVENT_DIRECTIONS)}")
        if set(cls.failures) - set(cls.events):
            raise WiringError(f"{cls.__name__}.failures: {', '.join(sorted(set(cls.failures) - set(cls.events)))} "
                              "not among its events")
        if isinstance(cls.feedthrough, Mapping):
            wrong = [o for o in cls.feedthrough if o not in cls.outputs]
            wrong += [i for reads in cls.feedthrough.values() for i in reads if i not in cls.inputs]
            if wrong:
                raise WiringError(f"{cls.__name__}.feedthrough: {', '.join(wrong)} not among its outputs and inputs")

    def direct_inputs(self) -> dict[str, tuple[str, ...]]:
        """Output name -> the inputs it reads directly (from :attr:`feedthrough`)."""
        if isinstance(self.feedthrough, Mapping):
            return {o: tuple(self.feedthrough.get(o, ())) for o in self.outputs}
        return {o: self.inputs if self.feedthrough else () for o in self.outputs}

    def __init__(self, name: str, sample_period_s: float | None = None):
        self.name = name
        #: period of ``update`` (a controller task's rate); None: after every integration step
        self.sample_period_s = sample_period_s

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"

    def initial_state(self, params: Params) -> Signals:
        """Continuous states at t = 0."""
        return {}

    def initial_discrete_state(self, params: Params) -> Signals:
        """Discrete states at t = 0."""
        return {}

    def rhs(self, time_s, states: Signals, inputs: Signals, params: Params) -> Signals:
        """Time derivatives of the continuous states."""
        return {}

    def output(self, time_s, states: Signals, inputs: Signals, params: Params) -> Signals:
        """Outputs; ``states`` holds continuous and discrete states together."""
        return {}

    def update(self, time_s, states: Signals, discrete: Signals, inputs: Signals, params: Params):
        """Between steps: return the new (continuous, discrete) states. Default: no change."""
        return states, discrete

    def event_conditions(self, time_s, states: Signals, inputs: Signals, params: Params) -> Signals:
        """Each event's condition (name -> number); the event is its zero crossing."""
        return {}

    def on_event(self, name: str, time_s, states: Signals, discrete: Signals, inputs: Signals, params: Params):
        """At event ``name``: return the new (continuous, discrete) states."""
        return states, discrete
