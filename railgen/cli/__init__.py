"""The ``railgen`` command line: the parser and the entry point; the commands are in one module per family
(:mod:`.derive`, :mod:`.analysis`, :mod:`.studies`, :mod:`.conicity`, :mod:`.tools`), what they share in :mod:`.common`.

Every subcommand is a thin layer over the Python API; heavy modules (sympy, casadi) are imported inside the command
that needs them, so that ``railgen --help`` and the solver commands start fast.
"""
from __future__ import annotations

import argparse
import sys

from .analysis import _cmd_simulate, _cmd_stability, _cmd_statlin
from .common import (CLIError, DeprecatedOption, add_case_options, add_speed_options, add_speeds_options,
                     add_units_option)
from .derive import _cmd_equations, _cmd_generate, _cmd_levels, _cmd_models
from .tools import _cmd_bench, _cmd_verify

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``railgen`` command."""
    p = argparse.ArgumentParser(prog="railgen", description="Nonlinear rail vehicle lateral dynamics after "
                                "Arslan (MIT 1980): derived equations, generated models, statistical linearization.")
    from .. import __version__
    p.add_argument("--version", action="version", version=f"railgen {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    p._railgen_sub = sub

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
    g.add_argument("--vehicle", help="half or full (the built-in SDP40; default: both of the SDP40), a built-in "
                   "vehicle (sdp40, coach) or a description TOML file")
    g.add_argument("--carbody", choices=("half", "full"), help="one carbody variant (default: both)")
    g.add_argument("--level", help="wheelset equation level (default: the description's, thesis)")
    g.add_argument("--out", help="output folder (default: the user cache; the package's models are never "
                   "overwritten)")
    g.add_argument("--creep-law", help="linear_kalker, heuristic_saturation (A.9; alias shen_hedrick_elkins, she) "
                   "or polach (Polach 1999/2005); the last two at level general only; default the description's")
    g.add_argument("--check", action="store_true", help="check that the generated models are up to date "
                   "(exit 1 and name the stale ones)")
    g.add_argument("--force", action="store_true", help="write the models even where an up-to-date one is there "
                   "(by default those are left as they are)")
    g.set_defaults(func=_cmd_generate)

    mo = sub.add_parser("models", help="list the generated models and their assumptions")
    mo.add_argument("--dir", help="folder of generated models (default: the user cache and the package's models)")
    mo.add_argument("--json", action="store_true")
    mo.set_defaults(func=_cmd_models)

    st = sub.add_parser("statlin", help="statistical linearization of a generated model on random track",
                        description="Statistical linearization (Chapters 4-5) at one speed, reached along the "
                        "branch of fixed points from --start-mph: status (stable, unstable, fold, not_converged, "
                        "out_of_table), rms of every nonlinearity input, accelerations, least damped mode.  Exit 1 "
                        "unless the status is stable (a stationary response).")
    add_case_options(st, speed=True)
    add_units_option(st)
    st.set_defaults(func=_cmd_statlin)

    sb = sub.add_parser("stability", help="the SL branch in speed, its tracked modes and the critical speed; "
                        "--linear: the linear stability at the equilibrium",
                        description="Follows the branch of SL fixed points in speed (pseudo-arclength continuation), "
                        "tracks the modes by their shapes and locates the critical speed where a tracked mode crosses "
                        "zero, or where the stable branch ends in a fold.  With --linear: the eigenvalues of the "
                        "model linearized at its equilibrium on a wheel/rail geometry (no random track), the modes "
                        "tracked and named, and the linear critical speed (root finding on the rightmost "
                        "eigenvalue's real part); --sl adds the SL branch's critical speed beside it.")
    add_case_options(sb, speed=False)
    add_units_option(sb)
    add_speeds_options(sb, "30:130:5")
    sb.add_argument("--linear", action="store_true", help="linear stability at the equilibrium on --geometry (or "
                    "the vehicle's own geometry), instead of the SL on a random track")
    sb.add_argument("--sl", action="store_true", help="with --linear: the SL branch's critical speed beside the "
                    "linear one (the SL options apply to it)")
    sb.add_argument("--frequency-band", metavar="LOW:HIGH", help="with --linear: only oscillatory modes between "
                    "LOW and HIGH Hz decide the stability and the least damped mode (e.g. 2:20)")
    sb.add_argument("--radius", help="with --linear: in a constant curve of this radius (e.g. 1600m; negative "
                    "towards the right), linearized at its steady-curving equilibrium")
    sb.add_argument("--cant", default=None, help="with --radius: the outer rail's height over --cant-base (110mm) "
                    "or the cant angle (0.0734rad); default none")
    sb.add_argument("--cant-base", default="1500mm", help="with --cant as a height: the distance it is over "
                    "(default 1500mm)")
    sb.set_defaults(func=_cmd_stability)

    si = sub.add_parser("simulate", help="time-domain simulation of a generated model on random alignment",
                        description="RK4 integration of the nonlinear model (Chapter 3), statistics with 90% "
                        "confidence intervals; --save writes the traces and spectra.")
    si.add_argument("--vehicle", default="half", help="half (default) or full: the SDP40; or a built-in vehicle "
                    "(sdp40, coach) or a description file, with --carbody")
    si.add_argument("--carbody", choices=("half", "full"), help="the carbody variant of --vehicle (default half)")
    si.add_argument("--geometry", help="the wheel/rail geometry: heumann or new_aar (recovered from Appendix D), "
                    "pair:WHEEL,RAIL[,GAUGE_MM[,R0_MM]], conical:LAMBDA, linear:LAMBDA,DELTA,A1, rsgeo:FILE (a DYTSI "
                    "contact table) or a .csv table (docs: its format); default the vehicle's own ([contact] "
                    "geometry of its description); a vehicle without one needs it")
    si.add_argument("--level", help="wheelset equation level (default the description's)")
    si.add_argument("--creep-law", help="creep law (level general; default the description's)")
    si.add_argument("--profile", dest="geometry", action=DeprecatedOption, new="--geometry", help=argparse.SUPPRESS)
    add_speed_options(si, required=True)
    si.add_argument("--track-class", type=int, default=6)
    si.add_argument("--track", help="the track input, instead of --track-class: fra:N, erri:low, erri:high, "
                    "psd:FILE or measured:FILE (a realization of its spectrum)")
    si.add_argument("--duration", type=float, default=100.0, help="seconds (default 100)")
    si.add_argument("--seed", type=int, default=0)
    si.add_argument("--dt", type=float, default=0.002, help="RK4 step [s], halved on the flange (default 0.002)")
    si.add_argument("--transient", type=float, default=5.0, help="seconds dropped before the statistics")
    si.add_argument("--radius", help="run into a curve of this radius (e.g. 1600m; negative towards the right): a "
                    "straight (--straight), a clothoid transition (--transition), then the curve (dynamic curving)")
    si.add_argument("--cant", help="with --radius: the outer rail's height over --cant-base (110mm) or the cant angle "
                    "(0.0734rad); default none")
    si.add_argument("--cant-base", default="1500mm", help="with --cant as a height: the distance it is over "
                    "(default 1500mm)")
    si.add_argument("--transition", default="100m", help="with --radius: the clothoid's length (default 100m)")
    si.add_argument("--straight", default="50m", help="with --radius: the straight before it (default 50m)")
    si.add_argument("--curve-length", help="with --radius: the curve's length, then a transition out and the "
                    "straight again (default: the curve to the end of the run)")
    si.add_argument("--save", help="folder for traces.npz, spectra.json, summary.json")
    si.add_argument("--plot", help="folder for the PSD (90 %% band) and PDF figures (PNG and SVG)")
    si.add_argument("--json", action="store_true")
    add_units_option(si)
    si.set_defaults(func=_cmd_simulate)

    ve = sub.add_parser("verify", help="built-in validation cases of the SL solver (Duffing, clearance spring)")
    ve.add_argument("--json", action="store_true")
    ve.set_defaults(func=_cmd_verify)

    be = sub.add_parser("bench", help="benchmarks, each against its straightforward baseline in the same run")
    be.add_argument("--json", action="store_true")
    be.add_argument("--quick", action="store_true", help="one repeat, and 10 s of simulation instead of 100")
    be.set_defaults(func=_cmd_bench)

    from .studies import add_parsers
    add_parsers(sub)
    from .sensitivity import add_optimize_parser, add_sensitivity_parser
    add_sensitivity_parser(sub)
    add_optimize_parser(sub)
    from .conicity import add_conicity_parser
    add_conicity_parser(sub)
    from .curving import add_curving_parser
    add_curving_parser(sub)
    from .standards import add_parser as add_assess_parser
    add_assess_parser(sub)

    lv = sub.add_parser("levels", help="list the simplification levels")
    lv.set_defaults(func=_cmd_levels)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``railgen`` console script."""
    import signal
    import threading
    import warnings
    # a deprecated spelling is reported as one plain line, not with the file and line of argparse
    plain, warnings.formatwarning = warnings.formatwarning, lambda message, *rest, **kw: f"warning: {message}\n"
    # SIGTERM (timeout, a batch scheduler) stops the command as an exit does, so that a study's worker processes
    # are ended with it (railgen.solvers.parallel) rather than left behind
    handler = None
    if threading.current_thread() is threading.main_thread():
        handler = signal.signal(signal.SIGTERM, _exit_on_sigterm)
    try:
        return _run(argv)
    finally:
        warnings.formatwarning = plain
        if handler is not None:
            signal.signal(signal.SIGTERM, handler)


