"""The kinetic-vs-MD study as one command (issue 11, item 5): a declared grid of MD runs of
examples/paper_run.rs (each keeps its checkpoint and CSV, resumes where it stopped, is skipped
when done), the kinetic model overlaid through ChargedGasKinetic.fmu (`integrals` with Enskog on
and off, `table`, and `integrals` with head-on contacts: oblique_contacts = off, the default
before docs/kinetic-oblique-contacts.md), small CSVs and the paper's panels as PNG.

    .venv/bin/python examples/paper_study.py --grid smoke --out /tmp/study   # seconds (CI)
    .venv/bin/python examples/paper_study.py --grid subset                   # what was run
    .venv/bin/python examples/paper_study.py --grid full --jobs 2            # the issue's grid
    .venv/bin/python examples/paper_study.py --grid subset --list            # states only
    .venv/bin/python examples/paper_study.py --grid subset --plots-only      # no MD runs

Without --out the MD CSVs and the study's CSVs go to docs/data/, the PNGs to examples/out/, the
checkpoints and run logs to examples/out/paper_study/; with --out DIR all go to DIR (checkpoints
and logs to DIR/ckpt). A run is named paper_run_N<N>[_phi<phi>][_K<K>][_cdq<C>]_seed<S> (the
parts in brackets only where they differ from the paper's scene phi = 0.076, K = 1,
C_dq = 0.1; a repeat for the analysis-variant columns ends in _<tag>), so the CSVs of earlier
sessions in docs/data/ count as done runs. Each run holds a
lock file (its pid) beside its checkpoint, so two calls never run the same one twice.

Outputs (PREFIX = study, or study_<grid> for a grid other than subset):
  PREFIX_runs.csv       one row per run: parameters, state, t* reached, wall seconds
  PREFIX_kinetic.csv    the kinetic variants per scene at the MD's output times
  PREFIX_agreement.csv  (kinetic - MD)/MD per scene, N, t*, observable, variant: seed mean and
                        standard deviation
  PREFIX_B.csv          per run: the largest B while no cluster holds 10 % of the monomers, when
                        B first exceeds 1, and the kinetic model's largest B
  PREFIX_instability.csv  per run and t*: the homogeneous cooling state's shear-instability
                        length L_c = 2 pi / k_c from the MD's own cooling rate, against the box L
  PREFIX_causes.csv     per run with paper_run's analysis-variant columns and per definition of
                        B (temperature with/without the local flow, aggregate rule, ...): B at
                        chosen t*, its largest value, first t* above 1, ratio to the default B
  PREFIX_fig3_<scene>.png   T, <dq^2>, n, B against t* (paper Fig. 3), MD per N and seed
  PREFIX_B.png              B against t* of every scene with the kinetic B (the B <= 1 verdict)
  PREFIX_B_causes.png       B of every definition and its ratio to the default B
  PREFIX_fig5_Df.png        D_f against t* (Fig. 5d)
  PREFIX_fig5_m_Rg.png      m against R_g at three times (Fig. 5a-c) of the first run with a
                            per-cluster table
  PREFIX_largest.png        the largest cluster's share of the monomers against t*
"""

import argparse
import csv
import dataclasses
import itertools
import math
import os
import pathlib
import shutil
import subprocess
import sys
import time

import numpy as np

from kinetic_demo import ROOT
from md_kinetic_overlay import KINETIC_FMU, MD_KEYS, kinetic_runs, nearest_index, read_md

PAPER_SCENE = {"phi": 0.076, "K": 1.0, "C_dq": 0.1}
# t* at which the agreement table compares (those within reach of a run).
AGREEMENT_TIMES = (1, 5, 10, 20, 30, 50, 100, 200)


@dataclasses.dataclass(frozen=True)
class Run:
    """One MD run of the grid."""

    n: int
    phi: float = PAPER_SCENE["phi"]
    K: float = PAPER_SCENE["K"]
    C_dq: float = PAPER_SCENE["C_dq"]
    seed: int = 1
    t_end: float = 120.0
    out_dt: float = 1.0
    clusters_at: tuple = ()
    # A second run of a grid point for the analysis-variant columns only (its name ends in
    # _<tag>); it is left out of every table but the causes' (a repeat, not another seed).
    tag: str = ""

    @property
    def scene(self):
        return (self.phi, self.K, self.C_dq)

    @property
    def name(self):
        parts = [f"paper_run_N{self.n}"]
        for key, label in (("phi", "phi"), ("K", "K"), ("C_dq", "cdq")):
            value = getattr(self, key)
            if value != PAPER_SCENE[key]:
                parts.append(f"{label}{value:g}")
        parts.append(f"seed{self.seed}")
        if self.tag:
            parts.append(self.tag)
        return "_".join(parts)


def scene_label(scene):
    phi, k, c_dq = scene
    return f"phi{phi:g}_K{k:g}_cdq{c_dq:g}"


def scene_title(scene):
    phi, k, c_dq = scene
    return f"φ = {phi:g}, K = {k:g}, C_Δq = {c_dq:g}"


def _grid_smoke():
    base = dict(n=300, t_end=3.0, out_dt=0.5, clusters_at=(1.0, 2.0, 3.0))
    return [Run(seed=1, **base), Run(seed=2, **base), Run(phi=0.137, seed=1, **base),
            Run(seed=1, tag="variants", **base)]


