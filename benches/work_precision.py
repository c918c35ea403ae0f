#!/usr/bin/env python3
"""Work-precision report of the ODE integrator, in one command:

    .venv/bin/python benches/work_precision.py [--diffsol] [--no-build] [--group generic|kinetic|all]

1. builds the C ABI of the benchmark scenes (`cargo build --release --example work_precision_ffi`),
2. runs the Rust bench (`cargo bench --bench work_precision`, with `--features bench-diffsol`
   under --diffsol): Method::Auto (DOP853 while not stiff, Rodas5P while stiff: what
   KineticSim and its FMU use) landing on every output time (`auto`, as the FMU) and
   interpolating them with the continuous extensions (`auto-dense`, as SciPy's t_eval),
   Rodas5P the same two ways (`rodas5p`, `rodas5p-dense`: the kinetic model's method before
   Auto, `integrator = rodas5p`) and Rodas4 (and diffsol) at rtol 1e-3 … 1e-12, CSV to
   target/work_precision/,
3. runs SciPy's solve_ivp (Radau, BDF, LSODA; DOP853 too on the scenes that are not stiff) on
   the *same compiled* right-hand side and Jacobian through ctypes, at the same tolerances and
   output times,
4. prints the tables and writes, per group of scenes, a table and a plot:
   generic (haff, robertson, chain) → docs/solver-work-precision-table.md / .png,
   kinetic (kinetic_haff, table_stiff, integrals_default: the kinetic model exactly as
   KineticSim integrates it) → docs/kinetic-work-precision-table.md / .png.
   `--group` (default all) runs one group only and leaves the other group's files alone.

Error: max over the 100 output times and the components of |y − y_ref| / (|y_ref| + floor_i) of
the observed state (kinetic scenes: (n, T, <dq^2>) of the integrated z = (ln n, ln T, <dq^2>))
against the closed form, or against the tightest Rust run where there is none (see
benches/work_precision/scenes.rs). The kinetic scenes are integrated in KineticSim's log time
s = ln(1 + t/t_c) by every solver. Time: process CPU time of one whole run (setup included;
the kinetic right-hand side is built once per scene, before any timing),
minimum over repetitions (Rust: ≥ 3, until 0.2 s are spent; SciPy: ≥ 3 until 0.3 s are
spent, or a single run where one takes > 0.1 s).
Needs numpy, scipy, matplotlib (`python3 -m venv .venv && .venv/bin/pip install numpy scipy
matplotlib`).
"""

import argparse
import csv
import ctypes
import math
import os
import pathlib
import platform
import subprocess
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "target" / "work_precision"
LIB = ROOT / "target" / "release" / "examples" / "libwork_precision_ffi.so"
DOCS = ROOT / "docs"
RTOLS = [10.0**-k for k in range(3, 13)]
SCIPY_METHODS = ["Radau", "BDF", "LSODA"]
# SciPy's explicit DOP853 where the scene is not stiff (on table_stiff, robertson and chain its
# steps are bounded by stability: minutes per run through ctypes, and never the fastest).
NONSTIFF_SCENES = {"kinetic_haff", "integrals_default", "haff"}
# Speed-up tables for these of our solvers (the shipped method, landing and interpolating).
OWN_SOLVERS = ("auto", "auto-dense")
N = 3
GROUPS = {
    "generic": ["haff", "robertson", "chain"],
    "kinetic": ["kinetic_haff", "table_stiff", "integrals_default"],
}
DOC_STEM = {"generic": "solver-work-precision", "kinetic": "kinetic-work-precision"}


def build(diffsol: bool, names) -> None:
    subprocess.run(["cargo", "build", "--release", "--example", "work_precision_ffi"],
                   cwd=ROOT, check=True)
    cmd = ["cargo", "bench", "--bench", "work_precision"]
    if diffsol:
        cmd += ["--features", "bench-diffsol"]
    subprocess.run(cmd + ["--", "--out", str(OUT), "--only", ",".join(names)], cwd=ROOT, check=True)


