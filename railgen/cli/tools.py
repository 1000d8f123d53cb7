"""``railgen verify`` and ``bench``: the solver's validation cases and the benchmarks."""
from __future__ import annotations

import argparse
import json

from .common import json_safe


def _cmd_verify(args: argparse.Namespace) -> int:
    from ..solvers.sl.oscillators import verify_cases

    rows = verify_cases()
    if args.json:
        print(json.dumps(json_safe(rows), indent=2))
    else:
        for r in rows:
            mark = "ok  " if r["passed"] else "FAIL"
            print(f"{mark} {r['name']:32s} computed {r['computed']!s:22s} reference {r['reference']:.10g} "
                  f"(tolerance {r['tolerance']:g})")
    return 0 if all(r["passed"] for r in rows) else 1


def _cmd_bench(args: argparse.Namespace) -> int:
    from ..bench import run_benchmarks

    r = run_benchmarks(repeat=1, simulation_s=10.0) if args.quick else run_benchmarks()
    if args.json:
        print(json.dumps(json_safe(r), indent=2))
    else:
        from ..bench import BENCH_KEYS
        for key in BENCH_KEYS:
            print(f"{key:30s} {r[key] * 1e3:9.2f} ms   baseline {r['baseline_' + key] * 1e3:9.1f} ms   "
                  f"ratio {r['ratio_' + key]:5.2f}x")
        print(f"critical speed {r['critical_speed_mph']:.2f} mph ({r['critical_kind']}, {r['branch_points']} branch "
              f"points); the previous sweep's: {r['baseline_critical_speed_mph']}")
        print(f"statlin() along the branch from 30 mph: half {r['statlin_half_s_along_branch'] * 1e3:.1f} ms, full "
              f"{r['statlin_full_s_along_branch'] * 1e3:.1f} ms")
    return 0
