"""ChargedGasKinetic.fmu through FMPy: validation, simulation against the Rust library,
closed forms, unit consistency, reset, interleaving, instance cycling, FMU state, bad input."""

import math
import re
import zipfile

import numpy as np
import psutil
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
from fmpy.fmi1 import FMICallException

from conftest import fmu_path, rust_trajectory

NAME = "ChargedGasKinetic"
T_REF = 4.78e-3  # d0/v_ref with the default scales (s)
OUTPUTS = ["n", "T", "dq2", "B", "d", "t_star", "n_star", "T_star", "dq2_star", "d_star", "m_star"]
VARIANTS = {"integrals": 1, "table": 2}


def simulate(start_values, stop_star=1e4, points=200):
    stop = stop_star * T_REF
    return simulate_fmu(
        fmu_path(NAME),
        start_time=0.0,
        stop_time=stop,
        output_interval=stop / points,
        start_values=start_values,
        output=OUTPUTS,
    )


def test_validate_fmu_reports_no_problems():
    assert validate_fmu(fmu_path(NAME)) == []


def test_start_values_in_display_units_equal_si_values():
    # The XML defines mm and µm for lengths: FMPy converts them to m before setting d0.
    si = simulate({"d0": 4.78e-3, "K": 2.0}, stop_star=100, points=10)
    for given in [(4.78, "mm"), (4780.0, "\u00b5m")]:
        res = simulate({"d0": given, "K": 2.0}, stop_star=100, points=10)
        for name in OUTPUTS:
            np.testing.assert_array_equal(res[name], si[name], err_msg=f"{given}: {name}")
    # and the result is not that of the default d0 read as 4.78 m
    big = simulate({"d0": 4.78, "K": 2.0}, stop_star=100, points=10)
    assert not np.array_equal(big["d"], si["d"])
    with pytest.raises(Exception, match="not defined"):
        simulate({"d0": (0.478, "cm")}, stop_star=10, points=1)


def test_the_fmu_documents_every_parameter_with_unit_default_and_range():
    with zipfile.ZipFile(fmu_path(NAME)) as z:
        html = z.read("documentation/index.html").decode()
    for row in [
        "<td><code>phi</code></td><td>Monomer filling fraction</td><td>1 (VolumeFraction)</td>"
        "<td>0.076</td><td>1e-12 \u2264 phi \u2264 0.5</td>",
        "<td><code>d0</code></td><td>Monomer diameter (length scale)</td><td>m (Length)</td>"
        "<td>0.00478</td><td>1e-9 \u2264 d0 \u2264 1000</td>",
        "<td>1 (integrals)</td><td>1 = integrals, 2 = table</td>",
        "<td>1 (auto)</td><td>1 = auto, 2 = exact, 3 = series</td>",
        "<tr><td>m</td><td>m^1</td><td>mm (1 m = 1000 mm); \u00b5m (1 m = 1000000 \u00b5m)</td></tr>",
    ]:
        assert row in html, row


@pytest.mark.parametrize("variant", ["integrals", "table"])
@pytest.mark.parametrize("aggregation", [True, False])
def test_simulation_matches_the_rust_library(variant, aggregation):
    params = {"phi": 0.1, "K": 2.0}
    start = dict(params, variant=VARIANTS[variant], aggregation=aggregation)
    res = simulate(start, stop_star=1e3, points=50)
    for name in OUTPUTS:
        assert np.all(np.isfinite(res[name])), name
    t_star = res["time"] / T_REF
    ref = rust_trajectory(
        dict(params, variant=variant, aggregation=str(aggregation).lower()), t_star
    )
    for name in ["n_star", "T_star", "dq2_star", "B", "d_star"]:
        np.testing.assert_allclose(res[name], ref[name], rtol=1e-10, atol=1e-300, err_msg=name)
    if not aggregation:
        assert np.all(res["n_star"] == res["n_star"][0])
        assert np.all(res["d_star"] == 1.0)