class Scene:
    """One scene: metadata from scenes.csv, f and J from the compiled Rust code."""

    def __init__(self, lib, row):
        self.lib = lib
        index = int(row["index"])
        # Builds the scene's RHS once (kinetic: ≈ 0.1 s); timed runs only call it.
        self.handle = ctypes.c_void_p(lib.wp_scene_new(index))
        assert self.handle.value, f"no scene {index} in the cdylib"
        self.name = row["scene"]
        self.t_end = float(row["t_end"])
        self.y0 = np.array([float(row[f"y0_{i}"]) for i in range(N)])
        self.scale = np.array([float(row[f"scale_{i}"]) for i in range(N)])
        self.floor = np.array([float(row[f"floor_{i}"]) for i in range(N)])
        self.rtols = [r for r in RTOLS if r >= float(row["tightest_rtol"]) * (1 - 1e-9)]
        ref = np.loadtxt(OUT / f"reference_{self.name}.csv", delimiter=",", skiprows=1)
        # t: output times; t_int: the solvers' independent variable there (log time for the
        # kinetic scenes); reference: observed state.
        self.times, self.t_int, self.reference = ref[:, 0], ref[:, 1], ref[:, 2:]
        self._dbl3 = ctypes.POINTER(ctypes.c_double)

    def fun(self, t, y):
        y = np.ascontiguousarray(y, dtype=np.float64)
        out = np.empty(N)
        self.lib.wp_rhs(self.handle, t, y.ctypes.data_as(self._dbl3), out.ctypes.data_as(self._dbl3))
        return out  # NaN where the Rust RHS reports OutOfDomain

    def jac(self, t, y):
        y = np.ascontiguousarray(y, dtype=np.float64)
        out = np.empty((N, N))
        self.lib.wp_jac(self.handle, t, y.ctypes.data_as(self._dbl3), out.ctypes.data_as(self._dbl3))
        return out

    def observe(self, ys):
        """The observed state of integrated states ys (rows), through the cdylib's wp_observe."""
        obs = np.empty_like(ys)
        for k in range(ys.shape[0]):
            y = np.ascontiguousarray(ys[k], dtype=np.float64)
            o = np.empty(N)
            self.lib.wp_observe(self.handle, y.ctypes.data_as(self._dbl3), o.ctypes.data_as(self._dbl3))
            obs[k] = o
        return obs

    def error(self, ys):
        """ys: integrated states, array (len(times), N)."""
        if ys.shape != self.reference.shape or not np.all(np.isfinite(ys)):
            return math.inf
        obs = self.observe(ys)
        return float(np.max(np.abs(obs - self.reference) / (np.abs(self.reference) + self.floor)))


def load_scenes(names):
    lib = ctypes.CDLL(str(LIB))
    dbl_p = ctypes.POINTER(ctypes.c_double)
    for name in ("wp_rhs", "wp_jac"):
        fn = getattr(lib, name)
        fn.argtypes = [ctypes.c_void_p, ctypes.c_double, dbl_p, dbl_p]
        fn.restype = ctypes.c_int32
    lib.wp_observe.argtypes = [ctypes.c_void_p, dbl_p, dbl_p]
    lib.wp_observe.restype = ctypes.c_int32
    lib.wp_scene_new.argtypes = [ctypes.c_uint32]
    lib.wp_scene_new.restype = ctypes.c_void_p
    lib.wp_scene_free.argtypes = [ctypes.c_void_p]
    lib.wp_scene_count.restype = ctypes.c_uint32
    with open(OUT / "scenes.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["scene"] in names]
    assert all(int(r["index"]) < lib.wp_scene_count() for r in rows), "scenes.csv and the cdylib disagree"
    return [Scene(lib, row) for row in rows]


class Failed:
    """Stands in for a solve_ivp result where SciPy raised (e.g. a NaN Jacobian: the Rust RHS
    reports a state outside the model's domain as NaN)."""

    def __init__(self, error):
        self.message, self.nfev, self.status = f"raised {error!r}", 0, -1


def run_scipy(scene, method, rtol):
    try:
        sol = solve_ivp(scene.fun, (0.0, scene.t_int[-1]), scene.y0, method=method,
                        t_eval=scene.t_int, rtol=rtol, atol=rtol * scene.scale, jac=scene.jac)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as error:
        return None, Failed(error)
    if sol.status != 0:
        return None, sol
    return sol.y.T, sol


def min_cpu_time(fn, budget=0.3):
    best, spent, reps = math.inf, 0.0, 0
    while reps < 3 or spent < budget:
        t0 = time.process_time()
        fn()
        dt = time.process_time() - t0
        best, spent, reps = min(best, dt), spent + dt, reps + 1
        if dt > 0.1:  # one slow run is measurement enough (and keeps the report ≈ 3 min)
            break
    return best


def scipy_methods(scene):
    return SCIPY_METHODS + (["DOP853"] if scene.name in NONSTIFF_SCENES else [])


def scipy_rows(scenes):
    rows = []
    for scene in scenes:
        for method in scipy_methods(scene):
            for rtol in scene.rtols:
                ys, sol = run_scipy(scene, method, rtol)
                err = scene.error(ys) if ys is not None else math.inf
                cpu = min_cpu_time(lambda: run_scipy(scene, method, rtol)) if math.isfinite(err) else math.nan
                rows.append(dict(solver=f"scipy-{method}", scene=scene.name, rtol=rtol, error=err,
                                 cpu_s=cpu, steps=0, rhs_evals=sol.nfev))
                print(f"  {scene.name:<10} scipy-{method:<6} rtol {rtol:.0e}: error {err:.2e}, "
                      f"{cpu * 1e6:10.0f} µs, {sol.nfev} f evals" + ("" if ys is not None else f" ({sol.message})"))
    return rows


def rust_rows(names):
    with open(OUT / "rust.csv") as f:
        return [dict(solver=r["solver"], scene=r["scene"], rtol=float(r["rtol"]),
                     error=float(r["error"]), cpu_s=float(r["cpu_s"]), steps=int(r["steps"]),
                     rhs_evals=int(r["rhs_evals"])) for r in csv.DictReader(f) if r["scene"] in names]


def time_at_error(points, error):
    """CPU time of a solver at `error`, interpolated log-log between its measured points; None
    outside their range (no extrapolation)."""
    pts = sorted((p["error"], p["cpu_s"]) for p in points
                 if math.isfinite(p["error"]) and p["error"] > 0 and math.isfinite(p["cpu_s"]))
    # Keep the monotone envelope: for each error level, the cheapest run reaching it.
    env = []
    for e, t in pts:
        if not env or t < env[-1][1]:
            env.append((e, t))
    for (e0, t0), (e1, t1) in zip(env, env[1:]):
        if e0 <= error <= e1:
            w = (math.log(error) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0)))
    if env and error == env[0][0]:
        return env[0][1]
    return None


