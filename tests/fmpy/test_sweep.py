"""examples/chargedgas_sweep.py on a 2-worker LocalCluster: a kinetic grid and an MD seed pair
against direct simulate_fmu runs, bit for bit; t_ref read per run; a failing point recorded with
its message while the others complete; resume computing only the missing runs; a scheduler
reached by address with a worker started elsewhere."""

import csv
import json
import os
import pathlib
import subprocess
import sys
import time

import distributed
import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "examples"))
import chargedgas_sweep as cs  # noqa: E402

T_REF = 4.78e-3
KIN_OUT = ["n_star", "T_star", "dq2_star", "B", "d_star", "n", "d"]


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def direct(name, start_values, h, n, outputs):
    """simulate_fmu with n communication steps of h seconds, as a dict of arrays."""
    res = simulate_fmu(fmu_path(name), stop_time=n * h, output_interval=h,
                       start_values=start_values, output=["t_star"] + outputs)
    return {k: res[k] for k in res.dtype.names}


def assert_run_equals(rows, ref, outputs):
    assert [r["status"] for r in rows] == ["ok"] * len(ref["time"])
    for col in ["time", "t_star"] + outputs:
        got = np.array([r[col] for r in rows], dtype=float)
        assert np.array_equal(got, ref[col]), (col, got, ref[col])


def test_kinetic_grid_and_md_seeds_match_simulate_fmu_bit_for_bit(client, tmp_path):
    runs = cs.grid(phi=[0.03, 0.076, 0.15, 0.3, 0.45], K=[0.0, 2.0],
                   variant=["integrals", "table"])
    assert len(runs) == 20
    h, n = 50 * T_REF, 20  # t* = 0 ... 1000
    res = cs.run_sweep(fmu_path("ChargedGasKinetic"), runs, times=[k * h for k in range(1, n + 1)],
                       outputs=KIN_OUT, table=tmp_path / "kin.csv", client=client, batch_size=3,
                       progress=False)
    assert (res.computed, res.skipped, res.failed) == (20, 0, 0)
    assert len(res.rows) == 20 * (n + 1)
    assert cs.read_table(tmp_path / "kin.csv") == res.rows  # the file reads back to the same bits
    by_run = cs.runs_of(res.rows, ["phi", "K", "variant"])
    assert list(by_run) == [(r["phi"], r["K"], r["variant"]) for r in runs]  # grid order
    for r in runs:
        ref = direct("ChargedGasKinetic", dict(r, variant={"integrals": 1, "table": 2}[r["variant"]]),
                     h, n, KIN_OUT)
        assert_run_equals(by_run[(r["phi"], r["K"], r["variant"])], ref, KIN_OUT)
    # The sweep is not trivially constant: B differs across the grid at the end.
    assert len({rows[-1]["B"] for rows in by_run.values()}) > 10

    md_out = ["n_star", "T_star", "dq2_star", "B", "N_agg"]
    seeds = cs.ensemble({"N": 300, "C_dq": 0.1, "threads": 1}, [11, 12])
    res = cs.run_sweep(fmu_path("ChargedGasMD"), seeds, times=[k * T_REF for k in range(1, 4)],
                       outputs=md_out, client=client, progress=False)
    assert (res.computed, res.failed) == (2, 0)
    by_seed = cs.runs_of(res.rows, ["N", "C_dq", "threads", "seed"])
    for s in seeds:
        ref = direct("ChargedGasMD", s, T_REF, 3, md_out)
        assert_run_equals(by_seed[tuple(s.values())], ref, md_out)
    a, b = by_seed.values()
    assert a[-1]["T_star"] != b[-1]["T_star"]  # the seed matters


