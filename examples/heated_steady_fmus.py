"""Heating against cooling through the two FMUs (issue 9): the steady granular temperature of
ChargedGasMD.fmu (N monomers, several seeds) against ChargedGasKinetic.fmu, restitution only
(K = 0, no exchange, aggregation off in the kinetic model), the same inputs and parameters on
both (a script that swaps FMUs).

Scene `stiff` (docs/md-coupling-drive.md, "Heating against cooling"): E = 27 800, D = 15.24
(C_eps ~ 0.05), phi = 0.076, heating 0.012265 v_ref^3/d0, which puts the kinetic steady state
near T* = 1/3 (0.3410 with the default contact-duration factor and oblique contacts, 0.3365 with
oblique_contacts = off, 0.3333 with contact_duration = off as well; docs/coupling.md). The kinetic FMU runs to its steady state; each MD run starts at that temperature
with the heating on and T_star is averaged over the second half of the run. The MD's T_star is
read with one flow cell (flow_cell = 1e6 d0), i.e. the kinetic energy about the box's mean
velocity: with the default cells of 10 d0 the local-flow estimate would also remove ~1 % of
the thermal energy of N = 2000 monomers (one cell's worth of degrees of freedom per cell).

    .venv/bin/python examples/heated_steady_fmus.py [--n 2000] [--stop 300] [--seeds 1 2]
        [--out examples/out]

Writes heated_steady_fmus.csv (the MD's T_star against t_star per seed) and
heated_steady_fmus.png, and prints T_MD/T_kinetic per seed. Takes minutes at N = 2000 (the
stiff contacts need ~1 200 MD steps per time unit); not a CI test.
"""

import argparse
import pathlib

import numpy as np
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[1]
T_REF = 4.78e-3  # d0/v_ref of the default scales (s); v_ref = 1 m/s, d0 = 4.78 mm
V_REF, D0 = 1.0, 4.78e-3
H_STAR = 0.012265  # reduced heating (v_ref^3/d0)
SCENE = {"K": 0.0, "C_dq": 0.0, "E": 27800.0, "D": 15.24, "phi": 0.076,
         "heating": H_STAR * V_REF ** 3 / D0}  # W/kg


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--stop", type=float, default=300.0, help="MD run length in t_ref")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--out", default=str(ROOT / "examples" / "out"))
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    kin = simulate_fmu(str(ROOT / "fmu" / "ChargedGasKinetic.fmu"), stop_time=2000 * T_REF,
                       output_interval=100 * T_REF,
                       start_values=dict(SCENE, aggregation=False), output=["T_star", "C_eps"])
    t_kin = kin["T_star"][-1]
    drift = abs(kin["T_star"][-2] / t_kin - 1)
    print(f"kinetic: C_eps = {kin['C_eps'][-1]:.5f}, steady T* = {t_kin:.6f} "
          f"(last two samples differ by {drift:.1e})")

    rows, ratios = [], []
    for seed in args.seeds:
        md = simulate_fmu(str(ROOT / "fmu" / "ChargedGasMD.fmu"), stop_time=args.stop * T_REF,
                          output_interval=args.stop * T_REF / args.samples,
                          start_values=dict(SCENE, N=args.n, seed=seed, T0_star=t_kin,
                                            flow_cell=1e6),
                          output=["t_star", "T_star", "collision_rate", "dissipation_rate",
                                  "monomer_mass_density"])
        half = md["t_star"] > args.stop / 2
        mean = md["T_star"][half].mean()
        spread = md["T_star"][half].std()
        ratios.append(mean / t_kin)
        # Steady state: the dissipation rate balances the heating power per volume.
        balance = md["dissipation_rate"][half].mean() / (SCENE["heating"] *
                                                         md["monomer_mass_density"][0])
        print(f"seed {seed}: MD T* over t* = {args.stop / 2:.0f}..{args.stop:.0f} = {mean:.5f} "
              f"(sample spread {spread:.5f}), T_MD/T_kinetic = {mean / t_kin:.4f}; "
              f"dissipation rate / heating power = {balance:.4f}")
        rows += [(seed, t, temp) for t, temp in zip(md["t_star"], md["T_star"])]
    np.savetxt(out / "heated_steady_fmus.csv", np.array(rows), delimiter=",",
               header=f"seed,t_star,T_star_md  (kinetic steady T_star = {t_kin:.6f})",
               fmt=["%d", "%.6g", "%.6g"])
    print("T_MD/T_kinetic: " + ", ".join(f"{r:.4f}" for r in ratios)
          + f"; within 3 %: {all(abs(r - 1) < 0.03 for r in ratios)}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    data = np.array(rows)
    for seed in args.seeds:
        sel = data[:, 0] == seed
        ax.plot(data[sel, 1], data[sel, 2], lw=0.8, label=f"MD, N = {args.n}, seed {seed}")
    ax.axhline(t_kin, color="k", ls="--", label="kinetic FMU steady state")
    ax.axhspan(0.97 * t_kin, 1.03 * t_kin, color="0.9", label="±3 %")
    ax.set_xlabel("t*")
    ax.set_ylabel("T*")
    ax.set_title("Heating against cooling, restitution only (E = 27 800)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "heated_steady_fmus.png", dpi=120)


if __name__ == "__main__":
    main()
