"""Cost of the critical speed's gradient with respect to every parameter (issue 13: at most 3 SL branch points).

    python benchmarks/bench_sensitivity.py

In one run, for the SDP40 half carbody (Heumann tables, Gaussian, class 6): the critical speed is located once by
the stability sweep; then, each the best of three,

* one SL branch point: the mean cost of a point of that sweep's branch (its continuation steps and corrector
  solves, over the branch's points);
* the gradient: :func:`railgen.solvers.design.sensitivity.sl_sensitivity` at the crossing, every parameter (62), rms
  values, the crossing mode and dV_cr/dp;
* the finite-difference baseline beside it: for every parameter, the crossing located again at p +- h by Brent's
  method on direct SL solves warm-started at the crossing.
"""
import time

import numpy as np
from scipy.optimize import brentq

from railgen.bench import best_of
from railgen.models import load_model
from railgen.solvers.design.sensitivity import critical_speed_sensitivity, sl_sensitivity
from railgen.solvers.modes import modes
from railgen.solvers.sl.statlin import StatisticalLinearization
from railgen.solvers.stability.sweep import stability_sweep


def main():
    m = load_model("sdp40_half_thesis")
    speeds = np.arange(40.0, 91.0, 10.0)
    t_sweep, sw = best_of(lambda: stability_sweep(m, speeds))
    points = len(sw.branch["speed_mph"])
    t_point = t_sweep / points
    sens = critical_speed_sensitivity(m, speeds, sweep=sw)
    V = sens.values[-1]
    n = len(m.nonlinearity_inputs)
    sigma = sens.values[:n]
    problem = StatisticalLinearization(m, "heumann", "gaussian", V)
    t_grad, g = best_of(lambda: sl_sensitivity(problem, sigma, critical=True))
    P = dict(zip(m.parameter_names, m.parameters()))

    def crossing(**over):
        guess = {"s": sigma}

        def real(v):
            sl = StatisticalLinearization(m, "heumann", "gaussian", v, parameters=over)
            fp = sl.fixed_point(guess["s"])
            guess["s"] = fp.sigma
            M, C, K = sl.matrices(sl.gains(fp.sigma))[:3]
            return modes(M, C, K)["eigenvalues"].real.max()
        return brentq(real, V - 0.5, V + 0.5, xtol=1e-9)

    t0 = time.perf_counter()
    fd = {}
    for name in m.parameter_names:
        h = 1e-4 * (abs(P[name]) or 1.0)
        fd[name] = (crossing(**{name: P[name] + h}) - crossing(**{name: P[name] - h})) / (2 * h)
    t_fd = time.perf_counter() - t0
    dv = g.derivatives[g.outputs.index("critical_speed_mph")]
    worst = max(abs(dv[k] - fd[p]) / max(abs(fd[p]), 1e-6 * V / (abs(P[p]) or 1.0))
                for k, p in enumerate(m.parameter_names))
    print(f"critical speed {V:.4f} mph; sweep {t_sweep:.3f} s over {points} branch points")
    print(f"one SL branch point (mean)           {t_point * 1e3:8.1f} ms")
    print(f"gradient, all {len(P)} parameters       {t_grad * 1e3:8.1f} ms = {t_grad / t_point:.2f} branch points")
    print(f"finite differences (located crossings) {t_fd:8.2f} s  = {t_fd / t_grad:.0f} x the gradient")
    print(f"largest disagreement, gradient vs differences: {worst:.2g} (relative)")


if __name__ == "__main__":
    main()
