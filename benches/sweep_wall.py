"""Wall time of a 400-point kinetic sweep on a 2-worker LocalCluster, and what it is made of.

    taskset -c 1 .venv/bin/python benches/sweep_wall.py [--side 20] [--workers 2] [--repeat 2]
        [--integrator auto rodas5p]

The grid is examples/sweep_kinetic.py's (phi 0.005 … 0.5 × K 0.05 … 20, log-spaced, side² points,
other parameters at their defaults); each run t* = 0 → 1e4 with 100 output times log-spaced from
t* = 0.01 (the issue's scene), recording B, n_star, d_star, no table file. For each variant:

1. sequential: the same runs in this process on one instance with fmi2Reset, through the helper's
   own run function (no Dask): the per-run cost;
2. the LocalCluster's start, the FMU sent to and extracted on the workers (once);
3. run_sweep on that cluster, `--repeat` times (the FMU already on the workers).

Prints each time with the load average. Pinned to one core (taskset -c 1) the workers share it, so
the sweep's wall is then about the sequential cost plus Dask's overhead; on free cores it would
be about sequential / workers plus that overhead.
"""

import argparse
import os
import pathlib
import statistics
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "examples"))
import chargedgas_sweep as cs  # noqa: E402

FMU = str(ROOT / "fmu" / "ChargedGasKinetic.fmu")
OUTPUTS = ["B", "n_star", "d_star"]


def load():
    return "load average " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def sequential(runs, t_star):
    model = cs._Model(FMU)
    params = list(runs[0])
    plugin = cs.FMUPlugin(FMU)
    plugin.setup()
    spec = {"t_star": t_star, "times": None, "t_ref_vr": model.vars["t_ref"].valueReference,
            "refs": model.output_refs(["t_star"] + OUTPUTS)}
    setters = model.setters(params)
    costs = []
    try:
        for r in runs:
            values = [model.normalise(n, r[n]) for n in params]
            t0 = time.perf_counter()
            status, err, _ = cs._run_one(plugin, setters, values, spec)
            costs.append(time.perf_counter() - t0)
            assert status == "ok", err
    finally:
        plugin.teardown()
    return costs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--variants", nargs="+", default=["integrals", "table"])
    ap.add_argument("--integrator", nargs="+", default=["auto"], choices=["auto", "rodas5p"],
                    help="the kinetic FMU's integrator parameter; several: each in turn")
    args = ap.parse_args()
    t_star = np.logspace(-2, 4, 100).tolist()
    phis = np.geomspace(0.005, 0.5, args.side).tolist()
    ks = np.geomspace(0.05, 20.0, args.side).tolist()
    cpus = sorted(os.sched_getaffinity(0))
    print(f"{os.cpu_count()} CPUs, this process on {cpus}; {load()}")

    grids = {f"{v}, {i}": cs.grid(phi=phis, K=ks, variant=v, integrator=[i])
             for v in args.variants for i in args.integrator}
    for v, runs in grids.items():
        c = sequential(runs, t_star)
        print(f"sequential {v}: {len(runs)} runs {sum(c):.2f} s, per run mean {1e3 * statistics.mean(c):.1f} ms, "
              f"median {1e3 * statistics.median(c):.1f} ms, max {1e3 * max(c):.1f} ms; {load()}")

    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)
    print(f"LocalCluster of {args.workers} workers started: {time.perf_counter() - t0:.2f} s; {load()}")
    try:
        for v, runs in grids.items():
            for i in range(args.repeat):
                res = cs.run_sweep(FMU, runs, t_star=t_star, outputs=OUTPUTS, client=client,
                                   progress=False)
                assert res.failed == 0
                sent = (f"FMU sent and extracted {res.setup_s:.2f} s (extraction "
                        f"{', '.join(f'{x:.2f}' for x in res.extract_s)} s per worker), "
                        if res.extract_s else "")
                print(f"sweep {v} #{i + 1}: {len(runs)} runs on {args.workers} workers, wall "
                      f"{res.wall_s:.2f} s ({sent}runs {res.run_s:.2f} s summed over workers); {load()}")
    finally:
        client.close()
        cluster.close()


if __name__ == "__main__":
    main()
