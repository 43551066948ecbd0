"""Plots (matplotlib, imported lazily, engineering units on the axes).

Every function writes PNG files atomically and returns their paths.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.plots import pyplot as _pyplot
from ..core.plots import save as _save
from ..core.plots import time_series as time_series  # the plots of every Result, here with the others
from ..units import pa_to_bar


def cycle_diagrams(results, out_dir: str | Path, stem: str = "cycle") -> list[Path]:
    """p-V and T-s diagrams of one or several evaluated cycles (``IdealCycle``), overlaid."""
    plt = _pyplot()
    out_dir = Path(out_dir)
    fig_pv, ax_pv = plt.subplots(figsize=(7, 5))
    fig_ts, ax_ts = plt.subplots(figsize=(7, 5))
    for index, result in enumerate(results):
        colour = f"C{index}"
        label = f"{result.kind.title} (η = {result.thermal_eff:.3f})"
        for number, line in enumerate(result.paths()):
            kw = {"color": colour, "label": label if number == 0 else None}
            ax_pv.plot(line["volume_m3"] * 1e6, pa_to_bar(line["pressure_pa"]), **kw)
            ax_ts.plot(line["entropy_j_kgk"] / 1e3, line["temperature_k"], **kw)
        c = result.cycle
        s = np.asarray(c.entropy_j_kgk)
        for name, v, p, t, s_i in zip(c.state_names, c.volume_m3, c.pressure_pa, c.temperature_k, s):
            ax_pv.annotate(name, (v * 1e6, pa_to_bar(p)), color=colour, fontsize=8,
                           xytext=(3, 3), textcoords="offset points")
            ax_ts.annotate(name, (s_i / 1e3, t), color=colour, fontsize=8, xytext=(3, 3), textcoords="offset points")
    ax_pv.set(xlabel="volume [cm³]", ylabel="pressure [bar]", title="p–V diagram")
    ax_ts.set(xlabel="specific entropy s − s₀ [kJ/(kg·K)], s₀ at the start of compression", ylabel="temperature [K]",
               title="T–s diagram")
    for ax in (ax_pv, ax_ts):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return [_save(fig_pv, out_dir / f"{stem}-pv.png"), _save(fig_ts, out_dir / f"{stem}-ts.png")]


def efficiency_vs_compression(curves: dict[str, np.ndarray], compression_ratio: np.ndarray, out_path: str | Path,
                              title: str = "Ideal-cycle efficiency (κ const, eq. 2.71, 2.73, 2.75)") -> Path:
    """η_th over ε, one line per labelled curve (Kiencke & Nielsen Figure 2.13).

    Curves labelled "… ρ=…" share a colour per load ρ (the others are then black); "Diesel …" lines
    are dashed, "Seiliger …" dotted.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 5))
    loads = sorted({label.split("ρ=")[1] for label in curves if "ρ=" in label}, key=float)
    for label, eta in curves.items():
        colour = f"C{loads.index(label.split('ρ=')[1])}" if "ρ=" in label else "black" if loads else None
        style = "--" if label.startswith("Diesel") else ":" if label.startswith("Seiliger") else "-"
        ax.plot(compression_ratio, eta, style, color=colour, label=label)
    ax.set(xlabel="compression ratio ε [-]", ylabel="thermal efficiency η_th [-]", title=title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, Path(out_path))


