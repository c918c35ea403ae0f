"""Two-way coupling demo (issue 9, docs/coupling.md): a Python master with a fixed communication
step couples ChargedGasKinetic.fmu (or ChargedGasMD.fmu: the same inputs and outputs) to a small
well-mixed chamber model written here.

The chamber (volume V) is ventilated: a carrier flow Q brings fresh neutral monomers at the
concentration C_IN and the exhaust takes the same flow out. A humidity history RH(t) makes the
charges leak (charge_relaxation), a mixer stirs the gas (heating). Every communication step the
master

  - computes the inputs from the chamber state: monomer_source = Q C_IN / V, the washout rate
    Q/V passed as dilution, charge_relaxation = k(RH), heating = mixer + the washout
    correction (below);
  - steps the FMU (the inputs hold over the step);
  - reads the FMU's rate outputs and advances the chamber's own balances: the monomer mass
    carried out by the exhaust, the energy the collisions dissipated into the chamber air, the
    aggregates formed.

Washout is not an expansion: the FMU's dilution removes aggregates at the rate r = Q/V
(-r n, -r rho) but also cools adiabatically (-(2/3) r T), which a washout (grains leave at the
mean temperature) does not; the master cancels that term with the extra heating r T / m0
(dT/dt gains (2/3) heating m0 per aggregate, docs/coupling-heating.md), read from the FMU's T
at each communication point: a coupling that needs the FMU's output to form its input.

    .venv/bin/python examples/coupled_chamber.py [--fmu fmu/ChargedGasKinetic.fmu]
        [--stop 60] [--step 0.1] [--out examples/out]
    .venv/bin/python examples/coupled_chamber.py --fmu fmu/ChargedGasMD.fmu --n 300 --stop 2

Writes coupled_chamber.csv and coupled_chamber.png (n, T, <dq^2>, B, the inputs and the
exchanged rates against time) to --out; with the MD FMU coupled_chamber_md.csv and .png. The MD
(N monomers, --n) resolves every collision: a second of chamber time is 209 t_ref at the default
scales, so at small N it covers the start of the chamber's history (charging, the first
aggregates) in about a minute; its rate outputs are averages over each communication step.
"""

import argparse
import math
import pathlib
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[1]

# The chamber.
V = 1.0  # m3
Q = 0.02  # m3/s of carrier flow in, and out through the exhaust
C_IN = 5e5  # fresh monomers per m3 of carrier flow


def humidity(t):
    """Relative humidity: dry (0.3) until 20 s, rising to 0.8 by 30 s."""
    return 0.3 + 0.5 * min(max((t - 20.0) / 10.0, 0.0), 1.0)


def relaxation_rate(rh):
    """Charge leakage rate (1/s), growing steeply with humidity (0.01/s dry, 0.55/s at 0.8)."""
    return 0.01 * math.exp(8.0 * (rh - 0.3))


def mixer(t):
    """Stirring power per monomer mass (W/kg): on from 10 s to 40 s."""
    return 5e-3 if 10.0 <= t < 40.0 else 0.0


# The outputs both FMUs have (the chamber reads the monomer mass density, not the kinetic FMU's
# own state monomer_density_star).
OUTPUTS = ["n", "T", "dq2", "B", "d", "n_star", "T_star", "dq2_star",
           "monomer_mass_density", "aggregation_rate", "collision_rate", "dissipation_rate"]
INPUTS = ["heating", "charge_relaxation", "dilution", "monomer_source"]