def test_haff_closed_form_holds_through_the_fmu():
    res = simulate({"K": 0.0, "variant": VARIANTS["table"], "rtol": 1e-12}, points=100)
    phi, t0 = 0.076, 1.0 / 3.0
    n0 = 6 * phi / math.pi
    c_eps = simulate_fmu(
        fmu_path(NAME), stop_time=T_REF, output=["C_eps"], start_values={"K": 0.0}
    )["C_eps"][0]
    c_res = 80 * 2 ** 0.2 * c_eps / (21 * math.sqrt(math.pi))
    t = res["time"] / T_REF
    exact = (t0 ** -0.6 + (math.pi / 5) * c_res * n0 ** 2 * t) ** (-5 / 3)
    np.testing.assert_allclose(res["T_star"], exact, rtol=1e-9)
    assert np.all(res["B"] == 0.0)


def test_si_and_reduced_outputs_are_consistent():
    d0, m0, v_ref, K = 2e-3, 3e-5, 0.5, 1.7
    res = simulate({"d0": d0, "m0": m0, "v_ref": v_ref, "K": K}, stop_star=100, points=10)
    k_e = 8.9875517923e9
    q_ref = math.sqrt(K * m0 * v_ref ** 2 * d0 / k_e)
    np.testing.assert_allclose(res["n"], res["n_star"] / d0 ** 3, rtol=1e-14)
    np.testing.assert_allclose(res["T"], res["T_star"] * m0 * v_ref ** 2, rtol=1e-14)
    np.testing.assert_allclose(res["dq2"], res["dq2_star"] * q_ref ** 2, rtol=1e-13)
    np.testing.assert_allclose(res["d"], res["d_star"] * d0, rtol=1e-14)
    np.testing.assert_allclose(res["t_star"], res["time"] * v_ref / d0, rtol=1e-13)
    b_si = k_e * res["dq2"][1:] / (res["T"][1:] * res["d"][1:])
    np.testing.assert_allclose(b_si, res["B"][1:], rtol=1e-12)


def run_steps(slave, vr, values, steps, h, stop=None):
    for name, value in values.items():
        slave.setReal([vr[name]], [value])
    slave.setupExperiment(startTime=0.0, stopTime=stop)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    out = []
    t = 0.0
    for _ in range(steps):
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        out.append(slave.getReal([vr["T_star"], vr["dq2_star"], vr["n_star"]]))
    return np.array(out)


def test_reset_returns_to_the_state_after_instantiation(kinetic):
    s = kinetic.instantiate()
    first = run_steps(s, kinetic.vr, {"phi": 0.05}, 20, 0.5)
    s.reset()
    second = run_steps(s, kinetic.vr, {"phi": 0.05}, 20, 0.5)
    assert np.array_equal(first, second)
    s.reset()
    default = run_steps(s, kinetic.vr, {}, 20, 0.5)
    assert not np.array_equal(first, default)


def test_two_interleaved_instances_do_not_affect_each_other(kinetic):
    from fmpy.fmi2 import FMU2Slave

    vr = kinetic.vr
    a = kinetic.instantiate()
    b = FMU2Slave(
        guid=kinetic.md.guid,
        unzipDirectory=kinetic.dir,
        modelIdentifier=NAME,
        instanceName="b",
    )
    b.instantiate(callbacks=kinetic.log.callbacks)
    try:
        for s, phi in ((a, 0.03), (b, 0.13)):
            s.setReal([vr["phi"]], [phi])
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
        ra, rb, t = [], [], 0.0
        for _ in range(30):
            for s, r in ((a, ra), (b, rb)):
                s.doStep(currentCommunicationPoint=t, communicationStepSize=1.0)
                r.append(s.getReal([vr["T_star"], vr["dq2_star"]]))
            t += 1.0
    finally:
        b.fmi2FreeInstance(b.component)
    a.reset()
    solo = run_steps(a, vr, {"phi": 0.03}, 30, 1.0)[:, :2]
    assert np.array_equal(np.array(ra), solo)
    assert not np.array_equal(np.array(ra), np.array(rb))


def test_thousand_instantiate_free_cycles_keep_memory_bounded(kinetic):
    proc = psutil.Process()

    def cycle(n):
        for _ in range(n):
            s = kinetic.instantiate()
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
            kinetic.free_instance()

    cycle(50)
    before = proc.memory_info().rss
    cycle(1000)
    growth = proc.memory_info().rss - before
    assert growth < 4 * 1024 * 1024, f"RSS grew by {growth} bytes over 1000 cycles"


