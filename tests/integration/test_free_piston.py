"""The NRC ME-240 free-piston gasifier: every cycle closes its energy audits, running settles to a
periodic motion, model II without advance is model I, the receiver's size changes the settling
but not the equilibrium (ME-240 §3.4), failures and bad parameters are reported."""

import numpy as np
import pytest

from enginelab.components import free_piston as fp
from enginelab.core.results import Result
from enginelab.errors import ParameterError
from enginelab.units import HORSEPOWER_W, INCH_M, POUND_MASS_KG, PSI_PA

CYCLES = 150  # one compilation per combustion model serves every test


@pytest.fixture(scope="module")
def runs():
    return {model: fp.simulate(fp.FreePistonParams(), fp.FreePistonModel(model), cycles=CYCLES) for model in (1, 2)}


@pytest.fixture(params=[1, 2], ids=["model I", "model II"])
def standard(request, runs):
    return runs[request.param]


def test_every_cycle_closes_the_charges_first_law_and_the_pistons_energy(standard):
    """Heat = the charge's work + what it hands the receiver + its change, the heat from the
    report's closed forms (eq. 2-7), the work integrated along the motion; the chambers' work on
    the pistons is friction's (their kinetic energy is zero at both inner dead points)."""
    assert standard.failure is None
    np.testing.assert_allclose(standard.cycles["diesel_energy_residual_frac"], 0.0, atol=1e-6)
    np.testing.assert_allclose(standard.cycles["mechanical_energy_residual_frac"], 0.0, atol=1e-6)


@pytest.mark.parametrize("peak_psi", [1000.0, 1e5], ids=["all at constant pressure", "all at constant volume"])
def test_model_one_closes_the_first_law_in_each_of_its_cases(peak_psi):
    run = fp.simulate(fp.FreePistonParams(peak_pressure_pa=peak_psi * PSI_PA), fp.FreePistonModel(1), cycles=CYCLES)
    assert run.failure is None  # the end of a constant-pressure burn is a kink the steps take with less accuracy
    np.testing.assert_allclose(run.cycles["diesel_energy_residual_frac"], 0.0, atol=1e-5)
    if peak_psi == 1000.0:  # eq. 4: it burns at its compression pressure, above the preset peak
        assert run.kpis["peak_pressure_pa"] > 1500 * PSI_PA


def test_running_settles_to_a_periodic_motion_inside_the_limits_in_the_report_s_range(standard):
    """Steady within 150 cycles of the air start; the dead points repeat, the pistons stay clear of
    both limits; frequency and SFC in the range of gasifiers of this size (1700-2400 /min, 0.3-0.5
    lbm/ghph: the free-piston brief's published figures)."""
    assert standard.settling.settled and standard.settling.after_cycles < CYCLES - 20
    last = {name: values[-10:] for name, values in standard.cycles.items()}
    for name in ("idp_m", "odp_m", "receiver_pressure_pa", "frequency_per_s"):
        np.testing.assert_allclose(last[name], last[name][-1], rtol=1e-3)
    assert 0.0 < standard.kpis["idp_m"] < standard.kpis["odp_m"] < standard.provenance["params"].stroke_limit_m
    assert 1700.0 < 60.0 * standard.kpis["frequency_per_s"] < 2400.0
    sfc_lbm_ghph = standard.kpis["specific_fuel_consumption_kg_j"] * HORSEPOWER_W * 3600.0 / POUND_MASS_KG
    assert 0.3 < sfc_lbm_ghph < 0.5


def test_model_two_without_advance_is_model_one():
    """ME-240 §3.1.2: model I is model II's Δx₅ = 0 end (Figure 5)."""
    params = fp.FreePistonParams(heat_release_advance_m=0.0, timing_dead_band_m=0.0)
    one = fp.simulate(params, fp.FreePistonModel(1), cycles=CYCLES).kpis
    two = fp.simulate(params, fp.FreePistonModel(2), cycles=CYCLES).kpis
    for name in fp.TABLE_FIGURES:
        assert two[name] == pytest.approx(one[name], rel=1e-5), name


def test_a_larger_receiver_settles_later_towards_the_same_equilibrium(runs):
    """ME-240 §3.4 (Figure 21): 4.70 ft³ (the engine's) against 2.0 ft³ (the simulation's). The
    same within 1.5 % here: a smaller receiver's larger ripple closes the ports at a slightly
    different pressure (the periodic runnings by shooting: 45.55 and 45.97 psia)."""
    small = runs[2]
    large = fp.simulate(fp.FreePistonParams(receiver_volume_m3=4.70 * fp.CUBIC_FOOT_M3), fp.FreePistonModel(2),
                        cycles=CYCLES)
    assert small.settling.settled and not large.settling.settled
    equilibrium = small.kpis
    for name in ("receiver_pressure_pa", "delivery_temperature_k", "idp_m"):
        gap = np.abs(large.cycles[name] / equilibrium[name] - 1.0)
        assert gap[-1] < 0.06 and gap[-1] < gap[110] < gap[80] < gap[40], name