def ratio_text(ratio):
    """A speed-up, rounded down (so that "10×" is never a 9.6× rounded up): one decimal below 10."""
    if ratio < 10:
        return f"{math.floor(ratio * 10) / 10:.1f}×"
    return f"{math.floor(ratio):.0f}×"


def accuracy_bound(points, own, own_runs):
    """Where `own` is more accurate than every run of a family: the comparison at each member's
    most accurate run instead, that run's time against the cheapest of our runs that is at least
    as accurate (`own_runs`: the same solver and scene; `own` is one of them; its time bounds ours
    at that error from above). Returns the member with the smallest such ratio (solver, its best
    error, its CPU time, ours) — a lower bound on the speed-up at equal error — or None if some
    run of the family reaches own's error."""
    runs = [p for p in points if math.isfinite(p["error"]) and math.isfinite(p["cpu_s"])]
    if not runs or min(p["error"] for p in runs) <= own["error"]:
        return None
    candidates = []
    for member in dict.fromkeys(p["solver"] for p in runs):
        best = min((p for p in runs if p["solver"] == member), key=lambda p: (p["error"], p["cpu_s"]))
        ours = min(p["cpu_s"] for p in own_runs
                   if math.isfinite(p["error"]) and p["error"] <= best["error"])
        candidates.append((best["solver"], best["error"], best["cpu_s"], ours))
    return min(candidates, key=lambda c: c[2] / c[3])


def report(scenes, rows):
    solvers = list(dict.fromkeys(r["solver"] for r in rows))
    lines = []
    for scene in scenes:
        spacing = "log-spaced from 1e-2" if scene.name in GROUPS["kinetic"] else "equidistant"
        lines.append(f"\n### Scene `{scene.name}` (t = 0 → {scene.t_end:g}, 100 outputs {spacing})\n")
        lines.append("Each cell: global error / CPU time in µs.\n")
        lines.append("| rtol | " + " | ".join(solvers) + " |")
        lines.append("|---|" + "---|" * len(solvers))
        for rtol in scene.rtols:
            cells = []
            for s in solvers:
                r = next((r for r in rows if r["solver"] == s and r["scene"] == scene.name
                          and r["rtol"] == rtol), None)
                if r is None or not math.isfinite(r["error"]):
                    cells.append("failed" if r else "–")
                else:
                    cells.append(f"{r['error']:.1e} / {r['cpu_s'] * 1e6:.0f}")
            lines.append(f"| {rtol:.0e} | " + " | ".join(cells) + " |")
        # Speed-up at equal error against the fastest method of each competing family.
        families = [("SciPy", [f"scipy-{m}" for m in scipy_methods(scene)])]
        diffsol = [s for s in solvers if s.startswith("diffsol")]
        if diffsol:
            families.append(("diffsol", diffsol))
        for own in (s for s in OWN_SOLVERS if s in solvers):
            lines.append(f"\nSpeed-up of {own} over the fastest method of each family at equal error "
                         f"(the other solver's CPU time interpolated log-log at {own}'s error; "
                         f"\"≥ N×\" where that error is below every run of the family: then at "
                         f"each method's most accurate run's error instead, against the cheapest "
                         f"{own} run at least as accurate, the smallest of these ratios — a lower "
                         "bound on the speed-up there; – where it is above them):\n")
            head = f"| rtol | {own} error | {own} µs |"
            for fam, _ in families:
                head += f" fastest {fam} | µs | speed-up |"
            lines.append(head)
            lines.append("|---|---|---|" + "---|---|---|" * len(families))
            for r in (r for r in rows if r["solver"] == own and r["scene"] == scene.name):
                line = f"| {r['rtol']:.0e} | {r['error']:.1e} | {r['cpu_s'] * 1e6:.0f} |"
                for _, members in families:
                    best = None
                    for m in members:
                        pts = [p for p in rows if p["solver"] == m and p["scene"] == scene.name]
                        t = time_at_error(pts, r["error"])
                        if t is not None and (best is None or t < best[1]):
                            best = (m, t)
                    if best is None:
                        own_runs = [p for p in rows if p["solver"] == own and p["scene"] == scene.name]
                        bound = accuracy_bound([p for p in rows if p["solver"] in members
                                                and p["scene"] == scene.name], r, own_runs)
                        line += " – | – | – |" if bound is None else \
                            (f" {bound[0]} at its best, {bound[1]:.1e} | {bound[2] * 1e6:.0f} | "
                             f"≥ {ratio_text(bound[2] / bound[3])} |")
                    else:
                        line += f" {best[0]} | {best[1] * 1e6:.0f} | {ratio_text(best[1] / r['cpu_s'])} |"
                lines.append(line)
    return "\n".join(lines) + "\n"


