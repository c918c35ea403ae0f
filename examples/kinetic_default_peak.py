"""The default scene's kinetic history through ChargedGasKinetic.fmu (docs/kinetic-charge-
exchange-default.md): `integrals` at its defaults (phi = 0.076, K = 1, C_dq = 0.01, E = 278,
D = 27.8, eta = 0.8, T0 = 1/3) on 801 log-spaced points t* = 1 ... 1e4, per variant of the
collision corrections: the peak Bjerrum number B_max and its t*, B at t* = 100, the t* at which
n has halved (the first grid point with n <= n0/2; the grid steps by 1.2 %).

    .venv/bin/python examples/kinetic_default_peak.py

Needs fmu/ChargedGasKinetic.fmu (cargo run --release --bin package_fmus).
"""

import numpy as np

from kinetic_demo import ROOT, run

VARIANTS = {
    "shipped (chi, f, oblique)": {},
    "head-on contacts (before)": {"oblique_contacts": 3},
    "chi alone": {"oblique_contacts": 3, "contact_duration": 3},
    "dilute (no chi, no f, head-on)": {"oblique_contacts": 3, "contact_duration": 3,
                                       "enskog": 3},
}


def main():
    t_star = np.logspace(0, 4, 801)
    fmu = str(ROOT / "fmu" / "ChargedGasKinetic.fmu")
    print(f"{'variant':>32s} {'B_max':>7s} {'t*(B_max)':>9s} {'B(100)':>7s} {'t*(n/2)':>8s}")
    for name, extra in VARIANTS.items():
        r = run(fmu, dict({"variant": 1}, **extra), t_star)
        b, n = np.asarray(r["B"])[1:], np.asarray(r["n_star"])
        k = int(np.argmax(b))
        half = np.nonzero(n[1:] <= 0.5 * n[0])[0]
        i100 = int(np.argmin(np.abs(t_star - 100.0)))
        t_half = f"{t_star[half[0]]:8.0f}" if len(half) else f"{'-':>8s}"
        print(f"{name:>32s} {b[k]:7.4f} {t_star[k]:9.0f} {b[i100]:7.4f} {t_half}")


if __name__ == "__main__":
    main()