def drive_trace(run, path: Path) -> Path:
    """A drive run over time: the vehicle's speed against the cycle's (for a pull, with its
    acceleration times), the gear, and the slip of the converter (or clutch) with the clutch's state."""
    from ..analysis.drives import ACCELERATION_TIMES_KM_H, WOT_NAME

    plt = _pyplot()
    c, made = {"time_s": run.time_s, **run.signals}, run.provenance
    fig, (ax_v, ax_g, ax_c) = plt.subplots(3, 1, figsize=(11, 7), sharex=True,
                                           gridspec_kw={"height_ratios": [3, 1, 1]})
    pull = made["cycle"] == WOT_NAME
    if not pull:
        ax_v.plot(c["time_s"], c["target_speed_m_s"] * 3.6, color="0.6", lw=2.5, label=f"{made['cycle']} (trace)")
    ax_v.plot(c["time_s"], c["speed_m_s"] * 3.6, color="C0", lw=1.0, label=f"vehicle ({made['mode']})")
    economy = ("did not move" if run.kpis["fuel_l_100km"] is None else
               f"{run.kpis['fuel_l_100km']:.2f} L/100 km, {run.kpis['co2_g_km']:.0f} g CO₂/km")
    if pull:
        times = [f"{ACCELERATION_TIMES_KM_H[k][0]:g}-{ACCELERATION_TIMES_KM_H[k][1]:g} km/h in {run.kpis[k]:.1f} s"
                 for k in ACCELERATION_TIMES_KM_H if run.kpis[k] is not None]
        economy = ", ".join(times) or "no acceleration time reached"
        for _, high in ACCELERATION_TIMES_KM_H.values():
            ax_v.axhline(high, color="C3", lw=0.6, ls=":")
    trace = made["cycle_title"]
    ax_v.set(ylabel="speed [km/h]", title=f"{made['vehicle']} on {trace}: {economy}")
    ax_v.legend(fontsize=8, loc="upper left")
    ax_g.step(c["time_s"], c["gear_count"], where="post", color="C1", lw=1.0)
    ax_g.set(ylabel="gear")
    slip_rpm = c["slip_speed_rad_s"] * 30.0 / np.pi
    ax_c.plot(c["time_s"], slip_rpm, color="C2", lw=0.8, label="slip, engine - gearbox input")
    low, high = min(float(slip_rpm.min()), 0.0), max(float(slip_rpm.max()), 1.0)
    ax_c.fill_between(c["time_s"], low, low + c["locked_frac"] * (high - low), step="post", color="C3", alpha=0.15,
                      label="clutch locked")
    ax_c.set(xlabel="time [s]", ylabel="slip [rpm]")
    ax_c.legend(fontsize=8, loc="lower right")
    for ax in (ax_v, ax_g, ax_c):
        ax.grid(alpha=0.3)
    return _save(fig, path)


def operating_points(run, engine, engine_params, path: Path) -> Path:
    """The engine's operating points of a drive run over its BSFC map (g/kWh contours, from the
    engine's own fuel flow, ``engine.fuel_flow_kg_s``, where it is a mapped engine), with the
    full-load and motoring curves; the time spent at each point as the dots' weight."""
    plt = _pyplot()
    p = engine_params
    full = np.asarray(p.full_load_torque_nm)
    grid_speed = np.linspace(p.curve_speed_rad_s[0], p.curve_speed_rad_s[-1], 80)
    grid_torque = np.linspace(1.0, full.max(), 80)
    full = np.interp(grid_speed, p.curve_speed_rad_s, p.full_load_torque_nm)
    fig, ax = plt.subplots(figsize=(8, 5.5))
    rpm = grid_speed * 60 / (2 * np.pi)
    mapped = hasattr(engine, "fuel_flow_kg_s")  # a mean-value engine's fuel is its own dynamics', no map
    if mapped:
        speed_mesh, torque_mesh = np.meshgrid(grid_speed, grid_torque)
        bsfc = np.asarray(engine.fuel_flow_kg_s(speed_mesh, torque_mesh, p)) / (speed_mesh * torque_mesh) * 3.6e9
        bsfc = np.where(grid_torque[:, None] <= full[None, :], bsfc, np.nan)
        levels = [200, 210, 220, 230, 240, 250, 260, 280, 300, 350, 400, 500, 700]
        contours = ax.contour(rpm, grid_torque, bsfc, levels=levels, colors="0.5", linewidths=0.7)
        ax.clabel(contours, fontsize=7, fmt="%d")
    ax.plot(rpm, full, color="k", lw=1.5, label="full load")
    ax.plot(rpm, np.interp(grid_speed, p.curve_speed_rad_s, p.motoring_torque_nm), color="k", lw=1, ls="--",
            label="motoring")
    c, made = run.signals, run.provenance
    ax.scatter(c["engine_speed_rad_s"] * 60 / (2 * np.pi), c["engine_torque_nm"], s=3, alpha=0.15, color="C0",
               label=f"operating points ({made['mode']})")
    ax.set(xlabel="engine speed [rpm]", ylabel="brake torque [N·m]",
           title=f"{made['vehicle']} on {made['cycle']}: operating points"
           + (" over BSFC [g/kWh]" if mapped else ""))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, path)


