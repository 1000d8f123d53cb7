"""Wheel/rail geometry tables: the contact quantities a generated model reads at each wheelset's excursion.

A generated model's right-hand side needs, for every wheelset, the wheel/rail geometry at its excursion dy (the
wheelset's lateral displacement relative to the rail, positive to the left): the rolling radii, the contact angles
and the roll of A.2 always (:data:`BASE_COLUMNS`), and, for a model whose contact follows a table
(``[contact]`` of the description), the contact points' lateral positions and the Kalker creep coefficients of each
wheel (:data:`CONTACT_POSITION_COLUMNS`, :data:`CREEP_COLUMNS`).  The manifest's ``geometry_columns`` says which.

A :class:`WheelRailTable` holds those columns against the excursion on its own grid (any strictly increasing one,
as fine as its source), read by linear interpolation or by a natural cubic spline through every row
(:data:`INTERPOLATIONS`).  A right-wheel column may be the left one read at -dy (a *mirror*, as DYTSI reads its
RSGEO tables: one wheel's table serves both).  The table is valid over :attr:`WheelRailTable.range_in`; a model
bound to it (:meth:`railgen.models.GeneratedModel.on_geometry`) reads it there and nowhere else.

Units inside, as everywhere in railgen: lengths in inches, angles in radians; the Kalker coefficients C_ij are
dimensionless.  Readers of files in other units convert (:func:`railgen.solvers.contact.contact_tables`).

This module is part of the model contract (no sympy; casadi only where a lookup is built).
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

__all__ = ["BASE_COLUMNS", "CONTACT_POSITION_COLUMNS", "CREEP_COLUMNS", "SPIN_CREEP_COLUMNS", "COLUMN_UNITS",
           "INTERPOLATIONS", "GeometryTableError", "WheelRailTable", "geometry_lookup", "default_grid_lookup"]

#: the columns every model reads: rolling radii [in], contact angles from the wheelset's body axes [rad] and the
#: wheelset's roll [rad] (A.2), left and right wheel
BASE_COLUMNS = ("r_L", "r_R", "delta_L", "delta_R", "phi")
#: a model whose contact points sit where the table says (``contact_position = "table"``): each contact point's
#: lateral distance from the wheelset's centre [in]
CONTACT_POSITION_COLUMNS = ("aw_L", "aw_R")
#: a model whose creep coefficients follow the contact (``creep_coefficients = "table"``): each wheel's contact
#: ellipse semi-axes a (longitudinal), b (lateral) [in] and Kalker's coefficients C11 (longitudinal), C22
#: (lateral), C23 (lateral/spin) [-] (Kalker's numbering: the thesis's f33 = G a b C11, f11 = G a b C22,
#: f12 = G (a b)^(3/2) C23)
CREEP_COLUMNS = ("a_L", "b_L", "C11_L", "C22_L", "C23_L", "a_R", "b_R", "C11_R", "C22_R", "C23_R")
#: with the spin moment as well, Kalker's C33 (f22 = G (a b)^2 C33)
SPIN_CREEP_COLUMNS = ("C33_L", "C33_R")

#: the unit of every known column, internal
COLUMN_UNITS = {**{c: "in" for c in ("r_L", "r_R", "aw_L", "aw_R", "a_L", "b_L", "a_R", "b_R")},
                **{c: "rad" for c in ("delta_L", "delta_R", "phi")},
                **{c: "1" for c in ("C11_L", "C22_L", "C23_L", "C33_L", "C11_R", "C22_R", "C23_R", "C33_R")}}

#: how a table is read between its rows: ``linear`` interpolation (the roll rate from the secants), or a ``cubic``
#: spline through every row (CasADi's B-spline interpolant: C2, its slope continuous)
INTERPOLATIONS = ("linear", "cubic")


class GeometryTableError(ValueError):
    """A geometry table that cannot be used: the message names the table, the column and the fix."""


def _sha(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        if isinstance(a, str):
            h.update(a.encode())
        else:
            arr = np.ascontiguousarray(np.asarray(a, dtype=float))
            h.update(str(arr.shape).encode())
            h.update(arr.tobytes())
    return h.hexdigest()


@dataclass(frozen=True, eq=False)
class WheelRailTable:
    """Wheel/rail geometry columns against the wheelset's excursion, on the table's own grid.

    Attributes
    ----------
    grid_in : numpy.ndarray
        Excursions dy [in], strictly increasing (positive: the wheelset to the left).
    columns : dict
        Column name (:data:`COLUMN_UNITS`) -> values on ``grid_in``, internal units.
    mirrors : dict
        Right-wheel column -> the left-wheel column it is read from at -dy (e.g. ``{"delta_R": "delta_L"}``): one
        wheel's table serves both, as in DYTSI's RSGEO convention.
    interpolation : {"linear", "cubic"}
        How the rows are read between them (:data:`INTERPOLATIONS`).
    source : str
        Where the table comes from (a label for messages and records).
    notes : dict
        What the reader assumed (e.g. how the roll was made), echoed in records.
    """

    grid_in: np.ndarray
    columns: dict
    mirrors: dict = field(default_factory=dict)
    interpolation: str = "linear"
    source: str = ""
    notes: dict = field(default_factory=dict)

    def __post_init__(self):
        grid = np.asarray(self.grid_in, dtype=float).ravel()
        where = self.source or "geometry table"
        if grid.size < 2:
            raise GeometryTableError(f"{where}: needs at least two rows (excursions)")
        if not np.all(np.isfinite(grid)):
            raise GeometryTableError(f"{where}: the excursion column has non-finite values")
        if np.any(np.diff(grid) <= 0):
            k = int(np.flatnonzero(np.diff(grid) <= 0)[0])
            raise GeometryTableError(f"{where}: the excursion column is not strictly increasing (rows {k + 1} and "
                                     f"{k + 2}: {grid[k]:g}, {grid[k + 1]:g} in); sort it and remove repeated rows")
        cols = {}
        for name, values in self.columns.items():
            v = np.asarray(values, dtype=float).ravel()
            if v.shape != grid.shape:
                raise GeometryTableError(f"{where}: column {name!r} has {v.size} values for {grid.size} excursions")
            if not np.all(np.isfinite(v)):
                raise GeometryTableError(f"{where}: column {name!r} has non-finite values")
            cols[name] = v
        for name, src in self.mirrors.items():
            if src not in cols:
                raise GeometryTableError(f"{where}: the mirrored column {name!r} reads {src!r}, which the table does "
                                         "not have")
            if name in cols:
                raise GeometryTableError(f"{where}: column {name!r} is given and mirrored")
        if self.interpolation not in INTERPOLATIONS:
            raise GeometryTableError(f"{where}: unknown interpolation {self.interpolation!r}; use "
                                     f"{' or '.join(INTERPOLATIONS)}")
        if self.interpolation == "cubic" and grid.size < 4:
            raise GeometryTableError(f"{where}: a cubic spline needs at least four rows")
        object.__setattr__(self, "grid_in", grid)
        object.__setattr__(self, "columns", cols)
        object.__setattr__(self, "mirrors", dict(self.mirrors))

    def __getstate__(self):
        # the built lookups are a cache (CasADi Functions), made again where the table is used
        return {k: v for k, v in self.__dict__.items() if k != "_lookups"}

    def __setstate__(self, state):
        self.__dict__.update(state)

    # --- what the table holds ---------------------------------------------------------------------------------
    @property
    def names(self) -> tuple:
        """Every column the table can give (its own and the mirrored ones)."""
        return tuple(self.columns) + tuple(self.mirrors)

    @property
    def range_in(self) -> tuple:
        """(lowest, highest) excursion [in] at which every column is defined: the grid's ends, narrowed to the
        mirror image of the grid where a column is read at -dy."""
        lo, hi = float(self.grid_in[0]), float(self.grid_in[-1])
        if self.mirrors:
            lo, hi = max(lo, -hi), min(hi, -lo)
        return lo, hi

    @property
    def key(self) -> str:
        """A hash of the table's content (grid, columns, mirrors, interpolation): the identity of built functions."""
        names = sorted(self.columns)
        return _sha(self.grid_in, *[self.columns[n] for n in names], ",".join(names),
                    ",".join(f"{k}<-{v}" for k, v in sorted(self.mirrors.items())), self.interpolation)

    def missing(self, names) -> list:
        """The columns of ``names`` the table cannot give."""
        return [n for n in names if n not in self.columns and n not in self.mirrors]

    def require(self, names, who: str = "the model") -> None:
        """Raise :class:`GeometryTableError` naming the columns of ``names`` this table lacks."""
        gone = self.missing(names)
        if gone:
            raise GeometryTableError(
                f"{who} reads the geometry columns {', '.join(names)}; the table {self.source or ''} has "
                f"{', '.join(self.names)} and lacks {', '.join(gone)}"
                + ("; a table with the contact's creep coefficients and contact positions comes from a contact "
                   "table such as rsgeo:FILE" if any(g not in BASE_COLUMNS for g in gone) else ""))

    def check_excursions(self, dy, units: str = "in") -> None:
        """Raise :class:`GeometryTableError` when an excursion [in] lies outside :attr:`range_in`; the message
        gives the range in ``units`` (``in`` or ``m``/``mm``)."""
        dy = np.asarray(dy, dtype=float)
        lo, hi = self.range_in
        bad = (dy < lo - 1e-12) | (dy > hi + 1e-12)
        if np.any(bad):
            worst = float(dy.ravel()[np.argmax(np.abs(dy).ravel())])
            raise GeometryTableError(f"an excursion of {_length(worst, units)} lies outside the geometry table "
                                     f"{self.source} ({_length(lo, units)} to {_length(hi, units)})")

    # --- reading it -------------------------------------------------------------------------------------------
    def lookup(self, names):
        """``lookup(dy) -> g``: the columns ``names`` at the excursion dy and, last, d phi / d dy (a CasADi
        Function, built once per set of names).

        The values are the table's interpolation (:attr:`interpolation`) of its rows; a mirrored column is its
        source at -dy.  The roll's slope is the derivative of the same interpolation where it is smooth (cubic),
        else the secant slopes between rows read by a second linear interpolation (so that its own derivative
        exists almost everywhere, as AD needs).
        """
        self.require(list(names) + ["phi"])
        names = tuple(names)
        cache = self.__dict__.setdefault("_lookups", {})
        if names not in cache:
            cache[names] = geometry_lookup(self.grid_in, {n: self.columns[n] for n in self.columns},
                                           self.mirrors, names, self.interpolation, name=f"geometry_lookup")
        return cache[names]

    def values(self, dy, names=None) -> np.ndarray:
        """The columns ``names`` (default: all of :attr:`names`) at the excursions ``dy`` [in], as the models read
        them: an array (len(dy), len(names)).  Outside :attr:`range_in` a cubic table extrapolates its end
        polynomials and a linear one its end segments; :meth:`check_excursions` refuses that where it matters."""
        names = tuple(self.names if names is None else names)
        dy = np.atleast_1d(np.asarray(dy, dtype=float)).ravel()
        f = self.lookup(names)
        out = np.asarray(f.map(dy.size)(dy.reshape(1, -1))).T
        return out[:, :len(names)]

    def as_array(self, grid_in, names=BASE_COLUMNS) -> np.ndarray:
        """The columns ``names`` on another grid (e.g. a model's default grid), read as the model reads them."""
        grid = np.asarray(grid_in, dtype=float)
        self.check_excursions(grid)
        return self.values(grid, names)

    def with_columns(self, source: str | None = None, **columns) -> "WheelRailTable":
        """A copy with columns replaced or added (values on the same grid); a replaced mirrored column stops
        being a mirror."""
        cols = dict(self.columns)
        mirrors = dict(self.mirrors)
        for k, v in columns.items():
            mirrors.pop(k, None)
            cols[k] = np.asarray(v, dtype=float)
        return WheelRailTable(self.grid_in, cols, mirrors, self.interpolation, source or self.source,
                              dict(self.notes))

    def to_dict(self) -> dict:
        """The table as plain lists (grid, columns, mirrors), with its interpolation, source, range and notes."""
        return {"grid_in": self.grid_in.tolist(), "columns": {k: v.tolist() for k, v in self.columns.items()},
                "mirrors": dict(self.mirrors), "interpolation": self.interpolation, "source": self.source,
                "range_in": list(self.range_in), "notes": dict(self.notes)}

    def describe(self) -> dict:
        """A short record of the table (no data): source, rows, range, step, interpolation, columns, notes."""
        step = np.diff(self.grid_in)
        return {"source": self.source, "rows": int(self.grid_in.size), "range_in": list(self.range_in),
                "step_in": float(np.min(step)) if np.allclose(step, step[0]) else [float(step.min()),
                                                                                   float(step.max())],
                "interpolation": self.interpolation, "columns": list(self.names), "notes": dict(self.notes)}

    @classmethod
    def from_array(cls, grid_in, array, names=BASE_COLUMNS, source: str = "", interpolation: str = "linear"):
        """A table from an array whose columns are ``names`` (the models' legacy input: the base columns on the
        model's default grid)."""
        array = np.asarray(array, dtype=float)
        if array.ndim != 2 or array.shape[1] != len(names):
            raise GeometryTableError(f"{source or 'geometry table'}: expected {len(names)} columns "
                                     f"({', '.join(names)}), got an array of shape {array.shape}")
        return cls(np.asarray(grid_in, dtype=float), {n: array[:, k] for k, n in enumerate(names)},
                   interpolation=interpolation, source=source)


