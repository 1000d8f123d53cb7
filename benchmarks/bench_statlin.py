"""SL benchmarks: the same harness as ``railgen bench`` (see railgen/bench.py for the baseline).

    python benchmarks/bench_statlin.py
"""
from railgen.bench import run_benchmarks

if __name__ == "__main__":
    r = run_benchmarks()
    for key in ("statlin_half_s", "statlin_full_s", "stability_sweep_21_s"):
        print(f"{key:22s} {r[key] * 1e3:9.2f} ms   baseline {r['baseline_' + key] * 1e3:9.1f} ms   "
              f"ratio {r['ratio_' + key]:5.1f}x")