def drive_histograms(run, engine_params, path: Path) -> Path:
    """Where a drive run spent its time: in each gear, and over the engine's speed and torque (a
    histogram weighted by time, with the full-load and motoring curves)."""
    from ..analysis.drives import time_in_gear_s

    plt = _pyplot()
    p, c = engine_params, run.signals
    fig, (ax_g, ax_o) = plt.subplots(1, 2, figsize=(12, 4.5), gridspec_kw={"width_ratios": [1, 2]})
    gears = time_in_gear_s(run)
    total = sum(gears.values())
    ax_g.bar(list(gears), [100 * t / total for t in gears.values()], color="C1")
    ax_g.set(xlabel="gear", ylabel="share of the time [%]", title="time in gear", xticks=list(gears))
    rpm = 30.0 / np.pi
    curve_rpm = np.asarray(p.curve_speed_rad_s) * rpm
    counts, speed_edges, torque_edges = np.histogram2d(
        c["engine_speed_rad_s"] * rpm, c["engine_torque_nm"], bins=(40, 30), weights=c["duration_s"],
        range=((0.0, curve_rpm[-1]), (min(p.motoring_torque_nm), max(p.full_load_torque_nm))))
    shown = np.where(counts > 0, counts, np.nan).T
    mesh = ax_o.pcolormesh(speed_edges, torque_edges, shown, cmap="viridis", norm="log")
    fig.colorbar(mesh, ax=ax_o, label="time [s]")
    ax_o.plot(curve_rpm, p.full_load_torque_nm, color="k", lw=1.5, label="full load")
    ax_o.plot(curve_rpm, p.motoring_torque_nm, color="k", lw=1, ls="--", label="motoring")
    ax_o.set(xlabel="engine speed [rpm]", ylabel="brake torque [N·m]", title="time over speed and torque")
    ax_o.legend(fontsize=8, loc="upper left")
    made = run.provenance
    fig.suptitle(f"{made['vehicle']} on {made['cycle']}, {made['mode']}")
    return _save(fig, path)


def speed_control_runs(runs: dict, speed: str, limits: tuple[float, float], path: Path) -> Path:
    """Closed-loop speed tests of several controllers (name -> Result) overlaid: the speed and its
    set point (rpm), the throttle's angle and command with its travel (degrees), the load (N·m)."""
    plt = _pyplot()
    fig, (ax_speed, ax_throttle, ax_load) = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True,
                                                         gridspec_kw={"height_ratios": [3, 2, 1]})
    to_rpm, to_deg = 30.0 / np.pi, 180.0 / np.pi
    for index, (name, result) in enumerate(runs.items()):
        colour = f"C{index}"
        if index == 0:
            ax_speed.plot(result.time_s, result["speed_control.set_speed_rad_s"] * to_rpm, color="k",
                          linestyle=":", label="set speed")
            ax_load.plot(result.time_s, result["crankshaft.load_torque_nm"], color="k")
        ax_speed.plot(result.time_s, result[speed] * to_rpm, color=colour, label=name)
        ax_throttle.plot(result.time_s, result["throttle_actuator.angle_rad"] * to_deg, color=colour,
                         label=f"{name}: angle")
        ax_throttle.plot(result.time_s, result["speed_control.command_rad"] * to_deg, color=colour, linestyle="--",
                         linewidth=0.8, label=f"{name}: command")
    for limit in limits:
        ax_throttle.axhline(limit * to_deg, color="C3", linewidth=0.8)
    ax_throttle.set_ylim(0.0, 1.15 * limits[1] * to_deg)
    for ax, label in ((ax_speed, "speed [rpm]"), (ax_throttle, "throttle [°]"), (ax_load, "load [N·m]")):
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    ax_speed.legend(fontsize=7)
    ax_throttle.legend(fontsize=7, ncol=2)
    ax_load.set_xlabel("time [s]")
    fig.suptitle("closed-loop speed control on the nonlinear engine (throttle travel in red)")
    return _save(fig, Path(path))


def loop_bode(loops: dict, path: Path) -> Path:
    """Bode diagrams of open loops (name -> python-control system, continuous or sampled; a sampled
    one up to its Nyquist frequency)."""
    import control

    plt = _pyplot()
    fig, (ax_gain, ax_phase) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for name, loop in loops.items():
        top = 3.0 if not loop.dt else np.log10(0.999 * np.pi / loop.dt)
        frequencies = np.logspace(-2, top, 500)
        response = np.squeeze(control.frequency_response(loop, frequencies).complex)
        ax_gain.loglog(frequencies, np.abs(response), label=name)
        ax_phase.semilogx(frequencies, np.degrees(np.unwrap(np.angle(response))), label=name)
    ax_gain.axhline(1.0, color="k", linewidth=0.8)
    ax_phase.axhline(-180.0, color="k", linewidth=0.8)
    ax_gain.set_ylabel("|L(jω)|")
    ax_phase.set_ylabel("phase [°]")
    ax_phase.set_xlabel("ω [rad/s]")
    for ax in (ax_gain, ax_phase):
        ax.grid(alpha=0.3, which="both")
    ax_gain.legend(fontsize=8)
    fig.suptitle("open loops: controller × throttle × engine")
    return _save(fig, Path(path))