def test_a_run_that_hits_a_limit_ends_there_with_a_typed_failure_and_no_figures_after(tmp_path):
    """The limit is a located failure event of the core: the run holds from it, its Result says
    which, when; the cycles completed before it are the run's figures."""
    run = fp.simulate(fp.FreePistonParams(fuel_per_cycle_kg=0.1e-3), fp.FreePistonModel(2), cycles=CYCLES)
    assert run.failure.event == "piston.outer_limit"
    assert run.failure.reason == fp.FreePiston.failures["outer_limit"]
    assert run.final()["piston.position_m"] == pytest.approx(5.2 * INCH_M, rel=1e-9) and 0.0 < run.failure.time_s < 1.0
    assert not run.settling.settled and len(run.cycles["idp_m"]) < CYCLES
    # saved and loaded, the run still says what made it (as dictionaries in the file)
    run.save(tmp_path / "run.npz")
    loaded = Result.load(tmp_path / "run.npz")
    assert fp.made_by(loaded) == fp.made_by(run) == (fp.FreePistonParams(fuel_per_cycle_kg=0.1e-3),
                                                     fp.FreePistonModel(2))
    assert loaded.failure == run.failure


def test_a_stroke_that_turns_before_the_ports_is_no_running():
    """Without gas exchange the run fails at the outer dead point short of the ports (or at the
    inner limit, if the burnt charge drives the pistons there first)."""
    run = fp.simulate(fp.FreePistonParams(exhaust_port_position_m=5.0 * INCH_M), fp.FreePistonModel(2), cycles=CYCLES)
    assert run.failure.event in ("piston.no_gas_exchange", "piston.inner_limit") and not run.settling.settled
    assert not run.kpis  # no cycle completed: each figure is absent, with the failure as the reason
    assert set(run.absent) == set(run.cycles) and str(run.failure) in run.absent["idp_m"]


def test_bad_parameters_are_named_with_what_is_allowed():
    with pytest.raises(ParameterError, match="piston_mass_kg.*> 0"):
        fp.FreePistonParams(piston_mass_kg=0.0)
    with pytest.raises(ParameterError, match="exhaust_port_position_m.*inside the stroke"):
        fp.FreePistonParams(exhaust_port_position_m=6.0 * INCH_M)
    with pytest.raises(ParameterError, match="stroke_limit_m.*bounce cylinders a volume"):
        fp.FreePistonParams(stroke_limit_m=6.5 * INCH_M)
    with pytest.raises(ParameterError, match="combustion_exponent_ratio.*exceed"):
        fp.FreePistonParams(combustion_exponent_ratio=1.2)
    with pytest.raises(ParameterError, match="did you mean 'piston_mass_kg'"):
        fp.FreePistonParams.from_dict({"piston_mas_kg": 20.0})


def test_sixteen_receiver_volumes_run_as_one_batch_of_the_core_and_match_their_single_runs():
    """The gasifier is a component of the shared core: ``run_batch`` maps its event-located run over
    the members; each member's cycles are those of its own run."""
    volumes = np.linspace(1.0, 4.7, 16) * fp.CUBIC_FOOT_M3
    simulation = fp.simulation(fp.FreePistonModel(2), 8)
    params = fp.as_arrays(fp.FreePistonParams()).replace(receiver_volume_m3=volumes)
    batch = simulation.run_batch({"piston": params}, initial_state={"simulation.stops_left_count": 8.0})
    assert batch["piston.cycles_count"].shape[0] == 16
    for member in (0, 15):
        single = fp.simulate(fp.FreePistonParams(receiver_volume_m3=volumes[member]), fp.FreePistonModel(2), cycles=7)
        records = fp.cycle_records(batch.member(member))
        figures = fp.cycle_figures(single.provenance["params"], {name: values[1:] for name, values in records.items()})
        for name in fp.TABLE_FIGURES:
            np.testing.assert_allclose(figures[name], single.cycles[name], rtol=1e-9, err_msg=name)


def test_the_frequency_s_gradient_by_the_bounce_pressure_through_solve_is_the_central_difference():
    """Forward mode through the core's adaptive solve and its located events (dead points, ports,
    valves, heat release): d frequency / d P_bref of the third cycle against central differences.
    (Measured: the differences at steps of 1e-3 and 1e-4 agree with each other to 4e-7 and with
    the derivative to 3e-6; at 1e-5 and below the event times' resolution is their noise.)"""
    import jax

    model = fp.FreePistonModel(2, 1e-12, 1e-14)
    simulation = fp.simulation(model, 4, forward_mode=True)
    base = fp.as_arrays(fp.FreePistonParams())

    def frequency(pressure_pa):
        result = simulation.solve({"piston": base.replace(bounce_reference_pressure_pa=pressure_pa)},
                                  initial_state={"simulation.stops_left_count": 4.0})
        return 1.0 / result["piston.last_period_s"][-1]

    pressure = float(base.bounce_reference_pressure_pa)
    gradient = float(jax.jit(jax.jacfwd(frequency))(pressure))
    value = jax.jit(frequency)
    step = 1e-4 * pressure
    central = (float(value(pressure + step)) - float(value(pressure - step))) / (2 * step)
    assert gradient > 0.0  # a stiffer bounce spring runs faster
    assert gradient == pytest.approx(central, rel=1e-5)
