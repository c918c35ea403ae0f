#!/usr/bin/env python3
"""High-precision reference values of the `integrals` variant's pair averages on the B grid,
written to tests/data/integrals.csv. Each is computed by a route independent of the Rust
reduction (which uses polar charge coordinates and closed radial integrals):

- aggregation averages: the velocity integral in closed form for fixed |xy| = p, then a
  quadrature over the density (2/pi) K0(p) of |xy| (half of the pairs, xy < 0, aggregate);
- Q2 and S_T: quadrature over u of u^k e^{-u^2} P(u^2/B), P(z) = Prob(|xy| < z) from mpmath's
  Bessel K and modified Struve functions (the focusing term averages to zero between attractive and repulsive pairs);
- Q1: quadrature over u of u^{3+eta} e^{-u^2} L(B/u^2), L by the polar-coordinate definition
  (polar radius integrated in closed form; the Rust code integrates the sum and difference
  coordinates (x +- y)/sqrt2 instead).

eta = 0.8 (the default). Q1 costs ~10 minutes per point at 22 digits; it is written for
B in Q1_GRID only (the Rust test checks Q1 on the whole grid against an independent f64
tanh-sinh quadrature of the same polar definition).
Run: .venv/bin/python tests/reference/integrals.py  (~30 minutes on the 2-core VM; the grid can
be split: integrals.py [--no-q1] OUT.csv B1 B2 ..., then concatenate the rows)
"""
import csv, os, sys
from mpmath import mp, mpf, quad, besselk, struvel, exp, sqrt, pi, erf, sin, inf, nstr

mp.dps = 40
ETA = mpf("0.8")
Q1_GRID = ["0", "1e-8", "1e-4"]
GRID = ["0", "1e-8", "1e-4", "0.5", "0.99999999", "1", "1.5", "1.99999999", "2", "2.00000001", "5", "50"]
rho = lambda p: 2 / pi * besselk(0, p)


def pts(B):
    base = [0, mpf(1) / 4, 1, 4, 200]
    if B > 0:
        base += [x for x in (1 / B / 4, 1 / B, 4 / B) if x < 200]
    return sorted(set(base))  # K0(p) < e^{-200} beyond p = 200


def agg(B, kind):
    if B == 0:
        return mpf(0)
    def f(p):
        # the brackets cancel to O(b^2) and O(b^3): evaluate them at 80 digits
        with mp.workdps(80):
            b = B * p
            if kind == "n":
                v = 2 / sqrt(pi) * (1 + b - exp(-b) * (1 + 2 * b))
            elif kind == "E":
                v = 4 / sqrt(pi) * (1 + b / 2 - exp(-b) * (1 + 3 * b / 2 + b * b))
            else:
                v = -p * 2 / sqrt(pi) * (1 + b - exp(-b) * (1 + 2 * b))
        return rho(p) * v
    return quad(f, pts(B)) / 2


def P(z):
    # Prob(|xy| < z) = (2/pi) int_0^z K0 = z [K0(z) L_{-1}(z) + K1(z) L0(z)]  (modified Struve L)
    if z == 0:
        return mpf(0)
    if z > 60:
        return 1 - 2 / pi * quad(lambda t: besselk(0, t), [z, inf])
    return z * (besselk(0, z) * struvel(-1, z) + besselk(1, z) * struvel(0, z))


def L(a):
    if a == 0:
        return 2 / sqrt(pi)
    def f(phi):
        w = sin(2 * phi)
        y = 1 / (a * w)
        # lower incomplete gammas gamma(3/2, y), gamma(5/2, y) by their erf forms
        e = exp(-y)
        g32 = sqrt(pi) / 2 * erf(sqrt(y)) - sqrt(y) * e
        g52r = (mpf(3) / 2 * g32 - y * sqrt(y) * e) / y
        return (sqrt(1 - w) + sqrt(1 + w)) * g32 + (sqrt(1 + w) - sqrt(1 - w)) * g52r
    with mp.workdps(18):
        return 2 / pi * quad(f, [0, pi / 8, pi / 4, 3 * pi / 8, pi / 2]) / sqrt(2)


def speed(B, k, g):
    def f(u):
        return 4 / sqrt(pi) * u**k * exp(-u * u) * g(u)
    p = [0, mpf(1) / 2, 1, 2, 3, 5, 9]
    if B > 0:
        p += [sqrt(B) / 4, sqrt(B), 2 * sqrt(B)]
    p = sorted(set(x for x in p if x <= 9))
    return quad(f, p)


OUT = os.path.join(os.path.dirname(__file__), "..", "data", "integrals.csv")


def write(rows):
    with open(OUT, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["function", "B", "value"])
        for name, Bs, v in rows:
            w.writerow([name, Bs, nstr(v, 20, min_fixed=0, max_fixed=0)])


def main():
    # Optional: a subset of the grid and another output file (to run the grid in two halves):
    #   integrals.py OUT.csv B1 B2 ...
    #   integrals.py --no-q1 OUT.csv B1 ...   skips Q1 (slow at large B: ~10 min per point)
    global OUT
    grid = GRID
    args = sys.argv[1:]
    with_q1 = "--no-q1" not in args
    args = [a for a in args if a != "--no-q1"]
    if len(args) > 1:
        OUT, grid = args[0], args[1:]
    rows = []
    for Bs in grid:
        B = mpf(float(Bs))
        mp.dps = 30
        rows += [("A_n", Bs, agg(B, "n")), ("A_E", Bs, agg(B, "E")), ("A_q", Bs, agg(B, "q"))]
        mp.dps = 22
        pf = (lambda u: 1) if B == 0 else (lambda u: P(u * u / B))
        rows.append(("Q2", Bs, speed(B, 3 + 2 * ETA, pf)))
        rows.append(("S_T", Bs, speed(B, mpf("5.2"), pf)))
        if with_q1 and Bs in Q1_GRID:
            rows.append(("Q1", Bs, speed(B, 3 + ETA, lambda u: L(B / (u * u)) if B > 0 else L(0))))
        print(Bs, [nstr(r[2], 18) for r in rows[-6:]], flush=True)
        write(rows)


if __name__ == "__main__":
    main()
