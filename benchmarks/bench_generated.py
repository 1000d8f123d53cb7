"""Benchmarks of the generated models (issue targets: derive+generate both default models < 60 s; one eqlin
evaluation of the half carbody < 50 us and one rhs evaluation < 10 us per call, in batch through CasADi map).

    python benchmarks/bench_generated.py

Each batch timing is reported next to its baseline in the same run: the same Function called once per point from
Python (the straightforward way), so the ratio says what batching buys on this machine.
"""
import subprocess
import sys
import time

import casadi as ca
import numpy as np

from railgen.models import load_model

N = 2000


def best(f, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "railgen.cli", "generate", "--out", "/tmp/railgen_bench_gen"], check=True,
                   capture_output=True)
    t_gen = time.perf_counter() - t
    model = load_model("sdp40_half_thesis")
    rng = np.random.default_rng(0)
    p = model.parameters()
    ng = len(model.gain_names)
    gains = rng.uniform(0.1, 10, (ng, N))
    V = np.full((1, N), 1000.0)
    P = np.repeat(p[:, None], N, axis=1)
    eq_map = model.eqlin.map(N, [False, True, True], [False] * 5)          # p, V shared by the batch
    t_eq = best(lambda: eq_map(gains, p, 1000.0)) / N
    t_eq_loop = best(lambda: [model.eqlin(gains[:, k], p, 1000.0) for k in range(200)], 3) / 200

    n, m = len(model.states), 6
    X = rng.normal(0, 0.05, (n, N))
    U = rng.normal(0, 0.05, (m, N))
    g = model.geometry_grid()
    table = np.column_stack([20 + 0.1 * g, 20 - 0.1 * g, 0.0366 + 0.08 * g, 0.0366 - 0.08 * g, 0.0013 * g])
    rhs_map = model.rhs.map(N, [False, False, True, True, True], [False])   # p, V, table shared by the batch
    t_rhs = best(lambda: rhs_map(X, U, p, 1000.0, table)) / N
    t_rhs_loop = best(lambda: [model.rhs(X[:, k], U[:, k], p, 1000.0, table) for k in range(200)], 3) / 200
    print(f"derive + generate both default models (fresh process): {t_gen:.2f} s   (target < 60 s)")
    print(f"eqlin half carbody, batch of {N} via map: {t_eq * 1e6:.2f} us/call; "
          f"Python loop baseline {t_eq_loop * 1e6:.2f} us/call; ratio {t_eq_loop / t_eq:.1f}x   (target < 50 us)")
    print(f"rhs half carbody, batch of {N} via map: {t_rhs * 1e6:.2f} us/call; "
          f"Python loop baseline {t_rhs_loop * 1e6:.2f} us/call; ratio {t_rhs_loop / t_rhs:.1f}x   (target < 10 us)")


if __name__ == "__main__":
    main()
