"""Neutral cooling (K = 0) through both FMUs: the MD against the kinetic `integrals` variant as
shipped (Enskog χ, the contact-duration factor of docs/kinetic-contact-duration.md and the
oblique-contact restitution of docs/kinetic-oblique-contacts.md), with the head-on restitution
law instead, with χ only, and dilute (none of them); prints T* and the time to T0/2, mean ± standard error over
the MD seeds, and each kinetic variant's deviation from the MD mean (issue 11 item 2's target).

    .venv/bin/python examples/neutral_cooling_vs_md.py [--N 5000] [--seeds 1 2 3] [--stop 10]

Needs fmu/*.fmu (./examples/build_fmus.sh). The MD runs one thread per seed, in turn, and its
T*(t*) is kept in docs/data/neutral_md_N{N}_seed{S}.csv: a later call with the same N, seed and
a stop inside the file reuses it (the kinetic side is milliseconds), `--rerun-md` runs it again.
"""

import argparse
import csv
import os

import numpy as np

from kinetic_demo import ROOT, run

# Kinetic variants: enskog, contact_duration and oblique_contacts (2 on, 3 off).
VARIANTS = {
    "shipped": {"enskog": 2, "contact_duration": 2, "oblique_contacts": 2},
    "head-on": {"enskog": 2, "contact_duration": 2, "oblique_contacts": 3},
    "chi only": {"enskog": 2, "contact_duration": 3, "oblique_contacts": 3},
    "dilute": {"enskog": 3, "contact_duration": 3, "oblique_contacts": 3},
}


def half_time(t, temp):
    """First time T falls to T(0)/2, by linear interpolation of ln T between output points."""
    target = np.log(temp[0] / 2)
    ln = np.log(temp)
    k = int(np.argmax(ln <= target))
    if ln[k] > target:
        return np.nan
    return t[k - 1] + (t[k] - t[k - 1]) * (ln[k - 1] - target) / (ln[k - 1] - ln[k])


def md_trace(n, seed, t_star, rerun):
    """The MD's T* at t = 0 and at `t_star` for N = n and `seed`, from its CSV when it covers
    `t_star` on the same output grid, otherwise run through the FMU and written there."""
    path = ROOT / "docs" / "data" / f"neutral_md_N{n}_seed{seed}.csv"
    if path.exists() and not rerun:
        with open(path) as f:
            rows = [(float(r["t_star"]), float(r["T_star"])) for r in csv.DictReader(f)]
        t_file = np.array([r[0] for r in rows])
        k = len(t_star) + 1
        if len(t_file) >= k and np.allclose(t_file[1:k], t_star, rtol=0, atol=1e-9):
            return np.array([r[1] for r in rows[:k]])
    temp = run(str(ROOT / "fmu" / "ChargedGasMD.fmu"),
               {"phi": 0.076, "K": 0.0, "N": n, "seed": seed, "threads": 1}, t_star)["T_star"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_star", "T_star"])
        for t, v in zip(np.concatenate([[0.0], t_star]), temp):
            w.writerow([f"{t:.4f}", repr(float(v))])
    return temp


def mean_sem(x):
    x = np.asarray(x, dtype=float)
    sem = x.std(axis=0, ddof=1) / np.sqrt(len(x)) if len(x) > 1 else np.zeros_like(x[0])
    return x.mean(axis=0), sem


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=5000, help="MD monomers")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--stop", type=float, default=10.0, help="final reduced time t*")
    ap.add_argument("--counts", action="store_true",
                    help="also the MD's collision counts against Enskog's and Boltzmann's rate")
    ap.add_argument("--rerun-md", action="store_true",
                    help="run the MD even where docs/data holds its trace")
    args = ap.parse_args()
    shared = {"phi": 0.076, "K": 0.0}
    # Output every t* = 0.05: the half time is interpolated between these points.
    t_star = np.arange(1, int(round(args.stop / 0.05)) + 1) * 0.05
    t_all = np.concatenate([[0.0], t_star])
    kin = {
        name: run(str(ROOT / "fmu" / "ChargedGasKinetic.fmu"), dict(shared, **sv), t_star)["T_star"]
        for name, sv in VARIANTS.items()
    }
    md = [md_trace(args.N, s, t_star, args.rerun_md) for s in args.seeds]
    t_mean, t_sem = mean_sem(md)
    h_mean, h_sem = mean_sem([half_time(t_all, m) for m in md])
    print(f"N = {args.N}, seeds {args.seeds}, load average {os.getloadavg()}")
    print(f"{'':>14s} {'MD mean':>9s} {'+- s.e.':>8s} "
          + " ".join(f"{name + '/MD-1':>15s}" for name in VARIANTS))
    picks = [t for t in (1.0, 2.0, 5.0) if t < args.stop] + [args.stop]
    for t in picks:
        i = int(np.argmin(np.abs(t_all - t)))
        print(f"{'T* at t* = ' + format(t, 'g'):>14s} {t_mean[i]:9.5f} {t_sem[i]:8.5f} "
              + " ".join(f"{kin[name][i] / t_mean[i] - 1:+15.4f}" for name in VARIANTS))
    print(f"{'t*(T0/2)':>14s} {h_mean:9.4f} {h_sem:8.4f} "
          + " ".join(f"{half_time(t_all, kin[name]) / h_mean - 1:+15.4f}" for name in VARIANTS))
    print("(relative s.e. of the MD mean: T at the last time "
          f"{t_sem[-1] / t_mean[-1]:.4f}, half time {h_sem / h_mean:.4f})")
    if not args.counts:
        return
    # Collision counts against Enskog's and Boltzmann's rate N/2 · 4nχ√π ∫√T dt with the MD's
    # own T(t) (output every t* = 0.1).
    from fmpy import simulate_fmu

    n, chi = 6 * 0.076 / np.pi, (1 - 0.038) / (1 - 0.076) ** 3
    for s in args.seeds:
        r = simulate_fmu(str(ROOT / "fmu" / "ChargedGasMD.fmu"), stop_time=args.stop * 4.78e-3,
                         output_interval=0.1 * 4.78e-3,
                         start_values=dict(shared, N=args.N, seed=s, threads=1),
                         output=["T_star", "collisions", "t_star"])
        integral = np.trapezoid(np.sqrt(np.asarray(r["T_star"])), np.asarray(r["t_star"]))
        count = float(r["collisions"][-1])
        rate = args.N / 2 * 4 * n * np.sqrt(np.pi) * integral
        print(f"seed {s}: {count:.0f} collisions by t* = {args.stop:g}; / Enskog "
              f"{count / (chi * rate):.3f}, / Boltzmann {count / rate:.3f}")


if __name__ == "__main__":
    main()
