"""``railgen statlin``, ``stability`` and ``simulate``: one case of a generated model."""
from __future__ import annotations

import argparse
import json

from ..units import rename_path
from .common import (CLIError, cant_of, geometry_for, lengths_in, model_for, quantity, record_in_units, refuse_unused,
                     run_case, sl_options, speed_range, track_of)


def _cmd_statlin(args: argparse.Namespace) -> int:
    from ..solvers.sl.statlin import SLStatus, statlin

    model, res, rec = run_case(args, lambda m: statlin(m, speed_mph=args.speed_mph, start_mph=args.start_mph,
                                                      **sl_options(args, m)))
    if args.plot and res.converged:
        from ..plots import plot_acceleration_psd, plot_psd_comparison
        psd = {k: {"simulation": None, args.pdf: {"frequency_hz": res.frequencies_hz, "psd": v}}
               for k, v in res.psd.items()}
        written = plot_psd_comparison(psd, args.plot, "statlin_psd")
        written += plot_acceleration_psd({args.pdf: {"frequency_hz": res.frequencies_hz, **res.acceleration_psd_g}},
                                         args.plot, "statlin_acceleration_psd")
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in written))
    if not args.json:
        _print_statlin(model, res, rec, args)
    return 0 if res.status == SLStatus.STABLE else 1


def _print_statlin(model, res, rec: dict, args) -> None:
    """The text form of an SL result, in the record's units."""
    print(f"{model.name}: {args.geometry or args.gains}, {args.pdf}, {res.inputs.get('track')}, "
          f"{quantity(rec, 'inputs.speed_mph', 'g')}: {res.status}: {res.message} ({res.iterations} iterations, "
          f"residual {res.residual:.2g})")
    if res.branch:
        b = rec["branch"]
        folds = ", ".join(f"{v:.2f}" for v in b[rename_path("folds_mph", rec["units_system"])]) or "none"
        print(f"  reached along the branch from {quantity(rec, 'branch.start_mph', 'g')} ({b['points']} points; "
              f"folds at {folds})")
    biased = any(v != 0.0 for v in res.means.values())
    for k in res.rms:
        print(f"  rms {k:22s} {quantity(rec, f'rms.{k}')}" + (f"   mean {quantity(rec, f'means.{k}')}" if biased
                                                              else ""))
    if biased:
        print("  (an asymmetric geometry: the rms is of the fluctuation about the mean)")
    for k in res.acceleration_rms_g:
        print(f"  lateral acceleration rms {k:10s} {quantity(rec, f'acceleration_rms_g.{k}', '.4g')}")
    if res.least_damped:
        ld = res.least_damped
        print(f"  least damped mode: {ld['frequency_hz']:.3f} Hz, damping ratio {ld['damping_ratio']:.4f}")


#: the options of the SL that the linear analysis does not use (dest -> option)
_SL_ONLY = {"gains": "--gains", "pdf": "--pdf", "track_class": "--track-class", "track": "--track", "grid": "--grid",
            "scheme": "--scheme", "start_mph": "--start-mph", "route": "--route", "order": "--order"}


def _frequency_band(text):
    if text is None:
        return None
    try:
        lo, hi = (float(v) for v in str(text).split(":"))
    except ValueError:
        raise CLIError(f"--frequency-band {text!r}: expected LOW:HIGH in Hz, e.g. 2:20") from None
    if not 0 <= lo < hi:
        raise CLIError(f"--frequency-band {text!r}: expected 0 <= LOW < HIGH")
    return lo, hi


def _curve_of(args):
    """The constant curve of ``--radius`` and ``--cant`` (None without --radius)."""
    if getattr(args, "radius", None) is None:
        if getattr(args, "cant", None) is not None:
            raise CLIError("--cant needs --radius (the curve it is the cant of)")
        return None
    from ..solvers.simulation.route import Curve
    radius = lengths_in(args.radius, "--radius", "inch")
    if len(radius) != 1 or radius[0] == 0:
        raise CLIError(f"--radius {args.radius!r}: one nonzero radius, e.g. 1600m")
    cant = cant_of(args.cant or "0mm", args.cant_base)
    return Curve.from_radius(radius[0], cant if radius[0] > 0 else -cant)