def lambda_margins(delays_s: np.ndarray, margins: dict, sensor_delay_s: float, delay_margin_s: float,
                   path: Path) -> Path:
    """The λ loop's gain and phase margins against the transport delay, exact and as Padé
    approximants (name -> figure -> one value per delay), the sensor's own delay and the delay
    margin marked."""
    plt = _pyplot()
    fig, (ax_gain, ax_phase) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    to_ms = 1e3
    for name, figures in margins.items():
        style = {"color": "k", "linewidth": 2.0} if name == "exact" else {"linestyle": "--"}
        ax_gain.semilogy(delays_s * to_ms, figures["gain_margin_ratio"], label=name, **style)
        ax_phase.plot(delays_s * to_ms, figures["phase_margin_deg"], label=name, **style)
    for ax in (ax_gain, ax_phase):
        ax.axvline(sensor_delay_s * to_ms, color="tab:gray", linewidth=0.8)
        ax.grid(alpha=0.3, which="both")
    ax_gain.axhline(1.0, color="tab:red", linewidth=0.8)
    ax_phase.axhline(0.0, color="tab:red", linewidth=0.8)
    ax_gain.set_ylabel("gain margin")
    ax_phase.set_ylabel("phase margin [°]")
    ax_phase.set_xlabel("transport delay [ms]")
    ax_gain.legend(fontsize=8)
    fig.suptitle(f"λ loop: margins against the delay (grey: the sensor's; unstable from {delay_margin_s * to_ms:.0f} "
                 "ms)")
    return _save(fig, Path(path))


def linear_responses(model, folder: Path) -> list[Path]:
    """Step responses (``step.png``) and Bode diagrams (``bode.png``) of a
    :class:`~enginelab.analysis.operating_point.LinearModel`, from each input to each output: the steps are
    1 % of each input's value at the operating point (1 of its unit where that is zero), the Bode
    gains per unit of input, over the model's own time scales (its modes, those that the inputs
    reach)."""
    import control

    plt = _pyplot()
    system = control.minreal(model.to_control(), tol=1e-9, verbose=False)
    poles = np.abs(system.poles()) if system.nstates else np.array([1.0])
    slow, fast = max(poles[poles > 0].min(initial=1.0), 1e-3), max(poles.max(initial=1.0), 1e-2)
    duration_s = min(5.0 / slow, 100.0)
    time_s = np.linspace(0.0, duration_s, 1000)
    frequencies = np.geomspace(slow / 100.0, fast * 10.0, 600)
    steps = [0.01 * abs(model.operating_point.inputs[name]) or 1.0 for name in model.input_names]
    files = []
    fig_step, axes_step = plt.subplots(len(model.output_names), 1, figsize=(7, 2.6 * len(model.output_names) + 1),
                                       squeeze=False, sharex=True)
    fig_bode, (ax_gain, ax_phase) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for j, (name, size) in enumerate(zip(model.input_names, steps)):
        response = control.forced_response(system[:, j], time_s, np.full(time_s.size, size))
        outputs = np.atleast_2d(response.outputs)
        for i, output in enumerate(model.output_names):
            axes_step[i, 0].plot(time_s, outputs[i], label=f"+{size:.3g} {name}")
            gain = np.array([complex(np.squeeze(system[i, j](1j * w))) for w in frequencies])
            label = f"{name} → {output}"
            ax_gain.loglog(frequencies, np.abs(gain), label=label)
            ax_phase.semilogx(frequencies, np.degrees(np.unwrap(np.angle(gain))), label=label)
    for i, output in enumerate(model.output_names):
        axes_step[i, 0].set_ylabel(f"Δ{output}")
        axes_step[i, 0].grid(alpha=0.3)
        axes_step[i, 0].legend(fontsize=7)
    axes_step[-1, 0].set_xlabel("time [s]")
    fig_step.suptitle("linear model: steps of 1 % of each input")
    ax_gain.set_ylabel("gain [output per unit of input]")
    ax_phase.set_ylabel("phase [°]")
    ax_phase.set_xlabel("ω [rad/s]")
    for ax in (ax_gain, ax_phase):
        ax.grid(alpha=0.3, which="both")
    ax_gain.legend(fontsize=7)
    fig_bode.suptitle("linear model: frequency responses")
    files.append(_save(fig_step, Path(folder) / "step.png"))
    files.append(_save(fig_bode, Path(folder) / "bode.png"))
    return files


