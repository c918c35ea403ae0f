"""examples/paper_study.py --grid smoke (issue 11 item 5): the study command runs its MD grid,
overlays ChargedGasKinetic.fmu, writes CSVs with finite values and the PNG panels, and a second
call skips the runs that are done."""

import csv
import math
import subprocess
import sys

from conftest import ROOT, fmu_path

SMOKE_RUNS = ["paper_run_N300_seed1", "paper_run_N300_seed2", "paper_run_N300_phi0.137_seed1",
              "paper_run_N300_seed1_variants"]
STUDY_CSVS = ["study_smoke_runs.csv", "study_smoke_kinetic.csv", "study_smoke_agreement.csv",
              "study_smoke_B.csv", "study_smoke_instability.csv", "study_smoke_causes.csv"]
PNGS = [
    "study_smoke_fig3_phi0.076_K1_cdq0.1.png",
    "study_smoke_fig3_phi0.137_K1_cdq0.1.png",
    "study_smoke_B.png",
    "study_smoke_B_causes.png",
    "study_smoke_fig5_Df.png",
    "study_smoke_fig5_m_Rg.png",
    "study_smoke_largest.png",
]


def study(out):
    fmu_path("ChargedGasKinetic")
    p = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "paper_study.py"), "--grid", "smoke",
         "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=900,
    )
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def numbers(path, skip=()):
    """All numeric cells of a CSV (empty cells are allowed: a seed scatter of one seed)."""
    values = []
    for row in rows(path):
        for key, cell in row.items():
            if key in skip or cell == "":
                continue
            values.append(float(cell))
    return values


def test_smoke_grid_writes_finite_csvs_and_pngs_and_resumes(tmp_path):
    first = study(tmp_path)
    for name in SMOKE_RUNS:
        assert f"start {name}" in first and f"done {name}" in first, first
        md = rows(tmp_path / f"{name}.csv")
        assert len(md) == 7, "rows at t* = 0, 0.5, ..., 3"
        assert all(math.isfinite(v) for v in numbers(tmp_path / f"{name}.csv"))
        assert float(md[-1]["T"]) > 0 and float(md[-1]["dq2"]) > 0
        clusters = rows(tmp_path / f"{name}_clusters.csv")
        times = sorted({round(float(r["t_star"])) for r in clusters})
        # Clusters of mass >= 2 at the chosen times t* = 1, 2, 3 (bound pairs may not exist yet
        # at t* = 1 in so small a gas).
        assert times and set(times) <= {1, 2, 3}, times
        assert all(int(r["mass"]) >= 2 for r in clusters)
    for name in STUDY_CSVS:
        text_cols = {"run", "state", "variant", "observable", "definition"}
        values = numbers(tmp_path / name, skip=text_cols)
        assert values and all(math.isfinite(v) for v in values), name
    agreement = rows(tmp_path / "study_smoke_agreement.csv")
    variants = {r["variant"] for r in agreement}
    assert variants == {"integrals (Enskog on)", "integrals, Enskog off", "table",
                        "integrals, head-on contacts"}
    # Two seeds: the tagged repeat of seed 1 is no third one.
    two_seeds = [r for r in agreement if r["phi"] == "0.076"]
    assert two_seeds and all(r["seeds"] == "2" and r["rel_dev_se"] != "" for r in two_seeds)
    # The repeat is the same trajectory (reproducible): equal in every column but wall_s.
    seed1, repeat = ([{k: v for k, v in row.items() if k != "wall_s"}
                      for row in rows(tmp_path / f"{name}.csv")]
                     for name in (SMOKE_RUNS[0], SMOKE_RUNS[3]))
    assert seed1 == repeat
    # The B definitions of paper_run's variant columns, for every smoke run (all carry them).
    causes = rows(tmp_path / "study_smoke_causes.csv")
    definitions = {"B", "B_global", "B_cell5", "B_uncorr", "B_finite", "B_distance", "B_free",
                   "B_monomers"}
    for name in SMOKE_RUNS:
        assert {r["definition"] for r in causes if r["run"] == name} == definitions, name
    assert {r["state"] for r in rows(tmp_path / "study_smoke_runs.csv")} == {"done"}
    for name in PNGS:
        head = (tmp_path / name).read_bytes()[:8]
        assert head == b"\x89PNG\r\n\x1a\n", name

    mtimes = {n: (tmp_path / f"{n}.csv").stat().st_mtime_ns for n in SMOKE_RUNS}
    second = study(tmp_path)
    for name in SMOKE_RUNS:
        assert f"skip {name}: done" in second, second
    assert "start " not in second and "resume " not in second, second
    assert mtimes == {n: (tmp_path / f"{n}.csv").stat().st_mtime_ns for n in SMOKE_RUNS}
