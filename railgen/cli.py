"""The ``railgen`` command line.

Every subcommand is a thin layer over the Python API; heavy modules (sympy, casadi) are imported inside the command
that needs them, so that ``railgen --help`` and the solver commands start fast.
"""
from __future__ import annotations

import argparse
import json
import sys

__all__ = ["main", "build_parser"]


class CLIError(Exception):
    """A user error: printed as one line on stderr, exit status 2."""


def _cmd_equations(args: argparse.Namespace) -> int:
    from .derivation.compare import FORMATS, diff_levels, format_equations
    from .derivation.levels import LEVELS, derive, level

    if args.format not in FORMATS:
        raise CLIError(f"--format {args.format!r} is not known; use one of: {', '.join(FORMATS)}")
    names = args.diff if args.diff else [args.level]
    for name in names:
        try:
            level(name)
        except ValueError:
            raise CLIError(f"unknown level {name!r}; known levels: {', '.join(LEVELS)}") from None
    if args.diff:
        d = diff_levels(*args.diff)
        print(json.dumps(d.to_dict(), indent=2) if args.json else d.format(args.format))
        return 0
    eqs = derive(args.level)
    if args.json:
        out = {"level": eqs.level.name, "equations": eqs.level.equations,
               "lateral": str(eqs.equations()["lateral"]), "yaw": str(eqs.equations()["yaw"]),
               "definitions": {str(k): str(v) for k, v in eqs.definitions.items()},
               "track_inputs": {k: str(v) for k, v in eqs.track_inputs.items()},
               "assumptions": [a.name for a in eqs.level.all_assumptions()]}
        print(json.dumps(out, indent=2))
    else:
        print(format_equations(eqs, args.format), end="")
    return 0


def _cmd_levels(args: argparse.Namespace) -> int:
    from .derivation.levels import LEVELS

    for lv in LEVELS.values():
        parent = f" <- {lv.parent}" if lv.parent else ""
        print(f"{lv.name:15s} {lv.equations:15s} {lv.title}{parent}")
    return 0


def _vehicle_choice(value: str):
    """``half``/``full`` (the built-in locomotive) or a description file: (description, variants)."""
    from .description import DescriptionError, default_description, load_description

    if value in ("half", "full"):
        return default_description(), (value,)
    try:
        return load_description(value), ("half", "full")
    except DescriptionError as exc:
        raise CLIError(str(exc)) from None


def _cmd_generate(args: argparse.Namespace) -> int:
    import time

    from .models import check_model, default_model_name, generated_dir, list_models

    out = args.out or generated_dir()
    if args.check:
        from pathlib import Path
        folder = Path(out)
        manifests = list_models(folder) if folder.is_dir() else []
        stale = 0
        present = {m["model"] for m in manifests}
        for variant in ("half", "full"):
            name = default_model_name(variant)
            if not args.out and name not in present:
                print(f"{name}: missing; generate it with: railgen generate --vehicle {variant}")
                stale += 1
        for m in manifests:
            problems = check_model(m, folder / m["model"])
            if problems:
                stale += 1
                print(f"{m['model']}: stale: {'; '.join(problems)}")
            else:
                print(f"{m['model']}: up to date")
        return 1 if stale else 0
    from .derivation.generate import generate
    from .derivation.levels import LEVELS

    if args.level is not None and args.level not in LEVELS:
        raise CLIError(f"unknown level {args.level!r}; known levels: {', '.join(LEVELS)}")
    if args.vehicle is None:
        from .description import default_description
        description, variants = default_description(), ("half", "full")
    else:
        description, variants = _vehicle_choice(args.vehicle)
    t0 = time.perf_counter()
    if args.creep_law not in ("linear_kalker", "heuristic_saturation"):
        raise CLIError(f"unknown creep law {args.creep_law!r}; known creep laws: linear_kalker, heuristic_saturation")
    try:
        folders = generate(description, variants, args.level, out, creep_law=args.creep_law)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    for f in folders:
        print(f"wrote {f}")
    print(f"generated {len(folders)} model(s) in {time.perf_counter() - t0:.1f} s")
    return 0


