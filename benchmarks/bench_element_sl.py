"""Cost of the element route's SL against the tables route (issue 23: within 3x) and at the general level against
the thesis level (issue 12: within 5x).

    python benchmarks/bench_element_sl.py

In one run, on the Heumann geometry recovered from Appendix D, FRA class 6, the SDP40 half carbody: a direct solve
at 40 mph and the solve at 60 mph reached along the branch from 30 mph, each the best of three, at the thesis
level and at the general level (linear creep), both by the element route, and the thesis level's tables route (the
describing functions of the same geometry) beside them.  The general level's model is generated into
the user cache when needed; its compiled element functions are built before the timing.

Then ``railgen stability`` over 15 speeds (30:100:5 mph) at the general level against the thesis level (issue 23:
within 3x), each command run once as a user runs it (a fresh process: imports and model loading included).

Last, the general level with the heuristic saturation creep law (issue 23: 10 s or less at 40 mph, its quadrature
error estimate reported and no larger than before): the direct solve at 40 mph, best of two, with every wheel/rail
element's error estimate (against the order 2n + 1 rule and every second knot) and its largest gain.
"""

from railgen.derivation.description import default_description
from railgen.derivation.generate import generate
from railgen.contract import models_cache_dir
from railgen.bench import best_of
from railgen.models import ModelError, load_model
from railgen.solvers.sl.statlin import statlin
from railgen.studies.specs import geometry_from_spec


def _general(creep_law="linear_kalker"):
    name = "sdp40_half_general" + ("" if creep_law == "linear_kalker" else "_saturated")
    try:
        return load_model(name)
    except ModelError:
        generate(default_description(), ("half",), "general", models_cache_dir(), creep_law=creep_law)
        return load_model(name)


def main():
    thesis = load_model("sdp40_half_thesis")
    general = _general()
    geometry, _ = geometry_from_spec(thesis, "heumann")
    cases = {"direct, 40 mph": dict(speed_mph=40.0, start_mph=None),
             "branch 30 -> 60 mph": dict(speed_mph=60.0, start_mph=30.0)}
    for label, kw in cases.items():
        statlin(general, geometry=geometry, route="elements", **kw)          # builds the compiled elements
        t_th, r_th = best_of(lambda: statlin(thesis, geometry=geometry, route="elements", **kw))
        t_ge, r_ge = best_of(lambda: statlin(general, geometry=geometry, route="elements", **kw))
        t_tab, _ = best_of(lambda: statlin(thesis, geometry=geometry, **kw))
        print(f"{label:22s} thesis: elements {t_th:7.3f} s, tables {t_tab:6.3f} s, ratio {t_th / t_tab:5.2f}x "
              f"(issue 23: within 3x)   general (elements) {t_ge:7.3f} s, {t_ge / t_th:5.2f}x the thesis level   "
              f"status {r_th.status}/{r_ge.status}")
    import subprocess
    import sys
    import time
    times = {}
    for level in ("thesis", "general"):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "railgen", "stability", "--level", level, "--speeds-mph", "30:100:5"],
                       check=True, capture_output=True)
        times[level] = time.perf_counter() - t0
    print(f"railgen stability --speeds-mph 30:100:5: thesis {times['thesis']:.2f} s, general {times['general']:.2f} s, "
          f"ratio {times['general'] / times['thesis']:.2f}x (issue 23: within 3x)")
    saturated = _general("heuristic_saturation")
    statlin(saturated, geometry=geometry, route="elements", speed_mph=40.0)      # compiles its elements once
    t_sat, r_sat = best_of(lambda: statlin(saturated, geometry=geometry, route="elements", speed_mph=40.0), repeat=2)
    print(f"general, heuristic saturation, direct 40 mph: {t_sat:.2f} s (target 10 s)   status {r_sat.status}   "
          f"rms excursion_1 {r_sat.rms['excursion_1']:.6g} in")
    for name, q in r_sat.gain_quadrature.items():
        print(f"    {name}: order {q['order']}, error estimate {q['error_estimate']:.6g} against order "
              f"{q['estimated_against_order']} (largest gain {q['largest_gain']:.6g}), {q['n_evaluations']} nodes")


if __name__ == "__main__":
    main()
