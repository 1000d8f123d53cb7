"""Benchmarks of statistical linearization (issue targets: half carbody SL solve on the thesis grid <= 10 ms, full
carbody <= 40 ms, a 21-speed stability sweep <= 0.5 s, each >= 5x faster than the straightforward way).

    python benchmarks/bench_statlin.py

Baseline, in the same run: one complex solve per frequency in a Python loop and a damped fixed-point iteration
sigma <- (sigma + sigma_c)/2 (the plain fixed point oscillates and does not converge on this model).
"""
import time

import numpy as np

from railgen.models import load_model
from railgen.solvers.statlin import StatisticalLinearization, statlin
from railgen.solvers.sweep import stability_sweep


def baseline_solve(model, speed, tol=1e-4, max_iterations=300):
    sl = StatisticalLinearization(model, speed_mph=speed, grid="thesis")
    sigma = sl.initial_sigma()
    n, m = sl.n, sl.m
    for it in range(max_iterations):
        try:
            gains = sl.gains(sigma)
        except ValueError:              # beyond the gain tables: hunting, as the SL solver reports
            return it + 1, sigma
        M, C, K, B0, B1 = sl.matrices(gains)
        H2 = np.zeros((len(sl.omega), len(sigma)))
        for k, w in enumerate(sl.omega):                      # one frequency at a time
            e = np.exp(-1j * w * sl.tau)
            y = np.linalg.solve(K - w**2 * M + 1j * w * C, (B0 + 1j * w * B1) @ e)
            z = sl.Zx[:, :n] @ y + sl.Zx[:, n:] @ (1j * w * y) + sl.Zu[:, :m] @ e + sl.Zu[:, m:] @ (1j * w * e)
            H2[k] = np.abs(z) ** 2
        computed = np.sqrt(np.trapezoid(H2 * sl.S[:, None], sl.omega, axis=0))
        if np.max(np.abs(computed - sigma) / sigma) < tol:
            return it + 1, computed
        sigma = 0.5 * (sigma + computed)
    return max_iterations, sigma


def timed(f, repeat=5):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    half, full = load_model("sdp40_half_thesis"), load_model("sdp40_full_thesis")
    rows = []
    for name, model in (("statlin_half_s", half), ("statlin_full_s", full)):
        t, res = timed(lambda: statlin(model, speed_mph=40, grid="thesis"))
        tb, (itb, sb) = timed(lambda: baseline_solve(model, 40), repeat=1)
        rows.append((name, t, tb, f"{res.iterations} iterations vs baseline {itb}"))
    speeds = np.linspace(30, 130, 21)
    t, sw = timed(lambda: stability_sweep(half, speeds, grid="thesis"), repeat=2)
    tb, _ = timed(lambda: [baseline_solve(half, v, max_iterations=60) for v in speeds], repeat=1)
    rows.append(("stability_sweep_21_s", t, tb, f"critical speed {sw.critical_speed_mph:.1f} mph"))
    for key, t, tb, note in rows:
        print(f"{key:22s} {t * 1e3:9.2f} ms   baseline_{key} {tb * 1e3:9.1f} ms   ratio {tb / t:6.1f}x   ({note})")


if __name__ == "__main__":
    main()
