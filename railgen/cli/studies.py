"""``railgen study NAME`` and ``railgen reproduce``: the parametric studies and the thesis report from the CLI."""
from __future__ import annotations

import argparse
import json

from .common import (CLIError, DeprecatedOption, _SpeedAction, _SpeedsAction, add_units_option, floats, json_safe,
                     model_for, record_in_units, speed_range, vehicle_choice)

#: the studies' CLI names -> their names in :data:`railgen.studies.STUDIES`
STUDY_NAMES = {"speed-sweep": "speed_sweep", "profiles": "profile_comparison", "track-classes": "track_class_study",
               "clearances": "clearance_study", "breakout": "breakout_study", "hardening": "hardening_study",
               "half-vs-full": "half_vs_full", "levels": "levels_study", "monte-carlo": "monte_carlo",
               "hunting": "hunting_study", "sl-vs-simulation": "sl_vs_simulation"}
#: one line on each study, by CLI name
STUDY_HELP = {
    "speed-sweep": "the SL branch in speed: tracked modes and the critical speed (crossing or fold)",
    "profiles": "Heumann against new AAR wheel: critical speeds, effective conicity (6.2.1)",
    "track-classes": "truck and carbody acceleration rms and PSDs on classes 4-6 (6.2.2)",
    "clearances": "the seven axle-clearance cases of Table 6.2 at one speed (6.2.3)",
    "breakout": "critical speed against the centreplate breakout torque (6.2.4)",
    "hardening": "hardening against linear primary yaw spring, classes 6 and 4 (6.2.2)",
    "half-vs-full": "half against full carbody at one speed, as Table 6.1",
    "levels": "the same case at several derivation levels and creep laws",
    "monte-carlo": "simulations on several track realizations and their spread",
    "hunting": "the nonlinear critical speed from the simulation: ramping method, bifurcation diagram (any level)",
    "sl-vs-simulation": "SL (Gaussian, trapezoidal) next to the time simulation (Chapter 5)",
}


#: the options each study reads (their dest names), beyond the ones every study has (:data:`_EVERY_STUDY`); a
#: study given an option it does not read refuses it
_STUDY_OPTIONS = {
    "speed-sweep": {"speeds_mph", "gains", "pdf", "track_class", "grid", "geometry", "level", "creep_law"},
    "profiles": {"speeds_mph", "profiles", "pdf", "track_class", "grid"},
    "breakout": {"speeds_mph", "torques", "gains", "pdf", "track_class", "grid"},
    "hardening": {"speeds_mph", "track_classes", "gains", "pdf", "grid"},
    "track-classes": {"speed_mph", "track_classes", "gains", "pdf", "grid", "geometry", "level", "creep_law"},
    "clearances": {"speed_mph", "speeds_mph", "gains", "pdf", "track_class", "grid"},
    "half-vs-full": {"speed_mph", "gains", "pdf", "track_class", "grid", "geometry"},
    "levels": {"geometry", "levels", "creep_laws", "speed_mph", "speeds_mph", "track_class", "duration", "seed",
               "models_dir", "no_sl", "no_hunting", "hunting_speeds_mph", "sl_speeds_mph"},
    "monte-carlo": {"geometry", "gains", "seeds", "speed_mph", "track_class", "duration", "level", "creep_law"},
    "hunting": {"geometry", "gains", "speeds_mph", "initial_excursion", "method", "rate", "settle", "no_refine",
                "floor", "tolerance", "duration", "level", "creep_law"},
    "sl-vs-simulation": {"geometry", "gains", "speed_mph", "pdfs", "track_class", "duration", "seeds", "grid",
                         "level", "creep_law"},
}
#: what every study takes
_EVERY_STUDY = {"study", "units", "vehicle", "carbody", "workers", "scheduler", "out", "csv", "netcdf", "plot",
                "json"}


def _refuse_unused(args, parser_actions) -> None:
    """An option the chosen study does not read is an error (not ignored)."""
    from .common import given_options
    used = _STUDY_OPTIONS.get(args.study, set()) | _EVERY_STUDY
    bad = sorted(given_options(args) - used)
    if bad:
        names = [parser_actions.get(d, "--" + d.replace("_", "-")) for d in bad]
        raise CLIError(f"study {args.study} does not use {', '.join(names)}; leave "
                       f"{'it' if len(names) == 1 else 'them'} out")