def _grid_subset():
    """What this session runs (docs/study-kinetic-vs-md.md), in order of priority; the first
    four are the runs of earlier sessions (their CSVs are in docs/data/, no per-cluster table)."""
    runs = [
        Run(n=5000, seed=1),
        Run(n=5000, seed=2),
        Run(n=20000, seed=1),
        Run(n=50016, seed=1, t_end=200.0),
        # (a) the paper's scene at N = 20 000, a second seed
        Run(n=20000, seed=2, clusters_at=(30.0, 60.0, 90.0)),
    ]
    # (b) phi and K at N = 5000, two seeds, to t* = 60: seed 1 of every scene first, so a short
    # budget still covers each phi and K once
    for seed in (1, 2):
        for phi, k in ((0.030, 1.0), (0.137, 1.0), (0.076, 0.4), (0.076, 5.0)):
            runs.append(Run(n=5000, phi=phi, K=k, seed=seed, t_end=60.0,
                            clusters_at=(20.0, 40.0, 60.0)))
    # (c) the paper's default charge exchange C_dq = 0.01 at the paper's scene, to t* = 150:
    # charging ten times slower, B passes 1 only at t* ~ 105-127 (N = 2000, issue 11)
    runs += [Run(n=5000, C_dq=0.01, seed=s, t_end=150.0,
                 clusters_at=(20.0, 40.0, 60.0, 100.0, 150.0)) for s in (1, 2)]
    # (d) the paper's scene at N = 5000 again to t* = 60, for the analysis-variant columns the
    # runs of earlier sessions lack (the causes of B > 1)
    runs += [Run(n=5000, seed=s, t_end=60.0, tag="variants") for s in (1, 2)]
    # (e) C_dq = 0.01 at N = 20 000: as far as about 40 min of one core reach per session
    # (checkpointed: the next call continues it)
    runs.append(Run(n=20000, C_dq=0.01, seed=1, t_end=120.0, clusters_at=(30.0, 60.0, 90.0)))
    # (f) its second seed, for the N-dependence of the C_dq = 0.01 crossing
    runs.append(Run(n=20000, C_dq=0.01, seed=2, t_end=120.0, clusters_at=(30.0, 60.0, 90.0)))
    # (g) phi = 0.030 and 0.137 at N = 5000 again to t* = 60, for the analysis-variant columns
    # the runs of (b) lack (the causes of B > 1 away from the paper's phi)
    runs += [Run(n=5000, phi=phi, seed=1, t_end=60.0, tag="variants") for phi in (0.030, 0.137)]
    # (h) the phi and K scenes at N = 20 000, seeds 1 and 2, each to about 10 t* past its N = 5000
    # crossing of B = 1 (t* = 33-35, 6, 18, 5-6): the crossing's N-dependence away from the
    # paper's scene
    runs += [Run(n=20000, phi=phi, K=k, seed=seed, t_end=t_end, clusters_at=(t_end,))
             for seed in (1, 2)
             for phi, k, t_end in ((0.137, 1.0, 20.0), (0.076, 5.0, 20.0), (0.076, 0.4, 30.0),
                                   (0.030, 1.0, 45.0))]
    return runs


def _grid_full():
    """Issue 11 item 5: N >= 20 000 and 50 016, two seeds, the paper's phi and K ranges, both
    C_dq, to t* = 200."""
    return [
        Run(n=n, phi=phi, K=k, C_dq=c, seed=seed, t_end=200.0, clusters_at=(30.0, 60.0, 120.0))
        for n, phi, k, c, seed in itertools.product(
            (20000, 50016), (0.013, 0.030, 0.076, 0.137), (0.4, 1.0, 5.0), (0.01, 0.1), (1, 2)
        )
    ]


GRIDS = {"smoke": _grid_smoke, "subset": _grid_subset, "full": _grid_full}


@dataclasses.dataclass
class Paths:
    data: pathlib.Path
    png: pathlib.Path
    work: pathlib.Path

    def csv(self, run):
        return self.data / f"{run.name}.csv"

    def clusters(self, run):
        return self.data / f"{run.name}_clusters.csv"

    def checkpoint(self, run):
        return self.work / f"{run.name}.ckpt"

    def log(self, run):
        return self.work / f"{run.name}.log"

    def lock(self, run):
        return self.work / f"{run.name}.lock"


def last_row(path):
    """The last data row of a paper_run CSV as a dict, or None."""
    if not path.exists():
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows[-1] if rows else None


def _alive(pid):
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, PermissionError):
        return False
    return True


def state(run, paths):
    """'done', 'running' (another process holds its lock), 'resume', 'new', or 'stale' (a CSV
    short of t_end without a checkpoint: it cannot be continued)."""
    lock = paths.lock(run)
    if lock.exists():
        try:
            if _alive(int(lock.read_text().split()[0])):
                return "running"
        except (ValueError, IndexError):
            pass
    row = last_row(paths.csv(run))
    if row is not None and float(row["t_star"]) >= run.t_end - 0.5 * run.out_dt:
        return "done"
    if paths.checkpoint(run).exists():
        return "resume"
    if paths.csv(run).exists() and row is not None:
        return "stale"
    return "new"


