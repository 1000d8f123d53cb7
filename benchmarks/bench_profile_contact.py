"""Cost of the contact search from profile curves (solvers/contact/profile_contact.py), each timing beside its baseline.

    python benchmarks/bench_profile_contact.py [--repeat N]

The two timings that tests/test_profile_contact.py used to assert as wall-clock limits (6 s and 4 s on two shared
cores), measured here instead, each against a baseline run in the same process so that the ratio, not the
machine's load, is the number to watch:

``contact_search_201``
    ``contact_geometry("RUIC519A", "SUIC519A", y)`` for 201 lateral displacements y = -6.4..6.4 mm (rigid wheelset
    with roll): the search vectorised over the displacements (every gap of every displacement in one array, the
    roll by a vectorised Illinois iteration).  Baseline: the same search one displacement at a time, a Python loop
    of 201 calls of the search on the profiles prepared once.
``geometry_table_201``
    ``geometry_table("RUIC519A", "RUIC519A", "SUIC519A", grid)`` on 201 excursions of -0.25..0.25 in (inside the
    flange-climb range): the table a model reads, with the search for the range of rigid contact.  Baseline: its
    columns point by point (201 calls of the search, no range search), which is the work the vectorised table
    saves.

Each line gives railgen's time and the baseline's (the best of ``--repeat`` runs, in seconds), the ratio baseline /
railgen, and the largest difference of the two results (the baseline is the same search, so they agree to the
roll iteration's tolerance): a check that the two timed jobs are the same job.
"""
from __future__ import annotations

import argparse

import numpy as np

from railgen.bench import best_of
from railgen.solvers.contact.profile_contact import MM_PER_IN, _setup, _solve, contact_geometry, geometry_table

WHEEL, RAIL = "RUIC519A", "SUIC519A"
COLUMNS = ("r_L", "r_R", "delta_L", "delta_R", "phi")


def contact_search(y_mm):
    return contact_geometry(WHEEL, RAIL, y_mm)


def baseline_contact_search(y_mm) -> dict:
    """The same search one displacement at a time (the profiles prepared once, as the vectorised call does)."""
    st = _setup(WHEEL, RAIL, include_roll=True)
    rows = [_solve(st, np.array([y])) for y in y_mm]
    names = {"r_L": "rL", "r_R": "rR", "delta_L": "deltaL", "delta_R": "deltaR", "phi": "phi"}
    return {c: np.concatenate([r[names[c]] for r in rows]) for c in COLUMNS}


def table(grid_in):
    return geometry_table(WHEEL, WHEEL, RAIL, grid_in)


def baseline_table(grid_in) -> dict:
    """The table's columns point by point (radii in inches, as the table gives them)."""
    cols = baseline_contact_search(np.asarray(grid_in) * MM_PER_IN)
    return {c: v / MM_PER_IN if c in ("r_L", "r_R") else v for c, v in cols.items()}


def largest_difference(result, baseline: dict) -> float:
    return max(float(np.max(np.abs(np.asarray(getattr(result, c)) - baseline[c]))) for c in COLUMNS)


def run(repeat: int = 3) -> dict:
    y = np.linspace(-6.4, 6.4, 201)
    grid = np.linspace(-0.25, 0.25, 201)
    contact_search([0.0])                                   # profile reading and splines warmed up (not timed)
    out = {}
    for key, job, base, arg in (("contact_search_201", contact_search, baseline_contact_search, y),
                                ("geometry_table_201", table, baseline_table, grid)):
        out[f"{key}_s"], res = best_of(lambda: job(arg), repeat)
        out[f"baseline_{key}_s"], ref = best_of(lambda: base(arg), repeat)
        out[f"ratio_{key}"] = out[f"baseline_{key}_s"] / out[f"{key}_s"]
        out[f"{key}_largest_difference"] = largest_difference(res, ref)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each timing; the best is kept (default 3)")
    args = parser.parse_args(argv)
    out = run(args.repeat)
    for key, label in (("contact_search_201", "contact search, 201 displacements"),
                       ("geometry_table_201", "geometry table, 201 excursions  ")):
        print(f"{label}  railgen {out[f'{key}_s']:7.3f} s   baseline (point by point) "
              f"{out[f'baseline_{key}_s']:7.3f} s   ratio {out[f'ratio_{key}']:6.1f}x   "
              f"largest difference {out[f'{key}_largest_difference']:.1e}")
    return out


if __name__ == "__main__":
    main()