def _geometry(model, spec):
    from ..studies.specs import geometry_from_spec
    try:
        return geometry_from_spec(model, spec)
    except ValueError as exc:
        raise CLIError(str(exc)) from None


def _simulation_geometry(args, model):
    """The wheel/rail geometry of a simulation study: --geometry, else the vehicle's own (its description's
    [contact] geometry), else -- for the SDP40's wheels only -- the geometry recovered from the Appendix D tables
    (--gains, default heumann)."""
    from ..solvers.sl.wheel_rail_gains import check_tables_fit
    from .common import geometry_for
    if args.geometry:
        return _geometry(model, args.geometry)
    table, label = geometry_for(args, model, required=False)
    if table is not None and model.reads_geometry:
        return table, label
    try:
        check_tables_fit(model.parameter_of("half_gauge"), model.parameter_of("rolling_radius"),
                         args.gains or "heumann")
    except ValueError as exc:
        raise CLIError(f"study {args.study}: {exc}") from None
    return _geometry(model, args.gains or "heumann")


def _run_study(args):
    from .. import studies as S

    name = args.study
    if name not in STUDY_HELP:
        raise CLIError(f"unknown study {name!r}; known studies: {', '.join(STUDY_HELP)}")
    _refuse_unused(args, getattr(args, "_option_names", {}))
    par = {"workers": args.workers, "scheduler": args.scheduler, "progress": False if args.json else None}
    gains_given, args.gains = args.gains, args.gains or "heumann"
    grid = args.grid
    speeds = speed_range(args.speeds_mph) if args.speeds_mph else None
    if name in ("speed-sweep", "profiles", "breakout", "hardening", "hunting") and speeds is None:
        raise CLIError(f"study {name} needs --speeds-mph START:STOP:STEP")
    if name == "levels":
        description, _ = vehicle_choice("sdp40" if args.vehicle in ("half", "full") else args.vehicle)
        return S.levels_study(geometry_spec=args.geometry or "linear:0.05,0.6,0.012", description=description,
                              levels=tuple(args.levels.split(",")), creep_laws=tuple(args.creep_laws.split(",")),
                              speed_mph=args.speed_mph or 40.0, speeds_mph=speeds, track_class=args.track_class,
                              duration_s=args.duration or 30.0, seed=args.seed, out=args.models_dir,
                              sl=not args.no_sl, hunting=not args.no_hunting,
                              hunting_speeds_mph=speed_range(args.hunting_speeds_mph) if args.hunting_speeds_mph
                              else None,
                              sl_speeds_mph=speed_range(args.sl_speeds_mph) if args.sl_speeds_mph else None, **par)
    model = model_for(args.vehicle, getattr(args, "carbody", None), args.level, args.creep_law)
    pdf = args.pdf
    # the SL studies: the Appendix D tables (--gains), or the describing functions of a geometry (--geometry)
    sl_geo = {}
    if args.geometry and name in ("speed-sweep", "track-classes", "half-vs-full"):
        table, label = _geometry(model, args.geometry)
        sl_geo = {"geometry": table, "geometry_label": label}
    elif args.geometry and name in ("profiles", "breakout", "hardening", "clearances"):
        raise CLIError(f"study {name} compares cases of the Appendix D tables (--gains); it takes no --geometry")
    if name == "speed-sweep":
        return S.speed_sweep(model, speeds, args.gains, pdf, args.track_class, grid, **sl_geo, **par)
    if name == "profiles":
        return S.profile_comparison(model, speeds, tuple(args.profiles.split(",")), pdf, args.track_class, grid, **par)
    if name == "breakout":
        return S.breakout_study(model, speeds, floats(args.torques, "--torques"), args.gains, pdf,
                                args.track_class, grid, **par)
    if name == "hardening":
        return S.hardening_study(model, speeds, tuple(int(c) for c in floats(args.track_classes,
                                                                                "--track-classes")),
                                 args.gains, pdf, grid, **par)
    if name == "track-classes":
        return S.track_class_study(model, args.speed_mph or 60.0,
                                   tuple(int(c) for c in floats(args.track_classes, "--track-classes")),
                                   args.gains, pdf, grid, **sl_geo, **par)
    if name == "clearances":
        return S.clearance_study(model, args.speed_mph or 80.0, None, args.gains, pdf, args.track_class, grid,
                                 speeds_mph=speeds, **par)
    if name == "half-vs-full":
        vehicle = "sdp40" if args.vehicle in ("half", "full") else args.vehicle
        half, full = model_for(vehicle, "half"), model_for(vehicle, "full")
        if sl_geo:
            sl_geo["geometry"] = _geometry(half, args.geometry)[0]
        return S.half_vs_full(half, full, args.speed_mph or 95.0, args.gains, pdf, args.track_class, grid,
                              **sl_geo, **par)
    geometry, label = _simulation_geometry(args, model)
    seeds = [int(s) for s in floats(args.seeds, "--seeds")]
    if name == "hunting":
        return S.hunting_study(model, geometry, speeds, initial_excursion=args.initial_excursion, method=args.method,
                               rate_mph_per_s=args.rate, settle_s=args.settle, refine=not args.no_refine,
                               floor_in=args.floor, tolerance=args.tolerance, duration_s=args.duration or 30.0,
                               profile_label=label, **par)
    if name == "monte-carlo":
        return S.monte_carlo(model, geometry, seeds, args.speed_mph or 40.0, args.track_class, args.duration or 60.0,
                             profile_label=label, **par)
    from ..solvers.sl.wheel_rail_gains import check_tables_fit
    gains = args.gains
    if gains_given is None:    # the SL of a vehicle without Appendix D wheels uses the simulated geometry
        try:
            check_tables_fit(model.parameter_of("half_gauge"), model.parameter_of("rolling_radius"), gains)
        except ValueError:
            gains = None
    return S.sl_vs_simulation(model, geometry, args.speed_mph or 40.0, gains,
                              tuple(args.pdfs.split(",")), args.track_class, args.duration or 60.0, seeds,
                              grid=grid, profile_label=label, **par)


