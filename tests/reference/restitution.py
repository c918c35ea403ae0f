#!/usr/bin/env python3
"""Reference restitution coefficients of the scaled Hertz pair equation
X'' = -2 X^{3/2} - 2 delta X^{1/2} X',  X(0) = 0, X'(0) = 1,  eps = -X'(t_end) at X(t_end) = 0,
written to tests/data/restitution.csv.

Independent of the Rust integrator (which uses analytic phase variables and RK4 + Richardson):
here the equation is integrated in plain time with SciPy's DOP853 at rtol = 2.3e-14 (its floor), atol = 1e-16,
started at t0 = 1e-6 from its series X = t - (8/15) delta t^{5/2} - (8/35) t^{7/2},
V = 1 - (4/3) delta t^{3/2} - (4/5) t^{5/2} (next terms O(delta^2 t^3) = 1e-18), and stopped by an event at
X = 0. Run: .venv/bin/python tests/reference/restitution.py
"""
import csv, os
import numpy as np
from scipy.integrate import solve_ivp

DELTAS = [0.0, 0.01, 0.05, 0.2, 0.5, 0.9496, 1.5, 2.5]


def eps(delta):
    def f(t, y):
        x, v = y
        sx = np.sqrt(max(x, 0.0))
        return [v, -2.0 * sx * (x + delta * v)]
    t0 = 1e-6
    x0 = t0 - 8.0 / 15.0 * delta * t0**2.5 - 8.0 / 35.0 * t0**3.5
    v0 = 1.0 - 4.0 / 3.0 * delta * t0**1.5 - 0.8 * t0**2.5
    hit = lambda t, y: y[0]
    hit.terminal, hit.direction = True, -1
    sol = solve_ivp(f, (t0, 100.0), [x0, v0], method="DOP853", rtol=2.3e-14, atol=1e-16, events=hit)
    return -sol.y_events[0][0][1]


def main():
    out = os.path.join(os.path.dirname(__file__), "..", "data", "restitution.csv")
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["delta", "epsilon"])
        for d in DELTAS:
            w.writerow([repr(float(d)), repr(float(eps(d)))])


if __name__ == "__main__":
    main()