def test_fmu_state_rollback_and_serialization_are_bit_identical(kinetic):
    vr = kinetic.vr
    names = [vr[n] for n in ["n_star", "T_star", "dq2_star", "B"]]
    s = kinetic.instantiate()
    run_steps(s, vr, {"K": 3.0}, 5, 1.0)
    state = s.getFMUstate()
    blob = s.serializeFMUstate(state)
    s.doStep(currentCommunicationPoint=5.0, communicationStepSize=2.0)
    ahead = s.getReal(names)
    s.setFMUstate(state)
    s.doStep(currentCommunicationPoint=5.0, communicationStepSize=2.0)
    assert s.getReal(names) == ahead
    s.freeFMUstate(state)
    kinetic.free_instance()

    s = kinetic.instantiate()
    restored = s.deSerializeFMUstate(blob)
    s.setFMUstate(restored)
    s.doStep(currentCommunicationPoint=5.0, communicationStepSize=2.0)
    assert s.getReal(names) == ahead  # bit-identical floats
    s.freeFMUstate(restored)

    kinetic.log.clear()
    with pytest.raises(FMICallException):
        s.deSerializeFMUstate(blob[:-5])
    assert any("truncated or malformed" in m for m in kinetic.log.errors())


BAD_PARAMETERS = [
    ("phi", 0.0, "1e-12 <= phi <= 0.5"),
    ("phi", 0.6, "1e-12 <= phi <= 0.5"),
    ("phi", float("nan"), "not finite"),
    ("K", -1.0, "0 <= K"),
    ("K", float("inf"), "not finite"),
    ("E", 0.0, "1e-6 <= E"),
    ("E", 1e300, "E <= 1e12"),
    ("D", -0.1, "0 <= D"),
    ("C_dq", -1.0, "0 <= C_dq"),
    ("T0_star", 0.0, "1e-6 <= T0_star"),
    ("T0_star", -1.0, "1e-6 <= T0_star"),
    ("T0_star", 1e300, "T0_star <= 1e6"),
    ("rtol", 0.0, "rtol"),
    ("rtol", -1e-6, "rtol"),
    ("d0", 0.0, "1e-9 <= d0"),
]


@pytest.mark.parametrize("name,value,valid", BAD_PARAMETERS)
def test_bad_parameter_is_refused_with_a_logged_message(kinetic, name, value, valid):
    s = kinetic.instantiate()
    with pytest.raises(FMICallException):
        s.setReal([kinetic.vr[name]], [value])
    errors = kinetic.log.errors()
    assert errors, "no message logged"
    assert name in errors[-1] and valid in errors[-1], errors[-1]
    if math.isfinite(value):
        shown = re.search(rf"\b{name} = (\S+)", errors[-1])
        assert shown and float(shown.group(1)) == value, errors[-1]
    # Nothing was lost: the instance still initialises and steps with the default value.
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    kinetic.free_instance()
    kinetic.instantiate()  # and the library can instantiate again


def expect_error(kinetic, call, fragment):
    kinetic.log.clear()
    with pytest.raises(FMICallException):
        call()
    errors = kinetic.log.errors()
    assert errors and fragment in errors[-1], errors


def test_bad_calls_are_refused_with_a_logged_message(kinetic):
    vr = kinetic.vr
    s = kinetic.instantiate()
    expect_error(kinetic, lambda: s.setReal([9999], [1.0]), "unknown value reference 9999")
    expect_error(kinetic, lambda: s.setReal([vr["n"]], [1.0]), "not a parameter")
    expect_error(kinetic, lambda: s.setInteger([vr["variant"]], [3]), "not an item of Variant")
    s.setInteger([vr["variant"]], [VARIANTS["table"]])
    expect_error(kinetic, lambda: s.setInteger([vr["restitution"]], [2]), "restitution")
    expect_error(
        kinetic,
        lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0),
        "not allowed in instantiated",
    )
    s.setupExperiment(startTime=0.0, stopTime=10.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    expect_error(kinetic, lambda: s.setReal([vr["phi"]], [0.1]), "fixed")
    expect_error(
        kinetic,
        lambda: s.doStep(currentCommunicationPoint=3.0, communicationStepSize=1.0),
        "does not match the instance time",
    )
    expect_error(
        kinetic,
        lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.0),
        "communicationStepSize = 0",
    )
    expect_error(
        kinetic,
        lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=-1.0),
        "communicationStepSize = -1",
    )
    expect_error(
        kinetic,
        lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=11.0),
        "stop time",
    )
    # After all of that the instance still steps from t = 0 to the stop time.
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=10.0)
    assert all(math.isfinite(x) for x in s.getReal([vr["T"], vr["B"]]))


