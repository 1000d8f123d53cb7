"""SL benchmarks: the same harness as ``railgen bench`` (see railgen/bench.py for the baseline).

    python benchmarks/bench_statlin.py
"""
from railgen.bench import BENCH_KEYS, run_benchmarks

if __name__ == "__main__":
    r = run_benchmarks()
    for key in BENCH_KEYS[:3]:
        print(f"{key:30s} {r[key] * 1e3:9.2f} ms   baseline {r['baseline_' + key] * 1e3:9.1f} ms   "
              f"ratio {r['ratio_' + key]:5.2f}x")
