"""ChargedGasKinetic.fmu as FMI 2.0 Model Exchange through FMPy: the description declares both
interfaces with four states, FMPy's CVode integrates the FMU's derivatives to the co-simulation
result, the FMU state works in Model Exchange, and the MD FMU stays co-simulation only."""

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model
from fmpy.validation import validate_fmu

from conftest import LogCapture, fmu_path

NAME = "ChargedGasKinetic"
OUTPUTS = ["n", "T", "dq2", "B", "d", "t_star", "n_star", "T_star", "dq2_star", "d_star", "m_star"]
STOP, INTERVAL = 47.8, 0.0478  # the default experiment: t* = 1e4 in 1000 output points
# CVode's relative tolerance, and the co-simulation reference's own rtol (tighter, so the
# comparison measures CVode): with these the largest deviation measured is 1.2e-7 (docs/fmi.md).
CVODE_RTOL, CS_RTOL = 1e-12, 1e-12
AGREEMENT = 1e-6
SCENES = {"integrals": {}, "restitution_only": {"aggregation": False}}


def test_both_interfaces_are_declared_with_four_states_and_no_event_indicators():
    assert validate_fmu(fmu_path(NAME)) == []
    md = read_model_description(fmu_path(NAME))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == NAME
    assert not md.modelExchange.needsCompletedIntegratorStep
    assert md.numberOfContinuousStates == 4 and md.numberOfEventIndicators == 0
    ders = [u.variable for u in md.derivatives]
    pairs = [(d.derivative.name, d.name) for d in ders]
    assert pairs == [
        ("n_star", "der(n_star)"),
        ("T_star", "der(T_star)"),
        ("dq2_star", "der(dq2_star)"),
        ("monomer_density_star", "der(monomer_density_star)"),
    ]
    assert all(d.unit == "1/s" and d.causality == "local" for d in ders)
    assert read_model_description(fmu_path("ChargedGasMD")).modelExchange is None


def simulate(fmi_type, start_values, rtol, name=NAME):
    kwargs = dict(
        stop_time=STOP,
        output_interval=INTERVAL,
        output=OUTPUTS,
        fmi_type=fmi_type,
    )
    if fmi_type == "ModelExchange":
        return simulate_fmu(fmu_path(name), start_values=start_values, relative_tolerance=rtol,
                            solver="CVode", **kwargs)
    return simulate_fmu(fmu_path(name), start_values=dict(start_values, rtol=rtol), **kwargs)


def deviation(a, b):
    """Largest relative deviation of every output after t = 0 (at t = 0 both must be equal)."""
    worst = 0.0
    for name in OUTPUTS:
        assert a[name][0] == b[name][0], name
        x, y = a[name][1:], b[name][1:]
        assert np.all(np.isfinite(y)), name
        worst = max(worst, float(np.max(np.abs(x - y) / np.abs(x))))
    return worst


@pytest.mark.parametrize("scene", SCENES)
def test_cvode_on_the_derivatives_matches_co_simulation(scene):
    cs = simulate("CoSimulation", SCENES[scene], CS_RTOL)
    me = simulate("ModelExchange", SCENES[scene], CVODE_RTOL)
    np.testing.assert_array_equal(me["time"], cs["time"])
    assert len(me) == round(STOP / INTERVAL) + 1
    dev = deviation(cs, me)
    print(f"{scene}: CVode rtol {CVODE_RTOL:g} vs CS rtol {CS_RTOL:g}: max rel deviation {dev:.2e}")
    assert dev <= AGREEMENT
    # The comparison can fail: a loose CVode tolerance is visibly off (1e-6: 2.6e-2 restitution
    # only, 5.5e-3 integrals). Not looser: with the Enskog factor (default) CVode at 1e-4 steps
    # T_star below 0 in the restitution-only scene, the FMU refuses that state, and FMPy's CVode
    # callback raising on it crashed the interpreter once (segfault in the full suite).
    loose = simulate("ModelExchange", SCENES[scene], 1e-6)
    assert deviation(cs, loose) > 10 * AGREEMENT


def test_the_md_fmu_refuses_model_exchange():
    with pytest.raises(Exception, match="ModelExchange"):
        simulate_fmu(fmu_path("ChargedGasMD"), stop_time=1e-3, fmi_type="ModelExchange")


def read(call, nx=4):
    buf = (ctypes.c_double * nx)()
    call(buf, nx)
    return np.array(buf[:])


def write(call, x):
    call((ctypes.c_double * len(x))(*x), len(x))


def test_model_exchange_state_machine_and_fmu_state_through_fmpy(tmp_path):
    md = read_model_description(fmu_path(NAME))
    unzipdir = extract(fmu_path(NAME), unzipdir=str(tmp_path))
    log = LogCapture()
    fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
    fmu.instantiate(callbacks=log.callbacks)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        info = fmu.newDiscreteStates()
        assert not any(info[:5])
        fmu.enterContinuousTimeMode()
        x0 = read(fmu.getContinuousStates)
        nominal = read(fmu.getNominalsOfContinuousStates)
        np.testing.assert_array_equal(nominal[:2], x0[:2])
        # An explicit Euler step through the C API moves the states along the derivatives.
        dx = read(fmu.getDerivatives)
        assert dx[1] < 0 < dx[2]
        fmu.setTime(1e-3)
        x1 = x0 + 1e-3 * dx
        write(fmu.setContinuousStates, x1)
        state = fmu.getFMUstate()
        blob = fmu.serializeFMUstate(state)
        write(fmu.setContinuousStates, x1 * 0.5)
        restored = fmu.deSerializeFMUstate(blob)
        fmu.setFMUstate(restored)
        np.testing.assert_array_equal(read(fmu.getContinuousStates), x1)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        assert fmu.getReal([vr["T_star"]])[0] == x1[1]
        # A negative temperature is refused with a message naming T_star; nothing changes.
        with pytest.raises(Exception):
            write(fmu.setContinuousStates, [x1[0], -1.0, x1[2], x1[3]])
        assert any("T_star" in m for m in log.errors()), log.errors()
        np.testing.assert_array_equal(read(fmu.getContinuousStates), x1)
        fmu.freeFMUstate(state)
        fmu.freeFMUstate(restored)
        fmu.terminate()
    finally:
        fmu.freeInstance()
