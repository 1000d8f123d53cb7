"""``railgen assess``: EN 14363 running stability and EN 12299 / Sperling ride comfort of one case."""
from __future__ import annotations

import argparse
import json

from .common import CLIError, add_case_options, floats, json_safe, model_for, track_of


def add_parser(sub) -> None:
    """Register ``assess`` on the ``railgen`` subparsers."""
    a = sub.add_parser("assess", help="EN 14363 running stability and EN 12299 / Sperling ride comfort at one speed",
                       description="The vehicle judged by the European standards at one speed: EN 14363's "
                       "simplified method and the EN 12299 / Sperling comfort indices from the SL's spectra; with "
                       "--seeds, also both EN 14363 methods (sum Y per wheelset, bogie frame acceleration) and the "
                       "comfort indices from simulations on realizations of the same track.  SI units.")
    add_case_options(a, speed=True)
    a.add_argument("--seeds", help="track realizations to simulate, e.g. 0,1,2 (default: the SL route only)")
    a.add_argument("--duration", type=float, default=100.0, help="simulated seconds per seed (default 100)")
    a.add_argument("--discard", type=float, default=5.0, help="seconds of each run left out (default 5)")
    a.add_argument("--dt", type=float, default=0.002, help="RK4 step [s] (default 0.002)")
    a.set_defaults(func=_cmd_assess)


def _cmd_assess(args: argparse.Namespace) -> int:
    from ..studies.specs import geometry_from_spec
    from ..studies.standards import assess_standards

    model = model_for(args.vehicle, getattr(args, "carbody", None), args.level, args.creep_law)
    seeds = [int(s) for s in floats(args.seeds, "--seeds")] if args.seeds else []
    try:
        table = geometry_from_spec(model, args.geometry)[0] if args.geometry else None
        a = assess_standards(model, args.speed_mph, geometry=table, geometry_label=args.geometry,
                             track=track_of(args), pdf=args.pdf, gains=args.gains, seeds=seeds,
                             duration_s=args.duration, discard_s=args.discard, dt=args.dt,
                             start_mph=args.start_mph)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    out = a.to_dict()
    out["inputs"]["vehicle"] = args.vehicle
    if args.json:
        print(json.dumps(json_safe(out), indent=2))
        return 0
    _print_assessment(model, a)
    return 0


def _interval(point, name: str) -> str:
    """``(lo-hi)`` of a simulated index, or ``(too few runs)`` where the runs cannot give one."""
    import math
    lo, hi = point.intervals.get(name, (math.nan, math.nan))
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "(too few runs)"
    return f"({lo:.3f}-{hi:.3f})"


def _method(unit: str) -> tuple:
    """The method a criterion's unit tells, and how to print its numbers."""
    return ("normal method (sum Y)", 1e-3, "kN") if unit == "N" else ("simplified method", 1.0, "m/s^2")


def _verdict(stable) -> str:
    return "passes" if stable else "FAILS"


def _print_assessment(model, a) -> None:
    from ..units import speed_in
    i = a.inputs
    _, kmh = speed_in("si")
    print(f"{model.name} at {kmh(i['speed_mph']):.4g} km/h ({i['speed_mph']:.4g} mph) on {i['track']}, "
          f"{i['geometry']}; SL density {i['pdf']}")
    print("EN 14363 running stability")
    if a.sl is None:
        print(f"  SL: {a.sl_status}: no stationary response to assess")
    for loc, r in a.sl_running_stability.items():
        method, scale, unit = _method(r.unit)
        print(f"  SL, {method}, {loc}: rms {r.rms * scale:.3g} {unit} of the limit {r.limit * scale:.3g} {unit} "
              f"(band {r.band_hz[0]:.2f}-{r.band_hz[1]:.2f} Hz): {_verdict(r.stable)}")
    for seed, run in zip(i["seeds"], a.simulation_running_stability):
        for loc, r in run.items():
            method, scale, unit = _method(r.unit)
            print(f"  simulation seed {seed}, {method}, {loc}: max sliding rms {r.max_rms * scale:.3g} {unit} of "
                  f"the limit {r.limit * scale:.3g} {unit}: {_verdict(r.stable)}")
    print("EN 12299 lateral comfort (N_MV,y = 6 a_YP95^Wd) and Sperling's Wz")
    sim = a.simulation_comfort
    head = f"  {'point':24s} {'SL N_MV,y':>10s} {'SL Wz':>7s}"
    if sim is not None:
        head += f" {'sim. N_MV,y (90 %)':>26s} {'sim. Wz (90 %)':>24s}"
    print(head)
    points = list(a.sl_comfort.points) if a.sl_comfort is not None else list(sim.points if sim else [])
    for p in points:
        row = f"  {p:24s}"
        if a.sl_comfort is not None:
            c = a.sl_comfort[p]
            row += f" {c.n_mv:10.3f} {c.wz:7.3f}"
        else:
            row += f" {'-':>10s} {'-':>7s}"
        if sim is not None:
            c = sim[p]
            row += f" {c.n_mv:8.3f} {_interval(c, 'n_mv'):17s} {c.wz:7.3f} {_interval(c, 'wz'):15s}"
        print(row)