def _cmd_models(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .models import ModelError, check_model, generated_dir, list_models
    folder = Path(args.dir) if args.dir else generated_dir()
    rows = []
    try:
        manifests = list_models(folder)
    except ModelError as exc:
        raise CLIError(str(exc)) from None
    for m in manifests:
        problems = check_model(m, folder / m["model"])
        rows.append({"model": m["model"], "vehicle": m["vehicle"], "variant": m["variant"], "level": m["level"],
                     "equations": m.get("level_equations"), "states": len(m["states"]),
                     "gains": len(m["gains"]), "up_to_date": not problems, "problems": problems,
                     "assumptions": [a["name"] for a in m["assumptions"]]})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    if not rows:
        print(f"no generated models in {folder}; run: railgen generate")
    for r in rows:
        status = "up to date" if r["up_to_date"] else "STALE: " + "; ".join(r["problems"])
        print(f"{r['model']}: {r['variant']} carbody, level {r['level']} ({r['equations']}), "
              f"{r['states']} states, {r['gains']} gains -- {status}")
        print(f"    assumptions: {', '.join(r['assumptions'])}")
    return 0


def _json_safe(obj):
    """Replace non-finite floats by None so that --json never prints NaN."""
    import math
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    return obj


def _model_for(vehicle: str):
    from .models import ModelError, default_model_name, load_model

    if vehicle not in ("half", "full"):
        raise CLIError(f"--vehicle {vehicle!r}: use half or full (the generated SDP40 models)")
    try:
        return load_model(default_model_name(vehicle))
    except ModelError as exc:
        raise CLIError(str(exc)) from None


def _sl_options(args, model=None) -> dict:
    o = {"profile": args.profile, "pdf": args.pdf, "track_class": args.track_class, "grid": args.grid,
         "scheme": args.scheme}
    if getattr(args, "geometry", None):
        from .solvers.simulate import geometry_from_spec
        o["geometry"], _ = geometry_from_spec(model, args.geometry)
    return o


def _run_case(args, solve):
    """Run an analysis on the chosen model; a ValueError is a user error.  Returns (model, result, dict)."""
    model = _model_for(args.vehicle)
    try:
        result = solve(model)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    out = result.to_dict()
    out["inputs"]["vehicle"] = args.vehicle
    if getattr(args, "geometry", None):
        out["inputs"]["geometry"] = args.geometry
    if args.json:
        print(json.dumps(_json_safe(out), indent=2))
    return model, result, out


def _cmd_statlin(args: argparse.Namespace) -> int:
    from .solvers.statlin import SLStatus, statlin

    model, res, _ = _run_case(args, lambda m: statlin(m, speed_mph=args.speed_mph, start_mph=args.start_mph,
                                                      **_sl_options(args, m)))
    if args.plot and res.converged:
        from .plots import plot_acceleration_psd, plot_psd_comparison
        psd = {k: {"simulation": None, args.pdf: {"frequency_hz": res.frequencies_hz, "psd": v}}
               for k, v in res.psd.items()}
        written = plot_psd_comparison(psd, args.plot, "statlin_psd")
        written += plot_acceleration_psd({args.pdf: {"frequency_hz": res.frequencies_hz, **res.acceleration_psd_g}},
                                         args.plot, "statlin_acceleration_psd")
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in written))
    if not args.json:
        print(f"{model.name}: {args.geometry or args.profile}, {args.pdf}, class {args.track_class}, {args.speed_mph} mph: "
              f"{res.status}: {res.message} ({res.iterations} iterations, residual {res.residual:.2g})")
        if res.branch:
            b = res.branch
            folds = ", ".join(f"{v:.2f}" for v in b["folds_mph"]) or "none"
            print(f"  reached along the branch from {b['start_mph']:g} mph ({b['points']} points; folds at {folds} "
                  "mph)")
        for k, v in res.rms.items():
            print(f"  rms {k:22s} {v:.5g}")
        for k, v in res.acceleration_rms_g.items():
            print(f"  lateral acceleration rms {k:10s} {v:.4g} g")
        if res.least_damped:
            ld = res.least_damped
            print(f"  least damped mode: {ld['frequency_hz']:.3f} Hz, damping ratio {ld['damping_ratio']:.4f}")
    return 0 if res.status == SLStatus.STABLE else 1


def _speed_range(text: str) -> list:
    try:
        lo, hi, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise CLIError(f"--speeds-mph {text!r}: expected START:STOP:STEP, e.g. 30:130:5") from None
    if step <= 0 or hi < lo or lo <= 0:
        raise CLIError(f"--speeds-mph {text!r}: an empty or invalid speed range (START > 0, STOP >= START, "
                       "STEP > 0)")
    import numpy as np
    return list(np.round(np.arange(lo, hi + step / 2, step), 10))


