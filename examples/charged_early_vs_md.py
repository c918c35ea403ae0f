"""The paper's charged scene at early times, MD against the kinetic `integrals` variant as shipped
(Enskog chi, the contact-duration factor f of docs/kinetic-contact-duration.md, the oblique soft
contacts of docs/kinetic-oblique-contacts.md) and with the head-on loss (oblique_contacts = off,
the default before), without f, and dilute: reads `paper_run` CSVs
(examples/paper_run.rs; default the committed N = 5000 seeds 1, 2) and prints
(kinetic − MD)/MD of n*, T*, <dq^2>*, B at t* = 1, 2, 5 per variant, mean over the CSVs and
their half spread.

    .venv/bin/python examples/charged_early_vs_md.py [CSV ...]

Needs fmu/ChargedGasKinetic.fmu (./examples/build_fmus.sh).
"""

import argparse

import numpy as np

from kinetic_demo import ROOT, run
from paper_run_vs_kinetic import read_md

VARIANTS = {
    "shipped (chi, f, obl.)": {"variant": 1},
    "chi, f, head-on": {"variant": 1, "oblique_contacts": 3},
    "chi, head-on": {"variant": 1, "contact_duration": 3, "oblique_contacts": 3},
    "dilute, f, obl.": {"variant": 1, "enskog": 3},
    "dilute, head-on": {"variant": 1, "enskog": 3, "contact_duration": 3,
                        "oblique_contacts": 3},
}
KEYS = {"n_star": "n", "T_star": "T", "dq2_star": "dq2", "B": "B"}
TIMES = (1.0, 2.0, 5.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", nargs="*", default=[
        str(ROOT / f"docs/data/paper_run_N5000_seed{s}.csv") for s in (1, 2)])
    args = ap.parse_args()
    scene = {"phi": 0.076, "K": 1.0, "C_dq": 0.1}
    deviations = {name: [] for name in VARIANTS}
    for path in args.csv:
        md = read_md(path)
        rows = [int(np.argmin(np.abs(md["t_star"] - t))) for t in TIMES]
        t_star = md["t_star"][rows]
        for name, extra in VARIANTS.items():
            kin = run(str(ROOT / "fmu" / "ChargedGasKinetic.fmu"), dict(scene, **extra), t_star)
            deviations[name].append([[kin[k][1 + i] / md[m][r] - 1 for k, m in KEYS.items()]
                                     for i, r in enumerate(rows)])
    print(f"{len(args.csv)} MD runs: {', '.join(p.split('/')[-1] for p in args.csv)}")
    print(f"{'variant':>22s} {'t*':>4s} " + " ".join(f"{k:>16s}" for k in KEYS))
    for name, d in deviations.items():
        d = np.array(d)  # [run, time, key]
        mean, half = d.mean(axis=0), (d.max(axis=0) - d.min(axis=0)) / 2
        for i, t in enumerate(TIMES):
            cells = " ".join(f"{mean[i, j]:+8.3f} ±{half[i, j]:.3f}" for j in range(len(KEYS)))
            print(f"{name:>22s} {t:4g} {cells}")


if __name__ == "__main__":
    main()