def _cmd_linear_stability(args: argparse.Namespace) -> int:
    from ..solvers.stability.linear_stability import linear_stability

    if not args.sl:
        refuse_unused(args, _SL_ONLY, "the linear analysis has no random track and no SL (add --sl for the SL "
                                      "branch beside it)")
    speeds = speed_range(args.speeds_mph)
    curve = _curve_of(args)
    if curve is not None and args.sl:
        raise CLIError("--radius with --sl: the SL in a curve is not available yet; the linear analysis in the "
                       "curve is (drop --sl)")
    model = model_for(args.vehicle, getattr(args, "carbody", None), args.level, args.creep_law)
    geometry, label = geometry_for(args, model)
    try:
        if curve is None:
            res = linear_stability(model, geometry, speeds, frequency_band_hz=_frequency_band(args.frequency_band))
        else:
            from ..solvers.curving import linear_stability_in_curve
            res = linear_stability_in_curve(model, geometry, speeds, curve,
                                            frequency_band_hz=_frequency_band(args.frequency_band))
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    out = res.to_dict()
    out["inputs"].update({"vehicle": args.vehicle, "geometry_spec": label})
    out["iterations"] = 0
    out["rms"] = {}
    out["least_damped_at_last_speed"] = res.least_damped[-1]
    sw = None
    if args.sl:
        from ..solvers.stability.sweep import stability_sweep
        try:
            sw = stability_sweep(model, speeds, start_mph=args.start_mph, **sl_options(args, model))
        except ValueError as exc:
            raise CLIError(str(exc)) from None
        out["sl"] = {"critical_speed_mph": sw.critical_speed_mph, "critical": sw.critical,
                     "inputs": {k: v for k, v in sw.to_dict(branch=False)["inputs"].items()}}
    out = record_in_units(args, model, out)
    if args.json:
        print(json.dumps(out, indent=2))
    if args.plot:
        from ..plots import plot_linear_stability, plot_mode_shape, plot_root_locus, save_figure
        written = save_figure(plot_linear_stability(res), args.plot, "linear_stability")
        written += plot_root_locus({model.name: res.curves()}, args.plot, "linear_root_locus")
        if res.critical and res.critical.get("mode_shape"):
            written += plot_mode_shape(res.critical["mode_shape"], args.plot, "linear_critical_mode_shape",
                                       title=f"{res.critical['mode']} at the critical speed")
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in written))
    if not args.json:
        _print_linear(model, res, label, out["units_system"], sw)
    return 0


def _print_linear(model, res, label, system: str = "us", sw=None):
    """The text form of a linear stability analysis: per speed the status, the least damped and the rightmost
    mode; the critical speed with its mode; the SL's beside it."""
    from ..units import speed_in
    unit, V = speed_in(system)
    band = res.inputs.get("frequency_band_hz")
    cv = res.inputs.get("curve")
    where = "" if cv is None else (f", in a curve of radius {cv['radius_in'] * 0.0254:.6g} m and cant "
                                   f"{1e3 * cv['cant_rad']:.4g} mrad (at its steady-curving equilibrium)")
    print(f"{model.name}: linear stability at the equilibrium on {label}{where}" +
          (f", modes {band[0]:g}-{band[1]:g} Hz" if band else ""))
    print(f"  {'speed':>7s} {'status':9s} {'least damped mode (Hz, damping ratio)':44s} {'rightmost real part':>22s}")
    print(f"  {'[' + unit + ']':>7s}")
    for v, st, ld, rm in zip(res.speeds_mph, res.status, res.least_damped, res.rightmost):
        desc = (f"{ld['mode']} {ld['frequency_hz']:.3f}, {ld['damping_ratio']:+.4f}" if ld["mode"] else "-")
        print(f"  {V(v):7.1f} {st:9s} {desc:44s} {rm['real']:+10.4f} 1/s ({rm['mode']})")
    c = res.critical
    if c is None:
        print("no linear critical speed in the range (stable throughout)")
    elif c["kind"] == "crossing":
        print(f"linear critical speed: {V(c['speed_mph']):.3f} {unit}: the {c['mode']} mode crosses into "
              f"instability at {c['frequency_hz']:.4f} Hz")
    elif c["kind"] == "jump":
        print(f"linear critical speed: {V(c['speed_mph']):.3f} {unit}: the equilibrium changes abruptly there and the "
              f"{c['mode']} mode ({c['frequency_hz']:.4f} Hz) jumps across into instability (not a continuous "
              "crossing: a contact jump of the geometry under a wheelset)")
    else:
        print(f"no linear critical speed: {c['note']}")
    if sw is not None:
        cs = sw.critical
        if cs is None:
            print("SL critical speed: none in the range (the branch stays stable)")
        else:
            print(f"SL critical speed: {V(cs['speed_mph']):.3f} {unit} ({cs['kind']}, {cs.get('mode')}) on "
                  f"{sw.inputs.get('track')}")