def _exit_on_sigterm(signum, frame):
    raise SystemExit(128 + signum)


def _actions(parser, args) -> list:
    sub = getattr(parser, "_railgen_sub", None)
    command = getattr(args, "command", None)
    actions = list(parser._actions)
    if sub is not None and command in sub.choices:
        actions += list(sub.choices[command]._actions)
    return actions


def _given(parser, args, argv) -> set:
    """The ``dest`` of every option the user typed (so that a command can refuse an option it does not use, rather
    than ignore it)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    actions = _actions(parser, args)
    by_option = {o: a.dest for a in actions for o in a.option_strings}
    given = set()
    for tok in argv:
        if tok.startswith("-"):
            opt = tok.split("=", 1)[0]
            if opt not in by_option:                      # an abbreviation argparse accepted
                matches = [o for o in by_option if o.startswith(opt) and opt.startswith("--")]
                opt = matches[0] if len(matches) == 1 else opt
            if opt in by_option:
                given.add(by_option[opt])
    return given


def _run(argv):
    parser = build_parser()
    args = parser.parse_args(argv)
    args._given = _given(parser, args, argv)
    args._option_names = {a.dest: a.option_strings[-1] for a in _actions(parser, args) if a.option_strings}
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
        from ..models import ModelError
        if isinstance(exc, ModelError):
            print(f"railgen {args.command}: error: {exc}", file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
