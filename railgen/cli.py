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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``railgen`` command."""
    p = argparse.ArgumentParser(prog="railgen", description="Nonlinear rail vehicle lateral dynamics after "
                                "Arslan (MIT 1980): derived equations, generated models, statistical linearization.")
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