def _cmd_stability(args: argparse.Namespace) -> int:
    from ..solvers.stability.sweep import stability_sweep

    if args.linear:
        return _cmd_linear_stability(args)
    refuse_unused(args, {"sl": "--sl", "frequency_band": "--frequency-band", "radius": "--radius", "cant": "--cant"},
                  "they are options of --linear (the SL in a curve is not available yet)")
    speeds = speed_range(args.speeds_mph)
    model = model_for(args.vehicle, getattr(args, "carbody", None), args.level, args.creep_law)
    try:
        sw = stability_sweep(model, speeds, start_mph=args.start_mph, **sl_options(args, model))
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    out = sw.to_dict()
    out["inputs"]["vehicle"] = args.vehicle
    if getattr(args, "geometry", None):
        out["inputs"]["geometry"] = args.geometry
    out = record_in_units(args, model, out)
    if args.json:
        print(json.dumps(out, indent=2))
    if args.plot:
        from ..plots import plot_mode_shape, plot_root_locus, save_figure, plot_sl_branch, plot_tracked_modes
        from ..studies import sweep_curves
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
        _print_sweep(model, sw, out["units_system"])
    return 0


def _print_sweep(model, sw, system: str = "us"):
    """The text form of a stability sweep: per speed, the status and the tracked modes; the critical speed; speeds
    in mph (``us``) or km/h (``si``)."""
    from ..units import speed_in
    unit, V = speed_in(system)
    main = [k for k in sw.modes if k.startswith("kinematic")] + \
        [k for k in sw.modes if k.startswith("carbody") or (k.startswith("truck") and "lateral" in k)]
    print(f"{model.name}: {sw.inputs['profile']}, {sw.inputs['pdf']}, {sw.inputs['track']}, "
          f"{sw.inputs['grid']} grid; branch from {V(sw.inputs['start_mph']):g} {unit}")
    head = "".join(f"  {k[:18]:>18s}" for k in main)
    print(f"  {'speed':>7s} {'status':13s} {'least damped mode':24s}{head}")
    print(f"  {'[' + unit + ']':>7s} {'':13s} {'(Hz, damping ratio)':24s}" + "".join(f"  {'real [1/s] @ Hz':>18s}" for _ in main))
    for k, (v, st, ld) in enumerate(zip(sw.speeds_mph, sw.status, sw.least_damped)):
        if ld["frequency_hz"] is None:
            print(f"  {V(v):7.1f} {st:13s}")
            continue
        cells = "".join(f"  {sw.modes[m]['real'][k]:+8.3f} @ {sw.modes[m]['frequency_hz'][k]:5.2f}" for m in main)
        desc = f"{ld['mode']} {ld['frequency_hz']:.2f}, {ld['damping_ratio']:+.4f}"
        print(f"  {V(v):7.1f} {st:13s} {desc:24s}{cells}")
    if sw.folds:
        print(f"folds of the branch [{unit}]: " + ", ".join(f"{V(f['speed_mph']):.2f} ({f['turns']}, "
                                                      f"{'stable' if f['stable'] else 'unstable'})" for f in sw.folds))
    c = sw.critical
    if c is None:
        print("no critical speed in the range (the branch stays stable)")
    elif c["kind"] == "crossing":
        print(f"critical speed: {V(c['speed_mph']):.2f} {unit}: the {c['mode']} mode crosses into instability at "
              f"{c['frequency_hz']:.3f} Hz" + (f" (the branch folds before it at "
                                               f"{', '.join(f'{V(v):.2f}' for v in c['folds_before_mph'])} {unit})"
                                               if c["folds_before_mph"] else ""))
    elif c["kind"] == "fold":
        j = c["jump_to"] or {}
        print(f"critical speed: {V(c['speed_mph']):.2f} {unit}: the stable branch ends in a fold; the solution jumps to an "
              f"{j.get('status', 'unstable')} branch ({j.get('mode') or 'mode'} real part {j.get('real', float('nan')):+.3f} "
              f"1/s)" + (f"; two stationary solutions coexist between {V(c['hysteresis_mph'][0]):.2f} and "
                         f"{V(c['hysteresis_mph'][1]):.2f} {unit} (hysteresis)" if c.get("hysteresis_mph") else ""))
    else:
        print(f"critical speed: {V(c['speed_mph']):.2f} {unit} ({c.get('note', c['kind'])})")


def _length_unit(args, model) -> str:
    """The unit of a length in the messages of a run: mm in SI (``--units si``, or a description in SI), else in."""
    from ..units import description_unit_system
    system = getattr(args, "units", None) or description_unit_system(model.description_raw())
    return "mm" if system == "si" else "in"


