"""``railgen sensitivity``: normalized design sensitivities of an SL solution, or of the critical speed."""
from __future__ import annotations

import argparse
import json

from ..units import description_unit_system
from .common import (CLIError, add_case_options, add_units_option, add_speed_options, add_speeds_options, floats, json_safe,
                     model_for, sl_options, speed_range)

#: outputs printed by default (the JSON has every one)
DEFAULT_OUTPUTS = ("rms:excursion_1", "rms:lateral_stroke_1", "mode_real", "critical_speed_mph")


def add_sensitivity_parser(sub) -> None:
    p = sub.add_parser("sensitivity", help="design sensitivities of the SL solution (implicit differentiation)",
                       description="Derivatives of the SL rms values and of the least damped mode with respect to "
                       "every parameter, by the implicit function theorem through the fixed point (exact "
                       "frequency-domain derivatives, CasADi AD of the generated model); with --critical, of the "
                       "critical speed.  Prints normalized sensitivities p/y dy/dp.")
    add_case_options(p, speed=False)
    add_units_option(p)
    add_speed_options(p, required=False)
    p.add_argument("--critical", action="store_true", help="at the critical speed located in --speeds-mph (the "
                   "sweep that brackets the crossing)")
    add_speeds_options(p, "30:130:10")
    p.add_argument("--params", help="comma-separated parameters: names, or a name's stem for every axle "
                   "(delta_y = delta_y_1, delta_y_2, ...); default all")
    p.add_argument("--outputs", help="comma-separated outputs to print (rms:<input>, mode_real, "
                   "mode_frequency_hz, critical_speed_mph); default " + ", ".join(DEFAULT_OUTPUTS))
    p.add_argument("--top", type=int, default=15, help="the tornado plot's number of parameters (default 15)")
    p.set_defaults(func=_cmd_sensitivity)


def _parameters(model, text):
    if not text:
        return None
    names = list(model.parameter_names)
    out = []
    for item in (t.strip() for t in text.split(",") if t.strip()):
        hits = [item] if item in names else [n for n in names if n.startswith(item + "_") and
                                             n[len(item) + 1:].isdigit()]
        if not hits:
            raise CLIError(f"--params: model {model.name} has no parameter {item!r} (nor {item}_1, ...); its "
                           f"parameters: {', '.join(names)}")
        out += [h for h in hits if h not in out]
    return out


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    from ..solvers.design.sensitivity import critical_speed_sensitivity, sl_sensitivity
    from ..solvers.sl.statlin import linearization, statlin

    if (args.speed_mph is None) == (not args.critical):
        raise CLIError("give --speed-mph SPEED or --critical (with --speeds-mph)")
    model = model_for(args.vehicle, getattr(args, "carbody", None), args.level, args.creep_law)
    params = _parameters(model, args.params)
    opts = sl_options(args, model)
    try:
        if args.critical:
            sens = critical_speed_sensitivity(model, speed_range(args.speeds_mph), parameters=params,
                                              start_mph=args.start_mph, **opts)
        else:
            res = statlin(model, speed_mph=args.speed_mph, start_mph=args.start_mph, **opts)
            if not res.converged:
                raise CLIError(f"no SL fixed point at {args.speed_mph:g} mph ({res.status}: {res.message})")
            problem = linearization(model, speed_mph=args.speed_mph, **opts)
            sens = sl_sensitivity(problem, [res.rms.get(z, 0.0) for z in problem.z_names], parameters=params)
    except (ValueError, TypeError) as exc:
        raise CLIError(str(exc)) from None
    outputs = [o.strip() for o in (args.outputs or ",".join(DEFAULT_OUTPUTS)).split(",") if o.strip()]
    unknown = [o for o in outputs if o not in sens.outputs and not (args.outputs is None and o == "critical_speed_mph")]
    if unknown:
        raise CLIError(f"--outputs: unknown {', '.join(unknown)}; known: {', '.join(sens.outputs)}")
    outputs = [o for o in outputs if o in sens.outputs]
    if args.json:
        from ..units import in_units, sensitivity_units
        out = json_safe(sens.to_dict())
        out["inputs"]["vehicle"] = args.vehicle
        system = args.units or description_unit_system(model.description_raw())
        print(json.dumps(in_units(out, model, system, units=sensitivity_units(out, model)), indent=2))
    if args.plot:
        from ..plots import plot_sensitivity_tornado, save_figure
        written = []
        for o in outputs:
            written += save_figure(plot_sensitivity_tornado(sens, o, top=args.top), args.plot,
                                   "tornado_" + o.replace(":", "_"))
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in written))
    if not args.json:
        _print(model, sens, outputs)
    return 0


def _print(model, sens, outputs):
    import numpy as np
    speed = sens.inputs.get("speed_mph")
    print(f"{model.name}: {sens.inputs.get('gains')}, {sens.inputs.get('pdf')}, {speed:.6g} mph: normalized "
          "sensitivities p/y dy/dp")
    for note in sens.notes:
        print(f"  note: {note}")
    rows = [sens.outputs.index(o) for o in outputs]
    print("  " + " " * 14 + "".join(f"{o:>22s}" for o in outputs))
    print("  " + f"{'value':14s}" + "".join(f"{sens.values[r]:22.5g}" for r in rows))
    norm = sens.normalized()
    order = np.argsort(-np.nan_to_num(np.abs(norm[rows[0]])))
    for c in order:
        print("  " + f"{sens.parameters[c]:14s}" + "".join(
            f"{norm[r, c]:22.4g}" if np.isfinite(norm[r, c]) else f"{'-':>22s}" for r in rows))


