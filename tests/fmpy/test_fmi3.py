"""The FMI 3.0 co-simulation FMUs (ChargedGasKinetic3.fmu, ChargedGasMD3.fmu; docs/fmi.md "FMI
3.0") through FMPy: validation clean, the same variables as the 2.0 FMUs, simulate_fmu equal to
the 2.0 result bit for bit (kinetic with and without an input signal; MD at small N), and an FMU
state serialized by one process continues bit-identically in another."""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import fmu_path

PAIRS = [("ChargedGasKinetic", "ChargedGasKinetic3"), ("ChargedGasMD", "ChargedGasMD3")]
T_REF = 4.78e-3


def assert_bit_identical(r2, r3):
    assert r2.dtype.names == r3.dtype.names
    assert len(r2) == len(r3) > 2
    for name in r2.dtype.names:
        a, b = np.ascontiguousarray(r2[name]), np.ascontiguousarray(r3[name])
        assert np.array_equal(a.view(np.uint8), b.view(np.uint8)), name


@pytest.mark.parametrize("name2,name3", PAIRS)
def test_fmi3_fmu_validates_and_declares_the_fmi2_variables(name2, name3):
    assert validate_fmu(fmu_path(name3)) == []
    md2 = read_model_description(fmu_path(name2))
    md3 = read_model_description(fmu_path(name3))
    assert md3.fmiVersion == "3.0"
    assert md3.instantiationToken == md2.guid
    assert md3.coSimulation.modelIdentifier == md2.coSimulation.modelIdentifier
    # Model Exchange where the 2.0 FMU has it (the kinetic one; tests/fmpy/test_fmi3_me.py).
    assert (md3.modelExchange is None) == (md2.modelExchange is None)
    assert md3.coSimulation.canGetAndSetFMUstate and md3.coSimulation.canSerializeFMUstate
    rows3 = [v for v in md3.modelVariables if v.causality != "independent"]
    assert [v.name for v in md3.modelVariables if v.causality == "independent"] == ["time"]
    assert len(rows3) == len(md2.modelVariables)
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean",
             "Enumeration": "Enumeration"}
    for v2, v3 in zip(md2.modelVariables, rows3):
        assert (v3.name, v3.valueReference, v3.causality, v3.variability, v3.start) == (
            v2.name, v2.valueReference, v2.causality, v2.variability, v2.start), v2.name
        assert v3.type == types[v2.type], v2.name
        assert (v3.unit, v3.min, v3.max) == (v2.unit, v2.min, v2.max), v2.name
    assert [o.variable.name for o in md3.outputs] == [o.variable.name for o in md2.outputs]


def test_kinetic_fmi3_simulate_fmu_equals_fmi2_bit_for_bit():
    r2 = simulate_fmu(fmu_path("ChargedGasKinetic"))
    r3 = simulate_fmu(fmu_path("ChargedGasKinetic3"))
    assert_bit_identical(r2, r3)


def test_kinetic_fmi3_with_an_input_signal_equals_fmi2_bit_for_bit():
    rows = [(0.0, 1e-3, 0.0), (0.51, 1e-3, 0.0), (0.51, 1e-3, 5.0), (1.0, 1e-3, 5.0)]
    signal = np.array(rows, dtype=[("time", float), ("heating", float),
                                   ("charge_relaxation", float)])
    kw = dict(stop_time=1.0, output_interval=0.02, input=signal,
              start_values={"dq2_0_star": 0.2, "variant": 2})
    r2 = simulate_fmu(fmu_path("ChargedGasKinetic"), **kw)
    r3 = simulate_fmu(fmu_path("ChargedGasKinetic3"), **kw)
    assert_bit_identical(r2, r3)


def test_md_fmi3_simulate_fmu_equals_fmi2_bit_for_bit_at_small_n():
    kw = dict(stop_time=3 * T_REF, output_interval=T_REF, start_values={"N": 300, "C_dq": 0.1})
    r2 = simulate_fmu(fmu_path("ChargedGasMD"), **kw)
    r3 = simulate_fmu(fmu_path("ChargedGasMD3"), **kw)
    assert_bit_identical(r2, r3)