def _length(value_in: float, units: str) -> str:
    if units in ("m", "si"):
        return f"{value_in * 0.0254:.6g} m"
    if units == "mm":
        return f"{value_in * 25.4:.4g} mm"
    return f"{value_in:.6g} in"


def geometry_lookup(grid, columns: dict, mirrors: dict, names, interpolation: str = "linear",
                    name: str = "geometry_lookup"):
    """``lookup(dy) -> [the columns names at dy, d phi / d dy]`` for tabulated columns (see
    :meth:`WheelRailTable.lookup`); a CasADi SX Function of one input."""
    import casadi as ca

    grid = [float(v) for v in np.asarray(grid, dtype=float)]
    dy = ca.SX.sym("dy")
    plugin = "linear" if interpolation == "linear" else "bspline"
    made = {}

    def column(src: str):
        if src not in made:
            made[src] = ca.interpolant(f"{name}_{src}", plugin, [grid], [float(v) for v in columns[src]])
        return made[src]

    def at(col: str, x):
        if col in mirrors:
            return column(mirrors[col])(-x)
        return column(col)(x)

    out = [at(n, dy) for n in names]
    if interpolation == "linear":
        phi = np.asarray(columns["phi"], dtype=float) if "phi" in columns else None
        if phi is None:
            raise GeometryTableError("the roll column phi cannot be a mirror")
        g = np.asarray(grid)
        step = np.diff(g)
        if np.all(step == step[0]) or np.allclose(step, step[0], rtol=1e-9, atol=0.0):
            # a uniform grid: one step, as the models' default-grid lookup has it (the same numbers)
            h = g[1] - g[0]
            mid, secant = list(g[:-1] + h / 2), list((phi[1:] - phi[:-1]) / h)
        else:
            mid, secant = list((g[:-1] + g[1:]) / 2), list(np.diff(phi) / step)
        slope = ca.interpolant(f"{name}_phi_slope", "linear", [mid], secant)
        dphi = slope(dy)
    else:
        dphi = ca.jacobian(at("phi", dy), dy)
    return ca.Function(name, [dy], [ca.vertcat(*out, dphi)], ["dy"], ["g"])


def default_grid_lookup(grid):
    """``lookup(dy, values) -> (value, slope)`` of the models' default grid: a column given as an input, read by
    linear interpolation at the excursion, and its secant slope read by a second linear interpolation at the cell
    midpoints (the derivative of a linear interpolant is piecewise constant, and differentiating that again breaks
    AD).  This is the parametric lookup of the ``rhs(x, u, p, V, geometry)`` of a model's default grid."""
    import casadi as ca

    grid = list(np.asarray(grid, dtype=float))
    table = ca.interpolant("geometry_table", "linear", [grid], 1)
    h_grid = grid[1] - grid[0]
    mid = list(np.asarray(grid[:-1]) + h_grid / 2)
    slope_table = ca.interpolant("geometry_slope", "linear", [mid], 1)
    xs, vs = ca.MX.sym("dy"), ca.MX.sym("values", len(grid))
    return ca.Function("lookup", [xs, vs], [table(xs, vs), slope_table(xs, (vs[1:] - vs[:-1]) / h_grid)],
                       ["dy", "values"], ["value", "slope"])
