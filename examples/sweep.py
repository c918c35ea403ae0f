"""A parameter sweep over the filling fraction with one loaded FMU and fmi2Reset between runs
(the pattern FMPy recommends for sweeps), printing the Bjerrum-number peak of each run. Sequential,
no Dask; the same on Dask workers with a table and resume: chargedgas_sweep.py, sweep_kinetic.py.

    .venv/bin/python examples/sweep.py [--fmu fmu/ChargedGasKinetic.fmu]
"""

import argparse
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from kinetic_demo import ROOT


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=str(ROOT / "fmu" / "ChargedGasKinetic.fmu"))
    args = ap.parse_args()
    md = read_model_description(args.fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(args.fmu)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="sweep")
    fmu.instantiate()
    points = np.logspace(-1, 4, 60)
    print(f"{'phi':>6s} {'B_max':>8s} {'t*(B_max)':>10s} {'d*(1e4)':>8s}")
    for phi in (0.013, 0.030, 0.076, 0.137):
        fmu.reset()
        fmu.setReal([vr["phi"]], [phi])
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        t_ref = fmu.getReal([vr["t_ref"]])[0]  # d0/v_ref of this run's parameters (s)
        t, b = 0.0, []
        for ts in points:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=ts * t_ref - t)
            t = ts * t_ref
            b.append(fmu.getReal([vr["B"]])[0])
        d = fmu.getReal([vr["d_star"]])[0]
        k = int(np.argmax(b))
        print(f"{phi:6.3f} {b[k]:8.4f} {points[k]:10.3g} {d:8.3f}")
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzipped, ignore_errors=True)


if __name__ == "__main__":
    main()