def _print_rows(rows):
    if not rows:
        return
    cols = list(dict.fromkeys(k for r in rows for k in r))

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.5g}"
        return "-" if v is None else str(v)

    cells = [[fmt(r.get(c)) for c in cols] for r in rows]
    width = [max(len(c), *(len(x[k]) for x in cells)) for k, c in enumerate(cols)]
    print("  ".join(c.ljust(w) for c, w in zip(cols, width)))
    for x in cells:
        print("  ".join(v.ljust(w) for v, w in zip(x, width)))


def cmd_study(args) -> int:
    from ..solvers.parallel import SchedulerError
    try:
        res = _run_study(args)
    except SchedulerError as exc:
        raise CLIError(str(exc)) from None
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    written = []
    if args.out:
        written += [str(p) for p in res.save(args.out)]
    if args.csv:
        res.to_csv(args.csv)
        written.append(args.csv)
    if args.netcdf:
        try:
            written.append(res.to_netcdf(args.netcdf))
        except ImportError as exc:
            raise CLIError(str(exc)) from None
    if args.plot:
        written += [str(p) for p in res.plot(args.plot)]
    # the units of what is printed: the study's vehicle (its nonlinearity inputs' units; the same at every level)
    d = res.to_dict()
    if res.name == "hunting_study" and res.curves.get("cycle_shape"):
        d["cycle_shape"] = res.curves["cycle_shape"]
    rec = record_in_units(args, model_for(args.vehicle, getattr(args, "carbody", None),
                                          getattr(args, "level", None) if args.study != "levels" else None,
                                          getattr(args, "creep_law", None) if args.study != "levels" else None), d)
    if args.json:
        rec["written"] = written
        print(json.dumps(rec, indent=2))
        return 0
    print(f"study {res.name} ({rec['units_system']} units): "
          f"{json.dumps({k: v for k, v in rec['inputs'].items() if k != 'cases'})}")
    _print_rows(rec["summary"] if res.name not in ("half_vs_full", "clearance_study") else rec["table"])
    if res.name in ("half_vs_full", "clearance_study"):
        _print_rows(rec["summary"])
    shape = res.curves.get("cycle_shape") if res.name == "hunting_study" else None
    if shape:
        from ..units import speed_in
        unit, V = speed_in(rec["units_system"])
        big = sorted(shape["shape"].items(), key=lambda kv: -kv[1]["magnitude"])[:6]
        print(f"limit cycle at {V(shape['speed_mph']):.1f} {unit}: {shape['frequency_hz']:.3f} Hz; its shape "
              "(first harmonic, largest first): " + ", ".join(f"{k} {v['magnitude']:.3g} at {v['phase_deg']:+.0f} deg"
                                                             for k, v in big))
    for n in res.notes:
        print(f"note: {n}")
    for w in written:
        print(f"wrote {w}")
    return 0