def command(run, paths, binary, st):
    clusters = []
    if run.clusters_at:
        clusters = ["--clusters-at", ",".join(f"{t:g}" for t in run.clusters_at),
                    "--clusters-csv", str(paths.clusters(run))]
    common = ["--t-end", f"{run.t_end:g}", "--progress-every", "30",
              "--checkpoint-every", "120"] + clusters
    if st == "resume":
        return [str(binary), "--resume", str(paths.checkpoint(run))] + common
    return [
        str(binary), "--n", str(run.n), "--phi", f"{run.phi:g}", "--k", f"{run.K:g}",
        "--c-dq", f"{run.C_dq:g}", "--seed", str(run.seed), "--threads", "1",
        "--out-dt", f"{run.out_dt:g}", "--csv", str(paths.csv(run)),
        "--checkpoint", str(paths.checkpoint(run)), "--force",
    ] + common


def last_line(path):
    try:
        lines = path.read_text(errors="replace").strip().splitlines()
    except FileNotFoundError:
        return ""
    return lines[-1] if lines else ""


def run_grid(runs, paths, binary, jobs, progress_every):
    """Runs what is not done, `jobs` at a time, with a progress line per running job."""
    todo = []
    for r in runs:
        st = state(r, paths)
        if st in ("done", "running", "stale"):
            note = {"stale": " (CSV without checkpoint, cannot be continued)",
                    "running": " (by another process)"}.get(st, "")
            print(f"skip {r.name}: {st}{note}", flush=True)
        else:
            todo.append((r, st))
    active = {}
    failed = []
    last_report = time.monotonic()
    while todo or active:
        while todo and len(active) < jobs:
            r, st = todo.pop(0)
            cmd = command(r, paths, binary, st)
            log = open(paths.log(r), "a")
            log.write(f"# {time.strftime('%Y-%m-%d %H:%M:%S')} {' '.join(cmd)}\n")
            log.flush()
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
            paths.lock(r).write_text(f"{proc.pid}\n")
            active[r] = (proc, log, time.monotonic())
            print(f"{'resume' if st == 'resume' else 'start'} {r.name} (pid {proc.pid}), "
                  f"{len(todo)} queued", flush=True)
        time.sleep(0.2)
        for r, (proc, log, t0) in list(active.items()):
            if proc.poll() is None:
                continue
            log.close()
            paths.lock(r).unlink(missing_ok=True)
            del active[r]
            if proc.returncode != 0:
                failed.append(r)
                print(f"FAILED {r.name} (exit {proc.returncode}): {last_line(paths.log(r))}",
                      flush=True)
            else:
                print(f"done {r.name} in {time.monotonic() - t0:.0f} s", flush=True)
        if active and time.monotonic() - last_report >= progress_every:
            last_report = time.monotonic()
            for r in active:
                print(f"  {r.name}: {last_line(paths.log(r))}", flush=True)
    return failed


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def _fmt(x):
    return "" if x is None or not math.isfinite(x) else f"{x:.4g}"


def load_runs(runs, paths):
    """{run: md columns} of the runs with at least one data row."""
    out = {}
    for r in runs:
        if paths.csv(r).exists():
            md = read_md(paths.csv(r))
            if md:
                out[r] = md
    return out


def kinetic_by_scene(md_runs):
    """The kinetic variants per scene, through the output times t* > 0 of its longest MD run."""
    out = {}
    for scene in sorted({r.scene for r in md_runs}):
        longest = max((md for r, md in md_runs.items() if r.scene == scene),
                      key=lambda md: md["t_star"][-1])
        t_star = longest["t_star"][longest["t_star"] > 0]
        phi, k, c_dq = scene
        out[scene] = (t_star, kinetic_runs({"phi": phi, "K": k, "C_dq": c_dq}, t_star))
    return out


def _se(values):
    """The standard error of the mean of `values` (two values: half their spread); None for
    one value."""
    return values.std(ddof=1) / math.sqrt(len(values)) if len(values) > 1 else None


def agreement_rows(md_runs, kinetic):
    """Per scene, N, t*, observable, variant: MD seed mean and its standard error, kinetic
    value, relative deviation (kinetic/MD - 1) as seed mean and standard error (with two seeds
    the s.e. is half their spread)."""
    rows = []
    groups = {}
    for r, md in md_runs.items():
        groups.setdefault((r.scene, r.n), []).append((r, md))
    for (scene, n), members in sorted(groups.items()):
        t_kin, kin = kinetic[scene]
        for target in AGREEMENT_TIMES:
            j = nearest_index(t_kin, target, 0.6)
            if j is None:
                continue
            values = {}
            for r, md in members:
                i = nearest_index(md["t_star"], target, 0.6)
                if i is not None:
                    for key, col in MD_KEYS.items():
                        values.setdefault(key, []).append(md[col][i])
            if not values:
                continue
            for key, vals in values.items():
                vals = np.array(vals)
                for variant, res in kin.items():
                    k_val = res[key][j + 1]
                    dev = k_val / vals - 1
                    rows.append([
                        *scene, n, len(vals), target, key, _fmt(vals.mean()),
                        _fmt(_se(vals)), variant, _fmt(k_val), _fmt(dev.mean()),
                        _fmt(_se(dev)),
                    ])
    return rows


def box_length(run):
    """L = (N pi / (6 phi))^(1/3) in monomer diameters."""
    return (run.n * math.pi / (6 * run.phi)) ** (1 / 3)


