"""``railgen curving``: steady-state curving of a vehicle over radii and speeds.

Only argparse at import time: the numerical modules are imported when the command runs.
"""
from __future__ import annotations

import argparse
import json

from .common import (CLIError, add_units_option, cant_of, floats, geometry_for, lengths_in, model_for,
                     record_in_units, speed_in_mph, speed_range, speeds_in_mph)

__all__ = ["add_curving_parser", "run_curving"]


class _Speeds(argparse.Action):
    """``--speeds``: a range or list with its unit (:func:`railgen.cli.common.speeds_in_mph`), or one speed."""

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            mph = speeds_in_mph(values, option_string) if ("," in values or ":" in values) else \
                repr(speed_in_mph(values, option_string))
        except CLIError as exc:
            raise argparse.ArgumentError(self, str(exc).split(": ", 1)[-1]) from None
        setattr(namespace, self.dest, mph)


def add_curving_parser(subparsers):
    """Register the ``curving`` subcommand.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction

    Returns
    -------
    argparse.ArgumentParser
    """
    c = subparsers.add_parser(
        "curving", help="steady-state curving: wheelset displacements, angles of attack and rail forces in curves",
        description="The steady state of the nonlinear model in constant curves (Newton on the static equations of "
        "the curved-track model; where the equilibrium jumps, the vehicle run into the curve first), over radii and "
        "speeds.  A positive radius curves towards +y (the left); the cant raises the outer rail.")
    c.add_argument("--vehicle", default="half", help="half (default) or full: the SDP40; or a built-in vehicle "
                   "(sdp40, coach, cooperrider) or a description file, with --carbody")
    c.add_argument("--carbody", choices=("half", "full"), help="the carbody variant of --vehicle (default half)")
    c.add_argument("--geometry", help="the wheel/rail geometry (as for simulate); default the vehicle's own")
    c.add_argument("--level", help="wheelset equation level (default the description's)")
    c.add_argument("--creep-law", help="creep law (level general; default the description's)")
    c.add_argument("--radius", required=True, metavar="R[,R...]",
                   help="curve radii with their unit, e.g. 1600m or 400m,800m,1600m (negative: towards the right)")
    c.add_argument("--cant", default="0mm", help="the outer rail's height over --cant-base (e.g. 110mm) or the cant "
                   "angle (0.0734rad); default none")
    c.add_argument("--cant-base", default="1500mm", help="the distance the cant height is measured over (default "
                   "1500mm, the rail-head centres of standard gauge)")
    g = c.add_mutually_exclusive_group(required=True)
    g.add_argument("--speeds-mph", dest="speeds_mph", help="START:STOP:STEP, a list A,B,C or one speed [mph]")
    g.add_argument("--speeds", dest="speeds_mph", action=_Speeds, metavar="RANGE",
                   help="the same with a unit, e.g. 60:160:20km/h, 80,120km/h or 160km/h")
    c.add_argument("--json", action="store_true", help="machine-readable output")
    c.add_argument("--plot", help="folder for the figures (PNG and SVG)")
    add_units_option(c)
    c.set_defaults(func=run_curving)
    return c


def run_curving(args: argparse.Namespace) -> int:
    """Run ``railgen curving``; 0 when every case has a steady state, 1 otherwise."""
    from ..solvers.curving import CurvingStatus, steady_curving
    from ..solvers.simulation.route import Curve

    radii_in = lengths_in(args.radius, "--radius", "inch")
    if any(r == 0 for r in radii_in):
        raise CLIError(f"--radius {args.radius!r}: a radius must not be zero (tangent track is no curve)")
    cant = cant_of(args.cant, args.cant_base)
    text = str(args.speeds_mph)
    speeds = speed_range(text) if ("," in text or ":" in text) else floats(text, "--speeds-mph")
    if any(v <= 0 for v in speeds):
        raise CLIError(f"--speeds-mph {text!r}: the speeds must be positive")
    model = model_for(args.vehicle, args.carbody, args.level, args.creep_law)
    geometry, label = geometry_for(args, model)
    cases = []
    try:
        for R in radii_in:
            curve = Curve.from_radius(R, cant if R > 0 else -cant)
            x0 = None
            for v in speeds:
                res = steady_curving(model, geometry, v, curve, x0=x0)
                if res.status == CurvingStatus.CONVERGED:
                    x0 = res.state
                cases.append(res)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    record = {"inputs": {"model": model.name, "vehicle": args.vehicle, "geometry": label,
                         "radii_in": radii_in, "cant_rad": cant, "speeds_mph": list(speeds)},
              "cases": [c.to_dict() for c in cases]}
    out = record_in_units(args, model, record)
    if args.json:
        print(json.dumps(out, indent=2))
    if args.plot:
        from ..plots import plot_curving, save_figure
        written = save_figure(plot_curving(cases, out["units_system"]), args.plot, "curving")
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in written))
    if not args.json:
        _print_curving(model, cases, label, out["units_system"])
    return 0 if all(c.status == CurvingStatus.CONVERGED for c in cases) else 1