def plot(scenes, rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    solvers = list(dict.fromkeys(r["solver"] for r in rows))
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.2 * len(scenes), 4.4), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        for s in solvers:
            pts = [(r["error"], r["cpu_s"]) for r in rows if r["solver"] == s and r["scene"] == scene.name
                   and math.isfinite(r["error"]) and r["error"] > 0 and math.isfinite(r["cpu_s"])]
            if pts:
                e, t = zip(*pts)
                style = "o-" if s.startswith(("auto", "rodas")) else ("s--" if s.startswith("scipy") else "^:")
                ax.loglog(e, t, style, label=s, ms=4)
        spacing = "log-spaced" if scene.name in GROUPS["kinetic"] else "equidistant"
        ax.set_title(f"{scene.name}: t = 0 → {scene.t_end:g}, 100 {spacing} outputs\n"
                     f"rtol 1e-3 … {scene.rtols[-1]:.0e}", fontsize=10)
        ax.set_xlabel("global error (max rel., floor = scale)")
        ax.set_ylabel("CPU time per run [s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.invert_xaxis()
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"Work-precision ({platform.machine()}, "
                 f"SciPy {scipy.__version__} via ctypes on the Rust RHS)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "cpu n/a"


def git_commit() -> str:
    """Short hash of HEAD, with "+changes" where the code (not the docs this writes) differs."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, check=True,
                              capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", "src",
                                "benches", "examples", "Cargo.toml", "Cargo.lock"], cwd=ROOT,
                               check=True, capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "n/a"
    return head + ("+changes" if dirty else "")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--diffsol", action="store_true", help="include diffsol (cargo feature bench-diffsol)")
    ap.add_argument("--no-build", action="store_true", help="reuse target/work_precision/ and the cdylib")
    ap.add_argument("--group", choices=["generic", "kinetic", "all"], default="all",
                    help="which scenes to run and which docs to write (default: all)")
    args = ap.parse_args()
    groups = list(GROUPS) if args.group == "all" else [args.group]
    names = [n for g in groups for n in GROUPS[g]]
    if not args.no_build:
        build(args.diffsol, names)
    DOCS.mkdir(exist_ok=True)
    for group in groups:
        scenes = load_scenes(GROUPS[group])
        print(f"SciPy solve_ivp on the same compiled RHS ({group} scenes):")
        load_before = os.getloadavg()
        rows = rust_rows(GROUPS[group]) + scipy_rows(scenes)
        load_after = os.getloadavg()
        text = report(scenes, rows)
        print(text)
        header = ("<!-- Generated by `.venv/bin/python benches/work_precision.py"
                  + (" --diffsol" if args.diffsol else "")
                  + (f" --group {args.group}" if args.group != "all" else "") + "`; do not edit. -->\n"
                  f"Machine: {platform.machine()}, {cpu_model()}, {os.cpu_count()} cores, "
                  f"Python {platform.python_version()}, NumPy {np.__version__}, SciPy {scipy.__version__}; "
                  "Rust: `cargo bench` (release profile), "
                  f"commit {git_commit()}; finished {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC. "
                  f"Load average (1 min) {load_before[0]:.1f} before, {load_after[0]:.1f} after.\n")
        stem = DOC_STEM[group]
        (DOCS / f"{stem}-table.md").write_text(header + text)
        plot(scenes, rows, DOCS / f"{stem}.png")
        print(f"wrote {DOCS / (stem + '-table.md')} and {DOCS / (stem + '.png')}")


if __name__ == "__main__":
    main()
