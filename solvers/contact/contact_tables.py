"""Wheel/rail contact tables from files: DYTSI's RSGEO tables and railgen's geometry CSV files.

Both give a :class:`railgen.geometry.WheelRailTable` on the file's own grid (every row kept, no resampling), in
railgen's internal units (in, rad).

RSGEO (DYTSI, the DTU train simulator; its ``RSGEOTable.h`` and ``WheelSetComponent.cpp``), SI units, the left
wheel's contact against the wheelset's lateral displacement y, one row per y; the right wheel is the left one read
at -y.  Columns (0-based): 0 y [m]; 1 N0, the static normal force [N]; 2 the contact angle [rad]; 3, 4 the contact
ellipse's semi-axes a (longitudinal), b (lateral) [m]; 5 aw, the contact point's lateral distance from the
wheelset's centre [m]; 6 the rolling radius [m]; 7-9 Kalker's C11, C22, C23 [-]; 10 Krz, the rail contact point's
height [m]; 11 the penetration [m]; 12 unused.  A comment line starting with ``#``, then one line of column names,
then the rows.  DYTSI reads it with a natural cubic spline through every row (``Interp="cspline"``), which is the
default here.

An RSGEO table has no wheelset roll column: DYTSI's wheelset roll is a degree of freedom held by the Hertz contact,
measured from the table's own static position at each y, so its suspension never sees the geometric roll.  railgen's
wheelset roll is geometric (A.2): ``roll="kinematic"`` makes it from the table's columns as the roll of a rigid
wheelset on rigid rails whose two contact points sit at the rails' contact heights,

    phi(y) = (r(y) - r(-y) + Krz(y) - Krz(-y)) / (aw(y) + aw(-y)),

and ``roll="none"`` sets it to zero, as DYTSI's suspension sees it.

Geometry CSV (railgen): comma-separated, ``#`` comment lines; a line ``# units: in`` or ``# units: m`` (``mm``)
says the unit of the lengths (angles are in rad and the C_ij dimensionless, whatever it says); an optional line
``# interpolation: linear`` (default) or ``cubic``; an optional header row of column names, else the six columns
``dy, r_L, r_R, delta_L, delta_R, phi``.  The excursion column first, strictly increasing; any grid.  Further
columns by their names (:data:`railgen.geometry.COLUMN_UNITS`): ``aw_L, aw_R`` and the creep columns.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from railgen.geometry import COLUMN_UNITS, GeometryTableError, WheelRailTable

__all__ = ["read_rsgeo", "read_geometry_csv", "write_geometry_csv", "RSGEO_COLUMNS", "ROLLS", "M_PER_IN",
           "CSV_UNITS"]

M_PER_IN = 0.0254
#: the RSGEO columns railgen reads, by index (DYTSI's ``rsgeo_values``)
RSGEO_COLUMNS = {"y": 0, "N0": 1, "delta": 2, "semi_axis_a": 3, "semi_axis_b": 4, "aw": 5, "r": 6, "C11": 7,
                 "C22": 8, "C23": 9, "Krz": 10, "q0": 11}
#: how the wheelset roll is made from an RSGEO table
ROLLS = ("kinematic", "none")
#: the length units a geometry CSV may say it is in: name -> inches per unit
CSV_UNITS = {"in": 1.0, "m": 1.0 / M_PER_IN, "mm": 1.0 / 25.4}


def _numeric_rows(lines, path: Path, expect: int):
    rows, first = [], None
    for n, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        parts = text.replace(",", " ").split()
        try:
            values = [float(p) for p in parts]
        except ValueError:
            if rows:
                raise GeometryTableError(f"{path}:{n}: not a row of numbers: {text[:60]!r}") from None
            continue                                              # the header of column names
        if len(values) != expect:
            raise GeometryTableError(f"{path}:{n}: {len(values)} columns, expected {expect}")
        if first is None:
            first = n
        rows.append(values)
    if not rows:
        raise GeometryTableError(f"{path}: no rows of numbers")
    return np.array(rows), first


def read_rsgeo(path, *, roll: str = "kinematic", interpolation: str = "cubic") -> WheelRailTable:
    """A DYTSI RSGEO contact table as a railgen geometry table.

    Parameters
    ----------
    path : str or os.PathLike
        The RSGEO file (SI units, the left wheel; see the module docstring).
    roll : {"kinematic", "none"}
        The wheelset roll: that of a rigid wheelset on the table's contact heights, or zero (DYTSI's suspension
        sees none).
    interpolation : {"cubic", "linear"}
        ``cubic``: a spline through every row, as DYTSI reads it; ``linear`` between the rows.

    Returns
    -------
    railgen.geometry.WheelRailTable
        Columns r_L, delta_L, aw_L, a_L, b_L, C11_L, C22_L, C23_L and phi on the file's rows (those whose mirror -y
        the file covers too), the right wheel's as mirrors (the left ones at -y); inches and radians.  ``notes``
        holds the static normal force and penetration at y = 0 and how the roll was made.

    Raises
    ------
    railgen.geometry.GeometryTableError
        A missing or malformed file, a non-increasing y column, an unknown ``roll`` or ``interpolation``.
    """
    path = Path(path)
    if roll not in ROLLS:
        raise GeometryTableError(f"rsgeo roll {roll!r}: use {' or '.join(ROLLS)}")
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        raise GeometryTableError(f"{path}: no such RSGEO file") from None
    data, first = _numeric_rows(lines, path, 13)
    y = data[:, 0]
    if np.any(np.diff(y) <= 0):
        k = int(np.flatnonzero(np.diff(y) <= 0)[0])
        raise GeometryTableError(f"{path}: the y column (0) is not strictly increasing at rows {k + 1}, {k + 2} "
                                 f"(file lines {first + k}, {first + k + 1})")
    lo, hi = max(y[0], -y[-1]), min(y[-1], -y[0])
    keep = (y >= lo - 1e-15) & (y <= hi + 1e-15)            # the rows whose mirror the table covers
    if keep.sum() < 4:
        raise GeometryTableError(f"{path}: y covers {y[0]:g} to {y[-1]:g} m, which leaves no rows whose mirror -y "
                                 "it covers (the right wheel is read at -y)")
    c = RSGEO_COLUMNS
    length = {"r": True, "aw": True, "semi_axis_a": True, "semi_axis_b": True, "Krz": True}
    col = {k: data[:, i] / M_PER_IN if length.get(k) else data[:, i] for k, i in c.items() if k not in ("y",)}
    grid = y / M_PER_IN
    if roll == "kinematic":
        if interpolation == "cubic":
            from scipy.interpolate import CubicSpline
            at = {k: CubicSpline(grid, col[k], bc_type="natural") for k in ("r", "Krz", "aw")}
            mirror = {k: at[k](-grid[keep]) for k in at}
        else:
            mirror = {k: np.interp(-grid[keep], grid, col[k]) for k in ("r", "Krz", "aw")}
        phi = ((col["r"][keep] - mirror["r"] + col["Krz"][keep] - mirror["Krz"])
               / (col["aw"][keep] + mirror["aw"]))
    else:
        phi = np.zeros(int(keep.sum()))
    names = {"r_L": "r", "delta_L": "delta", "aw_L": "aw", "a_L": "semi_axis_a", "b_L": "semi_axis_b",
             "C11_L": "C11", "C22_L": "C22", "C23_L": "C23"}
    columns = {n: col[k][keep] for n, k in names.items()}
    columns["phi"] = phi
    mirrors = {n.replace("_L", "_R"): n for n in names}
    i0 = int(np.argmin(np.abs(y)))
    notes = {"format": "rsgeo (DYTSI)", "roll": roll, "normal_force_at_centre_N": float(data[i0, 1]),
             "penetration_at_centre_m": float(data[i0, 11]), "rows": int(keep.sum()),
             "right_wheel": "the left wheel's columns at -y"}
    try:
        return WheelRailTable(grid[keep], columns, mirrors, interpolation, source=f"rsgeo:{path}", notes=notes)
    except GeometryTableError as exc:
        raise GeometryTableError(f"{path}: {exc}") from None


def read_geometry_csv(path, interpolation: str | None = None) -> WheelRailTable:
    """A railgen geometry CSV file (see the module docstring) as a table on its own grid.

    Parameters
    ----------
    path : str or os.PathLike
    interpolation : {"linear", "cubic"}, optional
        Overrides the file's ``# interpolation:`` line (default linear).

    Returns
    -------
    railgen.geometry.WheelRailTable

    Raises
    ------
    railgen.geometry.GeometryTableError
        No ``# units:`` line, an unknown unit or column, too few columns, a non-increasing excursion column.
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        raise GeometryTableError(f"{path}: no such geometry file") from None
    units = interp = None
    header = None
    for line in lines:
        t = line.strip()
        low = t.lower()
        if low.startswith("#") and ":" in low:
            key, _, value = low[1:].partition(":")
            key, value = key.strip(), value.strip().split()[0] if value.strip() else ""
            if key == "units":
                units = value
            elif key == "interpolation":
                interp = value
        elif t and not t.startswith("#") and header is None:
            parts = [p.strip() for p in t.split(",")]
            try:
                [float(p) for p in parts]
                header = False
            except ValueError:
                header = parts
            if header is not False:
                break
    if units is None:
        raise GeometryTableError(f"{path}: a geometry CSV file says the unit of its lengths in a comment line "
                                 f"'# units: in' (or m, mm); angles are in rad")
    if units not in CSV_UNITS:
        raise GeometryTableError(f"{path}: unknown length unit {units!r} in '# units:'; use "
                                 f"{', '.join(CSV_UNITS)}")
    names = header if header else ["dy", "r_L", "r_R", "delta_L", "delta_R", "phi"]
    if names[0] not in ("dy", "y"):
        raise GeometryTableError(f"{path}: the first column is the excursion, named dy (got {names[0]!r})")
    unknown = [n for n in names[1:] if n not in COLUMN_UNITS]
    if unknown:
        raise GeometryTableError(f"{path}: unknown columns {unknown}; known: {', '.join(COLUMN_UNITS)}")
    data, first = _numeric_rows(lines, path, len(names))
    scale = CSV_UNITS[units]
    cols = {n: data[:, k] * (scale if COLUMN_UNITS[n] == "in" else 1.0) for k, n in enumerate(names) if k > 0}
    try:
        return WheelRailTable(data[:, 0] * scale, cols, {}, interpolation or interp or "linear", source=str(path),
                              notes={"format": "railgen geometry CSV", "units": units})
    except GeometryTableError as exc:
        raise GeometryTableError(f"{path}: {exc}") from None


