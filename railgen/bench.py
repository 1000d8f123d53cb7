"""The benchmark harness of ``railgen bench``: each timing with its baseline in the same run.

Keys: ``statlin_half_s``, ``statlin_full_s`` (one SL solve at 40 mph, Heumann, Gaussian, class 6, thesis grid) and
``stability_sweep_21_s`` (21 speeds 30-130 mph with the critical speed), each with ``baseline_<key>``: the same job
the straightforward way, one complex solve per frequency in a Python loop and a damped fixed point
sigma <- (sigma + sigma_c)/2 (the plain fixed point oscillates on this model and never converges), and for the sweep
a bisection of the critical speed.
Times are the best of a few repeats, in seconds.
"""
from __future__ import annotations

import time

import numpy as np

__all__ = ["run_benchmarks", "baseline_statlin"]


def baseline_statlin(model, speed_mph: float, tol: float = 1e-4, max_iterations: int = 300):
    """SL the straightforward way (see the module docstring); returns (iterations, sigma)."""
    from .solvers.statlin import StatisticalLinearization
    sl = StatisticalLinearization(model, speed_mph=speed_mph, grid="thesis")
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


def baseline_sweep(model, speeds, max_iterations=60):
    """The sweep the straightforward way: baseline SL at each speed, the rightmost eigenvalue of its equivalent
    system, then bisection of the bracketing interval to 0.01 mph (the same job as the sweep: a critical speed)."""
    from .solvers.stability import modes
    from .solvers.statlin import StatisticalLinearization

    def real_part(v):
        _, sigma = baseline_statlin(model, v, max_iterations=max_iterations)
        sl = StatisticalLinearization(model, speed_mph=v, grid="thesis")
        try:
            M, C, K = sl.matrices(sl.gains(sigma))[:3]
        except ValueError:
            return 1.0
        return float(np.max(modes(M, C, K)["eigenvalues"].real))

    reals = [real_part(v) for v in speeds]
    for k in range(len(speeds) - 1):
        if reals[k] < 0 <= reals[k + 1]:
            lo, hi = speeds[k], speeds[k + 1]
            while hi - lo > 0.01:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if real_part(mid) < 0 else (lo, mid)
            return 0.5 * (lo + hi)
    return None


def _best(f, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def run_benchmarks(repeat: int = 3) -> dict:
    """Run the benchmarks; returns the DESIGN/issue keys with seconds, baselines and ratios."""
    from .models import load_model
    from .solvers.statlin import statlin
    from .solvers.sweep import stability_sweep

    half, full = load_model("sdp40_half_thesis"), load_model("sdp40_full_thesis")
    out: dict = {}
    for key, model in (("statlin_half_s", half), ("statlin_full_s", full)):
        out[key], res = _best(lambda: statlin(model, speed_mph=40, grid="thesis"), repeat)
        out[f"baseline_{key}"], _ = _best(lambda: baseline_statlin(model, 40), 1)
        out[f"{key}_iterations"] = res.iterations
    speeds = np.linspace(30, 130, 21)
    out["stability_sweep_21_s"], sw = _best(lambda: stability_sweep(half, speeds, grid="thesis"), max(1, repeat - 1))
    out["baseline_stability_sweep_21_s"], crit_b = _best(lambda: baseline_sweep(half, speeds), 1)
    out["baseline_critical_speed_mph"] = crit_b
    out["critical_speed_mph"] = sw.critical_speed_mph
    for key in ("statlin_half_s", "statlin_full_s", "stability_sweep_21_s"):
        out[f"ratio_{key}"] = out[f"baseline_{key}"] / out[key]
    return out