def add_optimize_parser(sub) -> None:
    p = sub.add_parser("optimize", help="optimize suspension parameters for the SL critical speed or rms response",
                       description="SLSQP with the exact gradients of the SL fixed point: maximize the critical "
                       "speed (--objective critical_speed, located in --speeds-mph) or minimize weighted rms values "
                       "at --speed-mph (--objective rms --rms-weights NAME=W,...), over --params within --bounds, "
                       "with --fixed-sum and --constraint OUTPUT<=BOUND[*PARAM] (or >=).")
    add_case_options(p, speed=False)
    p.add_argument("--params", required=True, help="comma-separated design parameters (names or stems)")
    p.add_argument("--bounds", required=True, help="LOW:HIGH for every parameter, or one LOW:HIGH per parameter "
                   "separated by commas")
    p.add_argument("--objective", default="critical_speed", choices=("critical_speed", "rms"))
    p.add_argument("--speeds-mph", default="30:130:10", help="the sweep that brackets the crossing "
                   "(START:STOP:STEP, default 30:130:10)")
    p.add_argument("--speed-mph", help="the speed(s) of the rms objective and of rms constraints, comma-separated "
                   "(e.g. 40,60)")
    p.add_argument("--rms-weights", help="NAME=W,... (objective rms): e.g. lateral_stroke_1=1,excursion_1=0.5")
    p.add_argument("--fixed-sum", action="store_true", help="keep the sum of the design parameters at its start value")
    p.add_argument("--constraint", action="append", default=[], help="OUTPUT<=BOUND, OUTPUT>=BOUND or "
                   "OUTPUT<=FACTOR*PARAM, e.g. critical_speed_mph>=70 or rms:lateral_stroke_1<=0.9*delta_y_1")
    p.add_argument("--start", help="comma-separated start values (default the model's)")
    p.set_defaults(func=_cmd_optimize)


def _constraint(text):
    from ..solvers.design.optimize import OutputConstraint
    for op in ("<=", ">="):
        if op in text:
            out, rhs = (t.strip() for t in text.split(op, 1))
            factor, _, rel = rhs.partition("*")
            try:
                return OutputConstraint(out, op, float(factor), rel.strip() or None)
            except ValueError:
                break
    raise CLIError(f"--constraint {text!r}: expected OUTPUT<=BOUND, OUTPUT>=BOUND or OUTPUT<=FACTOR*PARAM")


def _cmd_optimize(args: argparse.Namespace) -> int:
    from ..solvers.design.optimize import optimize

    model = model_for(args.vehicle, getattr(args, "carbody", None), args.level, args.creep_law)
    params = _parameters(model, args.params)
    try:
        pairs = [tuple(float(v) for v in b.split(":")) for b in args.bounds.split(",")]
        if any(len(b) != 2 for b in pairs):
            raise ValueError
    except ValueError:
        raise CLIError(f"--bounds {args.bounds!r}: expected LOW:HIGH (or one LOW:HIGH per parameter)") from None
    bounds = pairs * len(params) if len(pairs) == 1 else pairs
    if len(bounds) != len(params):
        raise CLIError(f"--bounds: {len(pairs)} pairs for {len(params)} parameters ({', '.join(params)})")
    weights = None
    if args.rms_weights:
        try:
            weights = {k.strip(): float(v) for k, v in (item.split("=") for item in args.rms_weights.split(","))}
        except ValueError:
            raise CLIError(f"--rms-weights {args.rms_weights!r}: expected NAME=W,...") from None
    speeds = floats(args.speed_mph, "--speed-mph") if args.speed_mph else None
    start = floats(args.start, "--start") if args.start else None
    opts = sl_options(args, model)
    if "geometry" in opts or opts.get("route", "tables") != "tables" or opts.get("scheme") != "newton":
        raise CLIError("optimize works on the thesis level's tables route with the newton scheme (no --geometry, "
                       "--route or --scheme)")

    def progress(entry):
        if not args.json:
            print("  " + ", ".join(f"{k} {v:.5g}" for k, v in entry["parameters"].items()) +
                  f": objective {entry['objective']:.6g}", flush=True)
    try:
        res = optimize(model, params, bounds, objective=args.objective,
                              speeds_mph=speed_range(args.speeds_mph), speed_mph=speeds, rms_weights=weights,
                              fixed_sum=args.fixed_sum, constraints=[_constraint(c) for c in args.constraint],
                              start=start, gains=opts["gains"], pdf=opts["pdf"], track_class=opts["track_class"],
                              grid=opts["grid"], start_mph=args.start_mph, callback=progress)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    if args.json:
        print(json.dumps(json_safe(res.to_dict()), indent=2))
    if args.plot:
        from ..plots import plot_optimization_history, save_figure
        written = save_figure(plot_optimization_history(res), args.plot, "optimization_history")
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in written))
    if not args.json:
        print(f"{model.name}: {res.status} after {res.iterations} iterations ({res.evaluations} evaluations): "
              f"{res.message}")
        print("  optimum: " + ", ".join(f"{k} {v:.5g} (from {res.start[k]:.5g})" for k, v in res.optimum.items()))
        label = "critical speed [mph]" if args.objective == "critical_speed" else "weighted rms"
        print(f"  {label}: {res.objective:.6g}")
        print("  active: " + (", ".join(res.active_constraints) or "none"))
    return 0 if res.converged else 1
