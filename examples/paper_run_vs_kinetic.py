"""The paper's scene, MD against the kinetic model: reads a `paper_run` CSV (examples/paper_run.rs)
and steps ChargedGasKinetic.fmu through the same t* for `integrals` (Enskog on, its default, and
off; with head-on contacts) and `table`; writes a four-panel plot (n*, T*, <dq^2>*, B against t*) and prints the relative
deviations of the kinetic model from the MD at a few times.

    .venv/bin/python examples/paper_run_vs_kinetic.py [CSV] [--out DIR]

CSV defaults to docs/data/paper_run_N50016_seed1.csv (one seed of the paper's scene, N = 50 016,
phi = 0.076, K = 1, C_dq = 0.1; docs/md-paper-run.md says which run it is).
"""

import argparse
import pathlib

from kinetic_demo import ROOT
from md_kinetic_overlay import MD_KEYS, kinetic_runs, read_md, relative_deviations


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", nargs="?", default=str(ROOT / "docs/data/paper_run_N50016_seed1.csv"))
    ap.add_argument("--out", default=str(ROOT / "examples" / "out"))
    args = ap.parse_args()
    md = read_md(args.csv)
    keep = md["t_star"] > 0
    t_star = md["t_star"][keep]
    scene = {"phi": 0.076, "K": 1.0, "C_dq": 0.1}
    kinetic = kinetic_runs(scene, t_star)
    md_keys = MD_KEYS

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(17, 4))
    for ax, (key, md_key) in zip(axes, md_keys.items()):
        ax.plot(t_star, md[md_key][keep], ".", ms=3, color="k", label="MD, N = 50 016")
        for name, r in kinetic.items():
            ax.plot(r["t_star"][1:], r[key][1:], "-", label=name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("t*")
        ax.set_title(key)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "paper_run_vs_kinetic.png", dpi=110)

    print("relative deviation (kinetic - MD)/MD")
    header = f"{'t*':>6s} {'variant':>28s}" + "".join(f" {k:>9s}" for k in md_keys)
    print(header)
    for t, name, dev in relative_deviations(md, kinetic, (1, 2, 5, 10, 20, 50, 100, 150, 200)):
        cells = "".join(f" {dev[k]:+9.3f}" for k in md_keys)
        print(f"{t:6.1f} {name:>28s}{cells}")
    print(f"wrote {out / 'paper_run_vs_kinetic.png'}")


if __name__ == "__main__":
    main()