def cmd_reproduce(args) -> int:
    from ..report import reproduce, vehicle_report
    from ..solvers.parallel import SchedulerError
    par = {"workers": args.workers, "scheduler": args.scheduler, "progress": False if args.json else None}
    vehicle = "sdp40" if args.vehicle in (None, "half", "full") else args.vehicle
    try:
        if vehicle == "sdp40":
            rep = reproduce(args.out, quick=args.quick, **par)
        else:
            if not args.geometry:
                raise CLIError(f"reproduce --vehicle {vehicle}: the thesis report's Appendix D tables belong to the "
                               "SDP40's wheels; give the vehicle's wheel/rail geometry with --geometry (e.g. "
                               "pair:RUIC519A,SUIC519A)")
            models = (model_for(vehicle, "half"), model_for(vehicle, "full"))
            rep = vehicle_report(models, args.out, args.geometry, quick=args.quick, **par)
            if not args.json:
                from ..report import SDP40_ONLY
                for part, why in SDP40_ONLY.items():
                    print(f"skipped {part}: {why}")
    except SchedulerError as exc:
        raise CLIError(str(exc)) from None
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    if args.json:
        print(json.dumps(json_safe(rep.to_dict()), indent=2))
    else:
        print(f"wrote {rep.report} ({len(rep.figures)} figures, {len(rep.tables)} tables) in {rep.seconds:.0f} s")
    return 0