def _cmd_stability(args: argparse.Namespace) -> int:
    from .solvers.sweep import stability_sweep

    speeds = _speed_range(args.speeds_mph)
    model = _model_for(args.vehicle)
    try:
        sw = stability_sweep(model, speeds, start_mph=args.start_mph, **_sl_options(args, model))
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    if args.json:
        out = sw.to_dict()
        out["inputs"]["vehicle"] = args.vehicle
        if getattr(args, "geometry", None):
            out["inputs"]["geometry"] = args.geometry
        print(json.dumps(_json_safe(out), indent=2))
    if args.plot:
        from .plots import plot_mode_shape, plot_root_locus, save_figure, plot_sl_branch, plot_tracked_modes
        from .solvers.studies import sweep_curves
        c = {model.name: sweep_curves(sw)}
        written = save_figure(plot_tracked_modes(sw), args.plot, "tracked_modes")
        for group in dict.fromkeys(z.rsplit("_", 1)[0] for z in sw.rms):          # excursion, lateral_stroke, ...
            names = [z for z in sw.rms if z.rsplit("_", 1)[0] == group]
            written += save_figure(plot_sl_branch(sw, names=names), args.plot, f"sl_branch_{group}")
        written += plot_root_locus(c, args.plot)
        if c[model.name]["mode_shape"]:
            written += plot_mode_shape(c[model.name]["mode_shape"], args.plot)
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in written))
    if not args.json:
        _print_sweep(model, sw)
    return 0


def _print_sweep(model, sw):
    """The text form of a stability sweep: per speed, the status and the tracked modes; the critical speed."""
    main = [k for k in sw.modes if k.startswith("kinematic")] + \
        [k for k in sw.modes if k.startswith("carbody") or (k.startswith("truck") and "lateral" in k)]
    print(f"{model.name}: {sw.inputs['profile']}, {sw.inputs['pdf']}, class {sw.inputs['track_class']}, "
          f"{sw.inputs['grid']} grid; branch from {sw.inputs['start_mph']:g} mph")
    head = "".join(f"  {k[:18]:>18s}" for k in main)
    print(f"  {'speed':>7s} {'status':13s} {'least damped mode':24s}{head}")
    print(f"  {'[mph]':>7s} {'':13s} {'(Hz, damping ratio)':24s}" + "".join(f"  {'real [1/s] @ Hz':>18s}" for _ in main))
    for k, (v, st, ld) in enumerate(zip(sw.speeds_mph, sw.status, sw.least_damped)):
        if ld["frequency_hz"] is None:
            print(f"  {v:7.1f} {st:13s}")
            continue
        cells = "".join(f"  {sw.modes[m]['real'][k]:+8.3f} @ {sw.modes[m]['frequency_hz'][k]:5.2f}" for m in main)
        desc = f"{ld['mode']} {ld['frequency_hz']:.2f}, {ld['damping_ratio']:+.4f}"
        print(f"  {v:7.1f} {st:13s} {desc:24s}{cells}")
    if sw.folds:
        print("folds of the branch [mph]: " + ", ".join(f"{f['speed_mph']:.2f} ({f['turns']}, "
                                                      f"{'stable' if f['stable'] else 'unstable'})" for f in sw.folds))
    c = sw.critical
    if c is None:
        print("no critical speed in the range (the branch stays stable)")
    elif c["kind"] == "crossing":
        print(f"critical speed: {c['speed_mph']:.2f} mph: the {c['mode']} mode crosses into instability at "
              f"{c['frequency_hz']:.3f} Hz" + (f" (the branch folds before it at "
                                               f"{', '.join(f'{v:.2f}' for v in c['folds_before_mph'])} mph)"
                                               if c["folds_before_mph"] else ""))
    elif c["kind"] == "fold":
        j = c["jump_to"] or {}
        print(f"critical speed: {c['speed_mph']:.2f} mph: the stable branch ends in a fold; the solution jumps to an "
              f"{j.get('status', 'unstable')} branch ({j.get('mode') or 'mode'} real part {j.get('real', float('nan')):+.3f} "
              f"1/s)" + (f"; two stationary solutions coexist between {c['hysteresis_mph'][0]:.2f} and "
                         f"{c['hysteresis_mph'][1]:.2f} mph (hysteresis)" if c.get("hysteresis_mph") else ""))
    else:
        print(f"critical speed: {c['speed_mph']:.2f} mph ({c.get('note', c['kind'])})")


