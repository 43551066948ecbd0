"""Idle-speed control of the four-state idle engine (idle-4) through a 10 → 20 N·m load step:
the throttle alone, against the throttle plus a spark reserve that is advanced at once when the
speed drops (Kiencke & Nielsen section 3.2.2; spark efficiency after Guzzella & Onder).

Run:  python examples/idle_speed_control_by_spark.py [OUT_DIR]
"""

import sys
from pathlib import Path

import numpy as np

import enginelab as el
from enginelab.plotting import time_series

out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
engine = el.presets.load("idle-4")
simulation = el.Simulation(engine.system, step_s=1e-3, duration_s=8.0)
load = np.where(simulation.time_s >= 4.0, 20.0, 10.0)
inputs = {**engine.operating_point, "crankshaft.load_torque_nm": load}
target = engine.params["idle"].idle_speed_rad_s

print(f"{'idle control':>28}  {'speed dip [rpm]':>15}  {'fuel at idle [g/s]':>18}")
for label, changes in [("throttle", {}),
                       ("throttle + 20° spark reserve", {"spark_reserve_rad": np.radians(20.0), "spark_gain_s": 0.05})]:
    params = {**engine.params, "idle": engine.params["idle"].replace(**changes)}
    result = simulation.run(params, inputs)
    dip_rpm = (target - result["crankshaft.speed_rad_s"][result.time_s > 4.0].min()) * 30 / np.pi
    fuel = result["film.cylinder_fuel_flow_kg_s"][np.searchsorted(result.time_s, 3.9)] * 1e3
    print(f"{label:>28}  {dip_rpm:15.1f}  {fuel:18.3f}")

path = time_series(result, [("speed [rpm]", "crankshaft.speed_rad_s", 30 / np.pi),
                            ("spark retard [°]", "idle.spark_retard_rad", 180 / np.pi),
                            ("throttle [°]", "idle.throttle_angle_rad", 180 / np.pi),
                            ("torque [N·m]", "combustion.torque_nm", 1.0)],
                   out_dir / "idle-spark-reserve.png", title="idle-4: load step with spark reserve")
print("wrote", path)
