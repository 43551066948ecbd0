"""The illustrative presets do what their descriptions say, swept at full load on a dynamometer."""

import numpy as np
import pytest

from enginelab import presets
from enginelab.core.simulation import Simulation
from enginelab.physics.four_stroke import CYCLE_ANGLE_RAD


def _full_load(name, rpm, pedal_input, pedal, duration_s):
    """(speed, brake torque, fuel flow) of ``name`` held at each speed with the pedal at ``pedal``."""
    base = presets.load(name)
    rows = []
    for speed in np.asarray(rpm) * np.pi / 30:
        bench = presets.on_dynamometer(base, speed)
        final = Simulation(bench.system, 1e-3, duration_s).run(
            bench.params, {**bench.operating_point, pedal_input: pedal}).final()
        rows.append((speed, final[bench.signals["torque"]], final[bench.signals["fuel_flow"]]))
    return np.array(rows).T, base.params["combustion"].displacement_m3


def test_si_2l_is_a_typical_2_litre_naturally_aspirated_engine():
    """At wide-open throttle: a peak bmep of 11–12 bar and about 100 kW at 6000 rpm."""
    (speed, torque, _), displacement = _full_load("si-2l", [1000, 2000, 3000, 4000, 5000, 6000],
                                                  "idle.pedal_angle_rad", np.radians(90.0), 4.0)
    bmep_bar = torque * CYCLE_ANGLE_RAD / displacement / 1e5
    assert 11.0 < bmep_bar.max() < 12.0
    assert round(speed[np.argmax(torque)] * 30 / np.pi) in (3000, 4000)
    assert speed[-1] * torque[-1] == pytest.approx(100e3, rel=0.05)


def test_turbo_diesel_bsfc_is_in_the_range_of_its_class():
    """Full-load BSFC of heavy-duty diesels, 200–230 g/kWh, lowest in mid-range, higher at rated speed."""
    (speed, torque, fuel), _ = _full_load("turbo-diesel-bf6m1015", [1000, 1500, 2100], "fueling.pedal_frac", 1.0,
                                          15.0)
    bsfc_g_kwh = fuel / (speed * torque) * 3.6e9
    assert np.all((200.0 < bsfc_g_kwh) & (bsfc_g_kwh < 230.0)), bsfc_g_kwh
    assert bsfc_g_kwh[1] < bsfc_g_kwh[2]
