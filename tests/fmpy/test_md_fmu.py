"""ChargedGasMD.fmu through FMPy: validation, a short run on the shared contract, lazily computed
analysis outputs, thread-count independence, reset, FMU state, bad input."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import Driver, fmu_path

NAME = "ChargedGasMD"
T_REF = 4.78e-3
COMMON = [
    "t_star", "n", "T", "dq2", "B", "d", "n_star", "T_star", "dq2_star", "d_star", "m_star",
]
SMALL = {"N": 400, "C_dq": 0.1}


@pytest.fixture
def md():
    d = Driver(NAME)
    yield d
    d.close()


def test_validate_fmu_reports_no_problems():
    assert validate_fmu(fmu_path(NAME)) == []


def test_short_run_gives_every_output_on_the_common_contract():
    res = simulate_fmu(
        fmu_path(NAME),
        stop_time=4 * T_REF,
        output_interval=T_REF,
        start_values=SMALL,
        output=COMMON + ["N_agg", "largest_cluster", "D_f", "Ma", "collisions", "dt_used"],
    )
    for name in COMMON + ["D_f", "Ma"]:
        assert np.all(np.isfinite(res[name])), name
    phi = 0.076
    assert res["n_star"][0] == pytest.approx(6 * phi / math.pi * 1.0, rel=1e-12)
    assert res["N_agg"][0] == SMALL["N"] and res["d_star"][0] == 1.0
    assert res["T_star"][0] == pytest.approx(1 / 3, rel=0.15)  # a Maxwellian sample of 400
    assert np.all(np.diff(res["collisions"]) >= 0) and res["collisions"][-1] > 0
    assert np.all((1 <= res["largest_cluster"]) & (res["largest_cluster"] <= SMALL["N"]))
    assert np.all(res["N_agg"] <= SMALL["N"])
    # B = K <dq2>*/(T* d*) with K = 1 at every point, from the outputs themselves.
    np.testing.assert_allclose(
        res["B"], res["dq2_star"] / (res["T_star"] * res["d_star"]), rtol=1e-12
    )
    assert np.all(res["dq2_star"][1:] > 0)  # collisions charge the gas
    # The MD advances in whole time steps: each communication point within half a step.
    half_step = 0.5 * res["dt_used"][0] / T_REF
    assert np.all(np.abs(res["t_star"] - res["time"] / T_REF) <= half_step * (1 + 1e-9))
    np.testing.assert_allclose(res["n"], res["n_star"] / 4.78e-3 ** 3, rtol=1e-14)
    # m_star as on the kinetic FMU: monomers per aggregate, N/N_agg = d_star^3 (Eq. 8).
    np.testing.assert_array_equal(res["m_star"], SMALL["N"] / res["N_agg"])
    np.testing.assert_allclose(res["m_star"], res["d_star"] ** 3, rtol=1e-12)


def test_the_common_contract_is_the_same_on_both_fmus():
    # A script that swaps the FMU file keeps every common column, with the same unit.
    from fmpy import read_model_description

    kinetic = {v.name: v for v in read_model_description(fmu_path("ChargedGasKinetic")).modelVariables}
    md = {v.name: v for v in read_model_description(fmu_path(NAME)).modelVariables}
    for name in COMMON + ["phi", "K", "E", "D", "C_dq", "eta", "T0_star", "d0", "m0", "v_ref"]:
        assert name in kinetic and name in md, name
        assert (md[name].unit, md[name].causality) == (kinetic[name].unit, kinetic[name].causality)
        assert md[name].declaredType.name == kinetic[name].declaredType.name


def run_steps(slave, vr, reals, ints, steps, h):
    for name, value in reals.items():
        slave.setReal([vr[name]], [value])
    for name, value in ints.items():
        slave.setInteger([vr[name]], [value])
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    out, t = [], 0.0
    for _ in range(steps):
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        out.append(slave.getReal([vr[n] for n in ["T_star", "dq2_star", "n_star"]]))
    return np.array(out)


def test_thread_count_does_not_change_the_numbers(md):
    s = md.instantiate()
    one = run_steps(s, md.vr, {"C_dq": 0.1}, {"N": 400, "threads": 1}, 3, T_REF)
    s.reset()
    two = run_steps(s, md.vr, {"C_dq": 0.1}, {"N": 400, "threads": 2}, 3, T_REF)
    assert np.array_equal(one, two)


def test_state_serialization_continues_bit_identically(md):
    vr = md.vr
    s = md.instantiate()
    run_steps(s, vr, {"C_dq": 0.1}, {"N": 400}, 2, T_REF)
    blob = s.serializeFMUstate(s.getFMUstate())
    s.doStep(currentCommunicationPoint=2 * T_REF, communicationStepSize=T_REF)
    ahead = s.getReal([vr["T_star"], vr["dq2_star"], vr["n_star"]])
    md.free_instance()
    s = md.instantiate()
    s.setFMUstate(s.deSerializeFMUstate(blob))
    s.doStep(currentCommunicationPoint=2 * T_REF, communicationStepSize=T_REF)
    assert s.getReal([vr["T_star"], vr["dq2_star"], vr["n_star"]]) == ahead


@pytest.mark.parametrize(
    "name,value,fragment",
    [
        ("N", 1, "2 <= N"),
        ("N", 3_000_000, "N <= 2000000"),
        ("threads", 0, "1 <= threads"),
        ("min_fit_mass", 1, "2 <= min_fit_mass"),
        ("N", -3, "N = -3"),
    ],
)
def test_bad_integer_parameters_are_refused(md, name, value, fragment):
    s = md.instantiate()
    with pytest.raises(FMICallException):
        s.setInteger([md.vr[name]], [value])
    assert md.log.errors() and fragment in md.log.errors()[-1], md.log.errors()


def test_the_densest_gas_starts_and_an_impossible_insertion_fails_with_a_message(md):
    # phi = 0.5 with N = 2000 starts (from a shuffled lattice); L follows from N and phi.
    res = simulate_fmu(
        fmu_path(NAME), stop_time=T_REF, output_interval=T_REF,
        start_values={"N": 2000, "phi": 0.5, "K": 0.0}, output=["L", "N_agg"],
    )
    assert res["L"][0] == pytest.approx(4.78e-3 * (2000 * math.pi / 3.0) ** (1 / 3), rel=1e-12)
    # Nine spheres in a box of edge 2.1 at phi = 0.5 cannot be placed: initialization fails
    # with the engine's reason, and the library instantiates again afterwards.
    s = md.instantiate()
    s.setReal([md.vr["phi"]], [0.5])
    s.setInteger([md.vr["N"]], [9])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert any("cannot place N = 9" in m for m in md.log.errors()), md.log.errors()
    md.free_instance()
    md.instantiate()


ANALYSIS = ["N_agg", "D_f", "D_f_error", "D_f_defined", "D_f_r2", "D_f_clusters", "D_f_mass_min",
            "D_f_mass_max", "percolating_clusters", "Ma", "Ma_noise_floor"]


def test_aggregate_rule_fractal_and_flow_outputs_are_consistent():
    runs = {
        rule: simulate_fmu(
            fmu_path(NAME), stop_time=4 * T_REF, output_interval=T_REF,
            start_values={**SMALL, "aggregate_rule": rule}, output=ANALYSIS,
        )
        for rule in (1, 2)  # bound (default), distance
    }
    bound, distance = runs[1], runs[2]
    # The same trajectory: the distance rule joins every pair the bound rule joins, and more.
    assert np.all(distance["N_agg"] <= bound["N_agg"])
    assert np.any(distance["N_agg"][1:] < SMALL["N"])
    for res in runs.values():
        undefined = res["D_f_defined"] == 0
        for name in ["D_f", "D_f_error", "D_f_r2", "D_f_clusters"]:
            assert np.all(res[name][undefined] == 0), name
        defined = ~undefined
        assert np.all(res["D_f_mass_max"][defined] >= 10 * res["D_f_mass_min"][defined])
        assert np.all((res["D_f_r2"][defined] > 0) & (res["D_f_r2"][defined] <= 1))
        assert np.all(res["percolating_clusters"] == 0)  # a dilute gas
        # N = 400 at phi = 0.076: L = 14 d0 < 2 flow cells, one cell, so the floor is
        # sqrt(1/N_agg).
        np.testing.assert_allclose(res["Ma_noise_floor"], 1 / np.sqrt(res["N_agg"]), rtol=1e-12)


def test_a_dense_gas_with_a_long_cutoff_percolates_under_the_distance_rule():
    # phi = 0.5 and cluster_cutoff = 1.5 d0: the contact network spans the box. Without Coulomb
    # (K = 0) no pair is bound, so under the bound rule nothing percolates.
    res = {
        rule: simulate_fmu(
            fmu_path(NAME), stop_time=T_REF, output_interval=T_REF,
            start_values={"N": 2000, "phi": 0.5, "K": 0.0, "cluster_cutoff": 1.5,
                          "aggregate_rule": rule},
            output=["N_agg", "percolating_clusters", "largest_cluster"],
        )
        for rule in (1, 2)
    }
    assert res[2]["percolating_clusters"][0] >= 1 and res[2]["largest_cluster"][0] > 1000
    assert res[1]["percolating_clusters"][0] == 0 and res[1]["N_agg"][0] == 2000


def test_finite_aggregate_outputs_leave_the_percolating_cluster_out():
    # docs/analysis-percolation.md: B_finite and dq2_finite_star over the aggregates that do not
    # span the box. A dense charged gas (phi = 0.5, cluster_cutoff 1.05 d0) percolates under the
    # distance rule (one cluster of ~1800 beside ~100 small ones): the spanning cluster's net
    # charge is left out; under the bound rule (K = 0: nothing bound) nothing percolates and the
    # finite outputs are the full ones, bit for bit.
    res = {
        rule: simulate_fmu(
            fmu_path(NAME), stop_time=T_REF, output_interval=T_REF,
            start_values={"N": 2000, "phi": 0.5, "K": 0.0, "cluster_cutoff": 1.05,
                          "aggregate_rule": rule, "dq2_0_star": 1.0},
            output=["dq2_star", "dq2_finite_star", "B", "B_finite", "percolating_clusters"],
        )
        for rule in (1, 2)
    }
    bound, distance = res[1][0], res[2][0]
    assert bound["percolating_clusters"] == 0
    assert bound["dq2_finite_star"] == bound["dq2_star"] and bound["B_finite"] == bound["B"]
    assert distance["percolating_clusters"] >= 1
    assert 0.0 < distance["dq2_finite_star"] != distance["dq2_star"]