def shear_instability_length(md, i, phi):
    """L_c = 2 pi / k_c of the homogeneous cooling state's shear mode at MD row i: a transverse
    velocity mode of wave number k decays as exp(-eta k^2 t / rho) while the thermal speed decays
    as exp(-zeta t / 2), so it grows against the thermal motion for k < k_c = (rho zeta /
    (2 eta))^(1/2) (Goldhirsch & Zanetti, PRL 70, 1619 (1993); Brey, Ruiz-Montero & Cubero,
    PRE 60, 3150 (1999)). zeta = -d ln T/dt from the MD's own T (central difference), rho = the
    monomer mass density 6 phi / pi, eta = (5/16) (T/pi)^(1/2) the dilute Chapman-Enskog shear
    viscosity of unit spheres (the Enskog and inelastic corrections to eta, which raise L_c by
    tens of per cent, are left out). None where T does not fall."""
    if i < 1 or i + 1 >= len(md["t_star"]) or min(md["T"][i - 1:i + 2]) <= 0:
        return None
    zeta = -(math.log(md["T"][i + 1]) - math.log(md["T"][i - 1])) / (
        md["t_star"][i + 1] - md["t_star"][i - 1])
    if zeta <= 0:
        return None
    eta = 5 / 16 * math.sqrt(md["T"][i] / math.pi)
    rho = 6 * phi / math.pi
    return 2 * math.pi / math.sqrt(rho * zeta / (2 * eta)), zeta


def instability_rows(md_runs):
    rows = []
    for r, md in md_runs.items():
        for target in AGREEMENT_TIMES:
            i = nearest_index(md["t_star"], target, 0.6)
            res = None if i is None else shear_instability_length(md, i, r.phi)
            if res is None:
                continue
            l_c, zeta = res
            # The Mach number's noise floor sqrt(N_occ / N_agg) (docs/analysis-flow.md) with
            # every one of the M^3 flow cells (edge >= 10, the FMU's default) occupied: an upper
            # bound, so Ma_flow = sqrt(Ma^2 - floor^2) is a lower bound of the flow's Mach number.
            cells = max(1, math.floor(box_length(r) / 10.0)) ** 3
            floor = math.sqrt(cells / md["N_agg"][i])
            ma = md["Ma"][i]
            rows.append([r.name, r.n, *r.scene, target, _fmt(md["T"][i]), _fmt(zeta),
                         _fmt(l_c), _fmt(box_length(r)), _fmt(box_length(r) / l_c),
                         _fmt(ma), _fmt(floor), _fmt(math.sqrt(max(0.0, ma * ma - floor * floor))),
                         _fmt(md["largest_cluster"][i] / r.n)])
    return rows


def b_summary(t, b, share_of_largest, share=0.1):
    """(index of the largest B while the largest cluster holds < `share` of the monomers, first
    t* with B > 1 or None, first t* when a cluster holds `share` or None)."""
    finite = share_of_largest < share
    i = int(np.argmax(np.where(finite, b, -np.inf)))
    above = np.nonzero(b > 1)[0]
    return (i, t[above[0]] if len(above) else None,
            t[np.nonzero(~finite)[0][0]] if (~finite).any() else None)


def bjerrum_rows(md_runs, kinetic, share=0.1):
    """Per run: the largest B (and its t*) while the largest cluster holds < `share` of the
    monomers, the first t* with B > 1, and the largest kinetic B of each variant."""
    rows = []
    for r, md in md_runs.items():
        t, b = md["t_star"], md["B"]
        i, above, big = b_summary(t, b, md["largest_cluster"] / r.n, share)
        _, kin = kinetic[r.scene]
        rows.append([r.name, r.n, *r.scene, r.seed, _fmt(t[-1]), _fmt(b[i]), _fmt(t[i]),
                     _fmt(above) if above is not None else "",
                     _fmt(big) if big is not None else "",
                     *[_fmt(np.max(res["B"])) for res in kin.values()]])
    return rows


# The analysis variants of B (examples/paper_run.rs, variant columns) against the default `B`:
# the two causes of the MD's B > 1 the study checks, the temperature and the aggregate rule.
B_DEFINITIONS = {
    "B": "default: bound aggregates, T without the local flow (cells of 10 d0)",
    "B_global": "T with the local flow in it (only the mean velocity removed)",
    "B_cell5": "T without the local flow on cells of 5 d0",
    "B_uncorr": "T normalised by 1/N_agg (the paper's text read literally)",
    "B_finite": "aggregates that do not percolate",
    "B_distance": "the paper's distance rule (every pair in contact)",
    "B_free": "free monomers (mass 1) only, population T, d = 1",
    "B_monomers": "every monomer on its own, d = 1",
}
CAUSE_TIMES = (5, 10, 20, 30, 50)


def cause_rows(md_runs, share=0.1):
    """Per run with the variant columns and per B definition: B at CAUSE_TIMES, the largest B
    while no cluster (bound rule) holds `share` of the monomers and its t*, the first t* with
    B > 1, and the least and largest ratio to the default B over the rows with default
    B > 0.5 while no cluster holds `share` (the range that decides B > 1)."""
    rows = []
    for r, md in md_runs.items():
        if "B_global" not in md:
            continue
        t, b0 = md["t_star"], md["B"]
        share_of_largest = md["largest_cluster"] / r.n
        window = (b0 > 0.5) & (share_of_largest < share)
        for col in B_DEFINITIONS:
            b = md[col]
            at = [nearest_index(t, x, 0.6) for x in CAUSE_TIMES]
            i, above, _ = b_summary(t, b, share_of_largest, share)
            ratio = b[window] / b0[window]
            rows.append([r.name, r.n, *r.scene, r.seed, col,
                         *[_fmt(b[j]) if j is not None else "" for j in at],
                         _fmt(b[i]), _fmt(t[i]), _fmt(above) if above is not None else "",
                         _fmt(ratio.min()) if window.any() else "",
                         _fmt(ratio.max()) if window.any() else ""])
    return rows