def _route_of(args):
    """The route of ``simulate --radius``: a straight, a clothoid into the curve, the curve (to the run's end, or for
    --curve-length, then out again); None without --radius."""
    if getattr(args, "radius", None) is None:
        unused = [o for o, v in (("--cant", args.cant), ("--curve-length", args.curve_length)) if v is not None]
        if unused:
            raise CLIError(f"{', '.join(unused)} needs --radius (the curve to run into)")
        return None
    from ..solvers.simulation.route import Route, Segment, curve_route
    from ..units import IN_S_PER_MPH
    radius = lengths_in(args.radius, "--radius", "inch")
    if len(radius) != 1 or radius[0] == 0:
        raise CLIError(f"--radius {args.radius!r}: one nonzero radius, e.g. 1600m")
    R = radius[0]
    cant = cant_of(args.cant or "0mm", args.cant_base)
    cant = cant if R > 0 else -cant
    (transition,), (straight,) = (lengths_in(v, o, "inch") for v, o in
                                  ((args.transition, "--transition"), (args.straight, "--straight")))
    if not transition > 0 or straight < 0:
        raise CLIError("--transition must be a positive length and --straight not negative")
    if args.curve_length is not None:
        (length,) = lengths_in(args.curve_length, "--curve-length", "inch")
        if not length > 0:
            raise CLIError(f"--curve-length {args.curve_length!r}: a positive length")
        return curve_route(R, cant, transition, length, straight)
    run = args.speed_mph * IN_S_PER_MPH * args.duration * 1.001 + args.speed_mph * IN_S_PER_MPH * args.dt
    rest = run - straight - transition
    if rest <= 0:
        raise CLIError(f"the run of {args.duration:g} s ends before the curve: lengthen --duration or shorten "
                       "--straight and --transition")
    segs = ([Segment("straight", straight)] if straight else []) + [
        Segment("transition", transition, 0.0, 1.0 / R, 0.0, cant), Segment("curve", rest, 1.0 / R, 1.0 / R, cant, cant)]
    return Route(tuple(segs))


def _cmd_simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from ..solvers.simulation.simulate import ExcursionOutOfTable, simulate
    from ..solvers.simulation.statistics import psd, trace_statistics

    model = model_for(args.vehicle, getattr(args, "carbody", None), getattr(args, "level", None),
                      getattr(args, "creep_law", None))
    table, profile = geometry_for(args, model)
    route = _route_of(args)
    try:
        sim = simulate(model, table, args.speed_mph, track_of(args), args.duration, args.seed, dt=args.dt,
                       save_every=1, route=route)
    except ExcursionOutOfTable as exc:
        raise CLIError(exc.describe(_length_unit(args, model))) from None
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
        (folder / "summary.json").write_text(json.dumps(record_in_units(args, model, out), indent=2))
        out["saved"] = str(folder)
    if args.plot:
        from ..plots import plot_pdf_comparison, plot_psd_comparison
        from ..solvers.sl.geometry_gains import axle_clearance
        from ..solvers.simulation.statistics import histogram_pdf, trace_psd
        psds, pdfs = {}, {}
        for k, v in sim.z.items():
            x = v[start:]
            psds[k] = {"simulation": trace_psd(x, dt)}
            c, h, _ = histogram_pdf(x)
            pdfs[k] = {"simulation": {"x": c, "density": h}, "rms": stats_[k].rms}
        written = plot_psd_comparison(psds, args.plot, "simulation_psd")
        written += plot_pdf_comparison(pdfs, args.plot, axle_clearance(model), "simulation_pdf")
        out["plots"] = [str(p) for p in written]
    rec = record_in_units(args, model, out)
    if args.json:
        print(json.dumps(rec, indent=2))
    else:
        print(f"{model.name}: {profile}, {sim.inputs['track']}, {quantity(rec, 'inputs.speed_mph', 'g')}, "
              f"{args.duration} s, seed {args.seed}")
        if route is not None:
            parts = [f"{sg.kind} {sg.length * 0.0254:.6g} m" + (f" (R {1 / sg.curvature_end * 0.0254:.6g} m, cant "
                                                                f"{1e3 * sg.cant_end:.4g} mrad)" if sg.kind == "curve" else "")
                     for sg in route.segments]
            print("  along the route: " + ", ".join(parts) + "; the statistics are of the run after --transient "
                  "(in the curve: about its steady-curving state, whose offset is the mean)")
        for k, s_ in stats_.items():
            lo, hi = rec["rms_ci90"][k]
            print(f"  {k:22s} rms {quantity(rec, f'rms.{k}')}  90% [{lo:.5g}, {hi:.5g}]  peak "
                  f"{quantity(rec, f'peak.{k}', '.4g')}" + (f"  mean {quantity(rec, f'mean.{k}', '.4g')}"
                                                             if route is not None else ""))
    return 0