def _plain_ticks():
    from matplotlib.ticker import FuncFormatter

    return FuncFormatter(lambda value, _: f"{value:g}" if str(int(round(value)))[0] in "125" else "")


def cylinder_cycle(result, gas_nm: np.ndarray, inertia_nm: np.ndarray, folder: Path) -> list[Path]:
    """The plots of a crank-angle cylinder cycle (the Result of
    :func:`~enginelab.components.cylinder_cycle.simulate`):
    pressure over crank angle and log p over log V (``pressure.png``), the heat-release rate and the
    mass fraction burned (``burn.png``), and the gas torque of each cylinder and of the engine with
    its oscillating masses' inertia torque over crank angle, with the engine torque's orders
    (``torque.png``; ``gas_nm`` and ``inertia_nm`` [cylinders, points])."""
    from ..components.cylinder_cycle import torque_orders

    plt = _pyplot()
    angles = result["crank_angle_rad"]
    angle_deg = np.degrees(angles)
    s = result.signals
    fig, (ax_p, ax_log) = plt.subplots(1, 2, figsize=(12, 4.5))
    ax_p.plot(angle_deg, pa_to_bar(s["pressure_pa"]))
    ax_p.set(xlabel="crank angle from firing TDC [°]", ylabel="cylinder pressure [bar]", xlim=(-360, 360))
    ax_log.loglog(s["volume_m3"] * 1e6, pa_to_bar(s["pressure_pa"]))
    ax_log.set(xlabel="cylinder volume [cm³]", ylabel="cylinder pressure [bar]", title="log p – log V")
    ax_log.xaxis.set_minor_formatter(_plain_ticks())  # not "3×10²4×10²" run together
    for ax in (ax_p, ax_log):
        ax.grid(True, which="both", alpha=0.3)
    files = [_save(fig, folder / "pressure.png")]
    burning = s["burn_rate_per_rad"] > 1e-6 * s["burn_rate_per_rad"].max()
    window = (angle_deg[burning].min() - 20, angle_deg[burning].max() + 20) if burning.any() else (-60, 120)
    fig, (ax_rate, ax_frac) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax_rate.plot(angle_deg, s["fuel_heat_rate_j_rad"] * np.pi / 180, label="fuel heat released")
    ax_rate.plot(angle_deg, s["wall_heat_rate_j_rad"] * np.pi / 180, label="heat to the walls")
    ax_rate.set(ylabel="heat rate [J/°CA]")
    ax_rate.legend()
    step = np.diff(angles, prepend=angles[0])
    burned = np.cumsum(s["burn_rate_per_rad"] * step)
    ax_frac.plot(angle_deg, burned / burned[-1] if burned[-1] > 0 else burned)
    ax_frac.set(xlabel="crank angle from firing TDC [°]", ylabel="mass fraction burned [-]", xlim=window)
    for ax in (ax_rate, ax_frac):
        ax.grid(True, alpha=0.3)
    files.append(_save(fig, folder / "burn.png"))
    fig, (ax, ax_orders) = plt.subplots(2, 1, figsize=(9, 8), gridspec_kw={"height_ratios": (3, 2)})
    for index, torque in enumerate(gas_nm):
        ax.plot(angle_deg, torque, lw=0.8, alpha=0.6, label=f"cylinder {index + 1}, gas")
    total = gas_nm.sum(axis=0)
    ax.plot(angle_deg, total, color="k", lw=1.6, label="engine, gas")
    ax.plot(angle_deg, total + inertia_nm.sum(axis=0), color="C3", lw=1.2, label="engine, gas and inertia")
    ax.axhline(float(np.trapezoid(total, angles) / np.ptp(angles)), color="k", ls="--",
               lw=1.0, label="engine, mean")
    ax.set(xlabel="crank angle of cylinder 1 from its firing TDC [°]", ylabel="torque [N·m]", xlim=(-360, 360))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    orders, gas_orders = torque_orders(angles, total, 16)
    _, all_orders = torque_orders(angles, total + inertia_nm.sum(axis=0), 16)
    ax_orders.bar(orders - 0.1, gas_orders, width=0.2, label="gas")
    ax_orders.bar(orders + 0.1, all_orders, width=0.2, color="C3", label="gas and inertia")
    ax_orders.set(xlabel="order of engine speed", ylabel="amplitude [N·m]", title="the engine's torque orders",
                  xticks=orders[1::2])
    ax_orders.grid(True, axis="y", alpha=0.3)
    ax_orders.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    files.append(_save(fig, folder / "torque.png"))
    return files


