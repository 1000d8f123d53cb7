"""Wheel/rail geometries from the short specifications a user types (``conical:0.15``, ``pair:WHEEL,RAIL``, ...).

Parsing belongs to the studies layer; the tables themselves are made by the solvers
(:func:`railgen.solvers.simulation.simulate.linear_geometry_table`, :func:`railgen.solvers.simulation.simulate.profile_pair_table`,
:func:`railgen.solvers.contact.contact_tables.read_rsgeo`, :func:`railgen.solvers.contact.contact_tables.read_geometry_csv`,
:func:`railgen.solvers.sl.geometry_recovery.load_geometry`).
"""
from __future__ import annotations

from pathlib import Path

from railgen.geometry import INTERPOLATIONS, WheelRailTable
from railgen.solvers.contact.contact_tables import ROLLS, read_geometry_csv, read_rsgeo
from railgen.solvers.simulation.simulate import linear_geometry_table, profile_pair_table

__all__ = ["geometry_from_spec", "GEOMETRY_SPECS"]

#: the forms of a geometry specification
GEOMETRY_SPECS = ("heumann", "new_aar", "conical:LAMBDA", "linear:LAMBDA,DELTA,A1",
                  "pair:WHEEL,RAIL[,GAUGE_MM[,R0_MM]]", "rsgeo:FILE[,roll=kinematic|none][,interpolation=cubic|linear]",
                  "csv:FILE[,interpolation=linear|cubic] or a .csv file")


def _file_options(spec: str, kind: str, allowed: dict) -> tuple[str, dict]:
    """``kind:FILE[,key=value...]`` -> (FILE, {key: value}), each value one of ``allowed[key]``."""
    body = spec.split(":", 1)[1]
    parts = [p.strip() for p in body.split(",")]
    path, opts = parts[0], {}
    if not path:
        raise ValueError(f"geometry {spec!r}: expected {kind}:FILE")
    for p in parts[1:]:
        key, eq, value = p.partition("=")
        if not eq or key not in allowed:
            raise ValueError(f"geometry {spec!r}: unknown option {p!r}; {kind}: takes "
                             + ", ".join(f"{k}={'|'.join(v)}" for k, v in allowed.items()))
        if value not in allowed[key]:
            raise ValueError(f"geometry {spec!r}: {key}={value!r}; use {' or '.join(allowed[key])}")
        opts[key] = value
    return path, opts


def _resolve(path: str, base) -> Path:
    """A file of a specification: as given, else relative to ``base`` (the description's folder), else in the
    package data (a built-in vehicle's own table)."""
    p = Path(path)
    if p.is_absolute() or p.exists() or base is None:
        if not p.exists() and not p.is_absolute():
            from importlib import resources
            packaged = Path(str(resources.files("railgen"))) / "data" / p
            if packaged.exists():
                return packaged
        return p
    return Path(base) / p


def _profile_pair(model, spec: str):
    parts = [p.strip() for p in spec.split(":", 1)[1].split(",")]
    if len(parts) < 2 or len(parts) > 4 or not all(parts):
        raise ValueError(f"geometry {spec!r}: expected pair:WHEEL,RAIL[,GAUGE_MM[,R0_MM]]")
    try:
        gauge = float(parts[2]) if len(parts) > 2 else None
        r0 = float(parts[3]) if len(parts) > 3 else None
    except ValueError:
        raise ValueError(f"geometry {spec!r}: the gauge and rolling radius must be numbers [mm]") from None
    return profile_pair_table(model, parts[0], parts[1], gauge, r0), spec


