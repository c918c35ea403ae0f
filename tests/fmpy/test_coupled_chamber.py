"""Smoke test of examples/coupled_chamber.py (issue 9): the master runs, writes its CSV and plot,
the chamber's inflow and washout reach the FMU exactly (the monomer mass density follows the
closed form of dm/dt = m0 S - r m), and the mixer heats the gas once it starts."""

import importlib.util
import math
import pathlib

import numpy as np
from fmpy import read_model_description

from conftest import fmu_path

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "coupled_chamber.py"


def load():
    spec = importlib.util.spec_from_file_location("coupled_chamber", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_coupled_chamber_runs_and_exchanges_consistently(tmp_path):
    ex = load()
    res = ex.main(["--fmu", fmu_path("ChargedGasKinetic"), "--stop", "15", "--step", "0.25",
                   "--out", str(tmp_path)])
    assert (tmp_path / "coupled_chamber.csv").stat().st_size > 0
    assert (tmp_path / "coupled_chamber.png").stat().st_size > 0
    for k, v in res.items():
        assert np.all(np.isfinite(v)), k
    t = res["time"]
    assert len(t) == 61 and t[-1] == 15.0
    m0 = {v.name: float(v.start) for v in
          read_model_description(fmu_path("ChargedGasKinetic")).modelVariables
          if v.name == "m0"}["m0"]
    r, s = ex.Q / ex.V, ex.Q * ex.C_IN / ex.V
    rho0 = res["monomer_mass_density"][0]
    exact = rho0 * np.exp(-r * t) + m0 * s / r * (1 - np.exp(-r * t))
    np.testing.assert_allclose(res["monomer_mass_density"], exact, rtol=1e-12)
    # The mixer (from 10 s) heats the gas the restitution had cooled.
    i10, i15 = int(np.argmin(abs(t - 10.0))), len(t) - 1
    assert res["T"][i15] > 1.5 * res["T"][i10]
    assert res["exhausted_mass"][-1] > 0 and res["aggregations"][-1] > 0
    assert res["heating"][i15] >= ex.mixer(14.0) and math.isclose(res["dilution"][-1], r)


def test_coupled_chamber_runs_with_the_md_fmu_at_small_n(tmp_path):
    """The same master drives ChargedGasMD.fmu (N = 100, 0.2 s = 42 t_ref): finite outputs, the
    monomer mass density within one monomer per box volume of the inflow/washout closed form
    (the source inserts whole monomers), rates read 0 before the first step and collisions
    after it."""
    ex = load()
    res = ex.main(["--fmu", fmu_path("ChargedGasMD"), "--n", "100", "--stop", "0.2",
                   "--step", "0.1", "--out", str(tmp_path)])
    assert (tmp_path / "coupled_chamber_md.csv").stat().st_size > 0
    assert (tmp_path / "coupled_chamber_md.png").stat().st_size > 0
    for k, v in res.items():
        assert np.all(np.isfinite(v)), k
    t = res["time"]
    assert len(t) == 3
    start = {v.name: float(v.start) for v in
             read_model_description(fmu_path("ChargedGasMD")).modelVariables
             if v.name in ("m0", "d0", "phi")}
    m0, d0, phi = start["m0"], start["d0"], start["phi"]
    r, s = ex.Q / ex.V, ex.Q * ex.C_IN / ex.V
    rho0 = res["monomer_mass_density"][0]
    assert math.isclose(rho0, phi * m0 / (math.pi * d0 ** 3 / 6), rel_tol=1e-12)
    exact = rho0 * np.exp(-r * t) + m0 * s / r * (1 - np.exp(-r * t))
    box = 100 * math.pi / 6 / phi * d0 ** 3 * np.exp(r * t)  # m3
    assert np.all(np.abs(res["monomer_mass_density"] - exact) <= m0 / box * (1 + 1e-9))
    assert res["collision_rate"][0] == 0 and np.all(res["collision_rate"][1:] > 0)
    assert np.all(res["dissipation_rate"][1:] > 0)