def write_geometry_csv(table: WheelRailTable, path, header: str = "", units: str = "in") -> Path:
    """Write a table as a railgen geometry CSV file (its own columns, mirrors written out, every row).

    Parameters
    ----------
    table : railgen.geometry.WheelRailTable
    path : str or pathlib.Path
    header : str
        Comment lines written first (each after a ``#``).
    units : {"in", "mm", "m"}
        The unit of the lateral displacement and the length columns (the ``# units:`` line that
        :func:`read_geometry_csv` requires).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    path = Path(path)
    if units not in CSV_UNITS:
        raise ValueError(f"units {units!r}: use {', '.join(CSV_UNITS)}")
    names = list(table.names)
    values = table.values(table.grid_in, names) if table.mirrors else np.column_stack([table.columns[n]
                                                                                         for n in names])
    scale = 1.0 / CSV_UNITS[units]
    out = np.column_stack([table.grid_in * scale] + [values[:, k] * (scale if COLUMN_UNITS.get(n) == "in" else 1.0)
                                                     for k, n in enumerate(names)])
    lines = [f"# {h}" for h in header.splitlines()] + [f"# units: {units}",
                                                       f"# interpolation: {table.interpolation}",
                                                       ",".join(["dy"] + names)]
    lines += [",".join(f"{v:.12g}" for v in row) for row in out]
    path.write_text("\n".join(lines) + "\n")
    return path
