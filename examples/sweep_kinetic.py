"""A (phi, K) map of the kinetic model on Dask: for each point and each variant (integrals,
table), the peak Bjerrum number B_max, the time of the peak, the time at which n has halved and
the aggregate size d at t* = 1e4, as heat maps.

    .venv/bin/python examples/sweep_kinetic.py [--side 20] [--variants integrals table]
        [--workers 2 | --scheduler tcp://host:8786] [--resume] [--out examples/out]

Writes, under --out: sweep_kinetic_<variant>.png (four heat maps), sweep_kinetic.csv (one row per
point and variant: the four numbers) and the tidy tables of the runs,
sweep_kinetic_<variant>_runs.csv (+ .json), which --resume continues (an interrupted map
recomputes only its missing points). Prints the wall time of each variant's sweep with its parts.

Each run steps t* = 0 → 1e4 through 20 log-spaced output times per decade from t* = 0.01; the
time of B_max is refined by a parabola in log t* through the grid maximum and its neighbours, the
halving time of n interpolated linearly in log t* (blank where n has not halved by t* = 1e4).
"""

import argparse
import csv
import math
import pathlib
import sys
import time

import numpy as np

import chargedgas_sweep as cs

ROOT = pathlib.Path(__file__).resolve().parents[1]
VARIANTS = ("integrals", "table")
QUANTITIES = [
    ("B_max", "peak Bjerrum number B_max", False),
    ("t_B_max", "t* of B_max", True),
    ("t_n_half", "t* at which n has halved", True),
    ("d_final", "d* at t* = 1e4", False),
]


def t_star_grid(per_decade=20, first=-2, last=4):
    return np.logspace(first, last, per_decade * (last - first) + 1)[1:].tolist()


def summarise(rows):
    """The four numbers of one run from its rows (time order, the first at t* = 0)."""
    t = np.array([r["t_star"] for r in rows])
    b = np.array([r["B"] for r in rows])
    n = np.array([r["n_star"] for r in rows])
    k = int(np.argmax(b))
    t_peak = t[k]
    if 1 < k < len(t) - 1:  # parabola through (log t, B) at k-1, k, k+1
        x = np.log(t[k - 1:k + 2])
        c = np.polyfit(x, b[k - 1:k + 2], 2)
        if c[0] < 0:
            t_peak = float(np.exp(np.clip(-c[1] / (2 * c[0]), x[0], x[2])))
    below = np.nonzero(n <= 0.5 * n[0])[0]
    if len(below) and below[0] > 1:
        j = below[0]
        f = (math.log(0.5 * n[0]) - math.log(n[j - 1])) / (math.log(n[j]) - math.log(n[j - 1]))
        t_half = math.exp(math.log(t[j - 1]) + f * (math.log(t[j]) - math.log(t[j - 1])))
    else:
        t_half = math.nan
    return {"B_max": float(b[k]), "t_B_max": float(t_peak), "t_n_half": t_half,
            "d_final": float(rows[-1]["d_star"])}


def plot(variant, phis, ks, summary, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    for ax, (key, label, log) in zip(axes.flat, QUANTITIES):
        z = np.array([[summary[(p, k)][key] for p in phis] for k in ks])
        finite = z[np.isfinite(z)]
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("φ")
        ax.set_ylabel("K")
        if not finite.size:
            ax.set_xlim(phis[0], phis[-1])
            ax.set_ylim(ks[0], ks[-1])
            ax.text(0.5, 0.5, "at no point by t* = 1e4", transform=ax.transAxes, ha="center")
            ax.set_title(label, fontsize=9)
            continue
        norm = mcolors.LogNorm(vmin=finite.min(), vmax=finite.max()) if log else None
        cmap = plt.get_cmap("viridis").copy()
        cmap.set_bad("0.85")
        m = ax.pcolormesh(phis, ks, np.ma.masked_invalid(z), shading="nearest", norm=norm,
                          cmap=cmap)
        fig.colorbar(m, ax=ax)
        blank = int(np.sum(~np.isfinite(z)))
        note = f" (grey: not by t* = 1e4, {blank} points)" if blank else ""
        if key == "t_B_max" and np.any(z >= 1e4 * (1 - 1e-12)):
            note = " (1e4: B still rising at the end)"
        ax.set_title(label + note, fontsize=9)
    fig.suptitle(f"ChargedGasKinetic, variant {variant}: {len(phis)} × {len(ks)} points "
                 f"(other parameters at their defaults)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=str(ROOT / "fmu" / "ChargedGasKinetic.fmu"))
    ap.add_argument("--side", type=int, default=20, help="points along phi and along K")
    ap.add_argument("--phi", type=float, nargs=2, default=[0.005, 0.5], help="phi range (log)")
    ap.add_argument("--K", type=float, nargs=2, default=[0.05, 20.0], help="K range (log)")
    ap.add_argument("--variants", nargs="+", choices=VARIANTS, default=list(VARIANTS))
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    ap.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    ap.add_argument("--resume", action="store_true", help="continue the tables under --out")
    ap.add_argument("--out", default=str(ROOT / "examples" / "out"))
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    phis = np.geomspace(*args.phi, args.side).tolist()
    ks = np.geomspace(*args.K, args.side).tolist()

    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    if args.scheduler:
        client, cluster = Client(args.scheduler), None
        client.upload_file(cs.__file__)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    cluster_s = time.perf_counter() - t0
    print(f"cluster: {sum(client.nthreads().values())} worker threads, started in {cluster_s:.2f} s")
    summary_rows = []
    try:
        for variant in args.variants:
            runs = cs.grid(phi=phis, K=ks, variant=variant)
            res = cs.run_sweep(args.fmu, runs, t_star=t_star_grid(), outputs=["B", "n_star", "d_star"],
                               table=out / f"sweep_kinetic_{variant}_runs.csv", client=client,
                               resume=args.resume)
            line = f"{variant}: {len(runs)} points, {res.computed} computed, {res.failed} failed, "
            if res.computed:
                sent = (f", of which extraction {', '.join(f'{x:.2f}' for x in res.extract_s)} s "
                        f"per worker" if res.extract_s else ", there already")
                line += (f"wall {res.wall_s:.2f} s (FMU to the workers {res.setup_s:.2f} s{sent}; runs "
                         f"{res.run_s:.2f} s summed over workers, "
                         f"{1e3 * res.run_s / res.computed:.1f} ms per run)")
            else:
                line += f"all from the table, {res.wall_s:.2f} s"
            print(line)
            for e in res.errors()[:5]:
                print(f"  failed: phi = {e['phi']}, K = {e['K']}: {e['error']}")
            summary = {}
            for (phi, k, _), rows in cs.runs_of(res.ok_rows(), ["phi", "K", "variant"]).items():
                summary[(phi, k)] = summarise(rows)
            nan = dict.fromkeys([q for q, _, _ in QUANTITIES], math.nan)
            summary = {(p, k): summary.get((p, k), nan) for p in phis for k in ks}
            plot(variant, phis, ks, summary, out / f"sweep_kinetic_{variant}.png")
            summary_rows += [dict(variant=variant, phi=repr(p), K=repr(k),
                                  **{q: f"{v[q]:.6g}" for q, _, _ in QUANTITIES})
                             for (p, k), v in summary.items()]
            print(f"wrote {out / f'sweep_kinetic_{variant}.png'}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    with open(out / "sweep_kinetic.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["variant", "phi", "K"] + [q for q, _, _ in QUANTITIES])
        w.writeheader()
        w.writerows(summary_rows)
    print(f"wrote {out / 'sweep_kinetic.csv'}")


if __name__ == "__main__":
    sys.exit(main())
