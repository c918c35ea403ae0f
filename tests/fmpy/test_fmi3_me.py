"""ChargedGasKinetic3.fmu as FMI 3.0 Model Exchange through FMPy (docs/fmi.md, "FMI 3.0"): the
description validates and declares both interfaces with four states, FMPy's CVode on the 3.0
derivatives gives the 2.0 Model Exchange result bit for bit and the 3.0 co-simulation result
within the 2.0 test's bound (and a loose CVode tolerance fails that bound), the 3.0 Model
Exchange calls and FMU state work through FMU3Model, and the MD 3.0 FMU refuses Model
Exchange."""

import ctypes
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Model, fmi3LogMessageCallback
from fmpy.validation import validate_fmu

from conftest import fmu_path
from test_kinetic_me import AGREEMENT, CS_RTOL, CVODE_RTOL, SCENES, deviation, simulate

NAME3 = "ChargedGasKinetic3"


def test_the_fmi3_description_validates_and_declares_model_exchange_with_four_states():
    assert validate_fmu(fmu_path(NAME3)) == []
    md = read_model_description(fmu_path(NAME3))
    assert md.fmiVersion == "3.0"
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "ChargedGasKinetic"
    assert not md.modelExchange.needsCompletedIntegratorStep
    assert md.modelExchange.canGetAndSetFMUstate and md.modelExchange.canSerializeFMUstate
    # The flags as written (FMPy reads only some of them): only what is implemented.
    with zipfile.ZipFile(fmu_path(NAME3)) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    me = root.find("ModelExchange")
    assert [e.tag for e in root][:2] == ["ModelExchange", "CoSimulation"]
    assert me.get("canGetAndSetFMUState") == me.get("canSerializeFMUState") == "true"
    for flag in ["needsExecutionTool", "canBeInstantiatedOnlyOncePerProcess",
                 "needsCompletedIntegratorStep", "providesDirectionalDerivatives",
                 "providesAdjointDerivatives", "providesPerElementDependencies",
                 "providesEvaluateDiscreteStates"]:
        assert me.get(flag) == "false", flag
    assert md.numberOfContinuousStates == 4 and md.numberOfEventIndicators == 0
    pairs = [(u.variable.derivative.name, u.variable.name) for u in md.derivatives]
    assert pairs == [
        ("n_star", "der(n_star)"),
        ("T_star", "der(T_star)"),
        ("dq2_star", "der(dq2_star)"),
        ("monomer_density_star", "der(monomer_density_star)"),
    ]
    # The same states, in the same order, as the 2.0 description.
    md2 = read_model_description(fmu_path("ChargedGasKinetic"))
    assert [u.variable.name for u in md2.derivatives] == [p[1] for p in pairs]
    initial = {u.variable.name for u in md.initialUnknowns}
    assert {n for p in pairs for n in p} <= initial
    assert read_model_description(fmu_path("ChargedGasMD3")).modelExchange is None


@pytest.mark.parametrize("scene", SCENES)
def test_cvode_on_the_fmi3_derivatives_matches_fmi2_and_fmi3_co_simulation(scene):
    me3 = simulate("ModelExchange", SCENES[scene], CVODE_RTOL, name=NAME3)
    me2 = simulate("ModelExchange", SCENES[scene], CVODE_RTOL)
    # The same derivatives, the same solver calls: the same numbers.
    for field in me2.dtype.names:
        assert np.array_equal(me2[field], me3[field]), field
    cs3 = simulate("CoSimulation", SCENES[scene], CS_RTOL, name=NAME3)
    np.testing.assert_array_equal(me3["time"], cs3["time"])
    dev = deviation(cs3, me3)
    print(f"{scene}: FMI 3.0 CVode rtol {CVODE_RTOL:g} vs FMI 3.0 CS rtol {CS_RTOL:g}: "
          f"max rel deviation {dev:.2e}")
    assert dev <= AGREEMENT
    # The comparison can fail: CVode at 1e-6 is visibly off (as in test_kinetic_me.py).
    loose = simulate("ModelExchange", SCENES[scene], 1e-6, name=NAME3)
    assert deviation(cs3, loose) > 10 * AGREEMENT


def test_the_md_fmi3_fmu_refuses_model_exchange():
    with pytest.raises(Exception, match="ModelExchange"):
        simulate_fmu(fmu_path("ChargedGasMD3"), stop_time=1e-3, fmi_type="ModelExchange")


def test_fmi3_model_exchange_calls_and_fmu_state_through_fmpy(tmp_path):
    md = read_model_description(fmu_path(NAME3))
    messages = []

    def log(env, status, category, message):
        messages.append((status, message.decode(errors="replace")))

    callback = fmi3LogMessageCallback(log)
    fmu = FMU3Model(guid=md.instantiationToken,
                    unzipDirectory=extract(fmu_path(NAME3), unzipdir=str(tmp_path)),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me3")
    fmu.instantiate(logMessage=callback)
    try:
        assert fmu.getNumberOfContinuousStates() == 4
        assert fmu.getNumberOfEventIndicators() == 0
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        assert not any(fmu.updateDiscreteStates()[:5])
        fmu.enterContinuousTimeMode()
        buf = lambda: (ctypes.c_double * 4)()  # noqa: E731
        x0, nominal, dx = buf(), buf(), buf()
        fmu.getContinuousStates(x0, 4)
        fmu.getNominalsOfContinuousStates(nominal, 4)
        fmu.getContinuousStateDerivatives(dx, 4)
        assert list(nominal)[:2] == list(x0)[:2]
        assert dx[1] < 0 < dx[2]
        # An explicit Euler step through the C API, then the FMU state round trip.
        fmu.setTime(1e-3)
        x1 = [a + 1e-3 * b for a, b in zip(x0, dx)]
        fmu.setContinuousStates((ctypes.c_double * 4)(*x1), 4)
        fmu.completedIntegratorStep()
        blob = fmu.serializeFMUState(fmu.getFMUState())
        fmu.setContinuousStates((ctypes.c_double * 4)(*[v * 0.5 for v in x1]), 4)
        fmu.setFMUState(fmu.deserializeFMUState(blob))
        back = buf()
        fmu.getContinuousStates(back, 4)
        assert list(back) == x1
        vr = {v.name: v.valueReference for v in md.modelVariables}
        assert fmu.getFloat64([vr["T_star"], vr["time"]]) == [x1[1], 1e-3]
        # A negative temperature is refused with a message naming T_star; nothing changes.
        with pytest.raises(Exception):
            fmu.setContinuousStates((ctypes.c_double * 4)(x1[0], -1.0, x1[2], x1[3]), 4)
        assert any("T_star" in m and "fmi3SetContinuousStates" in m
                   for s, m in messages if s >= 3), messages
        fmu.getContinuousStates(back, 4)
        assert list(back) == x1
        fmu.enterEventMode()
        fmu.terminate()
    finally:
        fmu.freeInstance()
