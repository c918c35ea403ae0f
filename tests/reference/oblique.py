#!/usr/bin/env python3
"""Reference oblique soft collisions and their Maxwellian average, written to
tests/data/oblique.csv (docs/kinetic-oblique-contacts.md).

One collision of two frictionless monomers, scaled with the normal speed g_n as the head-on law
(tests/reference/restitution.py):
    X'' = -2 X^{3/2} - 2 delta X^{1/2} X' - lam (1 - xi X)^{-3},  X(0) = 0, X'(0) = 1,
eps = -X'(t_end) at X(t_end) = 0, delta = D g_n^{1/5} E^{-3/5}, xi = (g_n^2/E)^{2/5},
lam = (g_t/g_n)^2 xi (the centrifugal force g_t^2/r^3 of the relative motion, exact here; the
Rust model keeps it to first order). Integrated in plain time with SciPy's DOP853 at rtol 1e-13,
started at t0 = 1e-6/(1 + lam) from the series X = t - lam t^2/2 - (8/15) delta t^{5/2},
V = 1 - lam t - (4/3) delta t^{3/2} - (3/2) lam xi t^2.

Rows "collision": eps for (delta, lam, xi). Rows "average": the ratio of the restitutive loss of
a Maxwellian gas at temperature T with the exact oblique collisions to that with the head-on law
eps(g_n) at every angle, for (E, D, T): impacts at relative speed g = 2 sqrt(T) u with weight
u^5 e^{-u^2} (flux times loss, relative Maxwellian), contact angle c = cos(theta) with weight c
(flux), loss c^2 (1 - eps^2); quadrature in s = u^2 (Gauss-Legendre panels) and v = c^{1/5}.
Run: .venv/bin/python tests/reference/oblique.py   (a few minutes)
"""
import csv
import os

import numpy as np
from scipy.integrate import solve_ivp

COLLISIONS = [(0.3, 0.05, 0.05), (0.95, 0.08, 0.1), (0.95, 0.5, 0.1), (1.5, 0.2, 0.02),
              (0.1, 1.0, 0.2)]
AVERAGES = [(278.0, 27.8, 1 / 3), (278.0, 27.8, 1 / 6), (278.0, 27.8, 1 / 12),
            (2780.0, 110.0, 1 / 3)]


def eps(delta, lam, xi):
    def f(t, y):
        x, v = y
        sx = np.sqrt(max(x, 0.0))
        return [v, -2.0 * sx * (x + delta * v) - lam / (1.0 - xi * x) ** 3]
    t0 = 1e-6 / (1.0 + lam)  # grazing impacts (lam >> 1) are brief
    x0 = t0 - 0.5 * lam * t0**2 - 8.0 / 15.0 * delta * t0**2.5
    v0 = 1.0 - lam * t0 - 4.0 / 3.0 * delta * t0**1.5 - 1.5 * lam * xi * t0**2
    hit = lambda t, y: y[0]
    hit.terminal, hit.direction = True, -1
    sol = solve_ivp(f, (t0, 100.0), [x0, v0], method="DOP853", rtol=1e-13, atol=1e-16, events=hit)
    return -sol.y_events[0][0][1]


def gauss_panels(edges, n):
    x, w = np.polynomial.legendre.leggauss(n)
    xs, ws = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        xs += list(0.5 * (b - a) * x + 0.5 * (a + b))
        ws += list(0.5 * (b - a) * w)
    return np.array(xs), np.array(ws)


def average_ratio(e, d, temp):
    s, ws = gauss_panels([0.0, 0.5, 1.5, 3.0, 5.5, 9.0, 14.0, 22.0, 32.0], 8)
    v, wv = gauss_panels([0.0, 0.5, 0.8, 1.0], 12)
    num = den = 0.0
    for si, wsi in zip(s, ws):
        g = 2.0 * np.sqrt(temp * si)
        weight = wsi * si**2 * np.exp(-si)  # u^5 e^{-u^2} du = s^2 e^{-s} ds / 2
        for vi, wvi in zip(v, wv):
            c = vi**5
            gn = g * c
            delta = d * gn**0.2 * e**-0.6
            xi = (gn * gn / e) ** 0.4
            lam = (1.0 - c * c) / (c * c) * xi
            w = weight * wvi * 5.0 * vi**4 * c * c * c
            num += w * (1.0 - eps(delta, lam, xi) ** 2)
            den += w * (1.0 - eps(delta, 0.0, xi) ** 2)
    return num / den


def main():
    out = os.path.join(os.path.dirname(__file__), "..", "data", "oblique.csv")
    with open(out, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["kind", "a", "b", "c", "value"])
        for delta, lam, xi in COLLISIONS:
            w.writerow(["collision", delta, lam, xi, repr(float(eps(delta, lam, xi)))])
            f.flush()
        for e, d, temp in AVERAGES:
            w.writerow(["average", e, d, repr(temp), repr(float(average_ratio(e, d, temp)))])
            f.flush()
    print(open(out).read())


if __name__ == "__main__":
    main()