# t* windows of the D_f table (Fig. 5d in numbers).
DF_WINDOWS = ((25, 35), (35, 50), (50, 70), (70, 100), (100, 150), (150, 200))


def df_window_rows(md_runs):
    """Per run: the mean of the CSV's D_f (where defined, > 0) over each window of t*."""
    rows = []
    for r, md in md_runs.items():
        t, d = md["t_star"], md["D_f"]
        means = []
        for a, b in DF_WINDOWS:
            m = (t >= a) & (t < b) & (d > 0)
            means.append(f"{d[m].mean():.2f}" if m.any() else "–")
        rows.append([r.name] + means)
    return rows


def _dev_cell(dev, se):
    if dev == "":
        return ""
    return f"{float(dev):+.3f}" if se == "" else f"{float(dev):+.3f} ± {float(se):.3f}"


def print_tables(agreement, bjerrum, instability, df_rows=(), run_rows=(), causes=()):
    """The study's tables in Markdown on stdout (docs/study-kinetic-vs-md.md quotes them)."""
    print("\nruns (wall s: one thread, from the CSV)")
    print("| run | t_end | state | t* reached | wall s |")
    print("|---|---|---|---|---|")
    for row in run_rows:
        reached = f"{float(row[8]):.0f}" if row[8] else "–"
        wall = f"{float(row[9]):.0f}" if row[9] else "–"
        print(f"| {row[0]} | {row[6]:g} | {row[7]} | {reached} | {wall} |")
    cells = {}
    for row in agreement:
        phi, k, c, n, seeds, t, key, _, _, variant, _, dev, se = row
        cells.setdefault(variant, {}).setdefault((phi, k, c, n, seeds, t), {})[key] = (
            _dev_cell(dev, se))
    for variant, by_point in cells.items():
        print(f"\n(kinetic {variant} - MD)/MD, seed mean ± s.e. (two seeds: ± half their "
              "spread; one seed: no ±)")
        print("| scene | N | seeds | t* | n* | T* | ⟨δq²⟩* | B |")
        print("|---|---|---|---|---|---|---|---|")
        for (phi, k, c, n, seeds, t), by_key in by_point.items():
            scene = "paper" if (phi, k, c) == tuple(PAPER_SCENE.values()) else scene_title(
                (phi, k, c))
            print(f"| {scene} | {n} | {seeds} | {t} | "
                  + " | ".join(by_key.get(key, "") for key in MD_KEYS) + " |")
    print("\nB: largest while no cluster holds 10 % of N (t*), first t* with B > 1, "
          "t* when a cluster first holds 10 %, kinetic largest B (integrals, Enskog on)")
    print("| run | t* reached | B max (t*) | B > 1 from | 10 % cluster at "
          "| kinetic B max (scene's t* range) |")
    print("|---|---|---|---|---|---|")
    for row in bjerrum:
        print(f"| {row[0]} | {row[6]} | {row[7]} ({row[8]}) | {row[9] or '–'} | "
              f"{row[10] or '–'} | {row[11]} |")
    print("\nD_f, mean over t* windows")
    print("| run | " + " | ".join(f"{a}–{b}" for a, b in DF_WINDOWS) + " |")
    print("|---|" + "---|" * len(DF_WINDOWS))
    for row in df_rows:
        print("| " + " | ".join(row) + " |")
    print("\nshear-instability length L_c against the box L")
    print("| run | t* | T* | ζ | L_c | L | L/L_c | Ma | Ma floor | Ma flow | largest/N |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for row in instability:
        print("| " + " | ".join(str(x) for x in [row[0]] + row[5:]) + " |")
    if causes:
        print("\nB by definition (the causes of B > 1): B at t*, the largest B while no cluster "
              "holds 10 % of N (t*), first t* with B > 1")
        print("| run | B | " + " | ".join(f"t* = {x}" for x in CAUSE_TIMES)
              + " | max (t*) | > 1 from | / B (B > 0.5, no 10 % cluster) |")
        print("|---|---|" + "---|" * len(CAUSE_TIMES) + "---|---|---|")
        for row in causes:
            lo, hi = row[-2:]
            print(f"| {row[0]} | {row[6]} | " + " | ".join(row[7:7 + len(CAUSE_TIMES)])
                  + f" | {row[-5]} ({row[-4]}) | {row[-3] or '–'} | "
                  + (f"{float(lo):.3f}–{float(hi):.3f}" if lo else "–") + " |")
        print_cause_summary(causes)


def _span(values, fmt):
    """'a–b' of the non-empty `values` (one value or all equal: 'a'), '–' when none."""
    v = sorted(float(x) for x in values if x != "")
    if not v:
        return "–"
    lo, hi = fmt.format(v[0]), fmt.format(v[-1])
    return lo if lo == hi else f"{lo}–{hi}"


def _seeds(count):
    return "1 seed" if count == 1 else f"{count} seeds"


def print_cause_summary(causes):
    """The causes table per scene and N over its runs (seeds): first t* with B > 1, and the
    ratio to the default B while default B > 0.5 and no cluster holds 10 %."""
    groups = {}
    for row in causes:
        groups.setdefault(tuple(row[2:5]) + (row[1],), []).append(row)
    keys = sorted(groups)
    print("\nB by definition, per scene (runs with the variant columns; ranges over the seeds): "
          "first t* with B > 1; B / default B while default B > 0.5 and no cluster holds 10 %")
    print("| definition | " + " | ".join(
        f"{scene_title(k[:3])}, N = {k[3]} ({_seeds(len({r[5] for r in groups[k]}))})"
        for k in keys) + " |")
    print("|---|" + "---|" * len(keys))
    for col in B_DEFINITIONS:
        cells = []
        for k in keys:
            rows = [r for r in groups[k] if r[6] == col]
            first = _span([r[-3] for r in rows], "{:.0f}")
            ratio = _span([r[-2] for r in rows] + [r[-1] for r in rows], "{:.2f}")
            cells.append(f"{first}; {ratio}")
        print(f"| `{col}` | " + " | ".join(cells) + " |")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


COLOURS = ["k", "tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown"]


def _n_colour(ns):
    return {n: COLOURS[i % len(COLOURS)] for i, n in enumerate(sorted(ns))}


def _positive(y):
    y = np.asarray(y, dtype=float)
    return np.where(y > 0, y, np.nan)


def plot_fig3(scene, md_runs, kinetic, png):
    plt = _plt()
    members = {r: md for r, md in md_runs.items() if r.scene == scene}
    colour = _n_colour({r.n for r in members})
    panels = [("T_star", "T", "T*"), ("dq2_star", "dq2", "⟨δq²⟩*"),
              ("n_star", "n", "n*"), ("B", "B", "B")]
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.2))
    t_kin, kin = kinetic[scene]
    for ax, (kkey, mkey, title) in zip(axes, panels):
        for r, md in sorted(members.items(), key=lambda x: (x[0].n, x[0].seed)):
            keep = md["t_star"] > 0
            ax.plot(md["t_star"][keep], _positive(md[mkey][keep]), ".-", ms=2, lw=0.5,
                    color=colour[r.n], alpha=1.0 if r.seed == 1 else 0.55,
                    label=f"MD N = {r.n}, seed {r.seed}")
        for (variant, res), style in zip(kin.items(), ("-", "--", ":", "-.")):
            ax.plot(t_kin, _positive(res[kkey][1:]), style, color="tab:gray", lw=1.5,
                    label=f"kinetic {variant}")
        if mkey == "B":
            ax.axhline(1.0, color="tab:red", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("t*")
        ax.set_title(title)
    axes[0].legend(fontsize=6)
    fig.suptitle(f"MD against the kinetic model, {scene_title(scene)}")
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def plot_b(md_runs, kinetic, png):
    plt = _plt()
    scenes = sorted(kinetic)
    fig, axes = plt.subplots(1, len(scenes), figsize=(4.2 * len(scenes), 4), squeeze=False,
                             sharey=True)
    for ax, scene in zip(axes[0], scenes):
        members = {r: md for r, md in md_runs.items() if r.scene == scene}
        colour = _n_colour({r.n for r in members})
        for r, md in sorted(members.items(), key=lambda x: (x[0].n, x[0].seed)):
            keep = md["t_star"] > 0
            ax.plot(md["t_star"][keep], md["B"][keep], "-", lw=0.8, color=colour[r.n],
                    alpha=1.0 if r.seed == 1 else 0.55, label=f"MD N = {r.n}, seed {r.seed}")
        t_kin, kin = kinetic[scene]
        for (variant, res), style in zip(kin.items(), ("-", "--", ":", "-.")):
            ax.plot(t_kin, res["B"][1:], style, color="tab:gray", label=f"kinetic {variant}")
        ax.axhline(1.0, color="tab:red", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("t*")
        ax.set_title(scene_title(scene), fontsize=9)
        ax.legend(fontsize=6)
    axes[0][0].set_ylabel("B (all aggregates)")
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def plot_b_causes(md_runs, png):
    """B of every definition in B_DEFINITIONS against t* (top) and over the default B
    (bottom), one column per scene, of the runs with the variant columns (seed 1 solid, seed 2
    dashed)."""
    plt = _plt()
    scenes = sorted({r.scene for r in md_runs})
    colours = COLOURS + ["tab:olive"]
    fig, axes = plt.subplots(2, len(scenes), figsize=(5.5 * len(scenes), 8), squeeze=False,
                             sharex="col")
    for c, scene in enumerate(scenes):
        top, bottom = axes[0][c], axes[1][c]
        members = sorted(((r, md) for r, md in md_runs.items() if r.scene == scene),
                         key=lambda x: (x[0].n, x[0].seed))
        for k, col in enumerate(B_DEFINITIONS):
            for j, (r, md) in enumerate(members):
                keep = md["t_star"] > 0
                t, b, b0 = md["t_star"][keep], md[col][keep], md["B"][keep]
                style = dict(ls="-" if j == 0 else "--", lw=0.8,
                             color=colours[k % len(colours)])
                top.plot(t, b, label=f"{col}: {B_DEFINITIONS[col]}" if j == 0 else None,
                         **style)
                bottom.plot(t, np.where(b0 > 0, b / np.where(b0 > 0, b0, 1), np.nan),
                            **style)
        top.axhline(1.0, color="tab:red", lw=0.8)
        bottom.axhline(1.0, color="tab:gray", lw=0.8)
        bottom.set_ylim(0.5, 2.0)
        for ax in (top, bottom):
            ax.set_xscale("log")
        top.set_yscale("log")
        bottom.set_xlabel("t*")
        runs = ", ".join(f"N = {r.n} s{r.seed}" for r, _ in members)
        top.set_title(f"{scene_title(scene)} ({runs})", fontsize=8)
    axes[0][0].set_ylabel("B = K⟨δq²⟩/(T d)")
    axes[1][0].set_ylabel("B / default B")
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def plot_series(md_runs, column, ylabel, png, scale=None, references=()):
    """One curve per run (colour per scene, line style per N) of `column` against t*, with
    horizontal reference lines (value, label)."""
    plt = _plt()
    scenes = sorted({r.scene for r in md_runs})
    colour = {s: COLOURS[i % len(COLOURS)] for i, s in enumerate(scenes)}
    ns = sorted({r.n for r in md_runs})
    style = {n: ("-", "--", ":", "-.")[i % 4] for i, n in enumerate(ns)}
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r, md in sorted(md_runs.items(), key=lambda x: (x[0].scene, x[0].n, x[0].seed)):
        keep = md["t_star"] > 0
        y = md[column][keep] / (r.n if scale == "per_monomer" else 1)
        ax.plot(md["t_star"][keep], np.where(y > 0, y, np.nan), style[r.n], lw=0.8,
                color=colour[r.scene], label=f"{scene_title(r.scene)}, N = {r.n}, s{r.seed}")
    # The t* range of the runs even where no value is positive (D_f undefined early).
    t_all = np.concatenate([md["t_star"][md["t_star"] > 0] for md in md_runs.values()])
    ax.set_xlim(t_all.min(), t_all.max())
    for value, label in references:
        ax.axhline(value, color="tab:gray", ls="--", lw=0.8)
        ax.text(0.01, value, label, fontsize=7, va="bottom", transform=ax.get_yaxis_transform())
    ax.set_xscale("log")
    if scale == "per_monomer":
        ax.set_yscale("log")
    ax.set_xlabel("t*")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=5, ncol=2)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def read_clusters(path):
    """{t*: (mass, R_g)} of a per-cluster table, R_g finite (spanning clusters left out)."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    out = {}
    for r in rows:
        rg = float(r["R_g"])
        if math.isfinite(rg):
            out.setdefault(float(r["t_star"]), []).append((int(r["mass"]), rg))
    return {t: np.array(v, dtype=float).T for t, v in sorted(out.items())}


def plot_m_rg(run, clusters, png, min_mass=10):
    """m against R_g at the table's times, with the fit ln R_g = a + ln m / D_f over m >=
    min_mass (the analysis' default estimator, docs/analysis-fractal-fit.md)."""
    plt = _plt()
    times = list(clusters)[:3]
    fig, axes = plt.subplots(1, len(times), figsize=(4.5 * len(times), 4), squeeze=False)
    for ax, t in zip(axes[0], times):
        m, rg = clusters[t]
        ax.loglog(rg, m, ".", ms=2, color="k", alpha=0.5)
        big = (m >= min_mass) & (rg > 0)
        title = f"t* = {t:.0f}"
        if big.sum() >= 3 and m[big].max() >= 10 * m[big].min():
            slope, icpt = np.polyfit(np.log(m[big]), np.log(rg[big]), 1)
            mm = np.array([m[big].min(), m[big].max()])
            ax.loglog(np.exp(icpt) * mm ** slope, mm, "-", color="tab:red")
            title += f", D_f = {1 / slope:.2f} ({big.sum()} clusters ≥ {min_mass})"
        ax.set_xlabel("R_g (d0)")
        ax.set_ylabel("m (monomers)")
        ax.set_title(title, fontsize=9)
    fig.suptitle(f"mass against radius of gyration, {scene_title(run.scene)}, N = {run.n}, "
                 f"seed {run.seed}")
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def report(runs, paths, prefix):
    all_runs = load_runs(runs, paths)
    # Repeats for the variant columns only enter the causes' table (they are no new seeds).
    md_runs = {r: md for r, md in all_runs.items() if not r.tag}
    run_rows = []
    for r in runs:
        row = last_row(paths.csv(r))
        run_rows.append([r.name, r.n, r.phi, r.K, r.C_dq, r.seed, r.t_end, state(r, paths),
                         row["t_star"] if row else "", row["wall_s"] if row else ""])
    write_csv(paths.data / f"{prefix}_runs.csv",
              ["run", "N", "phi", "K", "C_dq", "seed", "t_end", "state", "t_reached", "wall_s"],
              run_rows)
    if not md_runs:
        print("no MD data yet: nothing to compare")
        return
    if not KINETIC_FMU.exists():
        sys.exit(f"paper_study: {KINETIC_FMU} missing: run ./examples/build_fmus.sh first")
    kinetic = kinetic_by_scene(md_runs)
    kin_rows = []
    for scene, (t_star, kin) in kinetic.items():
        for variant, res in kin.items():
            for i, t in enumerate(t_star):
                kin_rows.append([*scene, variant, f"{t:.6f}"]
                                + [_fmt(res[k][i + 1]) for k in ("n_star", "T_star",
                                                                 "dq2_star", "B", "d_star")])
    write_csv(paths.data / f"{prefix}_kinetic.csv",
              ["phi", "K", "C_dq", "variant", "t_star", "n", "T", "dq2", "B", "d"], kin_rows)
    agreement = agreement_rows(md_runs, kinetic)
    write_csv(paths.data / f"{prefix}_agreement.csv",
              ["phi", "K", "C_dq", "N", "seeds", "t_star", "observable", "md_mean", "md_se",
               "variant", "kinetic", "rel_dev_mean", "rel_dev_se"], agreement)
    bjerrum = bjerrum_rows(md_runs, kinetic)
    instability = instability_rows(md_runs)
    write_csv(paths.data / f"{prefix}_B.csv",
              ["run", "N", "phi", "K", "C_dq", "seed", "t_reached", "B_max_finite",
               "t_B_max_finite", "t_first_B_above_1", "t_largest_10pct"]
              + [f"B_max_kinetic {v}" for v in kinetic[next(iter(kinetic))][1]],
              bjerrum)
    write_csv(paths.data / f"{prefix}_instability.csv",
              ["run", "N", "phi", "K", "C_dq", "t_star", "T", "zeta", "L_c", "L", "L_over_L_c",
               "Ma", "Ma_floor", "Ma_flow", "largest_share"], instability)
    causes = cause_rows(all_runs)
    write_csv(paths.data / f"{prefix}_causes.csv",
              ["run", "N", "phi", "K", "C_dq", "seed", "definition"]
              + [f"B_t{x}" for x in CAUSE_TIMES]
              + ["B_max_finite", "t_B_max_finite", "t_first_B_above_1", "ratio_to_B_min",
                 "ratio_to_B_max"], causes)
    print_tables(agreement, bjerrum, instability, df_window_rows(md_runs), run_rows, causes)
    pngs = []
    for scene in kinetic:
        png = paths.png / f"{prefix}_fig3_{scene_label(scene)}.png"
        plot_fig3(scene, md_runs, kinetic, png)
        pngs.append(png)
    pngs.append(paths.png / f"{prefix}_B.png")
    plot_b(md_runs, kinetic, pngs[-1])
    with_variants = {r: md for r, md in all_runs.items() if "B_global" in md}
    if with_variants:
        pngs.append(paths.png / f"{prefix}_B_causes.png")
        plot_b_causes(with_variants, pngs[-1])
    pngs.append(paths.png / f"{prefix}_fig5_Df.png")
    # The paper's Fig. 5d reference values: ballistic cluster-cluster and diffusion-limited
    # particle-cluster aggregation.
    plot_series(md_runs, "D_f", "$D_f$ (clusters ≥ 10 monomers)", pngs[-1],
                references=((1.94, "BCCA 1.94"), (2.46, "DLPCA 2.46")))
    pngs.append(paths.png / f"{prefix}_largest.png")
    plot_series(md_runs, "largest_cluster", "largest cluster / N", pngs[-1],
                scale="per_monomer")
    with_clusters = [r for r in runs if paths.clusters(r).exists()]
    for r in with_clusters:
        clusters = read_clusters(paths.clusters(r))
        if clusters:
            pngs.append(paths.png / f"{prefix}_fig5_m_Rg.png")
            plot_m_rg(r, clusters, pngs[-1])
            break
    for p in pngs:
        print(f"wrote {p}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", choices=sorted(GRIDS), default="subset")
    ap.add_argument("--jobs", type=int, default=1, help="MD runs at a time (one thread each)")
    ap.add_argument("--out", help="one folder for everything (default: see above)")
    ap.add_argument("--bin", help="the paper_run binary (default: cargo build --release "
                    "--example paper_run)")
    ap.add_argument("--list", action="store_true", help="print the grid and its states only")
    ap.add_argument("--plots-only", action="store_true", help="no MD runs: CSVs and PNGs of "
                    "what exists")
    ap.add_argument("--progress-every", type=float, default=60.0, help="seconds")
    args = ap.parse_args()
    if args.jobs < 1:
        ap.error(f"--jobs: expected a whole number >= 1, got {args.jobs}")
    runs = GRIDS[args.grid]()
    if args.out:
        out = pathlib.Path(args.out)
        paths = Paths(data=out, png=out, work=out / "ckpt")
    else:
        paths = Paths(data=ROOT / "docs" / "data", png=ROOT / "examples" / "out",
                      work=ROOT / "examples" / "out" / "paper_study")
    for d in (paths.data, paths.png, paths.work):
        d.mkdir(parents=True, exist_ok=True)
    prefix = "study" if args.grid == "subset" else f"study_{args.grid}"

    if args.list:
        for r in runs:
            row = last_row(paths.csv(r))
            reached = f"t* {float(row['t_star']):.1f}, {float(row['wall_s']):.0f} s" if row else ""
            print(f"{r.name:45s} t_end {r.t_end:6g}  {state(r, paths):8s} {reached}")
        return
    failed = []
    if not args.plots_only:
        binary = args.bin
        if binary is None:
            subprocess.run(["cargo", "build", "--release", "--example", "paper_run"],
                           cwd=ROOT, check=True)
            binary = ROOT / "target" / "release" / "examples" / "paper_run"
        if shutil.which(str(binary)) is None and not pathlib.Path(binary).exists():
            sys.exit(f"paper_study: no paper_run binary at {binary}")
        failed = run_grid(runs, paths, binary, args.jobs, args.progress_every)
    report(runs, paths, prefix)
    if failed:
        sys.exit(f"paper_study: {len(failed)} run(s) failed: "
                 + ", ".join(r.name for r in failed))


if __name__ == "__main__":
    main()
