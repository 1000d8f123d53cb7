"""The benchmark harness of ``railgen bench``: each timing with its baseline in the same run.

Keys: ``statlin_half_s``, ``statlin_full_s`` (one SL solve at 40 mph, Heumann, Gaussian, class 6, thesis grid, from
the initial rms values to the baseline's tolerance 1e-4; ``<key>_along_branch`` times the default ``statlin()``,
which reaches the speed along the branch from 30 mph to 1e-9) and
``critical_speed_continuation_s`` (the branch of fixed points over 30-130 mph by 5 with its tracked modes and the
critical speed located on it), each with ``baseline_<key>``: for one SL the same job the straightforward way, one
complex solve per frequency in a Python loop and a damped fixed point sigma <- (sigma + sigma_c)/2 (the plain fixed
point oscillates on this model and never converges); for the branch, the sweep of the previous release (Anderson at
each speed from the previous solution, Brent between the last stable and the first failed speed), which does not
follow folds, track modes or locate a crossing, so the ratio prices what the branch adds.
``simulate_half_100s_s``: 100 s of the nonlinear half carbody at 40 mph (the RK4 step with flange half steps and
centreplate stick/slip compiled to C, run in chunks of a CasADi mapaccum); its baseline runs the same step
interpreted, one call per step from a Python loop, for the same 100 s, and must give the same traces
(``simulate_same_result``).  Times are the best of a few repeats, in seconds.
"""
from __future__ import annotations

import time

import numpy as np

__all__ = ["run_benchmarks", "baseline_statlin", "baseline_sweep", "BENCH_KEYS"]

#: the timed jobs, each with ``baseline_<key>`` and ``ratio_<key>`` (baseline / railgen)
BENCH_KEYS = ("statlin_half_s", "statlin_full_s", "critical_speed_continuation_s", "simulate_half_100s_s")


def baseline_statlin(model, speed_mph: float, tol: float = 1e-4, max_iterations: int = 300):
    """SL the straightforward way (see the module docstring); returns (iterations, sigma)."""
    from .solvers.sl.statlin import StatisticalLinearization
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
    """The sweep as railgen did it before the branch (the previous release): at each speed the Anderson iteration
    from the previous speed's solution, the rightmost eigenvalue where it converged, and the critical speed by
    Brent's method between the last speed with a stable solution and the first without one (a failed iteration
    counted as unstable), with fresh iterations inside the bracket."""
    from scipy.optimize import brentq

    from .solvers.modes import modes
    from .solvers.sl.statlin import StatisticalLinearization

    def real_part(v, sigma0=None):
        sl = StatisticalLinearization(model, speed_mph=v, grid="thesis", scheme="anderson",
                                      max_iterations=max_iterations)
        fp = sl.fixed_point(sigma0)
        if not fp.converged:
            return np.inf, None
        M, C, K = sl.matrices(sl.gains(fp.sigma))[:3]
        return float(np.max(modes(M, C, K)["eigenvalues"].real)), fp.sigma

    reals, sigma, branch = [], None, []
    for v in speeds:
        r, s = real_part(v, sigma)
        reals.append(r)
        branch.append(s)
        sigma = s if s is not None else sigma
    for k in range(len(speeds) - 1):
        if reals[k] < 0 <= reals[k + 1]:
            start = branch[k]
            return brentq(lambda v: min(real_part(v, start)[0], 1.0), speeds[k], speeds[k + 1], xtol=0.05)
    return None


def best_of(f, repeat: int = 3):
    """(the shortest wall time of ``repeat`` calls of ``f`` [s], the last call's value): the benchmarks' timer."""
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def run_benchmarks(repeat: int = 3, simulation_s: float = 100.0) -> dict:
    """Run the benchmarks; returns the keys of :data:`BENCH_KEYS` with seconds, baselines and ratios.

    Parameters
    ----------
    repeat : int
        Repeats of each timing (the best is kept).
    simulation_s : float
        Simulated seconds of the simulation benchmark (100 by default; the quick run uses 10).

    Returns
    -------
    dict
    """
    from .models import load_model
    from .solvers.sl.statlin import statlin
    from .solvers.stability.sweep import stability_sweep

    half, full = load_model("sdp40_half_thesis"), load_model("sdp40_full_thesis")
    out: dict = {}
    for key, model in (("statlin_half_s", half), ("statlin_full_s", full)):
        # the same job as the baseline: one solve at 40 mph from the initial rms values, to its tolerance (1e-4)
        out[key], res = best_of(lambda: statlin(model, speed_mph=40, grid="thesis", start_mph=None, tol=1e-4), repeat)
        out[f"baseline_{key}"], _ = best_of(lambda: baseline_statlin(model, 40), 1)
        out[f"{key}_iterations"] = res.iterations
        # the default call reaches 40 mph along the branch from 30 mph (to 1e-9): what a user's statlin() costs
        out[f"{key}_along_branch"], _ = best_of(lambda: statlin(model, speed_mph=40, grid="thesis"), repeat)
    speeds = np.linspace(30, 130, 21)
    out["critical_speed_continuation_s"], sw = best_of(lambda: stability_sweep(half, speeds, grid="thesis"), repeat)
    out["baseline_critical_speed_continuation_s"], crit_b = best_of(lambda: baseline_sweep(half, speeds), 1)
    out["baseline_critical_speed_mph"] = crit_b
    out["critical_speed_mph"] = sw.critical_speed_mph
    out["critical_kind"] = (sw.critical or {}).get("kind")
    out["branch_points"] = len(sw.branch["speed_mph"])
    from .solvers.simulation.simulate import linear_geometry_table, simulate
    table = linear_geometry_table(half, 0.1, 2.5, 0.04)
    half.compiled_rhs()                                   # build output, made once and cached (not timed)
    simulate(half, table, 40, 6, 1.0, seed=1)             # the compiled step, likewise
    out["simulate_half_100s_s"], fast = best_of(lambda: simulate(half, table, 40, 6, simulation_s, seed=1), 1)
    out["baseline_simulate_half_100s_s"], slow = best_of(
        lambda: simulate(half, table, 40, 6, simulation_s, seed=1, method="rk4_python"), 1)
    out["simulated_s"] = simulation_s
    out["simulate_same_result"] = bool(all(np.array_equal(fast.z[k], slow.z[k]) for k in fast.z))
    for key in BENCH_KEYS:
        out[f"ratio_{key}"] = out[f"baseline_{key}"] / out[key]
    return out