def _cmd_simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from .solvers.simulate import geometry_from_spec, simulate
    from .solvers.statistics import psd, trace_statistics

    model = _model_for(args.vehicle)
    try:
        table, profile = geometry_from_spec(model, args.profile)
        sim = simulate(model, table, args.speed_mph, args.track_class, args.duration, args.seed, dt=args.dt,
                       save_every=1)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    dt = sim.inputs["dt"]
    start = int(round(args.transient / dt))
    if start >= len(sim.t) - 100:
        raise CLIError(f"--transient {args.transient} s leaves no data of a {args.duration} s run")
    stats_ = {k: trace_statistics(v[start:]) for k, v in sim.z.items()}
    out = {"inputs": {**sim.inputs, "vehicle": args.vehicle, "profile": profile, "transient_s": args.transient},
           "converged": True, "rms": {k: s_.rms for k, s_ in stats_.items()},
           "rms_ci90": {k: list(s_.rms_ci) for k, s_ in stats_.items()},
           "mean": {k: s_.mean for k, s_ in stats_.items()},
           "mean_ci90": {k: list(s_.mean_ci) for k, s_ in stats_.items()},
           "peak": {k: s_.peak for k, s_ in stats_.items()},
           "stationary": {k: s_.stationary for k, s_ in stats_.items()},
           "centreplate_stuck_fraction": sim.stuck_fraction}
    if args.save:
        from pathlib import Path
        folder = Path(args.save)
        folder.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(folder / "traces.npz", t=sim.t, states=sim.states, state_names=np.array(sim.state_names),
                            **{f"z_{k}": v for k, v in sim.z.items()})
        spectra = {}
        for k, v in sim.z.items():
            f, S, lo, hi = psd(v[start:], 1.0 / dt)
            spectra[k] = {"frequency_hz": f.tolist(), "psd": S.tolist(), "lower90": lo.tolist(), "upper90": hi.tolist()}
        (folder / "spectra.json").write_text(json.dumps(spectra))
        (folder / "summary.json").write_text(json.dumps(_json_safe(out), indent=2))
        out["saved"] = str(folder)
    if args.plot:
        from .plots import plot_pdf_comparison, plot_psd_comparison
        from .solvers.geometry_gains import axle_clearance
        from .solvers.statistics import histogram_pdf
        psds, pdfs = {}, {}
        for k, v in sim.z.items():
            x = v[start:]
            f, S, lo, hi = psd(x, 1.0 / dt, segment_s=min(10.24, len(x) * dt / 4), average=2)
            keep = (f > 0) & (f <= 15.0)
            psds[k] = {"simulation": {"frequency_hz": f[keep], "psd": S[keep], "lower90": lo[keep],
                                      "upper90": hi[keep]}}
            c, h, _ = histogram_pdf(x)
            pdfs[k] = {"simulation": {"x": c, "density": h}, "rms": stats_[k].rms}
        written = plot_psd_comparison(psds, args.plot, "simulation_psd")
        written += plot_pdf_comparison(pdfs, args.plot, axle_clearance(model), "simulation_pdf")
        out["plots"] = [str(p) for p in written]
    if args.json:
        print(json.dumps(_json_safe(out), indent=2))
    else:
        print(f"{model.name}: {profile}, class {args.track_class}, {args.speed_mph} mph, {args.duration} s, seed "
              f"{args.seed}")
        for k, s_ in stats_.items():
            print(f"  {k:22s} rms {s_.rms:.5g}  90% [{s_.rms_ci[0]:.5g}, {s_.rms_ci[1]:.5g}]  peak {s_.peak:.4g}")
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from .solvers.oscillators import verify_cases

    rows = verify_cases()
    if args.json:
        print(json.dumps(_json_safe(rows), indent=2))
    else:
        for r in rows:
            mark = "ok  " if r["passed"] else "FAIL"
            print(f"{mark} {r['name']:32s} computed {r['computed']!s:22s} reference {r['reference']:.10g} "
                  f"(tolerance {r['tolerance']:g})")
    return 0 if all(r["passed"] for r in rows) else 1