def run(path, stop, step, n_monomers=None):
    """Couples the FMU to the chamber from t = 0 to `stop` with the communication step `step`
    (`n_monomers`: N of the MD FMU); returns a dict of arrays (the FMU outputs, the inputs in
    force over the step that ended at each time, the humidity and the chamber's balances)."""
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None
             and v.type == "Real"}
    m0 = start["m0"]
    unzipped = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="chamber")
    rows = []
    try:
        fmu.instantiate()
        if n_monomers is not None:
            fmu.setInteger([vr["N"]], [n_monomers])
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        out = dict(zip(OUTPUTS, fmu.getReal([vr[n] for n in OUTPUTS])))
        chamber = {"exhausted_mass": 0.0, "dissipated_energy": 0.0, "aggregations": 0.0}
        inputs = dict.fromkeys(INPUTS, 0.0)
        rows.append(dict(time=0.0, rh=humidity(0.0), **out, **inputs, **chamber))
        steps = round(stop / step)
        for i in range(steps):
            t = i * step
            washout = Q / V
            inputs = {
                "heating": mixer(t) + washout * out["T"] / m0,
                "charge_relaxation": relaxation_rate(humidity(t)),
                "dilution": washout,
                "monomer_source": Q * C_IN / V,
            }
            fmu.setReal([vr[n] for n in INPUTS], [inputs[n] for n in INPUTS])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            new = dict(zip(OUTPUTS, fmu.getReal([vr[n] for n in OUTPUTS])))
            # The chamber's balances over the step (trapezoid of the FMU's rates).
            mid = {k: 0.5 * (out[k] + new[k]) for k in OUTPUTS}
            chamber["exhausted_mass"] += Q * mid["monomer_mass_density"] * step
            chamber["dissipated_energy"] += V * mid["dissipation_rate"] * step
            chamber["aggregations"] += V * mid["aggregation_rate"] * step
            out = new
            rows.append(dict(time=t + step, rh=humidity(t), **out, **inputs, **chamber))
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def plot(res, png, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = res["time"]
    fig, ax = plt.subplots(2, 3, figsize=(14, 7.5))
    ax[0, 0].plot(t, res["n"], label="n (aggregates)")
    ax[0, 0].plot(t, res["monomer_mass_density"] / res["monomer_mass_density"][0] * res["n"][0],
                  "--", label="monomers (scaled to n(0))")
    ax[0, 0].set_ylabel("1/m3")
    ax[0, 0].set_yscale("log")
    ax[0, 0].legend()
    ax[0, 1].plot(t, res["T"])
    ax[0, 1].set_ylabel("T (J)")
    ax[0, 1].set_yscale("log")
    ax[0, 2].plot(t, res["dq2"])
    ax[0, 2].set_ylabel("<dq^2> (C^2)")
    ax[1, 0].plot(t, res["B"])
    ax[1, 0].set_ylabel("Bjerrum number B")
    ax[1, 1].plot(t, res["heating"], label="heating (W/kg)")
    ax[1, 1].plot(t, res["charge_relaxation"], label="charge_relaxation (1/s)")
    ax[1, 1].plot(t, res["rh"], ":", label="relative humidity")
    ax[1, 1].set_yscale("symlog", linthresh=1e-3)
    ax[1, 1].legend()
    ax[1, 1].set_title("inputs (held over each step)")
    ax[1, 2].plot(t, res["aggregation_rate"], label="aggregation_rate (1/(m3 s))")
    ax[1, 2].plot(t, res["collision_rate"], label="collision_rate (1/(m3 s))")
    ax[1, 2].plot(t, res["monomer_source"], label="monomer_source (1/(m3 s))")
    ax[1, 2].plot(t, res["dissipation_rate"], label="dissipation_rate (W/m3)")
    ax[1, 2].set_yscale("log")
    ax[1, 2].legend(fontsize=8)
    ax[1, 2].set_title("exchanged rates")
    for a in ax.flat:
        a.set_xlabel("t (s)")
    fig.suptitle(f"{title} coupled to a ventilated, stirred, humidified chamber")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmu", default=str(ROOT / "fmu" / "ChargedGasKinetic.fmu"))
    p.add_argument("--stop", type=float, default=60.0)
    p.add_argument("--step", type=float, default=0.1)
    p.add_argument("--n", type=int, default=300, help="monomers of the MD FMU")
    p.add_argument("--out", default=str(ROOT / "examples" / "out"))
    args = p.parse_args(argv)
    name = read_model_description(args.fmu).modelName
    is_md = name == "ChargedGasMD"
    res = run(args.fmu, args.stop, args.step, args.n if is_md else None)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = "coupled_chamber_md" if is_md else "coupled_chamber"
    keys = list(res)
    np.savetxt(out / f"{stem}.csv", np.column_stack([res[k] for k in keys]),
               delimiter=",", header=",".join(keys), comments="")
    plot(res, out / f"{stem}.png", f"{name} (N = {args.n})" if is_md else name)
    last = {k: res[k][-1] for k in ("n", "T", "dq2", "B", "exhausted_mass",
                                    "dissipated_energy", "aggregations")}
    print(f"t = {res['time'][-1]:g} s: " + ", ".join(f"{k} = {v:.4g}" for k, v in last.items()))
    return res


if __name__ == "__main__":
    main()