def geometry_from_spec(model, spec: str, base=None):
    """A geometry table from a command-line specification.

    ``conical:LAMBDA`` (A.8.20: linear radii, equal contact angles, roll a1 = lambda), ``linear:LAMBDA,DELTA,A1``
    (A.8.17), ``pair:WHEEL,RAIL[,GAUGE_MM[,R0_MM]]`` (a wheel and a rail profile, files or bundled names such as
    RUIC519A and SUIC519A, by :func:`railgen.solvers.contact.profile_contact.geometry_table`), a DYTSI contact table
    (``rsgeo:``) or a geometry CSV file (below).  ``heumann`` and ``new_aar`` are the geometries recovered from the Appendix D tables
    (:mod:`railgen.solvers.sl.geometry_recovery`, shipped as package data).  Any of them followed by
    ``+radius_difference:DR`` has the left wheel's rolling radius DR [in] larger than the right's (a wheel diameter
    difference of 2 DR; not mirror-symmetric, so the response has a mean).

    ``rsgeo:FILE`` is a DYTSI contact table (:func:`railgen.solvers.contact.contact_tables.read_rsgeo`: SI, the left
    wheel, the right one read at -y; ``roll=kinematic`` (default) makes the wheelset roll of a rigid wheelset from
    the table, ``roll=none`` leaves it out as DYTSI's suspension does; ``interpolation=cubic`` (default) reads the
    rows with a spline through every row, as DYTSI, ``linear`` between them).  ``csv:FILE``, or any ``.csv`` file,
    is a railgen geometry CSV (:func:`railgen.solvers.contact.contact_tables.read_geometry_csv`: a ``# units:`` line,
    optional column names).  Both keep the file's own rows (no resampling) and give a
    :class:`railgen.geometry.WheelRailTable`; the other forms give the base columns on the model's grid.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Gives the excursion grid and the nominal radius and contact angle.
    spec : str
        One of the forms above (:data:`GEOMETRY_SPECS`).
    base : path, optional
        The folder a relative file is read from (a description's own ``[contact] geometry``: the description's
        folder); files are also looked for as given and in the package data.

    Returns
    -------
    (numpy.ndarray or railgen.geometry.WheelRailTable, str)
        The table and a label of its source.

    Raises
    ------
    ValueError
        For a specification of none of these forms, or a file that is not a geometry table.
    """
    base_spec, plus, diff = spec.rpartition("+radius_difference:")
    if plus:
        try:
            dr = float(diff)
        except ValueError:
            raise ValueError(f"geometry {spec!r}: expected SPEC+radius_difference:DR with DR the left wheel's rolling "
                             "radius minus the right's [in], a number") from None
        table, label = geometry_from_spec(model, base_spec, base)
        if isinstance(table, WheelRailTable):
            r = table.values(table.grid_in, ["r_L", "r_R"])
            return (table.with_columns(f"{table.source}+radius_difference:{dr:g}", r_L=r[:, 0] + dr / 2,
                                       r_R=r[:, 1] - dr / 2), f"{label}, r_L - r_R {dr:+g} in")
        table = table.copy()
        table[:, 0] += dr / 2                     # a wheel diameter difference: not mirror-symmetric
        table[:, 1] -= dr / 2
        return table, f"{label}, r_L - r_R {dr:+g} in"
    if spec in ("heumann", "new_aar"):
        from railgen.solvers.sl.geometry_recovery import load_geometry
        return load_geometry(spec, model), f"{spec} (recovered from Appendix D)"
    if spec.startswith("pair:"):
        return _profile_pair(model, spec)
    if spec.startswith("conical:"):
        try:
            lam = float(spec.split(":", 1)[1])
        except ValueError:
            raise ValueError(f"geometry {spec!r}: expected conical:LAMBDA with LAMBDA a number (the conicity)") \
                from None
        return linear_geometry_table(model, lam, 0.0, lam), spec
    if spec.startswith("linear:"):
        try:
            lam, Delta, a1 = (float(v) for v in spec.split(":", 1)[1].split(","))
        except ValueError:
            raise ValueError(f"geometry {spec!r}: expected linear:LAMBDA,DELTA,A1") from None
        return linear_geometry_table(model, lam, Delta, a1), spec
    if spec.startswith("rsgeo:"):
        path, opts = _file_options(spec, "rsgeo", {"roll": ROLLS, "interpolation": INTERPOLATIONS})
        table = read_rsgeo(_resolve(path, base), roll=opts.get("roll", "kinematic"),
                           interpolation=opts.get("interpolation", "cubic"))
        return table, spec
    if spec.startswith("csv:") or spec.endswith(".csv"):
        if spec.startswith("csv:"):
            path, opts = _file_options(spec, "csv", {"interpolation": INTERPOLATIONS})
        else:
            path, opts = spec, {}
        table = read_geometry_csv(_resolve(path, base), interpolation=opts.get("interpolation"))
        return table, spec
    raise ValueError(f"unknown geometry {spec!r}: not heumann/new_aar, conical:..., linear:..., pair:WHEEL,RAIL, "
                     "rsgeo:FILE or a .csv file (csv:FILE)")