def heat_release_analysis(analysis: dict, folder: Path) -> list[Path]:
    """The plots of a heat-release analysis (:func:`enginelab.analysis.heat_release.analyse`): the apparent
    heat-release rate and the heat released, and the mass fraction burned by the first law and by
    Rassweiler-Withers with the burn points (``heat_release.png``); log p over log V with the
    compression's polytrope (``log_p_log_v.png``)."""
    plt = _pyplot()
    arrays, figures = analysis["arrays"], analysis["figures"]
    angle_deg = np.degrees(arrays["angles_rad"])
    fig, (ax_rate, ax_frac) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True)
    ax_rate.plot(angle_deg, arrays["heat_release_rate_j_rad"] * np.pi / 180, label="rate [J/°CA]")
    ax_heat = ax_rate.twinx()
    ax_heat.plot(angle_deg, arrays["heat_released_j"], color="C1", label="released [J]")
    ax_rate.set(ylabel="apparent heat-release rate [J/°CA]")
    ax_heat.set_ylabel("heat released [J]", color="C1")
    ax_frac.plot(angle_deg, arrays["burned_frac"], label="first law")
    ax_frac.plot(angle_deg, arrays["rassweiler_withers_frac"], ls="--", label="Rassweiler-Withers")
    for level in ("10", "50", "90"):
        ax_frac.axvline(np.degrees(figures[f"ca{level}_rad"]), color="0.6", lw=0.8)
        ax_frac.annotate(f"CA{level}", (np.degrees(figures[f"ca{level}_rad"]), 0.02), fontsize=8)
    ax_frac.set(xlabel="crank angle from firing TDC [°]", ylabel="mass fraction burned [-]")
    ax_frac.legend()
    for ax in (ax_rate, ax_frac):
        ax.grid(True, alpha=0.3)
    files = [_save(fig, folder / "heat_release.png")]
    fig, ax = plt.subplots(figsize=(6, 5))
    volume, pressure = arrays["volume_m3"], arrays["pressure_pa"]
    ax.loglog(volume * 1e6, pa_to_bar(pressure), label="trace")
    ax.loglog(volume * 1e6, pa_to_bar(pressure[0] * (volume[0] / volume) ** figures["compression_exponent"]),
              ls=":", color="0.4", label=f"polytrope n = {figures['compression_exponent']:.3f}")
    ax.set(xlabel="cylinder volume [cm³]", ylabel="cylinder pressure [bar]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    files.append(_save(fig, folder / "log_p_log_v.png"))
    return files


def ignition_control(runs: dict, target_rad: float, path: Path) -> Path:
    """CA50 and the ignition angle over the cycles of closed-loop ignition control, for each run
    (label -> the Result of :func:`enginelab.control.ignition_control.run`, whose per-cycle table is
    drawn), with the target."""
    plt = _pyplot()
    fig, (ax_ca50, ax_ignition, ax_imep) = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    for label, result in runs.items():
        run = result.cycles
        cycles = np.arange(1, len(run["ca50_rad"]) + 1)
        ax_ca50.plot(cycles, np.degrees(run["ca50_rad"]), marker=".", lw=0.8, label=label)
        ax_ignition.plot(cycles, np.degrees(run["ignition_rad"]), lw=1.0, label=label)
        ax_imep.plot(cycles, pa_to_bar(run["net_imep_pa"]), lw=0.8, label=label)
    ax_ca50.axhline(np.degrees(target_rad), color="k", ls="--", lw=1.0, label="target")
    ax_ca50.set(ylabel="CA50 [° after TDC]")
    ax_ignition.set(ylabel="ignition [° from TDC]")
    ax_imep.set(xlabel="cycle", ylabel="net IMEP [bar]")
    for ax in (ax_ca50, ax_ignition, ax_imep):
        ax.grid(True, alpha=0.3)
    ax_ca50.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(fig, path)


def bsfc_map(table, path: Path) -> Path:
    """The BSFC of an engine map (:func:`enginelab.analysis.cylinder_maps.cylinder_map`) as filled contours over
    speed and brake torque, with the map's points and its full-load line."""
    plt = _pyplot()
    speed_rpm = np.asarray(table.speed_rad_s) * 30.0 / np.pi
    torque = np.asarray(table["brake_torque_nm"])
    bsfc = np.asarray(table["bsfc_kg_j"]) * 3.6e9
    grid = np.broadcast_to(speed_rpm[:, None], torque.shape)
    fig, ax = plt.subplots(figsize=(8, 5.5))
    finite = np.isfinite(bsfc)
    if finite.sum() >= 3:
        low, high = np.nanpercentile(bsfc[finite], [0, 90])
        levels = np.unique(np.round(np.linspace(low, high, 12)))
        shown = np.where(finite, np.minimum(bsfc, levels[-1]), np.nan)
        filled = ax.contourf(grid, torque, shown, levels=levels, cmap="viridis_r", extend="max")
        lines = ax.contour(grid, torque, shown, levels=levels[::2], colors="k", linewidths=0.5)
        ax.clabel(lines, fmt="%.0f", fontsize=7)
        fig.colorbar(filled, ax=ax, label="BSFC [g/kWh]")
    ax.plot(grid.ravel(), torque.ravel(), "wo", ms=3, mec="k", mew=0.5, label="map points")
    ax.plot(speed_rpm, torque[:, -1], "r-", lw=1.5, label="highest load")
    ax.set(xlabel="engine speed [rpm]", ylabel="brake torque [N·m]",
           title=f"{table.attrs.get('preset', '')}: BSFC over speed and torque")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8)
    return _save(fig, path)