def _print_curving(model, cases, label: str, system: str) -> None:
    """One row per radius and speed: the unbalanced acceleration, every wheelset's lateral displacement and angle
    of attack, and the rails' lateral force on it."""
    from ..units import curving_units
    u = curving_units(system)
    print(f"{model.name}: steady-state curving on {label}")
    n = len(cases[0].lateral_in) if cases else 0
    head = (f"  {'radius':>9s} {'cant':>7s} {'speed':>7s} {'a_n':>7s}  "
            + " ".join(f"{'y' + str(i + 1):>7s} {'aoa' + str(i + 1):>6s} {'Y' + str(i + 1):>7s}" for i in range(n))
            + "  how")
    print(head)
    print(f"  {'[' + u['length_long'] + ']':>9s} {'[mrad]':>7s} {'[' + u['speed'] + ']':>7s} "
          f"{'[' + u['acceleration'] + ']':>7s}  "
          + " ".join(f"{'[' + u['length'] + ']':>7s} {'[mrad]':>6s} {'[' + u['force'] + ']':>7s}" for _ in range(n)))
    for c in cases:
        cv = c.inputs["curve"]
        if c.status != "converged":
            print(f"  {u['to_long'](cv['radius_in']):9.1f} {1e3 * cv['cant_rad']:7.2f} "
                  f"{u['to_speed'](c.inputs['speed_mph']):7.1f}  {c.status}: no steady state found")
            continue
        cols = " ".join(f"{u['to_length'](y):7.2f} {1e3 * a:6.2f} {u['to_force'](f):7.1f}"
                        for y, a, f in zip(c.lateral_in, c.angle_of_attack_rad, c.wheel_rail_force_lbf))
        print(f"  {u['to_long'](cv['radius_in']):9.1f} {1e3 * cv['cant_rad']:7.2f} "
              f"{u['to_speed'](c.inputs['speed_mph']):7.1f} {u['to_acceleration'](c.unbalanced_acceleration_in_s2):7.3f}"
              f"  {cols}  {c.method}")
    if any(c.wheels for c in cases):
        print(f"  per wheel (the general level): Y/Q of the left and right wheel, and their wear numbers T gamma "
              f"[{u['wear']}]")
        for c in cases:
            if not c.wheels:
                continue
            cv = c.inputs["curve"]
            cols = "   ".join(f"ws{i + 1} {w['Y_over_Q_L']:+.3f} {w['Y_over_Q_R']:+.3f} "
                               f"{u['to_wear'](w['T_gamma_L_lbf']):.3g} {u['to_wear'](w['T_gamma_R_lbf']):.3g}"
                               for i, w in enumerate(c.wheels))
            print(f"  {u['to_long'](cv['radius_in']):9.1f} {1e3 * cv['cant_rad']:7.2f} "
                  f"{u['to_speed'](c.inputs['speed_mph']):7.1f}  {cols}")
    print("  a_n = V^2/R - g phi_se (towards the outside); y the lateral displacement (negative: towards the right "
          "rail); aoa the angle of attack (positive: pointing to the outer rail); Y the rails' lateral force on the "
          "wheelset (EN 14363's sum Y is its negative)")