def test_reduced_output_times_use_each_runs_own_t_ref(client):
    t_star = [0.5, 5.0, 50.0]
    d0s = [4.78e-3, 2e-3]
    res = cs.run_sweep(fmu_path("ChargedGasKinetic"), cs.grid(d0=d0s, v_ref=[1.0, 0.25]),
                       t_star=t_star, outputs=["B"], client=client, progress=False)
    assert res.failed == 0
    for (d0, v_ref), rows in cs.runs_of(res.rows, ["d0", "v_ref"]).items():
        t_ref = simulate_fmu(fmu_path("ChargedGasKinetic"), stop_time=1e-9, output=["t_ref"],
                             start_values={"d0": d0, "v_ref": v_ref})["t_ref"][0]
        assert t_ref == pytest.approx(d0 / v_ref, rel=1e-14)
        assert [r["time"] for r in rows] == [0.0] + [ts * t_ref for ts in t_star]
        np.testing.assert_allclose([r["t_star"] for r in rows[1:]], t_star, rtol=1e-12)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_a_failing_point_is_recorded_and_a_rerun_computes_only_what_is_missing(client, tmp_path):
    fmu = fmu_path("ChargedGasKinetic")
    table = tmp_path / "sweep.csv"
    kw = dict(times=[k * 20 * T_REF for k in range(1, 6)], outputs=["B", "n_star"], table=table,
              client=client, progress=False)
    # One batch: the failing point and the points after it share one worker's instance.
    runs = cs.grid(phi=[0.05, 0.7, 0.1, 0.2])
    res = cs.run_sweep(fmu, runs, batch_size=4, **kw)
    assert (res.computed, res.failed) == (4, 1)
    [bad] = res.errors()
    assert bad["phi"] == 0.7 and bad["time"] is None and bad["B"] is None
    assert "phi = 0.7" in bad["error"] and "<= phi <= 0.5" in bad["error"], bad  # the FMU's log
    for phi in [0.05, 0.1, 0.2]:
        ref = direct("ChargedGasKinetic", {"phi": phi}, 20 * T_REF, 5, ["B", "n_star"])
        assert_run_equals(cs.runs_of(res.rows, ["phi"])[(phi,)], ref, ["B", "n_star"])
    meta = json.loads(pathlib.Path(str(table) + ".json").read_text())
    assert meta["parameters"] == ["phi"] and meta["fmu_sha256"] == cs._sha256(fmu)

    # An interrupted sweep: the rows of phi = 0.1 are lost, phi = 0.2 has two rows and a cut
    # line; the grid also gains a point.
    before = read_csv(table)
    kept = [r for r in before if r["phi"] in ("0.05", "0.7")]
    with open(table, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(before[0]))
        w.writeheader()
        w.writerows(kept + [r for r in before if r["phi"] == "0.2"][:2])
        f.write("0.2,ok,0.3")
    res = cs.run_sweep(fmu, runs + [{"phi": 0.3}], **kw)
    assert (res.computed, res.skipped, res.failed) == (3, 2, 0)
    after = read_csv(table)
    assert [r for r in after if r["phi"] in ("0.05", "0.7")] == kept  # untouched
    for phi in ("0.1", "0.2"):
        assert [r for r in after if r["phi"] == phi] == [r for r in before if r["phi"] == phi]
    assert [r["phi"] for r in after] == ["0.05"] * 6 + ["0.7"] + ["0.1"] * 6 + ["0.2"] * 6 + ["0.3"] * 6
    assert cs.read_table(table) == res.rows

    # Nothing missing: no cluster work at all; retry_failed runs the failed point alone.
    res = cs.run_sweep(fmu, runs, **kw)
    assert (res.computed, res.skipped) == (0, 4) and res.cluster_s == 0 and res.setup_s == 0
    res = cs.run_sweep(fmu, runs, retry_failed=True, **kw)
    assert (res.computed, res.failed) == (1, 1) and res.errors()[0]["phi"] == 0.7

    # A table made with other outputs is not resumed into.
    with pytest.raises(ValueError, match="outputs"):
        cs.run_sweep(fmu, runs, **dict(kw, outputs=["B"]))


def _batch_that_fails_on_phi_0_3(plugin_name, setters, batch, spec):
    if any(values[0] == 0.3 for _, values in batch):
        raise RuntimeError("worker lost")
    return cs._run_batch(plugin_name, setters, batch, spec)


def test_a_batch_whose_task_fails_is_recorded_and_the_others_complete(client, monkeypatch):
    """A task that raises (as a batch whose worker keeps dying does, KilledWorker): every run of
    that batch becomes an error row with the reason, the other batches complete."""
    monkeypatch.setattr(cs, "_run_batch", _batch_that_fails_on_phi_0_3)
    runs = cs.grid(phi=[0.05, 0.1, 0.2, 0.3])
    res = cs.run_sweep(fmu_path("ChargedGasKinetic"), runs, times=[10 * T_REF], outputs=["B"],
                       client=client, batch_size=2, progress=False)
    assert (res.computed, res.failed) == (4, 2)
    assert [e["phi"] for e in res.errors()] == [0.2, 0.3]
    assert all("RuntimeError: worker lost" in e["error"] for e in res.errors())
    assert [r["phi"] for r in res.ok_rows()] == [0.05, 0.05, 0.1, 0.1]


def test_a_scheduler_by_address_with_a_worker_started_elsewhere(tmp_path):
    """A scheduler and a worker as separate processes whose working directory does not hold the
    module: the helper uploads itself and ships the FMU's bytes."""
    dask = pathlib.Path(sys.executable).with_name("dask")
    sched_file = tmp_path / "scheduler.json"
    env = dict(os.environ, PYTHONPATH="")
    procs = [subprocess.Popen([str(dask), "scheduler", "--no-dashboard", "--port", "0",
                               "--scheduler-file", str(sched_file)], cwd=tmp_path, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(300):
            if sched_file.exists() and sched_file.stat().st_size > 0:
                break
            time.sleep(0.05)
        address = json.loads(sched_file.read_text())["address"]
        procs.append(subprocess.Popen([str(dask), "worker", address, "--nworkers", "1",
                                       "--nthreads", "1", "--no-dashboard"], cwd=tmp_path,
                                      env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))
        with distributed.Client(address) as c:
            c.wait_for_workers(1, timeout=60)
        runs = cs.grid(phi=[0.05, 0.1], K=[1.0])
        res = cs.run_sweep(fmu_path("ChargedGasKinetic"), runs, times=[10 * T_REF, 20 * T_REF],
                           outputs=["B"], scheduler=address, progress=False)
        assert (res.computed, res.failed) == (2, 0)
        for r in runs:
            ref = direct("ChargedGasKinetic", r, 10 * T_REF, 2, ["B"])
            assert_run_equals(cs.runs_of(res.rows, ["phi", "K"])[(r["phi"], r["K"])], ref, ["B"])
        # A second sweep uploads (reloads) the module on the worker that keeps its instance:
        # the FMU's messages still reach the table.
        res = cs.run_sweep(fmu_path("ChargedGasKinetic"), cs.grid(phi=[0.9, 0.05], K=[1.0]),
                           times=[10 * T_REF], outputs=["B"], scheduler=address, progress=False)
        assert (res.computed, res.failed) == (2, 1)
        assert "<= phi <= 0.5" in res.errors()[0]["error"], res.errors()
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
