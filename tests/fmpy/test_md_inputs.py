"""Two-way coupling of ChargedGasMD.fmu through FMPy (docs/coupling.md, "MD FMU"): the inputs,
coupling parameters and rate outputs are the kinetic FMU's rows (a script swaps FMUs), charge
relaxation, dilution and the source follow their closed forms, simulate_fmu(..., input=...) with
a step change mid-run gives the trajectory of setting the inputs by hand, and a bad input is
refused with a message while the instance keeps its state. Small N: each test runs in seconds."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import Driver, fmu_path

NAME = "ChargedGasMD"
T_REF = 4.78e-3  # d0/v_ref of the defaults (s); v_ref = 1 m/s
INPUTS = ["heating", "charge_relaxation", "dilution", "monomer_source"]
COUPLING = INPUTS + ["T_source_star", "dq2_0_star", "monomer_mass_density",
                     "aggregation_rate", "collision_rate", "dissipation_rate"]
# Elastic, uncharged, no exchange: no aggregate ever binds, so the aggregates are the monomers.
QUIET = {"N": 300, "K": 0.0, "C_dq": 0.0, "D": 0.0}


@pytest.fixture
def md():
    d = Driver(NAME)
    yield d
    d.close()


def test_the_coupling_rows_are_the_kinetic_fmus():
    rows = {}
    for name in ["ChargedGasKinetic", NAME]:
        by_name = {v.name: v for v in read_model_description(fmu_path(name)).modelVariables}
        rows[name] = [(v.name, v.causality, v.variability, v.type, v.declaredType.name,
                       v.declaredType.unit, v.min, v.max, v.start, v.description)
                      for v in (by_name[n] for n in COUPLING)]
    assert rows["ChargedGasKinetic"] == rows[NAME]
    md_vars = read_model_description(fmu_path(NAME)).modelVariables
    assert [v.name for v in md_vars if v.causality == "input"] == INPUTS


def test_relaxation_alone_is_the_exact_exponential():
    """K = 0, C_dq = 0, dq2_0_star > 0: <dq^2>* = <dq^2>_0 e^{-2 r t} to a charge quantum."""
    r = 0.4  # per t_ref
    res = simulate_fmu(fmu_path(NAME), stop_time=3 * T_REF, output_interval=0.25 * T_REF,
                       start_values=dict(QUIET, dq2_0_star=0.5, charge_relaxation=r / T_REF),
                       output=["dq2_star", "t_star", "N_agg"])
    assert np.all(res["N_agg"] == QUIET["N"])
    np.testing.assert_allclose(res["dq2_star"][0], 0.5, rtol=1e-6)
    np.testing.assert_allclose(res["dq2_star"], res["dq2_star"][0] *
                               np.exp(-2 * r * res["t_star"]), rtol=1e-6)
    assert res["dq2_star"][-1] < 0.1


def test_dilution_alone_gives_n0_exp_minus_rt_and_the_adiabatic_temperature():
    """Elastic, K = 0: n = n0 e^{-r t} exactly (N fixed, the box grows affinely); T follows
    the adiabatic -(2/3) r T (a dilute elastic gas has no cooling; one flow cell, so T is the
    kinetic energy about the box's mean velocity, without the noise of a local-flow estimate)."""
    r = 0.3  # per t_ref
    res = simulate_fmu(fmu_path(NAME), stop_time=2 * T_REF, output_interval=0.25 * T_REF,
                       start_values=dict(QUIET, phi=0.01, flow_cell=1e6, dilution=r / T_REF),
                       output=["n_star", "T_star", "t_star", "monomer_mass_density"])
    t = res["t_star"]
    n0 = 6 * 0.01 / math.pi
    np.testing.assert_allclose(res["n_star"], n0 * np.exp(-r * t), rtol=1e-9)
    np.testing.assert_allclose(res["monomer_mass_density"],
                               res["monomer_mass_density"][0] * np.exp(-r * t), rtol=1e-9)
    np.testing.assert_allclose(res["T_star"] / res["T_star"][0], np.exp(-2 * r * t / 3),
                               rtol=5e-3)
    assert res["n_star"][-1] < 0.6 * n0


def test_source_alone_grows_the_monomer_mass_density_as_m0_s_t():
    """Whole monomers are inserted as the source owes them: within one monomer per volume."""
    s_star = 0.02  # monomers per d0^3 and t_ref: about 41 per t_ref in this box
    by_name = {v.name: float(v.start) for v in read_model_description(fmu_path(NAME)).modelVariables
               if v.name in ("m0", "d0")}
    m0, d0 = by_name["m0"], by_name["d0"]
    s = s_star / (d0 ** 3 * T_REF)  # 1/(m3 s)
    res = simulate_fmu(fmu_path(NAME), stop_time=T_REF, output_interval=0.1 * T_REF,
                       start_values=dict(QUIET, monomer_source=s),
                       output=["monomer_mass_density", "L", "N_agg", "aggregation_rate"])
    rho0 = 0.076 * m0 / (math.pi * d0 ** 3 / 6)
    one_monomer = m0 / res["L"][0] ** 3
    err = np.abs(res["monomer_mass_density"] - (rho0 + m0 * s * res["time"]))
    assert np.all(err <= one_monomer * (1 + 1e-9)), err / one_monomer
    inserted = res["monomer_mass_density"][-1] / one_monomer - QUIET["N"]
    assert round(inserted) >= 35, inserted
    # Every inserted monomer is a new aggregate and none binds: no net aggregation.
    np.testing.assert_array_equal(res["N_agg"], np.round(res["monomer_mass_density"] / one_monomer))
    np.testing.assert_array_equal(res["aggregation_rate"], 0.0)


H, STOP, T_JUMP = 0.5 * T_REF, 4 * T_REF, 2.1 * T_REF
OUT = ["n_star", "T_star", "dq2_star", "aggregation_rate", "collision_rate", "dissipation_rate",
       "monomer_mass_density"]


def signal(heating, relax):
    rows = [(0.0, heating, 0.0), (T_JUMP, heating, 0.0), (T_JUMP, heating, relax),
            (STOP, heating, relax)]
    return np.array(rows, dtype=[("time", float), ("heating", float),
                                 ("charge_relaxation", float)])


def test_simulate_fmu_input_with_a_step_change_equals_setting_the_inputs_by_hand(md):
    heating, relax = 2.0, 50.0  # W/kg (0.0096 v_ref^3/d0), 1/s (0.24 per t_ref)
    start = {"N": 300, "dq2_0_star": 0.2, "C_dq": 0.1}
    res = simulate_fmu(fmu_path(NAME), stop_time=STOP, output_interval=H,
                       input=signal(heating, relax), start_values=start, output=OUT)
    vr = md.vr
    s = md.instantiate()
    s.setInteger([vr["N"]], [300])
    s.setReal([vr["dq2_0_star"], vr["C_dq"]], [0.2, 0.1])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    rows = [s.getReal([vr[n] for n in OUT])]
    times = res["time"]
    assert len(times) == round(STOP / H) + 2 and T_JUMP in times
    for t, t_next in zip(times[:-1], times[1:]):
        s.setReal([vr["heating"], vr["charge_relaxation"]],
                  [heating, relax if t >= T_JUMP else 0.0])
        s.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        rows.append(s.getReal([vr[n] for n in OUT]))
    by_hand = np.array(rows)
    for j, name in enumerate(OUT):
        np.testing.assert_array_equal(res[name], by_hand[:, j], err_msg=name)
    # The rates are 0 at the start (no interval yet), finite and positive after.
    assert np.all(res["collision_rate"][0] == 0) and np.all(res["collision_rate"][1:] > 0)
    assert np.all(res["dissipation_rate"][1:] > 0)
    # The step change acted: the charge relaxes after the jump against a run without it.
    plain = simulate_fmu(fmu_path(NAME), stop_time=STOP, output_interval=H,
                         start_values=dict(start, heating=heating), output=OUT)
    regular = res[res["time"] != T_JUMP]
    np.testing.assert_array_equal(regular["time"], plain["time"])
    after = regular["time"] > T_JUMP + 1e-12
    assert np.all(regular["dq2_star"][after] < plain["dq2_star"][after])
    before = regular["time"] < T_JUMP
    np.testing.assert_array_equal(regular["dq2_star"][before], plain["dq2_star"][before])


def test_a_bad_input_is_refused_in_step_mode_naming_it_and_the_state_is_kept(md):
    vr = md.vr
    s = md.instantiate()
    s.setInteger([vr["N"]], [200])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=T_REF)
    state = ["n_star", "T_star", "dq2_star", "collision_rate"]
    before = s.getReal([vr[n] for n in state])
    for name, value, valid in [
        ("heating", float("nan"), "0 <= heating <= 1e12"),
        ("dilution", 5e12, "-1e12 <= dilution <= 1e12"),
        # Inside the contract, outside the MD engine's |r*| <= 10 at t_ref = 4.78 ms.
        ("dilution", 1e4, "-2092.05 <= dilution <= 2092.05 1/s"),
        ("monomer_source", -1.0, "0 <= monomer_source <= 1e40"),
    ]:
        md.log.clear()
        with pytest.raises(FMICallException):
            s.setReal([vr[name]], [value])
        errors = md.log.errors()
        assert errors and f"input {name}" in errors[-1] and valid in errors[-1], errors
        assert s.getReal([vr[name]]) == [0.0]
        assert s.getReal([vr[n] for n in state]) == before
    md.log.clear()
    with pytest.raises(FMICallException):
        s.setReal([vr["T_source_star"]], [1.0])
    assert "only inputs" in md.log.errors()[-1]
    s.doStep(currentCommunicationPoint=T_REF, communicationStepSize=T_REF)
