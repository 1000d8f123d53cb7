"""``python -m railgen.cli.recovery``: regenerate (or ``--check``) the shipped Appendix D geometry files.

The numerics are :func:`railgen.solvers.sl.geometry_recovery.recovered_files`; this module parses, writes and prints.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..solvers.sl.geometry_recovery import _COMMAND, PDFS, PROFILES, data_dir, recovered_files

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Regenerate (or ``--check``) the shipped geometry files and print their fit; returns the exit status."""
    ap = argparse.ArgumentParser(prog=_COMMAND, description="Recover the Appendix D wheel/rail geometries and "
                                 "write railgen/data/geometry_<profile>.csv.")
    ap.add_argument("profiles", nargs="*", default=list(PROFILES), help="profiles (default: all)")
    ap.add_argument("--model", default="sdp40_half_thesis", help="generated model giving grid and parameters")
    ap.add_argument("--out", type=Path, default=None, help="folder to write to (default: the package's data)")
    ap.add_argument("--check", action="store_true", help="compare with the files instead of writing; exit status 1 "
                    "if one differs")
    ap.add_argument("--json", action="store_true", help="print the fit summaries as JSON")
    args = ap.parse_args(argv)
    for prof in args.profiles:
        if prof not in PROFILES:
            ap.error(f"unknown profile {prof!r}; known: {', '.join(PROFILES)}")
    from ..models import load_model
    model = load_model(args.model)
    out = args.out or data_dir()
    status, summaries = 0, {}
    for prof, f in recovered_files(model, args.profiles).items():
        rec, text = f["recovered"], f["text"]
        path = out / f["file"]
        summaries[prof] = rec.to_dict()
        if args.check:
            same = path.exists() and path.read_text() == text
            print(f"{path}: {'up to date' if same else 'DIFFERS from a fresh recovery'}", file=sys.stderr)
            status |= 0 if same else 1
        else:
            path.write_text(text)
            print(f"wrote {path}", file=sys.stderr)
        if not args.json:
            for pdf in PDFS:
                print(f"{prof} {pdf}: " + ", ".join(f"{c} max {v['max'] * 100:.2f}% rms {v['rms'] * 100:.2f}%"
                                                    for c, v in rec.fit[pdf].items()))
    if args.json:
        print(json.dumps(summaries, indent=1))
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
