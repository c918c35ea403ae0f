"""Demo: steps ChargedGasKinetic.fmu from FMPy for both variants and restitution-only, writes a
log-log plot of n, T, <dq^2>, B and d against t* (like the paper's Figs. 3-4) and prints a table.

    .venv/bin/python examples/kinetic_demo.py [--fmu fmu/ChargedGasKinetic.fmu] [--out DIR]

The same script drives ChargedGasMD.fmu (same variable names) when given --fmu for it.
"""

import argparse
import pathlib
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUTPUTS = ["t_star", "n_star", "T_star", "dq2_star", "B", "d_star"]


def run(path, start_values, t_star):
    """Steps the FMU through the reduced times `t_star` (log-spaced, variable step size) and
    returns the outputs at each point, including t* = 0."""
    md = read_model_description(path)
    vr = {v.name: v for v in md.modelVariables}
    unzipped = extract(path)
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="demo",
    )
    try:
        fmu.instantiate()
        for name, value in start_values.items():
            v = vr[name]
            if v.type == "Boolean":
                fmu.setBoolean([v.valueReference], [bool(value)])
            elif v.type in ("Integer", "Enumeration"):
                fmu.setInteger([v.valueReference], [int(value)])
            else:
                fmu.setReal([v.valueReference], [float(value)])
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        t_ref = fmu.getReal([vr["t_ref"].valueReference])[0]
        refs = [vr[n].valueReference for n in OUTPUTS]
        rows = [fmu.getReal(refs)]
        t = 0.0
        for ts in t_star:
            t_next = ts * t_ref
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
            t = t_next
            rows.append(fmu.getReal(refs))
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    return {n: np.array([r[i] for r in rows]) for i, n in enumerate(OUTPUTS)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=str(ROOT / "fmu" / "ChargedGasKinetic.fmu"))
    ap.add_argument("--out", default=str(ROOT / "examples" / "out"))
    ap.add_argument("--stop", type=float, default=1e4, help="final reduced time t*")
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    t_star = np.logspace(-2, np.log10(args.stop), 120)
    scenes = {
        "integrals": {"variant": 1},
        "table": {"variant": 2},
        "integrals, restitution only": {"variant": 1, "aggregation": False},
        "table, restitution only": {"variant": 2, "aggregation": False},
    }
    results = {label: run(args.fmu, sv, t_star) for label, sv in scenes.items()}

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [
        ("n_star", "n* (aggregates per d0³)"),
        ("T_star", "T* (m0 v_ref²)"),
        ("dq2_star", "⟨δq²⟩* (q_ref²)"),
        ("B", "Bjerrum number B"),
        ("d_star", "d* (d0)"),
    ]
    fig, axes = plt.subplots(1, 5, figsize=(20, 4))
    for ax, (key, label) in zip(axes, panels):
        for name, r in results.items():
            style = "--" if "restitution" in name else "-"
            t = r["t_star"][1:]
            y = r[key][1:]
            ax.plot(t, np.where(y > 0, y, np.nan), style, label=name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("t*")
        ax.set_title(label)
    axes[0].legend(fontsize=7)
    fig.suptitle("ChargedGasKinetic (phi = 0.076, K = 1): solid with aggregation, dashed restitution only")
    fig.tight_layout()
    png = out / "kinetic_demo.png"
    fig.savefig(png, dpi=110)

    print(f"{'scene':32s} {'t*':>8s} {'n*':>11s} {'T*':>11s} {'<dq2>*':>11s} {'B':>9s} {'d*':>7s}")
    for name, r in results.items():
        for i in (0, 60, 90, len(t_star)):
            print(
                f"{name:32s} {r['t_star'][i]:8.3g} {r['n_star'][i]:11.4e} {r['T_star'][i]:11.4e} "
                f"{r['dq2_star'][i]:11.4e} {r['B'][i]:9.4f} {r['d_star'][i]:7.3f}"
            )
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
