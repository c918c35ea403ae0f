"""MD against the kinetic model, the pieces shared by examples/paper_run_vs_kinetic.py and
examples/paper_study.py: reading a `paper_run` CSV (examples/paper_run.rs), stepping
ChargedGasKinetic.fmu through the MD's output times for `integrals` (Enskog on, its default, and
off; with head-on contacts, oblique_contacts = off) and `table`, and the relative deviation
(kinetic - MD)/MD at chosen times.
"""

import csv

import numpy as np

from kinetic_demo import ROOT, run

KINETIC_FMU = ROOT / "fmu" / "ChargedGasKinetic.fmu"

# The kinetic variants overlaid on the MD (start values of ChargedGasKinetic.fmu). The last is
# `integrals` with the head-on restitutive loss (oblique_contacts = off), the default model
# before docs/kinetic-oblique-contacts.md, kept for the comparison.
VARIANTS = {
    "integrals (Enskog on)": {"variant": 1},
    "integrals, Enskog off": {"variant": 1, "enskog": 3},
    "table": {"variant": 2},
    "integrals, head-on contacts": {"variant": 1, "oblique_contacts": 3},
}

# Kinetic FMU output -> paper_run CSV column, the observables compared.
MD_KEYS = {"n_star": "n", "T_star": "T", "dq2_star": "dq2", "B": "B"}


def read_md(path):
    """A paper_run CSV as a dict of numpy columns (an empty dict when it has no data row)."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def kinetic_runs(scene, t_star, fmu=KINETIC_FMU):
    """The kinetic variants through `t_star` (> 0, increasing) at `scene` (the FMU's start
    values phi, K, C_dq, ...): {variant: {output: array}}, each array starting at t* = 0."""
    return {
        name: run(str(fmu), dict(scene, **extra), t_star) for name, extra in VARIANTS.items()
    }


def nearest_index(t_star, target, tolerance):
    """Index of the entry of `t_star` nearest to `target`, or None when none is within
    `tolerance`."""
    if len(t_star) == 0:
        return None
    i = int(np.argmin(np.abs(t_star - target)))
    return i if abs(t_star[i] - target) <= tolerance else None


def relative_deviations(md, kinetic, targets, tolerance=0.6):
    """(t*, variant, {observable: (kinetic - MD)/MD}) at the MD output times nearest to
    `targets`; `kinetic` was run through the MD's t* > 0 (its index 0 is t* = 0)."""
    keep = md["t_star"] > 0
    t_star = md["t_star"][keep]
    rows = []
    for target in targets:
        i = nearest_index(t_star, target, tolerance)
        if i is None:
            continue
        for name, r in kinetic.items():
            dev = {k: r[k][i + 1] / md[m][keep][i] - 1 for k, m in MD_KEYS.items()}
            rows.append((t_star[i], name, dev))
    return rows
