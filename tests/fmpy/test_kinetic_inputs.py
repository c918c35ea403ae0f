"""Two-way coupling of ChargedGasKinetic.fmu through FMPy (docs/coupling.md): the inputs are
declared as FMI 2.0 inputs, simulate_fmu(..., input=...) with a step change mid-run gives the
trajectory of setting them by hand, charge relaxation and dilution follow their closed forms in
co-simulation and in Model Exchange, and a bad input is refused with a message while the instance
keeps its state."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import fmu_path

NAME = "ChargedGasKinetic"
T_REF = 4.78e-3  # d0/v_ref of the defaults (s)
N0 = 6 * 0.076 / math.pi  # n0* at the default phi
INPUTS = ["heating", "charge_relaxation", "dilution", "monomer_source"]
STATE = ["n_star", "T_star", "dq2_star", "monomer_density_star"]


def test_inputs_are_declared_as_continuous_inputs_starting_off():
    assert validate_fmu(fmu_path(NAME)) == []
    md = read_model_description(fmu_path(NAME))
    by_name = {v.name: v for v in md.modelVariables}
    for name in INPUTS:
        v = by_name[name]
        assert (v.causality, v.variability, v.type, float(v.start)) == (
            "input", "continuous", "Real", 0.0), name
    assert [v.name for v in md.modelVariables if v.causality == "input"] == INPUTS
    assert by_name["T_source_star"].causality == "parameter"
    assert by_name["dq2_0_star"].causality == "parameter"
    for name in ["monomer_mass_density", "aggregation_rate", "collision_rate",
                 "dissipation_rate"]:
        assert by_name[name].causality == "output", name


# Communication step h; the humidity arrives at T_JUMP, between regular communication points:
# FMPy (a step-size-variable FMU) then adds T_JUMP as a communication point and applies the new
# value from there (after the event).
H, STOP = 0.02, 1.0
T_JUMP = 0.51
HEATING, RELAX = 1e-3, 5.0


def signal():
    rows = [(0.0, HEATING, 0.0), (T_JUMP, HEATING, 0.0), (T_JUMP, HEATING, RELAX),
            (STOP, HEATING, RELAX)]
    return np.array(rows, dtype=[("time", float), ("heating", float),
                                 ("charge_relaxation", float)])


def test_simulate_fmu_input_with_a_step_change_equals_setting_the_inputs_by_hand(kinetic):
    start = {"dq2_0_star": 0.2}
    res = simulate_fmu(fmu_path(NAME), stop_time=STOP, output_interval=H, input=signal(),
                       start_values=start, output=STATE)
    vr = kinetic.vr
    s = kinetic.instantiate()
    s.setReal([vr["dq2_0_star"]], [0.2])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    rows = [s.getReal([vr[n] for n in STATE])]
    times = res["time"]
    # The regular points and the jump.
    assert len(times) == round(STOP / H) + 2 and T_JUMP in times
    for t, t_next in zip(times[:-1], times[1:]):
        s.setReal([vr["heating"], vr["charge_relaxation"]],
                  [HEATING, RELAX if t >= T_JUMP else 0.0])
        s.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        rows.append(s.getReal([vr[n] for n in STATE]))
    by_hand = np.array(rows)
    for j, name in enumerate(STATE):
        np.testing.assert_array_equal(res[name], by_hand[:, j], err_msg=name)
    # The step change acted: the charge falls faster after the jump than a run without it.
    plain = simulate_fmu(fmu_path(NAME), stop_time=STOP, output_interval=H,
                         start_values=dict(start, heating=HEATING), output=STATE)
    regular = res[res["time"] != T_JUMP]
    np.testing.assert_array_equal(regular["time"], plain["time"])
    after = regular["time"] > T_JUMP
    assert np.all(regular["dq2_star"][after] < plain["dq2_star"][after])
    np.testing.assert_array_equal(regular["dq2_star"][~after], plain["dq2_star"][~after])


def closed_form_scene(fmi_type, relax, dilution):
    start = {"K": 0.0, "C_dq": 0.0, "aggregation": False, "dq2_0_star": 0.5,
             "charge_relaxation": relax, "dilution": dilution}
    kwargs = dict(stop_time=2.0, output_interval=0.1, start_values=start,
                  output=["dq2_star", "n_star", "monomer_density_star"], fmi_type=fmi_type)
    if fmi_type == "ModelExchange":
        kwargs.update(solver="CVode", relative_tolerance=1e-10)
    return simulate_fmu(fmu_path(NAME), **kwargs)


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_relaxation_and_dilution_alone_follow_their_closed_forms(fmi_type):
    """K = 0, no exchange, restitution only: dq2 = dq2_0 e^{-2kt}, n = n0 e^{-rt}."""
    k, r = 0.8, 0.3
    res = closed_form_scene(fmi_type, k, r)
    t = res["time"]
    np.testing.assert_allclose(res["dq2_star"], 0.5 * np.exp(-2 * k * t), rtol=1e-6)
    np.testing.assert_allclose(res["n_star"], N0 * np.exp(-r * t), rtol=1e-6)
    np.testing.assert_allclose(res["monomer_density_star"], N0 * np.exp(-r * t), rtol=1e-6)
    assert res["dq2_star"][-1] < 0.1 and res["n_star"][-1] < 0.6 * N0


def test_source_alone_grows_the_monomer_mass_density_as_m0_s_t():
    s = 1e6  # monomers per m3 and s (phi 0.076 -> 0.13 in 1 s)
    res = simulate_fmu(fmu_path(NAME), stop_time=1.0, output_interval=0.1,
                       start_values={"monomer_source": s},
                       output=["monomer_mass_density"])
    start = {v.name: float(v.start) for v in read_model_description(fmu_path(NAME)).modelVariables
             if v.name in ("m0", "d0")}
    m0, d0 = start["m0"], start["d0"]  # the default scales (kg, m)
    rho0 = 0.076 * m0 / (math.pi * d0 ** 3 / 6)
    np.testing.assert_allclose(res["monomer_mass_density"], rho0 + m0 * s * res["time"],
                               rtol=1e-12)


def test_a_bad_input_is_refused_in_step_mode_naming_it_and_the_state_is_kept(kinetic):
    vr = kinetic.vr
    s = kinetic.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.05)
    before = s.getReal([vr[n] for n in STATE])
    for name, value, valid in [("heating", float("nan"), "0 <= heating <= 1e12"),
                               ("dilution", 5e12, "-1e12 <= dilution <= 1e12"),
                               ("monomer_source", -1.0, "0 <= monomer_source <= 1e40")]:
        kinetic.log.clear()
        with pytest.raises(FMICallException):
            s.setReal([vr[name]], [value])
        errors = kinetic.log.errors()
        assert errors and f"input {name}" in errors[-1] and valid in errors[-1], errors
        assert s.getReal([vr[name]]) == [0.0]
        assert s.getReal([vr[n] for n in STATE]) == before
    # A parameter stays fixed in step mode.
    kinetic.log.clear()
    with pytest.raises(FMICallException):
        s.setReal([vr["T_source_star"]], [1.0])
    assert "only inputs" in kinetic.log.errors()[-1]
    s.doStep(currentCommunicationPoint=0.05, communicationStepSize=0.05)


def test_heating_against_cooling_reaches_the_closed_form_steady_temperature():
    """Series restitution, K = 0, restitution only: (2/3) h* = restitutive cooling per aggregate
    gives T*^1.6 = h* / (2 chi pi n* (10/21) C_eps 2^0.2 S_T(0)), S_T(0) = (2/sqrt(pi)) Gamma(3.1)
    (docs/coupling-heating.md)."""
    h_star = 1e-3
    res = simulate_fmu(fmu_path(NAME), stop_time=1e5 * T_REF, output_interval=1e4 * T_REF,
                       start_values={"K": 0.0, "aggregation": False, "restitution": 3,
                                     "contact_duration": 3,  # the closed form's instantaneous
                                     "heating": h_star / T_REF},  # collisions; v_ref = 1 m/s
                       output=["T_star", "C_eps"])
    chi = (1 - 0.076 / 2) / (1 - 0.076) ** 3
    s_t0 = 2 / math.sqrt(math.pi) * math.gamma(3.1)
    t_ss = (h_star / (2 * chi * math.pi * N0 * (10 / 21) * res["C_eps"][-1] * 2 ** 0.2 * s_t0)) \
        ** (1 / 1.6)
    assert abs(res["T_star"][-1] / t_ss - 1) < 1e-6, (res["T_star"][-1], t_ss)
    # It is a steady state, reached from above (the gas starts hotter).
    assert abs(res["T_star"][-2] / t_ss - 1) < 1e-6 and res["T_star"][0] > t_ss


def test_model_exchange_follows_a_step_change_of_an_input_signal():
    """Model Exchange with input=: dilution 0.2/s, then 1/s from 1 s (restitution only, K = 0):
    n = n0 e^{-0.2 t}, then n(1) e^{-(t - 1)}; FMPy stops CVode at the input event."""
    sig = np.array([(0.0, 0.2), (1.0, 0.2), (1.0, 1.0), (2.0, 1.0)],
                   dtype=[("time", float), ("dilution", float)])
    res = simulate_fmu(fmu_path(NAME), stop_time=2.0, output_interval=0.05, input=sig,
                       fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                       start_values={"K": 0.0, "aggregation": False},
                       output=["n_star", "monomer_density_star"])
    t = res["time"]
    exact = np.where(t <= 1.0, N0 * np.exp(-0.2 * t), N0 * np.exp(-0.2) * np.exp(-(t - 1.0)))
    np.testing.assert_allclose(res["n_star"], exact, rtol=1e-6)
    np.testing.assert_allclose(res["monomer_density_star"], exact, rtol=1e-6)