def _cmd_bench(args: argparse.Namespace) -> int:
    from .bench import run_benchmarks

    r = run_benchmarks(repeat=1, simulation_s=10.0) if args.quick else run_benchmarks()
    if args.json:
        print(json.dumps(_json_safe(r), indent=2))
    else:
        from .bench import BENCH_KEYS
        for key in BENCH_KEYS:
            print(f"{key:30s} {r[key] * 1e3:9.2f} ms   baseline {r['baseline_' + key] * 1e3:9.1f} ms   "
                  f"ratio {r['ratio_' + key]:5.2f}x")
        print(f"critical speed {r['critical_speed_mph']:.2f} mph ({r['critical_kind']}, {r['branch_points']} branch "
              f"points); the previous sweep's: {r['baseline_critical_speed_mph']}")
        print(f"statlin() along the branch from 30 mph: half {r['statlin_half_s_along_branch'] * 1e3:.1f} ms, full "
              f"{r['statlin_full_s_along_branch'] * 1e3:.1f} ms")
    return 0


def _add_case_options(p, speed: bool):
    p.add_argument("--vehicle", default="half", help="half (default) or full")
    p.add_argument("--profile", default="heumann", help="heumann (default) or new_aar")
    p.add_argument("--pdf", default="gaussian", help="density of the inputs to the nonlinearities: gaussian "
                   "(default), trapezoidal, trapezoidal_gaussian or a registered density")
    p.add_argument("--track-class", type=int, default=6, help="FRA class 1-6 (default 6)")
    p.add_argument("--grid", default="thesis", choices=("thesis", "dense"),
                   help="frequency grid: thesis (default; 0.4-10 Hz, 50 log points, trapezoidal, Chapter 5) or "
                   "dense (0.05-40 Hz, 801 points, with its quadrature error)")
    p.add_argument("--thesis-grid", dest="grid", action="store_const", const="thesis",
                   help="the same as --grid thesis (the default)")
    p.add_argument("--scheme", default="newton", choices=("newton", "anderson", "thesis"),
                   help="how sigma = S(sigma) is solved: newton (default, exact Jacobian), anderson, or thesis "
                   "(the listing's (4.26)-(4.27))")
    p.add_argument("--start-mph", type=float, default=30.0,
                   help="speed where the branch of fixed points starts (default 30); higher speeds are reached by "
                   "continuation")
    p.add_argument("--geometry", help="a wheel/rail geometry whose describing functions replace the Appendix D "
                   "tables: pair:WHEEL,RAIL[,GAUGE_MM[,R0_MM]], conical:LAMBDA, linear:LAMBDA,DELTA,A1 or a CSV table")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", help="folder for the figures (PNG and SVG)")
    if speed:
        p.add_argument("--speed-mph", type=float, required=True)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``railgen`` command."""
    p = argparse.ArgumentParser(prog="railgen", description="Nonlinear rail vehicle lateral dynamics after "
                                "Arslan (MIT 1980): derived equations, generated models, statistical linearization.")
    from . import __version__
    p.add_argument("--version", action="version", version=f"railgen {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    e = sub.add_parser("equations", help="print the wheelset equations of a simplification level, or compare two",
                       description="Print the lateral and yaw wheelset equations of a level of Appendix A.8, or "
                       "with --diff the terms one level has that the other drops.")
    e.add_argument("--level", default="thesis", help="general, linear_creep, thesis (default), small_angle, "
                   "linear_profile or conical")
    e.add_argument("--format", default="text", help="text (default), latex or markdown")
    e.add_argument("--diff", nargs=2, metavar=("L1", "L2"), help="compare two levels term by term")
    e.add_argument("--json", action="store_true", help="machine-readable output")
    e.set_defaults(func=_cmd_equations)

    g = sub.add_parser("generate", help="derive and generate the CasADi models of a vehicle",
                       description="Assemble the vehicle equations from a description and write CasADi Functions "
                       "(rhs, z, eqlin, delays) with a manifest to generated/<model>/.")
    g.add_argument("--vehicle", help="half or full (the built-in SDP40; default: both) or a description TOML file")
    g.add_argument("--level", help="wheelset equation level (default: the description's, thesis)")
    g.add_argument("--out", help="output folder (default: the package's generated/)")
    g.add_argument("--creep-law", default="linear_kalker", help="linear_kalker (default) or heuristic_saturation "
                   "(A.9; level general only)")
    g.add_argument("--check", action="store_true", help="check that the generated models are up to date "
                   "(exit 1 and name the stale ones)")
    g.set_defaults(func=_cmd_generate)

    mo = sub.add_parser("models", help="list the generated models and their assumptions")
    mo.add_argument("--dir", help="folder of generated models (default: the package's generated/)")
    mo.add_argument("--json", action="store_true")
    mo.set_defaults(func=_cmd_models)

    st = sub.add_parser("statlin", help="statistical linearization of a generated model on random track",
                        description="Statistical linearization (Chapters 4-5) at one speed, reached along the "
                        "branch of fixed points from --start-mph: status (stable, unstable, fold, not_converged, "
                        "out_of_table), rms of every nonlinearity input, accelerations, least damped mode.  Exit 1 "
                        "unless the status is stable (a stationary response).")
    _add_case_options(st, speed=True)
    st.set_defaults(func=_cmd_statlin)

    sb = sub.add_parser("stability", help="the SL branch in speed, its tracked modes and the critical speed",
                        description="Follows the branch of SL fixed points in speed (pseudo-arclength continuation), "
                        "tracks the modes by their shapes and locates the critical speed where a tracked mode crosses "
                        "zero, or where the stable branch ends in a fold.")
    _add_case_options(sb, speed=False)
    sb.add_argument("--speeds-mph", default="30:130:5", help="START:STOP:STEP (default 30:130:5)")
    sb.set_defaults(func=_cmd_stability)

    si = sub.add_parser("simulate", help="time-domain simulation of a generated model on random alignment",
                        description="RK4 integration of the nonlinear model (Chapter 3), statistics with 90% "
                        "confidence intervals; --save writes the traces and spectra.")
    si.add_argument("--vehicle", default="half", help="half (default) or full")
    si.add_argument("--profile", default="conical:0.05", help="heumann or new_aar (recovered from Appendix D), "
                    "pair:WHEEL,RAIL[,GAUGE_MM[,R0_MM]], conical:LAMBDA, linear:LAMBDA,DELTA,A1 or a CSV table "
                    "(dy, r_L, r_R, delta_L, delta_R, phi)")
    si.add_argument("--speed-mph", type=float, required=True)
    si.add_argument("--track-class", type=int, default=6)
    si.add_argument("--duration", type=float, default=100.0, help="seconds (default 100)")
    si.add_argument("--seed", type=int, default=0)
    si.add_argument("--dt", type=float, default=0.002, help="RK4 step [s], halved on the flange (default 0.002)")
    si.add_argument("--transient", type=float, default=5.0, help="seconds dropped before the statistics")
    si.add_argument("--save", help="folder for traces.npz, spectra.json, summary.json")
    si.add_argument("--plot", help="folder for the PSD (90 % band) and PDF figures (PNG and SVG)")
    si.add_argument("--json", action="store_true")
    si.set_defaults(func=_cmd_simulate)

    ve = sub.add_parser("verify", help="built-in validation cases of the SL solver (Duffing, clearance spring)")
    ve.add_argument("--json", action="store_true")
    ve.set_defaults(func=_cmd_verify)

    be = sub.add_parser("bench", help="benchmarks, each against its straightforward baseline in the same run")
    be.add_argument("--json", action="store_true")
    be.add_argument("--quick", action="store_true", help="one repeat, and 10 s of simulation instead of 100")
    be.set_defaults(func=_cmd_bench)

    from ._cli_studies import add_parsers
    add_parsers(sub)
    from ._cli_conicity import add_conicity_parser
    add_conicity_parser(sub)

    lv = sub.add_parser("levels", help="list the simplification levels")
    lv.set_defaults(func=_cmd_levels)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``railgen`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except CLIError as exc:
        print(f"railgen {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:
        # what a command did not turn into a CLIError is still the user's input (a file, a number, a spec): one
        # line, not a traceback (RAILGEN_DEBUG=1 shows the traceback)
        import os
        if os.environ.get("RAILGEN_DEBUG"):
            raise
        print(f"railgen {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:
        from .models import ModelError
        if isinstance(exc, ModelError):
            print(f"railgen {args.command}: error: {exc}", file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
