"""Time to derive all six levels of A.8 from the Newton-Euler equations, in a fresh interpreter (target < 30 s).

    python benchmarks/derive_levels.py
"""
import time

t0 = time.perf_counter()
from railgen.derivation.levels import LEVELS, derive  # noqa: E402

t_import = time.perf_counter() - t0
times = {}
for name in LEVELS:
    t = time.perf_counter()
    derive(name)
    times[name] = time.perf_counter() - t
total = time.perf_counter() - t0
for name, dt in times.items():
    print(f"{name:15s} {dt:6.2f} s")
print(f"{'import':15s} {t_import:6.2f} s")
print(f"{'total':15s} {total:6.2f} s")
