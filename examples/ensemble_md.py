"""An MD seed ensemble on Dask: one small scene of ChargedGasMD.fmu run with several seeds, the
mean ± standard error of n*, T*, <dq^2>*, B and d* over the seeds against the kinetic model's
curve (both variants) for the same start values.

    .venv/bin/python examples/ensemble_md.py [--N 2000] [--seeds 4] [--stop 30] [--C_dq 0.1]
        [--workers 2 | --scheduler tcp://host:8786] [--resume] [--out examples/out]

Writes, under --out: ensemble_md.png, ensemble_md.csv (per output time: the seeds' mean and
standard error of each quantity, the kinetic values) and the tidy table of the MD runs,
ensemble_md_runs.csv (+ .json), which --resume continues. Each MD instance runs with threads = 1
(one per worker; the MD's results are bit-identical for any thread count). The standard error is
the seeds' sample standard deviation / sqrt(seeds).
"""

import argparse
import csv
import math
import pathlib
import time

import numpy as np

import chargedgas_sweep as cs

ROOT = pathlib.Path(__file__).resolve().parents[1]
QUANTITIES = [("n_star", "n* (aggregates per d0³)"), ("T_star", "T* (m0 v_ref²)"),
              ("dq2_star", "⟨δq²⟩* (q_ref²)"), ("B", "Bjerrum number B"), ("d_star", "d* (d0)")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=2000, help="MD monomers")
    ap.add_argument("--seeds", type=int, default=4, help="seeds 1 … SEEDS")
    ap.add_argument("--stop", type=float, default=30.0, help="final reduced time t*")
    ap.add_argument("--points", type=int, default=20, help="log-spaced output times from t* = 0.1")
    ap.add_argument("--phi", type=float, default=0.076)
    ap.add_argument("--K", type=float, default=1.0)
    ap.add_argument("--C_dq", type=float, default=0.1)
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    ap.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    ap.add_argument("--resume", action="store_true", help="continue ensemble_md_runs.csv")
    ap.add_argument("--out", default=str(ROOT / "examples" / "out"))
    args = ap.parse_args()
    if args.seeds < 2:
        ap.error("a standard error needs at least 2 seeds")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    shared = {"phi": args.phi, "K": args.K, "C_dq": args.C_dq}
    t_star = np.geomspace(0.1, args.stop, args.points).tolist()
    names = [q for q, _ in QUANTITIES]

    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    if args.scheduler:
        client, cluster = Client(args.scheduler), None
        client.upload_file(cs.__file__)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        md_runs = cs.ensemble(dict(shared, N=args.N, threads=1), range(1, args.seeds + 1))
        md = cs.run_sweep(str(ROOT / "fmu" / "ChargedGasMD.fmu"), md_runs, t_star=t_star,
                          outputs=names, table=out / "ensemble_md_runs.csv", client=client,
                          resume=args.resume)
        kin = cs.run_sweep(str(ROOT / "fmu" / "ChargedGasKinetic.fmu"),
                           cs.grid(**shared, variant=["integrals", "table"]),
                           t_star=np.geomspace(0.1, args.stop, 200).tolist(), outputs=names,
                           client=client, progress=False)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - t0
    for e in md.errors() + kin.errors():
        print(f"failed: {e}")
    seeds = cs.runs_of(md.ok_rows(), list(md_runs[0]))
    if len(seeds) < 2:
        raise SystemExit(f"only {len(seeds)} MD run(s) succeeded: no standard error")
    ts = np.array([r["t_star"] for r in next(iter(seeds.values()))])
    stack = {q: np.array([[r[q] for r in rows] for rows in seeds.values()]) for q in names}
    mean = {q: v.mean(axis=0) for q, v in stack.items()}
    sem = {q: v.std(axis=0, ddof=1) / math.sqrt(len(seeds)) for q, v in stack.items()}
    curves = cs.runs_of(kin.ok_rows(), list(shared) + ["variant"])

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 5, figsize=(21, 4.2))
    for ax, (q, label) in zip(axes, QUANTITIES):
        for (*_, variant), rows in curves.items():
            ax.plot([r["t_star"] for r in rows[1:]], [r[q] for r in rows[1:]],
                    "-" if variant == "integrals" else ":", color="k" if variant == "integrals" else "0.5",
                    label=f"kinetic ({variant})")
        m, e = mean[q][1:], sem[q][1:]
        ax.fill_between(ts[1:], m - e, m + e, color="C1", alpha=0.35, lw=0,
                        label="MD mean ± standard error")
        ax.plot(ts[1:], m, "o-", color="C1", ms=3, lw=1)
        ax.set_xscale("log")
        if q != "B":
            ax.set_yscale("log")
        ax.set_xlabel("t*")
        ax.set_title(label)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"ChargedGasMD, N = {args.N}, {len(seeds)} seeds, against ChargedGasKinetic "
                 f"(φ = {args.phi}, K = {args.K}, C_Δq = {args.C_dq}, other parameters at defaults)")
    fig.tight_layout()
    fig.savefig(out / "ensemble_md.png", dpi=90)

    kin_at = {v: {q: np.interp(np.log(ts[1:]), np.log([r["t_star"] for r in rows[1:]]),
                               [r[q] for r in rows[1:]]) for q in names}
              for (*_, v), rows in curves.items()}
    with open(out / "ensemble_md.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_star"] + [f"{q}_{s}" for q in names for s in ("mean", "sem")]
                   + [f"{q}_kinetic_integrals" for q in names])
        for i in range(1, len(ts)):
            w.writerow([f"{ts[i]:.6g}"] + [f"{x:.6g}" for q in names for x in (mean[q][i], sem[q][i])]
                       + [f"{kin_at['integrals'][q][i - 1]:.6g}" for q in names])
    print(f"{'t*':>8s}" + "".join(f" {q + ' MD':>19s} {'kinetic':>9s}" for q in names))
    for i in range(1, len(ts), max(1, len(ts) // 8)):
        print(f"{ts[i]:8.3g}" + "".join(
            f" {mean[q][i]:9.4g} ± {sem[q][i]:7.2g} {kin_at['integrals'][q][i - 1]:9.4g}" for q in names))
    print(f"{md.computed} MD runs computed ({md.skipped} from the table), {md.failed} failed; "
          f"MD runs {md.run_s:.1f} s summed over workers; whole script {wall:.1f} s")
    print(f"wrote {out / 'ensemble_md.png'} and {out / 'ensemble_md.csv'}")


if __name__ == "__main__":
    main()
