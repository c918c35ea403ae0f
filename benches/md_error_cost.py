#!/usr/bin/env python3
"""Error-versus-cost plot of the MD bench (docs/md-benchmark.md):

    .venv/bin/python benches/md_error_cost.py [CSV] [PNG]

CSV defaults to target/md-bench/error_cost.csv (written by `cargo bench --bench md`), PNG to
docs/md-benchmark-error-cost.png. One panel per N: ms per MD step (contacts + Coulomb, one core)
against the measured absolute RMS Coulomb force error (K q^2/d0^2, against our Ewald at accuracy
parameter 1e-10) of each of our solvers and of LAMMPS PPPM. Needs matplotlib
(`python3 -m venv .venv && .venv/bin/pip install matplotlib`).
"""

import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    src = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target/md-bench/error_cost.csv"
    dst = Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "docs/md-benchmark-error-cost.png"
    series: dict[int, dict[str, list[tuple[float, float, str, str]]]] = defaultdict(lambda: defaultdict(list))
    with open(src, newline="") as f:
        for row in csv.DictReader(f):
            series[int(row["n"])][row["code"]].append(
                (
                    float(row["rms_force_error"]),
                    float(row["ms_per_step"]),
                    row["setting"],
                    row.get("load") or "",
                )
            )
    sizes = sorted(series)
    fig, axes = plt.subplots(1, len(sizes), figsize=(5.5 * len(sizes), 4.5), squeeze=False)
    for ax, n in zip(axes[0], sizes):
        for code, pts in sorted(series[n].items()):
            pts.sort()
            err = [p[0] for p in pts]
            ms = [p[1] for p in pts]
            marker = "s" if code.startswith("LAMMPS") else "o"
            label = f"{code} (labels: pppm accuracy)" if code.startswith("LAMMPS") else f"ours, {code} (labels: accuracy parameter)"
            ax.plot(err, ms, marker=marker, label=label)
            for e, m, s, _ in pts:
                ax.annotate(s, (e, m), textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("measured RMS Coulomb force error (K q²/d0²)")
        ax.set_ylabel("ms per MD step (1 core)")
        loads = sorted({p[3] for pts in series[n].values() for p in pts if p[3]}, key=float)
        load = f", load {loads[0]}–{loads[-1]}" if loads else ""
        ax.set_title(f"N = {n}, φ = 0.076, ±1 charges, K = 1{load}", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(dst, dpi=120)
    print(f"wrote {dst}")


if __name__ == "__main__":
    main()
