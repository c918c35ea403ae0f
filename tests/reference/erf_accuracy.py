#!/usr/bin/env python3
"""Errors, in ulps of the exact value (mpmath, 40 digits), of the erf-type functions printed by
`cargo run --release --example erf_values` (docs/special-functions.md): libm's erf and erfc,
the positive series x·G(x) of erf and 1 − x·G(x) of erfc, G = erf(x)/x from the series and
from libm, and the series H.
Run: cargo run --release --example erf_values > /tmp/erf.txt
     python3 tests/reference/erf_accuracy.py /tmp/erf.txt   (needs mpmath)
"""
import math, sys
import mpmath as mp

mp.mp.dps = 40


def ulps(got, exact):
    return float(abs(mp.mpf(got) - exact) / math.ulp(float(exact)))


def main(path):
    worst, sq, count = {}, {}, {}

    def add(name, got, exact):
        e = ulps(got, exact)
        worst[name] = max(worst.get(name, 0.0), e)
        sq[name] = sq.get(name, 0.0) + e * e
        count[name] = count.get(name, 0) + 1

    for line in open(path):
        x, erf_libm, erfc_libm, erf_series, g, h = map(float, line.split())
        erf, erfc = mp.erf(x), mp.erfc(x)
        add("libm erf", erf_libm, erf)
        add("series x*G(x)", erf_series, erf)
        add("libm erfc", erfc_libm, erfc)
        add("1 - series x*G(x)", 1.0 - erf_series, erfc)
        if x > 0:
            add("libm erf(x)/x", erf_libm / x, erf / x)
            add("series G(x)", g, erf / x)
            add("series H(x)", h, (erf - 2 * x * mp.exp(-x * x) / mp.sqrt(mp.pi)) / x**3)
    for name in worst:
        rms = math.sqrt(sq[name] / count[name])
        print(f"{name:18s} max {worst[name]:9.3g} ulp   rms {rms:8.3g} ulp   ({count[name]} points)")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "/tmp/erf.txt")