ENSKOG = {"auto": 1, "on": 2, "off": 3}


def test_enskog_switch_through_the_fmu(kinetic):
    """docs/kinetic-enskog.md: enskog (vr 31, appended) auto = on for integrals; on/off reach the
    library's right-hand side; on is refused with table; table is unaffected."""
    assert kinetic.vr["enskog"] == 31
    chi = (1 - 0.076 / 2) / (1 - 0.076) ** 3  # Carnahan-Starling at the default phi
    # Neutral, restitution-only cooling: the whole RHS scales by chi, so T_on(t) = T_off(chi t)
    # (without the contact-duration factor, which depends on chi through nu_E).
    base = {"K": 0.0, "aggregation": False, "rtol": 1e-11,
            "contact_duration": CONTACT_DURATION["off"]}
    stop = 5.0
    auto = simulate(base, stop_star=stop, points=5)
    on = simulate(dict(base, enskog=ENSKOG["on"]), stop_star=stop, points=5)
    off = simulate(dict(base, enskog=ENSKOG["off"]), stop_star=stop * chi, points=5)
    np.testing.assert_array_equal(auto["T_star"], on["T_star"])
    np.testing.assert_allclose(on["T_star"], off["T_star"], rtol=1e-8)
    assert on["T_star"][-1] < simulate(dict(base, enskog=ENSKOG["off"]), stop_star=stop,
                                       points=5)["T_star"][-1]
    # Charged and aggregating: the FMU equals the library with the same switch.
    for mode in ("on", "off"):
        res = simulate({"phi": 0.1, "K": 2.0, "enskog": ENSKOG[mode]}, stop_star=stop, points=5)
        ref = rust_trajectory({"phi": 0.1, "K": 2.0, "enskog": mode}, res["time"] / T_REF)
        for name in ["n_star", "T_star", "dq2_star", "B"]:
            np.testing.assert_allclose(res[name], ref[name], rtol=1e-10, atol=1e-300,
                                       err_msg=f"{mode} {name}")
    # table: auto and off are the paper's model, on is refused at initialisation.
    table = {"variant": VARIANTS["table"]}
    np.testing.assert_array_equal(
        simulate(table, stop_star=stop, points=5)["T_star"],
        simulate(dict(table, enskog=ENSKOG["off"]), stop_star=stop, points=5)["T_star"],
    )
    vr = kinetic.vr
    s = kinetic.instantiate()
    s.setInteger([vr["variant"]], [VARIANTS["table"]])
    expect_error(kinetic, lambda: s.setInteger([vr["enskog"]], [ENSKOG["on"]]), "enskog")
    expect_error(kinetic, lambda: s.setInteger([vr["enskog"]], [4]), "not an item of Enskog")


CONTACT_DURATION = {"auto": 1, "on": 2, "off": 3}


def test_contact_duration_switch_through_the_fmu(kinetic):
    """docs/kinetic-contact-duration.md: contact_duration (vr 47, appended) auto = on for
    integrals; on/off reach the library (on cools more slowly); on is refused with table."""
    assert kinetic.vr["contact_duration"] == 47
    base = {"K": 0.0, "aggregation": False}
    auto = simulate(base, stop_star=5.0, points=5)
    on = simulate(dict(base, contact_duration=CONTACT_DURATION["on"]), stop_star=5.0, points=5)
    off = simulate(dict(base, contact_duration=CONTACT_DURATION["off"]), stop_star=5.0, points=5)
    np.testing.assert_array_equal(auto["T_star"], on["T_star"])
    assert np.all(on["T_star"][1:] > off["T_star"][1:])
    # Charged and aggregating, on (the library's default) equals the library.
    res = simulate({"phi": 0.1, "K": 2.0, "contact_duration": CONTACT_DURATION["on"]},
                   stop_star=5.0, points=5)
    ref = rust_trajectory({"phi": 0.1, "K": 2.0}, res["time"] / T_REF)
    for name in ["n_star", "T_star", "dq2_star", "B"]:
        np.testing.assert_allclose(res[name], ref[name], rtol=1e-10, atol=1e-300, err_msg=name)
    vr = kinetic.vr
    s = kinetic.instantiate()
    s.setInteger([vr["variant"]], [VARIANTS["table"]])
    expect_error(kinetic, lambda: s.setInteger([vr["contact_duration"]],
                                               [CONTACT_DURATION["on"]]), "contact_duration")
    expect_error(kinetic, lambda: s.setInteger([vr["contact_duration"]], [4]),
                 "not an item of ContactDuration")


