"""The same scene through both FMUs: ChargedGasKinetic (reduced kinetic model) and ChargedGasMD
(molecular dynamics), stepped by one function with the same start values, plotted together.

    .venv/bin/python examples/kinetic_vs_md.py [--N 1000] [--stop 20] [--out DIR]

The MD costs minutes at large N and t*: start small.
"""

import argparse
import pathlib

import numpy as np

from kinetic_demo import ROOT, run


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=1000, help="MD monomers")
    ap.add_argument("--stop", type=float, default=20.0, help="final reduced time t*")
    ap.add_argument("--C_dq", type=float, default=0.1)
    ap.add_argument("--out", default=str(ROOT / "examples" / "out"))
    args = ap.parse_args()
    shared = {"phi": 0.076, "K": 1.0, "C_dq": args.C_dq}
    t_star = np.logspace(-1, np.log10(args.stop), 25)
    kinetic = run(str(ROOT / "fmu" / "ChargedGasKinetic.fmu"), shared, t_star)
    md = run(str(ROOT / "fmu" / "ChargedGasMD.fmu"), dict(shared, N=args.N), t_star)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(16, 4))
    for ax, key in zip(axes, ["n_star", "T_star", "dq2_star", "B"]):
        for label, r, style in (("kinetic (integrals)", kinetic, "-"), (f"MD, N = {args.N}", md, "o")):
            y = r[key][1:]
            ax.plot(r["t_star"][1:], np.where(y > 0, y, np.nan), style, label=label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("t*")
        ax.set_title(key)
    axes[0].legend()
    fig.tight_layout()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "kinetic_vs_md.png", dpi=110)
    print(f"{'t*':>8s} {'T* kin':>10s} {'T* MD':>10s} {'dq2* kin':>10s} {'dq2* MD':>10s}")
    for i in range(0, len(t_star) + 1, 4):
        print(f"{kinetic['t_star'][i]:8.3g} {kinetic['T_star'][i]:10.4g} {md['T_star'][i]:10.4g} "
              f"{kinetic['dq2_star'][i]:10.4g} {md['dq2_star'][i]:10.4g}")
    print(f"wrote {out / 'kinetic_vs_md.png'}")


if __name__ == "__main__":
    main()
