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
    """Every column of the 2.0 result equal bit for bit in the 3.0 one; the 3.0 result has the
    2.0 columns in the same order and, for the MD, its array outputs (FMI 3.0 only) too."""
    assert [n for n in r3.dtype.names if n in r2.dtype.names] == list(r2.dtype.names)
    assert all(n.startswith("size_bin_") for n in r3.dtype.names if n not in r2.dtype.names)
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
    # FMI 2.0 has no arrays and no structural parameters: the 3.0 rows are the 2.0 ones plus
    # those (the MD's size distribution, docs/fmi.md "Arrays").
    only3 = [v for v in md3.modelVariables
             if v.causality == "structuralParameter" or v.dimensions]
    rows3 = [v for v in md3.modelVariables if v.causality != "independent" and v not in only3]
    assert [v.name for v in md3.modelVariables if v.causality == "independent"] == ["time"]
    assert len(rows3) == len(md2.modelVariables)
    assert bool(only3) == (name3 == "ChargedGasMD3")
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean",
             "Enumeration": "Enumeration"}
    for v2, v3 in zip(md2.modelVariables, rows3):
        assert (v3.name, v3.valueReference, v3.causality, v3.variability, v3.start) == (
            v2.name, v2.valueReference, v2.causality, v2.variability, v2.start), v2.name
        assert v3.type == types[v2.type], v2.name
        assert (v3.unit, v3.min, v3.max) == (v2.unit, v2.min, v2.max), v2.name
    assert [o.variable.name for o in md3.outputs if o.variable not in only3] == [
        o.variable.name for o in md2.outputs]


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
    vrs = [v.valueReference for v in md.modelVariables  # the scalars (arrays: test below)
           if v.causality == "output" and v.type == "Float64" and not v.dimensions]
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

# ---- FMI 3.0 arrays: the MD's aggregate size distribution (docs/fmi.md, "Arrays").

def md3_slave(tmp_path, bins=None, n=300):
    """An initialized FMU3Slave of ChargedGasMD3 at n monomers, with `bins` size bins set in
    configuration mode (None: the default 16)."""
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave
    path = fmu_path("ChargedGasMD3")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU3Slave(guid=md.instantiationToken, unzipDirectory=extract(path, unzipdir=tmp_path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="arrays")
    s.instantiate()
    if bins is not None:
        s.enterConfigurationMode()
        s.setUInt64([vr["size_bins"]], [bins])
        s.exitConfigurationMode()
    s.setInt32([vr["N"]], [n])
    s.setFloat64([vr["cluster_cutoff"]], [1.5])
    s.setInt64([vr["aggregate_rule"]], [2])  # distance: several bins occupied early
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    return s, md, vr


def test_md3_declares_the_arrays_with_their_structural_parameter():
    md = read_model_description(fmu_path("ChargedGasMD3"))
    size = next(v for v in md.modelVariables if v.name == "size_bins")
    assert (size.type, size.causality, size.variability, size.start) == (
        "UInt64", "structuralParameter", "fixed", "16")
    arrays = [v for v in md.modelVariables if v.dimensions]
    assert {v.name for v in arrays} == {
        "size_bin_lower_mass", "size_bin_count", "size_bin_monomers", "size_bin_q_star",
        "size_bin_q", "size_bin_q2_star", "size_bin_q2"}
    for v in arrays:
        assert v.type == "Float64" and v.shape == (16,)
        assert [d.valueReference for d in v.dimensions] == [size.valueReference]
    outputs = {o.variable.name for o in md.outputs}
    assert {v.name for v in arrays if v.causality == "output"} <= outputs


def test_md3_arrays_through_fmu3slave_sum_to_n_agg_and_n(tmp_path):
    s, md, vr = md3_slave(tmp_path, bins=8)
    assert s.getUInt64([vr["size_bins"]]) == [8]
    t_ref = s.getFloat64([vr["t_ref"]])[0]
    assert s.getFloat64([vr["size_bin_lower_mass"]], nValues=8) == [2.0 ** b for b in range(8)]
    t = 0.0
    for _ in range(3):
        s.doStep(t, 2 * t_ref)
        t += 2 * t_ref
        # Two arrays and a scalar in one call: nValues counts every element.
        v = s.getFloat64([vr["size_bin_count"], vr["size_bin_monomers"], vr["n_star"]],
                         nValues=17)
        count, monomers, n_star = np.array(v[:8]), np.array(v[8:16]), v[16]
        n_agg = s.getInt32([vr["N_agg"]])[0]
        assert count.sum() == n_agg and monomers.sum() == 300
        assert (count[1:] > 0).sum() >= 2
        box = s.getFloat64([vr["L"]])[0] / 4.78e-3
        assert abs(count.sum() / box ** 3 / n_star - 1) < 1e-12
        q, q2 = (np.array(s.getFloat64([vr[k]], nValues=8))
                 for k in ("size_bin_q_star", "size_bin_q2_star"))
        assert np.all(np.isfinite(q)) and np.all(q2 >= 0)
        assert np.all(q[count == 0] == 0) and np.all(q2[count == 0] == 0)
    # A wrong nValues is refused (FMPy raises on fmi3Error).
    with pytest.raises(Exception):
        s.getFloat64([vr["size_bin_count"]], nValues=16)
    s.terminate()
    s.freeInstance()


def test_md3_simulate_fmu_records_the_arrays():
    kw = dict(stop_time=3 * T_REF, output_interval=T_REF,
              start_values={"N": 300, "aggregate_rule": 2, "cluster_cutoff": 1.5})
    r = simulate_fmu(fmu_path("ChargedGasMD3"), **kw)
    assert r["size_bin_count"].shape == (len(r), 16)
    assert np.array_equal(r["size_bin_count"].sum(axis=1), r["N_agg"])
    assert np.all(r["size_bin_monomers"].sum(axis=1) == 300)
    # simulate_fmu sets start values in instantiated, not in configuration mode: the FMU
    # refuses the structural parameter there (docs/fmi.md, "Arrays").
    with pytest.raises(Exception, match="fmi3SetUInt64"):
        simulate_fmu(fmu_path("ChargedGasMD3"), stop_time=T_REF,
                     start_values={"N": 300, "size_bins": 8})
    # The kinetic FMU has no arrays: the column is missing, and asking for it names it.
    k = simulate_fmu(fmu_path("ChargedGasKinetic3"), stop_time=0.1, output=["n", "size_bin_count"])
    with pytest.raises(ValueError, match="size_bin_count"):
        k["size_bin_count"]
