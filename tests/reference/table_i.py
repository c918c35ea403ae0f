#!/usr/bin/env python3
"""High-precision reference values of the paper's Table I functions g1..g5 (prefactors C excluded,
g4 with its printed sign) on the B grid of the test plan, written to tests/data/table_i.csv.

Evaluated with mpmath at 100 digits directly from the printed closed forms. Branches: the printed
arctangents tan^-1(B/l), tan^-1(B/l1), cot^-1(B/l) are rewritten as pi/2 - tan^-1(l/B), ... for
B >= 0.5 (the analytic continuation past B = 1 and B = 2; mpmath's complex sqrt/atan do the
rest), the printed form is used for B < 0.5; the removable points B = 1 (g1) and B = 2 are taken
as the mean of B -/+ 1e-15 (error O(1e-30)). Run: .venv/bin/python tests/reference/table_i.py
"""
import csv, os
from mpmath import mp, mpf, sqrt, atan, pi, nstr, re

mp.dps = 100
GRID = ["0", "1e-8", "1e-4", "0.5", "0.99999999", "1", "1.5", "1.99999999", "2", "2.00000001", "5", "50"]


def shapes(B, far):
    l = sqrt(4 - B**2); l1 = sqrt(1 - B**2); spi = sqrt(pi)
    if far:
        AtlB = atan(l / B); Atl1B = atan(l1 / B); AtBl = pi / 2 - AtlB; AtBl1 = pi / 2 - Atl1B
    else:
        AtBl = atan(B / l); AtBl1 = atan(B / l1); AtlB = pi / 2 - AtBl; Atl1B = pi / 2 - AtBl1
    a1 = -B**2 * l**3; a4 = a1
    a2 = l1 * l * B * (-4 + 7 * B**2) + l1 * pi * (B**2 - 1) * (8 - 4 * l + B**2 * (-6 + l))
    a3 = 4 * l1 * (4 - 7 * B**2 + 3 * B**4)
    a5 = l1 * l * (B * (-4 + 7 * B**2) + pi * (4 - 5 * B**2 + B**4))
    a6 = -4 * l1 * (4 - 7 * B**2 + 3 * B**4)
    g1 = (a1 * Atl1B + a2 + a3 * AtBl + a4 * Atl1B + a5 + a6 * AtlB) / (l1**3 * l**3)
    t1 = B * (8 - 5 * B**2) * l + pi * (16 - 10 * B**2 + 3 * B**4); t2 = -32 + 20 * B**2 - 6 * B**4
    g2 = (t1 + t2 * AtBl) / l**5
    t3 = l * (2 * pi * (B**2 - 4)**2 + B * (-32 + 28 * B**2 + B**4)); t4 = -4 * (32 - 20 * B**2 + 9 * B**4)
    t5 = l * B * (-32 + 28 * B**2 + B**4) + 2 * pi * (B**2 * (20 - 8 * l) + B**4 * (-9 + l) + 16 * (-2 + l))
    t6 = 4 * (32 - 20 * B**2 + 9 * B**4)
    g3 = (t3 + t4 * AtlB + t5 + t6 * AtBl) / l**5
    q1 = 2 * B * l * (B**2 - 1) - pi * (4 - 2 * B**2 + B**4); q2 = 2 * (4 - 2 * B**2 + B**4)
    g4 = (q1 + q2 * AtBl) / l**5
    P = (4 - 5 * B**2 + B**4)**2
    q3 = 16 * l * spi * l1 * P
    q4 = -spi * B * l * (pi * (B**2 - 4) * (1 + 2 * B**2) + 2 * B * l1 * (-8 - 54 * B**2 + 33 * B**4 + 2 * B**6))
    q5 = 2 * spi * B * l**5 * (1 + 2 * B**2)
    q6 = 16 * spi * B * l1**5 * (4 + 5 * B**2)
    q7 = 8 * l * spi * l1 * P
    q8 = -spi * B * l**5 * (1 + 2 * B**2)
    q9 = spi * B * l1 * B * l * (8 + 54 * B**2 - 33 * B**4 - 2 * B**6)
    q10 = 8 * spi * B * l1 * (B**2 - 1)**2 * (4 + 5 * B**2)
    g5 = (q4 + q5 * AtBl1 + q6 * AtlB) / q3 + (q8 * Atl1B + q9 + q10 * AtlB) / q7
    return [g1, g2, g3, g4, g5]


def value(k, B):
    # The reference is taken at the double nearest to the grid point, as the Rust test reads it
    # (near the g5 pole 1 - B differs from 1e-8 by 5e-9 relative).
    B = mpf(float(B))
    if B in (1, 2):
        eps = mpf("1e-15")  # symmetric mean: error O(eps^2)
        return (re(shapes(B - eps, True)[k]) + re(shapes(B + eps, True)[k])) / 2
    v = shapes(B, B >= mpf("0.5"))[k]
    return re(v)


def main():
    out = os.path.join(os.path.dirname(__file__), "..", "data", "table_i.csv")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["function", "B", "value"])
        for k in range(5):
            for B in GRID:
                if k == 4 and mpf(B) >= 1:
                    continue
                w.writerow([f"g{k+1}", B, nstr(value(k, B), 25, min_fixed=0, max_fixed=0)])


if __name__ == "__main__":
    main()
