"""``railgen conicity``: Delta r function and EN 15302 equivalent conicity of a wheel/rail profile pair.

Only argparse at import time: the numerical modules are imported when the command runs.
"""
from __future__ import annotations

import json

__all__ = ["add_conicity_parser", "run_conicity"]


def _amplitudes(text: str):
    import numpy as np
    try:
        lo, hi, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise ValueError(f"--amplitudes-mm {text!r}: expected START:STOP:STEP, e.g. 1:7.5:0.1") from None
    if not (0 < lo <= hi and step > 0):
        raise ValueError(f"--amplitudes-mm {text!r}: need 0 < START <= STOP and STEP > 0")
    return np.round(np.arange(lo, hi + step / 2, step), 10)


def add_conicity_parser(subparsers):
    """Register the ``conicity`` subcommand.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction

    Returns
    -------
    argparse.ArgumentParser
    """
    c = subparsers.add_parser(
        "conicity", help="Delta r function and EN 15302 equivalent conicity of a wheel/rail profile pair",
        description="Rigid wheel/rail contact of two profile curves (two columns, mm; or a bundled profile name such "
        "as RUIC519A, SUIC519A) and the equivalent conicity against the amplitude by EN 15302 Annex B "
        "(integration of the nonlinear kinematic equation).  y and Delta r = r_L - r_R count towards the left wheel.")
    c.add_argument("--wheel", required=True, help="wheel profile file (the left wheel, both unless --wheel-right)")
    c.add_argument("--wheel-right", help="a different right wheel profile")
    c.add_argument("--rail", required=True, help="rail profile file (both rails)")
    c.add_argument("--gauge-mm", type=float, default=1435.0, help="track gauge [mm] (default 1435)")
    c.add_argument("--rolling-radius-mm", type=float, default=460.0,
                   help="nominal rolling radius [mm] (default 460; the left wheel's with --rolling-radius-right-mm)")
    c.add_argument("--rolling-radius-right-mm", type=float, help="the right wheel's nominal rolling radius [mm]")
    c.add_argument("--rail-inclination", default="0",
                   help="further inclination of the rail file, e.g. 1:40 (default 0: the file as given; "
                   "S-UIC 519 A is already inclined 1:20)")
    c.add_argument("--taping-line-distance-mm", type=float, default=1500.0,
                   help="distance between the wheels' taping lines [mm] (default 1500)")
    c.add_argument("--include-roll", action="store_true",
                   help="rigid wheelset with roll in the contact search (default: roll neglected, as EN 15302)")
    c.add_argument("--amplitudes-mm", default="1:7.5:0.1", help="START:STOP:STEP (default 1:7.5:0.1)")
    c.add_argument("--json", action="store_true", help="machine-readable output")
    c.set_defaults(func=run_conicity)
    return c


def run_conicity(args) -> int:
    """Run ``railgen conicity``.

    Parameters
    ----------
    args : argparse.Namespace

    Returns
    -------
    int
        Exit status 0 (errors raise the CLI's user error: one line on stderr, status 2).
    """
    from .common import CLIError, json_safe
    try:
        from ..solvers.contact.conicity import conicity_report
        r0 = args.rolling_radius_mm if args.rolling_radius_right_mm is None else \
            (args.rolling_radius_mm, args.rolling_radius_right_mm)
        inclination = args.rail_inclination
        try:
            inclination = float(inclination)
        except ValueError:
            pass
        rep = conicity_report(args.wheel, args.rail, args.gauge_mm, r0, wheel_right=args.wheel_right,
                              amplitudes_mm=_amplitudes(args.amplitudes_mm), include_roll=args.include_roll,
                              rail_inclination=inclination, taping_line_distance_mm=args.taping_line_distance_mm)
    except (ValueError, OSError) as exc:
        raise CLIError(str(exc)) from None
    out = rep.to_dict()
    if args.json:
        print(json.dumps(json_safe(out), indent=2))
        return 0
    inp = rep.inputs
    print(f"wheels {inp['wheel_left']} (left) / {inp['wheel_right']} (right) on {inp['rail_left']}, gauge "
          f"{inp['gauge_mm']:g} mm, rolling radii {inp['rolling_radius_left_mm']:g}/{inp['rolling_radius_right_mm']:g}"
          f" mm, roll {'included' if inp['include_roll'] else 'neglected'} in the contact search")
    print(f"rigid contact for y = {rep.y_range_mm[0]:.2f}..{rep.y_range_mm[1]:.2f} mm "
          f"(largest amplitude {inp['largest_amplitude_mm']:.2f} mm)")
    print("   y [mm]   Delta r [mm]   (every 0.5 mm; --json for every sample)")
    for y, d in zip(rep.y_mm, rep.delta_r):
        if abs(y * 2 - round(y * 2)) < 1e-9:
            print(f"  {y:7.2f}   {d:10.4f}")
    print("   amplitude [mm]   equivalent conicity")
    for a, g in zip(rep.amplitude_mm, rep.equivalent_conicity):
        print(f"  {a:10.2f}        {'  -  ' if g != g else f'{g:.4f}'}")
    return 0