def free_piston_run(run, trace: dict, folder: Path) -> list[Path]:
    """The plots of a free-piston run (of :func:`~enginelab.components.free_piston.simulate`) in the units of
    its report (NRC ME-240: inches, psi): the pistons' position and speed over one settled cycle
    (``motion.png``), the p–V loop of each chamber (``pv.png``) and the dead points, receiver
    pressure and frequency cycle by cycle from the start (``settling.png``)."""
    from ..units import INCH_M, PSI_PA

    plt = _pyplot()
    time_ms = trace["time_s"] * 1e3
    fig, (ax_x, ax_v) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax_x.plot(time_ms, trace["position_m"] / INCH_M)
    from ..components.free_piston import made_by

    params = made_by(run)[0]
    ax_x.axhline(params.stroke_limit_m / INCH_M, color="grey", linestyle="--", label="outer mechanical limit")
    ax_x.axhline(params.exhaust_port_position_m / INCH_M, color="tab:red", linestyle=":",
                 label="exhaust ports (x_d4)")
    ax_x.set(ylabel="piston travel from IML [in]")
    ax_x.legend(loc="lower center", fontsize="small")
    ax_v.plot(time_ms, trace["speed_m_s"] / INCH_M)
    ax_v.set(xlabel="time from inner dead point [ms]", ylabel="piston speed [in/s]")
    for ax in (ax_x, ax_v):
        ax.grid(True, alpha=0.3)
    files = [_save(fig, folder / "motion.png")]
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), layout="constrained")
    for ax, (chamber, title) in zip(axes.flat, (("diesel", "diesel cylinder"), ("compressor", "compressor cylinders"),
                                                ("bounce", "bounce cylinders"),
                                                ("negative_bounce", "negative bounce cylinders"))):
        ax.plot(trace[f"{chamber}_volume_m3"] / INCH_M**3, trace[f"{chamber}_pressure_pa"] / PSI_PA)
        ax.set(xlabel="volume [in³]", ylabel="pressure [psia]", title=title)
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_yscale("log")
    axes[0, 0].set_xscale("log")
    axes[0, 0].xaxis.set_minor_formatter(_plain_ticks())
    files.append(_save(fig, folder / "pv.png"))
    figures, steady = run.cycles, run.settling.after_cycles
    cycle = np.arange(1, len(figures["idp_m"]) + 1)
    fig, (ax_dead, ax_idp, ax_p) = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    ax_dead.plot(cycle, figures["odp_m"] / INCH_M)
    ax_dead.set(ylabel="outer dead point [in]")
    ax_idp.plot(cycle, figures["idp_m"] / INCH_M, color="tab:orange")
    ax_idp.set(ylabel="inner dead point [in]")
    ax_p.plot(cycle, figures["receiver_pressure_pa"] / PSI_PA, color="tab:green")
    ax_p.set(xlabel="cycle", ylabel="receiver pressure [psia]")
    for ax in (ax_dead, ax_idp, ax_p):
        ax.grid(True, alpha=0.3)
        if steady is not None:
            ax.axvline(steady + 1, color="grey", linestyle="--")
    ax_dead.set_title("from the air start" + ("" if steady is None else f": steady from cycle {steady + 1} (dashed)"))
    files.append(_save(fig, folder / "settling.png"))
    return files


