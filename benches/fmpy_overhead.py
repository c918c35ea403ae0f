"""Cost per fmi2DoStep through FMPy's Python loop (ctypes call + FMPy wrapper), for the kinetic
FMU (`table` variant, whose right-hand side is cheapest) after t* = 1, with communication steps
so small that the model's own integration is one Rosenbrock step.

    .venv/bin/python benches/fmpy_overhead.py

Prints a table: microseconds per doStep, per getReal of 6 outputs, and per simulate_fmu output
point (FMPy's own loop, which also records the outputs).
"""

import pathlib
import shutil
import time

from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[1]
PATH = str(ROOT / "fmu" / "ChargedGasKinetic.fmu")


def main(n=20000):
    md = read_model_description(PATH)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(PATH)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    fmu.instantiate()
    fmu.setInteger([vr["variant"]], [2])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    t = 4.78e-3
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=t)
    h = 1e-9
    outs = [vr[n] for n in ["n", "T", "dq2", "B", "d", "t_star"]]
    start = time.perf_counter()
    for _ in range(n):
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    step_us = (time.perf_counter() - start) / n * 1e6
    start = time.perf_counter()
    for _ in range(n):
        fmu.getReal(outs)
    get_us = (time.perf_counter() - start) / n * 1e6
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzipped, ignore_errors=True)

    points = 1000
    start = time.perf_counter()
    simulate_fmu(PATH, stop_time=47.8, output_interval=47.8 / points)
    sim_us = (time.perf_counter() - start) / points * 1e6

    print("| through FMPy (kinetic FMU, tiny steps) | us per call |")
    print("|---|---|")
    print(f"| fmu.doStep (table variant, h = 1e-9 s: one Rosenbrock step each) | {step_us:.2f} |")
    print(f"| fmu.getReal, 6 values | {get_us:.2f} |")
    print(f"| simulate_fmu, per output point (1000 points to t* = 1e4, incl. integration) | {sim_us:.1f} |")


if __name__ == "__main__":
    main()
