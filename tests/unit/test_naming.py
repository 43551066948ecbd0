"""Names carry their units: parameters (checked when a parameter class is defined), every signal of
every preset, and every parameter has a doc."""

import dataclasses

import pytest

from enginelab import presets
from enginelab.analysis import cycles
from enginelab.components.crankshaft import Crankshaft
from enginelab.core.component import Component
from enginelab.errors import WiringError
from enginelab.params import Params, param
from enginelab.units import unit_of


def test_a_parameter_without_a_unit_suffix_is_refused_when_its_class_is_defined():
    with pytest.raises(ValueError, match="'volume' has no unit suffix"):
        class Unsuffixed(Params):
            volume: float = param(1.0, doc="a volume without its unit")


def test_a_component_signal_without_a_unit_suffix_is_refused_when_its_class_is_defined():
    with pytest.raises(WiringError, match="Unsuffixed.outputs: name 'flow' has no unit suffix"):
        class Unsuffixed(Component):
            outputs = ("flow",)


@pytest.mark.parametrize("name", presets.names())
def test_signals_a_component_sets_when_built_carry_a_unit_suffix(name):
    """Signals set per instance (the stall event's discrete states) escape the class-level check."""
    system = presets.load(name).system
    if "crankshaft" in system.components:
        system = system.replaced(Crankshaft("crankshaft", stall=True))
    for signal in (*system.states, *system.discrete_states, *system.inputs, *system.outputs):
        unit_of(signal)  # raises on a missing suffix


def _documented_fields(params_class):
    for field in dataclasses.fields(params_class):
        if isinstance(field.default, Params):
            yield from _documented_fields(type(field.default))
        else:
            yield field


@pytest.mark.parametrize("name", presets.names())
def test_every_parameter_of_every_preset_is_documented(name):
    for component, values in presets.load(name).params.items():
        for field in _documented_fields(type(values)):
            assert len(field.metadata["doc"].split()) >= 2, f"{component}.{field.name}"


@pytest.mark.parametrize("name", list(cycles.KINDS))
def test_cycle_parameters_are_documented(name):
    for field in dataclasses.fields(cycles.kind(name).params):
        assert len(field.metadata["doc"].split()) >= 2, field.name