def small_changes(labels: list[str], outputs: list[str], elasticities: np.ndarray, title: str, path: Path) -> Path:
    """The effects of small changes (NRC ME-240 Table 2, Figures 9-20) as a heat map: % change of each
    output (columns) per 1 % change of each parameter (rows), each cell labelled."""
    plt = _pyplot()
    limit = max(float(np.max(np.abs(elasticities))), 1e-12)
    fig, ax = plt.subplots(figsize=(11, 0.45 * len(labels) + 2.5), layout="constrained")
    image = ax.imshow(elasticities, cmap="RdBu_r", vmin=-limit, vmax=limit, aspect="auto")
    for (row, column), value in np.ndenumerate(elasticities):
        ax.text(column, row, f"{value:.2f}", ha="center", va="center", fontsize=8,
                color="white" if abs(value) > 0.6 * limit else "black")
    ax.set_xticks(range(len(outputs)), outputs, rotation=30, ha="right")
    ax.set_yticks(range(len(labels)), labels)
    ax.set_title(title, loc="left")
    fig.colorbar(image, ax=ax, label="% change of the output per 1 % change of the parameter")
    return _save(fig, path)


def free_piston_stability(runs: dict, path: Path) -> Path:
    """Settling from the air start for several receiver volumes (NRC ME-240 Figure 21): the inner dead
    point and the receiver pressure cycle by cycle, one line per volume (``runs``: label -> run)."""
    from ..units import INCH_M, PSI_PA

    plt = _pyplot()
    fig, (ax_idp, ax_p) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, layout="constrained")
    for label, run in runs.items():
        cycle = np.arange(1, len(run.cycles["idp_m"]) + 1)
        ax_idp.plot(cycle, run.cycles["idp_m"] / INCH_M, label=label)
        ax_p.plot(cycle, run.cycles["receiver_pressure_pa"] / PSI_PA, label=label)
    ax_idp.set(ylabel="inner dead point [in]", title="settling from the air start, by receiver volume")
    ax_p.set(xlabel="cycle", ylabel="receiver pressure [psia]")
    for ax in (ax_idp, ax_p):
        ax.grid(True, alpha=0.3)
    ax_idp.legend(title="receiver")
    return _save(fig, path)


def free_piston_sweep(curves: dict, axis: tuple[str, float, float], shown, path: Path) -> Path:
    """The gasifier's performance against a parameter (NRC ME-240 Figures 5-20): each of ``shown``'s
    figures ((key, label, factor from SI, unit)) in a panel, one line per curve (``curves``: label
    -> sweep points), the parameter's standard value a vertical line (``axis``: its label, its factor
    from SI, that value in SI). Unstable runnings are hollow; points without one are left out."""
    label, factor, standard = axis
    plt = _pyplot()
    columns = (len(shown) + 1) // 2
    fig, axes = plt.subplots(2, columns, figsize=(3.4 * columns, 6.5), sharex=True, layout="constrained")
    for (key, name, to_unit, unit), ax in zip(shown, axes.flat):
        for curve, points in curves.items():
            found = sorted((p for p in points if p.figures is not None), key=lambda p: p.value)
            x = np.array([p.value * factor for p in found])
            y = np.array([p.figures[key] * to_unit for p in found])
            line, = ax.plot(x, y, "-", label=curve)
            stable = np.array([p.stable for p in found], bool)
            ax.plot(x[stable], y[stable], "o", color=line.get_color(), ms=4)
            ax.plot(x[~stable], y[~stable], "o", mfc="none", color=line.get_color(), ms=6)
        ax.axvline(standard * factor, color="0.5", lw=0.8, ls="--")
        ax.set_title(f"{name} [{unit}]", fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel(label)
    if len(curves) > 1:
        axes.flat[0].legend(fontsize=8)
    fig.suptitle("free-piston gasifier: periodic running against " + label.split(" [")[0])
    return _save(fig, path)