# Run in this process and, for the resumed half, in a fresh Python process: extract the FMU,
# start an FMU3Slave at t = 0 (or from a serialized state) and step; prints the outputs' bits.
SLAVE = """
import json, sys
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

def run(path, unzipdir, blob_in=None, blob_out=None):
    md = read_model_description(path)
    vrs = [v.valueReference for v in md.modelVariables
           if v.causality == "output" and v.type == "Float64"]
    s = FMU3Slave(guid=md.instantiationToken, unzipDirectory=extract(path, unzipdir=unzipdir),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s")
    s.instantiate()
    if blob_in is None:
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        s.doStep(0.0, 0.5)
        if blob_out is not None:
            open(blob_out, "wb").write(bytes(s.serializeFMUState(s.getFMUState())))
    else:
        s.setFMUState(s.deserializeFMUState(open(blob_in, "rb").read()))
    s.doStep(0.5, 0.5)
    out = np.array(s.getFloat64(vrs)).view(np.uint64).tolist()
    s.terminate()
    s.freeInstance()
    return out

if __name__ == "__main__":
    print(json.dumps(run(sys.argv[1], sys.argv[2], blob_in=sys.argv[3])))
"""


def test_fmi3_serialized_state_continues_bit_identically_in_a_new_process(tmp_path):
    import json
    import subprocess
    import sys

    script = tmp_path / "slave.py"
    script.write_text(SLAVE)
    namespace = {}
    exec(compile(SLAVE, str(script), "exec"), namespace)
    path = fmu_path("ChargedGasKinetic3")
    blob = tmp_path / "state.bin"
    straight = namespace["run"](path, str(tmp_path / "a"), blob_out=str(blob))
    assert blob.stat().st_size > 100
    done = subprocess.run([sys.executable, str(script), path, str(tmp_path / "b"), str(blob)],
                          capture_output=True, text=True, check=True)
    resumed = json.loads(done.stdout.strip().splitlines()[-1])
    assert len(straight) > 5
    assert resumed == straight


def test_md_fmi3_intermediate_updates_and_early_return_through_fmpy(tmp_path):
    """FMPy's FMU3Slave.instantiate takes an intermediateUpdate callback: a long MD doStep sends
    updates (finished steps, nothing to set or get, canReturnEarly) with increasing times and
    returns early on request; the instance then equals one that stepped to lastSuccessfulTime
    directly, bit for bit, and continues identically."""
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    path = fmu_path("ChargedGasMD3")
    md = read_model_description(path)
    vrs = [v.valueReference for v in md.modelVariables
           if v.causality == "output" and v.type == "Float64"]
    n_vr = next(v.valueReference for v in md.modelVariables if v.name == "N")
    unzipdir = extract(path, unzipdir=str(tmp_path / "md3"))
    h, t_e = 4 * T_REF, 1.5 * T_REF
    updates, request = [], [t_e]

    def intermediate_update(env, time, set_requested, get_allowed, step_finished,
                            can_return_early, early_return_requested, early_return_time):
        updates.append((time, set_requested, get_allowed, step_finished, can_return_early))
        if request:
            early_return_requested[0] = True
            early_return_time[0] = request.pop()

    def slave(name, callback):
        s = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate(earlyReturnAllowed=callback is not None, intermediateUpdate=callback)
        s.setInt32([n_vr], [300])
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        return s

    def bits(s):
        return np.array(s.getFloat64(vrs)).view(np.uint64).tolist()

    early, direct = slave("early", intermediate_update), slave("direct", None)
    event, terminate, early_return, last = early.doStep(0.0, h)
    assert (event, terminate, early_return, last) == (False, False, True, t_e)
    assert not request and updates
    times = [u[0] for u in updates]
    assert times == sorted(set(times)) and 0.0 < times[0] < t_e and times[-1] <= t_e
    assert all(u[1:] == (False, False, True, True) for u in updates)
    direct.doStep(0.0, t_e)
    assert bits(early) == bits(direct)
    assert early.doStep(t_e, h)[2:] == (False, t_e + h)
    direct.doStep(t_e, h)
    assert bits(early) == bits(direct)
    for s in (early, direct):
        s.terminate()
        s.freeInstance()
