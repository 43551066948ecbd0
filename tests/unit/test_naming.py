"""Meta-test: every parameter name carries a unit suffix from the vocabulary, and a doc."""

import dataclasses

import pytest

from enginelab import cycles
from enginelab.units import unit_of


@pytest.mark.parametrize("name", list(cycles.KINDS))
def test_cycle_parameters_are_unit_suffixed_and_documented(name):
    for field in dataclasses.fields(cycles.kind(name).params):
        unit_of(field.name)  # raises on a missing suffix
        assert field.metadata["doc"], field.name