OBLIQUE_CONTACTS = {"auto": 1, "on": 2, "off": 3}


def test_oblique_contacts_switch_through_the_fmu(kinetic):
    """docs/kinetic-oblique-contacts.md: oblique_contacts (vr 49, appended) auto = on for
    integrals with the exact law; on/off reach the library (on cools more slowly); on is refused
    with table and with restitution = series."""
    assert kinetic.vr["oblique_contacts"] == 49
    base = {"K": 0.0, "aggregation": False}
    auto = simulate(base, stop_star=5.0, points=5)
    on = simulate(dict(base, oblique_contacts=OBLIQUE_CONTACTS["on"]), stop_star=5.0, points=5)
    off = simulate(dict(base, oblique_contacts=OBLIQUE_CONTACTS["off"]), stop_star=5.0, points=5)
    np.testing.assert_array_equal(auto["T_star"], on["T_star"])
    assert np.all(on["T_star"][1:] > off["T_star"][1:])
    # The series law has no contact dynamics: auto leaves it as it was (= off).
    series = dict(base, restitution=3)
    np.testing.assert_array_equal(
        simulate(series, stop_star=5.0, points=5)["T_star"],
        simulate(dict(series, oblique_contacts=OBLIQUE_CONTACTS["off"]), stop_star=5.0,
                 points=5)["T_star"],
    )
    vr = kinetic.vr
    for refused in ({"variant": VARIANTS["table"]}, {"restitution": 3}):
        s = kinetic.instantiate()
        for name, value in refused.items():
            s.setInteger([vr[name]], [value])
        expect_error(kinetic, lambda: s.setInteger([vr["oblique_contacts"]],
                                                   [OBLIQUE_CONTACTS["on"]]), "oblique_contacts")
    s = kinetic.instantiate()
    expect_error(kinetic, lambda: s.setInteger([vr["oblique_contacts"]], [4]),
                 "not an item of ObliqueContacts")


def test_finite_aggregate_outputs_equal_the_full_ones():
    # The kinetic model's gas never percolates: B_finite and dq2_finite_star (the MD's outputs
    # without a spanning cluster, docs/analysis-percolation.md) are B and dq2_star.
    res = simulate_fmu(fmu_path("ChargedGasKinetic"), stop_time=1.0, output_interval=0.05,
                       output=["B", "B_finite", "dq2_star", "dq2_finite_star"])
    assert np.array_equal(res["B"], res["B_finite"])
    assert np.array_equal(res["dq2_star"], res["dq2_finite_star"])
    assert res["B"][-1] > 0.0


INTEGRATOR = {"auto": 1, "rodas5p": 2}


def test_integrator_choice_through_the_fmu(kinetic):
    """docs/kinetic-integration.md: integrator (appended) auto = DOP853 while not stiff, Rodas5P
    while stiff; rodas5p = Rodas5P throughout. Both integrate the same model at rtol 1e-8: the
    default scene to t* = 1e4 and the stiff table scene at C_dq = 30 agree within 1e-6 (the
    Rodas5P runs' own error is ≈ 6e-9, docs/kinetic-work-precision-table.md); other values are
    refused."""
    assert kinetic.vr["integrator"] == 48
    for scene in [{}, {"variant": VARIANTS["table"], "C_dq": 30.0}]:
        auto = simulate(scene, points=100)
        rodas = simulate(dict(scene, integrator=INTEGRATOR["rodas5p"]), points=100)
        assert not np.array_equal(auto["T_star"], rodas["T_star"]), scene
        for name in ["n_star", "T_star", "dq2_star", "B"]:
            np.testing.assert_allclose(auto[name], rodas[name], rtol=1e-6, atol=1e-300,
                                       err_msg=f"{scene} {name}")
    s = kinetic.instantiate()
    expect_error(kinetic, lambda: s.setInteger([kinetic.vr["integrator"]], [3]),
                 "not an item of Integrator")
