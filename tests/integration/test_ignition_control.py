"""Closed-loop ignition control across cycles (Kiencke & Nielsen Figure 3.13): it converges as a
discrete integral loop does, and with seeded cycle-to-cycle variation it holds CA50 on average."""

import math

import numpy as np
import pytest

from enginelab.components import cylinder_cycle as cc
from enginelab.control import ignition_control as ic
from enginelab.errors import ParameterError

TARGET = math.radians(8.0)
CYCLES = 100  # as `enginelab ignition-control` runs by default: one compiled loop for both


@pytest.fixture(scope="module")
def cylinder():
    return cc.CylinderModel(), cc.CylinderParams(), cc.CycleConditions()


def test_the_loop_retards_an_early_spark_until_ca50_is_on_target(cylinder):
    """From -25° (CA50 at 2°, too early) the spark is retarded; the error shrinks each cycle by
    1 - K dCA50/dα_ign, about 0.7 with K = 0.3 and a slope near 1."""
    runs = ic.run(*cylinder, ic.IgnitionControl(target_ca50_rad=TARGET, gain_ratio=0.3, cycles=CYCLES))
    error = np.degrees(runs.cycles["ca50_rad"] - TARGET)
    assert error[0] < -4.0 and abs(error[-1]) < 0.02
    assert np.degrees(runs.cycles["ignition_rad"][-1]) > -25.0 + 4.0
    ratios = error[1:6] / error[:5]
    assert np.all((0.6 < ratios) & (ratios < 0.8))
    assert np.all(np.diff(runs.cycles["ignition_rad"][:10]) > 0)  # monotone: no overshoot at this gain


def test_with_cycle_to_cycle_variation_the_loop_holds_ca50_on_average_and_filters_the_spark(cylinder):
    loop = ic.IgnitionControl(target_ca50_rad=TARGET, gain_ratio=0.1, cycles=CYCLES,
                              start_sigma_rad=math.radians(2.0), duration_sigma_ratio=0.1, seed=7)
    runs = ic.run(*cylinder, loop)
    late = slice(CYCLES // 2, None)
    ca50, ignition = np.degrees(runs.cycles["ca50_rad"][late]), np.degrees(runs.cycles["ignition_rad"][late])
    assert abs(ca50.mean() - 8.0) < 1.5 and ca50.std() > 1.0  # the variation shows in CA50
    assert ignition.std() < 0.5 * ca50.std()  # a small gain does not pass it on to the spark
    again = ic.run(*cylinder, loop)
    np.testing.assert_array_equal(again.cycles["ca50_rad"], runs.cycles["ca50_rad"])  # the seed makes it reproducible


def test_a_gain_that_would_oscillate_is_refused(cylinder):
    with pytest.raises(ParameterError, match="gain_ratio"):
        ic.run(*cylinder, ic.IgnitionControl(gain_ratio=2.5))
