"""Neutral cooling (K = 0) through both FMUs: the MD against the kinetic `integrals` variant with
and without the Enskog contact value (docs/kinetic-enskog.md); prints T* and the ratios.

    .venv/bin/python examples/neutral_cooling_vs_md.py [--N 1000] [--seeds 1 2 3] [--stop 10]

Needs fmu/*.fmu (./examples/build_fmus.sh). The MD runs one thread per seed, in turn.
"""

import argparse
import os

import numpy as np

from kinetic_demo import ROOT, run


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=1000, help="MD monomers")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--stop", type=float, default=10.0, help="final reduced time t*")
    args = ap.parse_args()
    shared = {"phi": 0.076, "K": 0.0}
    t_star = np.array([t for t in (0.25, 0.5, 1.0, 2.0, 3.0, 5.0, 7.0) if t < args.stop]
                      + [args.stop])
    kin = {
        mode: run(str(ROOT / "fmu" / "ChargedGasKinetic.fmu"), dict(shared, enskog=code), t_star)
        for mode, code in (("on", 2), ("off", 3))
    }
    md = [
        run(str(ROOT / "fmu" / "ChargedGasMD.fmu"),
            dict(shared, N=args.N, seed=s, threads=1), t_star)["T_star"]
        for s in args.seeds
    ]
    md = np.array(md)
    mean, sem = md.mean(axis=0), md.std(axis=0, ddof=1) / np.sqrt(len(md)) if len(md) > 1 else 0
    print(f"N = {args.N}, seeds {args.seeds}, load average {os.getloadavg()}")
    print(f"{'t*':>6s} {'T* MD':>10s} {'+-':>8s} {'kin on':>10s} {'kin off':>10s} "
          f"{'on/MD-1':>8s} {'off/MD-1':>9s}")
    for i, t in enumerate([0.0, *t_star]):
        e = sem[i] if np.ndim(sem) else 0.0
        print(f"{t:6.3g} {mean[i]:10.5g} {e:8.2g} {kin['on']['T_star'][i]:10.5g} "
              f"{kin['off']['T_star'][i]:10.5g} {kin['on']['T_star'][i] / mean[i] - 1:+8.3f} "
              f"{kin['off']['T_star'][i] / mean[i] - 1:+9.3f}")
    # Cooling-rate ratio from (T0/T)^{3/5} − 1 (linear in t for Haff's law) at the last time.
    haff = {k: (v[0] / v[-1]) ** 0.6 - 1 for k, v in
            (("MD", mean), ("on", kin["on"]["T_star"]), ("off", kin["off"]["T_star"]))}
    print(f"Haff-rate ratio at t* = {t_star[-1]:g}: MD/on = {haff['MD'] / haff['on']:.4f}, "
          f"MD/off = {haff['MD'] / haff['off']:.4f}")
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