def add_parsers(sub) -> None:
    """Register ``study`` and ``reproduce`` on the ``railgen`` subparsers."""
    lines = "\n".join(f"  {k:18s} {v}" for k, v in STUDY_HELP.items())
    s = sub.add_parser("study", help="parametric studies of Chapter 6 and the comparisons of Chapter 5",
                       description=f"Run a study; --out writes CSV and JSON, --plot writes figures.\n\n{lines}",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("study", help="the study: " + ", ".join(STUDY_HELP))
    add_units_option(s)
    s.add_argument("--vehicle", default="half", help="half (default) or full: the SDP40; or a built-in vehicle "
                   "(sdp40, coach) or a description file, with --carbody")
    s.add_argument("--carbody", choices=("half", "full"), help="the carbody variant of --vehicle (default half)")
    s.add_argument("--gains", help="the Appendix D gain tables: heumann (default) or new_aar")
    s.add_argument("--profile", dest="gains", action=DeprecatedOption, new="--gains", help=argparse.SUPPRESS)
    s.add_argument("--profiles", default="new_aar,heumann", help="profiles to compare (study profiles)")
    s.add_argument("--pdf", default="trapezoidal", help="density (default trapezoidal, as Chapter 6)")
    s.add_argument("--pdfs", default="gaussian,trapezoidal", help="densities (study sl-vs-simulation)")
    s.add_argument("--track-class", type=int, default=6)
    s.add_argument("--track-classes", default="6,5,4", help="classes (track-classes, hardening)")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--speeds-mph", dest="speeds_mph", help="START:STOP:STEP (or A,B,C) [mph] for the sweeps")
    g.add_argument("--speeds", action=_SpeedsAction, dest="speeds_mph", metavar="RANGE",
                   help="the same with a unit, e.g. 80:200:10km/h or 20,60,100m/s")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--speed-mph", type=float, dest="speed_mph", help="the speed of one-speed studies [mph]")
    g.add_argument("--speed", action=_SpeedAction, dest="speed_mph", metavar="QUANTITY",
                   help="the same with a unit, e.g. 160km/h")
    s.add_argument("--level", help="the wheelset equation level of the study's model (default the description's); "
                   "the levels study takes --levels")
    s.add_argument("--creep-law", help="the creep law of the study's model (default the description's); the levels "
                   "study takes --creep-laws")
    s.add_argument("--torques", default="1e5,1e4", help="breakout torques [lb in] (study breakout)")
    s.add_argument("--geometry", help="wheel/rail table for simulations: a profile name, conical:, linear: or CSV")
    s.add_argument("--seeds", default="0", help="track realizations (monte-carlo, sl-vs-simulation)")
    s.add_argument("--duration", type=float, help="simulated seconds per run (default: 60 monte-carlo and "
                   "sl-vs-simulation, 30 levels, 30 hunting --method disturbed)")
    s.add_argument("--seed", type=int, default=0, help="the realization of the levels study")
    s.add_argument("--initial-excursion", type=float, default=0.2, help="disturbance of the hunting study [in]")
    s.add_argument("--method", default="ramp", choices=("ramp", "disturbed"),
                   help="hunting study: the ramping method (default; from the highest speed down) or disturbed runs")
    s.add_argument("--rate", type=float, default=0.05, help="hunting ramp: deceleration [mph/s] (default 0.05)")
    s.add_argument("--settle", type=float, default=30.0, help="hunting ramp: seconds at the start speed (default 30)")
    s.add_argument("--no-refine", action="store_true", help="hunting ramp: no constant-speed refinement")
    s.add_argument("--floor", type=float, default=1e-4, help="hunting ramp: amplitudes below it are rest [in]")
    s.add_argument("--tolerance", type=float, default=0.005,
                   help="hunting ramp: trend per cycle below -tolerance is a decay (default 0.005)")
    s.add_argument("--levels", default="general,linear_creep,thesis,small_angle,linear_profile,conical")
    s.add_argument("--no-sl", action="store_true", help="levels: no SL per level (nor its branch)")
    s.add_argument("--no-hunting", action="store_true",
                   help="levels: no disturbed runs for the nonlinear critical speed (hunting_speed_mph left empty)")
    s.add_argument("--hunting-speeds-mph", help="levels: the disturbed runs' scan START:STOP:STEP [mph] "
                   "(default 20:160:20)")
    s.add_argument("--sl-speeds-mph", help="levels: the SL branch's speeds START:STOP:STEP [mph] (default 30:140:10)")
    s.add_argument("--creep-laws", default="linear_kalker,heuristic_saturation")
    s.add_argument("--models-dir", help="where the levels study generates its models (default: the cache)")
    s.add_argument("--grid", default="thesis", choices=("thesis", "dense"),
                   help="SL frequency grid: thesis (default; 0.4-10 Hz, 50 log points, Chapter 5) or dense")
    s.add_argument("--thesis-grid", dest="grid", action="store_const", const="thesis",
                   help="the same as --grid thesis (the default)")
    _parallel_options(s)
    s.add_argument("--out", help="folder for <study>.csv and <study>.json")
    s.add_argument("--csv", help="write the table as CSV to this file")
    s.add_argument("--netcdf", help="write the table as NetCDF (the (case, speed) grid for sweeps; needs xarray)")
    s.add_argument("--plot", help="folder for the figures (PNG and SVG)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_study)

    r = sub.add_parser("reproduce", help="run the thesis's cases of Chapters 5 and 6 and write a report",
                       description="Runs the cases of Chapters 5 and 6 and writes report.md with figures and CSV "
                       "tables, railgen's numbers next to the thesis's visible ones.")
    r.add_argument("--out", required=True, help="report folder")
    r.add_argument("--vehicle", help="sdp40 (default: the thesis report) or another vehicle (built-in, e.g. coach, "
                   "or a description file): what of the analysis applies to it, the SDP40-only parts skipped")
    r.add_argument("--geometry", help="the wheel/rail geometry of a vehicle other than the SDP40 (e.g. "
                   "pair:RUIC519A,SUIC519A)")
    r.add_argument("--quick", action="store_true", help="coarser sweeps and shorter simulations (< 10 min)")
    _parallel_options(r)
    r.add_argument("--json", action="store_true")
    r.set_defaults(func=cmd_reproduce)


def _parallel_options(p):
    p.add_argument("--workers", type=int, default=None, help="local worker processes (default: one per core)")
    p.add_argument("--scheduler", help="a Dask scheduler address (tcp://host:8786) instead of local processes")

