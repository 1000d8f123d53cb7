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
``simulate_half_100s_s``: 100 s of the nonlinear half carbody at 40 mph (compiled rhs, RK4 in CasADi);
its baseline lambdifies the sympy equations and runs scipy's ``solve_ivp`` for at most 20 s of wall time, scaled to
100 s from the simulated time it reached (a lower bound: it slows down further wherever the centreplate sticks).  Times are the best of a few repeats, in seconds.
"""
from __future__ import annotations

import time

import numpy as np

__all__ = ["run_benchmarks", "baseline_statlin", "baseline_sweep", "BENCH_KEYS"]

#: the timed jobs, each with ``baseline_<key>`` and ``ratio_<key>`` (baseline / railgen)
BENCH_KEYS = ("statlin_half_s", "statlin_full_s", "critical_speed_continuation_s", "simulate_half_100s_s")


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
    """The sweep as railgen did it before the branch (the previous release): at each speed the Anderson iteration
    from the previous speed's solution, the rightmost eigenvalue where it converged, and the critical speed by
    Brent's method between the last speed with a stable solution and the first without one (a failed iteration
    counted as unstable), with fresh iterations inside the bracket."""
    from scipy.optimize import brentq

    from .solvers.stability import modes
    from .solvers.statlin import StatisticalLinearization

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


class _OutOfTime(Exception):
    pass


def baseline_simulation(duration_s: float = 100.0, speed_mph: float = 40.0, seed: int = 1, budget_s: float = 20.0):
    """The simulation the straightforward way: the assembled sympy equations lambdified to numpy and integrated by
    scipy's ``solve_ivp`` (RK45), with the same geometry table and track realization.

    Returns (seconds taken for the integration, simulated seconds reached).  The centreplate's sign() makes the
    adaptive integrator crawl where the bolster sticks, so the run stops at ``budget_s`` of wall time; the time for
    the whole duration is then at least budget * duration / reached (a lower bound).
    """
    import sympy as sp
    from scipy.integrate import solve_ivp

    from .derivation.vehicle import GEOMETRY_COLUMNS, assemble
    from .description import default_description
    from .models import load_model
    from .solvers.simulate import linear_geometry_table
    from .solvers.track import MPH, axle_inputs, synthesize_alignment, track_class

    t0 = time.perf_counter()
    vm = assemble(default_description(), "half")
    n, m = len(vm.coordinates), len(vm.track)
    res = sp.Matrix(vm.residuals)
    Mdiag = [sp.diff(r, a) for r, a in zip(vm.residuals, vm.accelerations)]
    forces = res.subs({a: 0 for a in vm.accelerations})
    args = (*vm.coordinates, *vm.rates, *vm.track, *vm.track_rates, *vm.parameters, vm.V, *vm.geometry)
    f_num = sp.lambdify(args, list(forces), "numpy")
    M_num = sp.lambdify(args, Mdiag, "numpy")
    model = load_model("sdp40_half_thesis")
    table = linear_geometry_table(model, 0.1, 2.5, 0.04)
    grid = model.geometry_grid()
    V = speed_mph * MPH
    p = model.parameters()
    tau = np.array(model.delays(p, V)).ravel()
    lead = 50.0 + V / 12 * tau.max()
    real = synthesize_alignment(lead + V / 12 * (duration_s + 1) + 10, 0.25, track_class(6), seed)
    lat = [vm.coordinate_names.index(f"y_w{i}") for i in range(1, m + 1)]

    t_start = [0.0]
    reached = [0.0]

    def rhs(t, x):
        if time.perf_counter() - t_start[0] > budget_s:
            raise _OutOfTime
        reached[0] = max(reached[0], t)
        u, ud = axle_inputs(real, V, tau, [t], lead_ft=lead)
        geo = []
        for i in range(m):
            dy = x[lat[i]] - u[0, i]
            vals = [np.interp(dy, grid, table[:, c]) for c in range(len(GEOMETRY_COLUMNS))]
            k = min(max(np.searchsorted(grid, dy) - 1, 0), len(grid) - 2)
            slope = (table[k + 1, 4] - table[k, 4]) / (grid[k + 1] - grid[k])
            geo += vals + [slope]
        a = (*x[:n], *x[n:], *u[0], *ud[0], *p, V, *geo)
        return np.concatenate([x[n:], -np.array(f_num(*a), float) / np.array(M_num(*a), float)])

    del t0
    t_start[0] = time.perf_counter()
    try:
        solve_ivp(rhs, (0.0, duration_s), np.zeros(2 * n), method="RK45", rtol=1e-6, atol=1e-9, max_step=0.01)
        reached[0] = duration_s
    except _OutOfTime:
        pass
    return time.perf_counter() - t_start[0], reached[0]


def _best(f, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def run_benchmarks(repeat: int = 3, simulation_budget_s: float = 20.0) -> dict:
    """Run the benchmarks; returns the DESIGN/issue keys with seconds, baselines and ratios."""
    from .models import load_model
    from .solvers.statlin import statlin
    from .solvers.sweep import stability_sweep

    half, full = load_model("sdp40_half_thesis"), load_model("sdp40_full_thesis")
    out: dict = {}
    for key, model in (("statlin_half_s", half), ("statlin_full_s", full)):
        # the same job as the baseline: one solve at 40 mph from the initial rms values, to its tolerance (1e-4)
        out[key], res = _best(lambda: statlin(model, speed_mph=40, grid="thesis", start_mph=None, tol=1e-4), repeat)
        out[f"baseline_{key}"], _ = _best(lambda: baseline_statlin(model, 40), 1)
        out[f"{key}_iterations"] = res.iterations
        # the default call reaches 40 mph along the branch from 30 mph (to 1e-9): what a user's statlin() costs
        out[f"{key}_along_branch"], _ = _best(lambda: statlin(model, speed_mph=40, grid="thesis"), repeat)
    speeds = np.linspace(30, 130, 21)
    out["critical_speed_continuation_s"], sw = _best(lambda: stability_sweep(half, speeds, grid="thesis"), repeat)
    out["baseline_critical_speed_continuation_s"], crit_b = _best(lambda: baseline_sweep(half, speeds), 1)
    out["baseline_critical_speed_mph"] = crit_b
    out["critical_speed_mph"] = sw.critical_speed_mph
    out["critical_kind"] = (sw.critical or {}).get("kind")
    out["branch_points"] = len(sw.branch["speed_mph"])
    from .solvers.simulate import linear_geometry_table, simulate
    table = linear_geometry_table(half, 0.1, 2.5, 0.04)
    half.compiled_rhs()                                   # build output, made once and cached (not timed)
    out["simulate_half_100s_s"], _ = _best(lambda: simulate(half, table, 40, 6, 100.0, seed=1), 1)
    taken, reached = baseline_simulation(100.0, budget_s=simulation_budget_s)
    out["baseline_simulate_half_100s_s"] = taken * 100.0 / max(reached, 1e-9)
    out["baseline_simulate_half_100s_reached_s"] = reached      # < 100: the baseline is a lower bound
    for key in BENCH_KEYS:
        out[f"ratio_{key}"] = out[f"baseline_{key}"] / out[key]
    return out
