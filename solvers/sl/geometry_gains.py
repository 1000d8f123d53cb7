"""Describing-function tables of the wheel/rail geometry from any geometry table and any density (4.47)-(4.51).

For a geometry table (r_L, r_R, delta_L, delta_R, phi against the excursion) the generated model's
``geometry_functions`` give the odd nonlinearities of the thesis level, (r_L - r_R)/2, phi, Delta_L, Delta_1,
Delta_2, and the five gains are

    lambda = E[x (r_L - r_R)/2] / sigma^2,  k_phi = a E[x phi] / sigma^2,  k_g = a E[x Delta_L] / sigma^2,
    k_Delta1 = a E[x Delta_1] / sigma^2,  k_Delta2 = a E[x Delta_2] / sigma^2,

integrated over the table with the density of the excursion.  The result is a
:class:`railgen.solvers.sl.wheel_rail_gains.GeometryGainTable`, so the SL uses it as it uses the Appendix D tables.
"""
from __future__ import annotations

import numpy as np
from scipy import integrate

from .describing import DENSITIES, GAUSSIAN, Density, trapezoidal_density
from .wheel_rail_gains import GAIN_COLUMNS, GeometryGainTable

__all__ = ["describing_table", "geometry_function_values", "excursion_density", "axle_clearance",
           "mirror_asymmetry"]


def geometry_function_values(model, geometry) -> dict:
    """Values of the model's ``geometry_functions`` on every row of a geometry table: name -> array."""
    f = model.function("geometry_functions")
    vals = np.array(f.map(geometry.shape[0])(np.asarray(geometry, float).T, model.parameter_of("half_gauge")))
    return dict(zip(model.manifest["geometry_functions"], vals))


def _rows(model, geometry):
    """(excursions, rows of the base columns r_L, r_R, delta_L, delta_R, phi) of a geometry: an array on the model's
    grid as it is, a :class:`railgen.geometry.WheelRailTable` on its own rows inside its range."""
    if hasattr(geometry, "grid_in"):
        lo, hi = geometry.range_in
        g = geometry.grid_in
        x = g[(g >= lo - 1e-12) & (g <= hi + 1e-12)]
        return x, geometry.values(x, ("r_L", "r_R", "delta_L", "delta_R", "phi"))
    return model.geometry_grid(), np.asarray(geometry, dtype=float)


def mirror_asymmetry(geometry) -> float:
    """How far a geometry table is from mirror symmetry: the largest of |r_L(y) - r_R(-y)|,
    |delta_L(y) - delta_R(-y)|, |phi(y) + phi(-y)|, each relative to its column's largest value.  Zero for a
    wheelset whose left and right wheel/rail pairs are alike (every geometry function of the thesis level then
    odd); a wheel diameter difference or unlike profiles make it positive.  An array is on a grid symmetric about
    zero; a :class:`railgen.geometry.WheelRailTable` is read at its rows and their mirror images."""
    if hasattr(geometry, "grid_in"):
        base = ("r_L", "r_R", "delta_L", "delta_R", "phi")
        lo, hi = geometry.range_in
        x = geometry.grid_in[(geometry.grid_in >= lo - 1e-12) & (geometry.grid_in <= hi + 1e-12)]
        g, m = geometry.values(x, base), geometry.values(-x, base)
    else:
        g = np.asarray(geometry, dtype=float)
        m = g[::-1]
    parts = [(g[:, 0] - m[:, 1], g[:, :2]), (g[:, 2] - m[:, 3], g[:, 2:4]), (g[:, 4] + m[:, 4], g[:, 4])]
    return float(max(np.max(np.abs(d)) / max(np.max(np.abs(c)), 1e-300) for d, c in parts))


def axle_clearance(model) -> float | None:
    """The first wheelset's primary lateral clearance [in], the trapezoidal density's fixed parameter for the
    excursions (Section 5.3); None when the model has no dead-band primary lateral spring."""
    P = dict(zip(model.parameter_names, model.parameters()))
    for info in model.manifest["nonlinear_elements"].values():
        if info["kind"] == "deadband_spring":
            return float(P[info["parameters"]["clearance"]])
    return None


def excursion_density(pdf, clearance: float | None = None) -> Density:
    """The density of the wheelset excursion for the geometry gains: Gaussian, trapezoidal with the axle
    clearance as its fixed parameter (Section 5.3), or any registered density.

    Parameters
    ----------
    pdf : str or Density
        ``gaussian``, ``trapezoidal``, the name of a density registered with
        :func:`railgen.solvers.sl.describing.register_density`, or a :class:`Density`.
    clearance : float, optional
        The trapezoid's fixed parameter [in]; required for ``trapezoidal``.

    Returns
    -------
    Density
    """
    if isinstance(pdf, Density):
        return pdf
    if pdf == "gaussian":
        return GAUSSIAN
    if pdf == "trapezoidal":
        if clearance is None:
            raise ValueError("the trapezoidal density needs its fixed parameter: the axle clearance (the clearance of "
                             "a dead-band lateral element between wheelset and truck), and this model has none; use "
                             "the gaussian density (pdf='gaussian', --pdf gaussian) or register a density of its own")
        return trapezoidal_density(clearance)
    if pdf in DENSITIES:
        return DENSITIES[pdf]
    raise ValueError(f"unknown density {pdf!r} for geometry gains; known: gaussian, trapezoidal, "
                     f"{', '.join(k for k in DENSITIES if k != 'gaussian') or '(none registered)'}")


def _slope_at_zero(x, f) -> float:
    """The slope at dy = 0 of a function tabulated on ``x``: the central difference of the rows around zero (a row at
    zero itself is skipped: an odd function's value there is zero anyway)."""
    k = int(np.searchsorted(x, 0.0))
    lo = k - 1 if k > 0 else 0
    hi = k + 1 if k < len(x) and abs(x[k]) <= 1e-12 * max(1.0, np.max(np.abs(x))) else k
    hi = min(hi, len(x) - 1)
    return float((f[hi] - f[lo]) / (x[hi] - x[lo]))


def describing_table(model, geometry, pdf: str = "gaussian", sigmas=None, clearance: float | None = None,
                     profile: str = "custom", tail: float = 0.02) -> GeometryGainTable:
    """The five geometry gains against sigma for a geometry table and a density.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : numpy.ndarray or railgen.geometry.WheelRailTable
        The table on the model's excursion grid (columns r_L, r_R, delta_L, delta_R, phi), or a table on its own
        grid (integrated over its rows inside its range).
    pdf : str or Density
        ``gaussian``, ``trapezoidal`` (fixed parameter ``clearance``, the axle clearance, Section 5.3) or a
        registered density (see :func:`excursion_density`).
    sigmas : array_like, optional
        rms excursions of the table rows (default 0.005-0.40 in by 0.005, and for the Gaussian a first row at 0: the
        gains' limit at a vanishing rms, the slopes of the odd functions at the centred position -- so that the SL
        on a vanishing track tends to the linear model).
    tail : float
        Largest density mass allowed beyond the table's range (default 2 %, sigma = 0.40 in on a +-1 in table);
        more is an error (the table is too short).  The gain is a ratio of two integrals over the table, so the
        truncation largely cancels.

    Returns
    -------
    GeometryGainTable
    """
    table = hasattr(geometry, "grid_in")
    x, rows = _rows(model, geometry)
    if not table and not np.allclose(x, -x[::-1], rtol=0, atol=1e-12 * np.max(np.abs(x))):
        raise ValueError("the model's excursion grid is not symmetric about zero")
    asym = mirror_asymmetry(geometry)
    if asym > 1e-9:
        raise ValueError(f"the geometry is not mirror-symmetric (relative asymmetry {asym:.2g}): its response has a "
                         "mean, and the describing functions (4.47)-(4.51) take odd geometric functions only; "
                         "solve it by the element route (route='elements'), which solves for the mean")
    vals = geometry_function_values(model, rows)
    a = model.parameter_of("half_gauge")
    dens = excursion_density(pdf, clearance)
    zero_row = sigmas is None and dens is GAUSSIAN
    sigmas = np.arange(0.005, 0.4001, 0.005) if sigmas is None else np.asarray(sigmas, float)
    funcs = {"lambda": vals["half_radius_difference"], "k_phi": a * vals["phi"], "k_g": a * vals["Delta_L"],
             "k_delta1": a * vals["Delta_1"], "k_delta2": a * vals["Delta_2"]}
    rows = []
    if zero_row:
        # a vanishing rms: the Gaussian tends to the centred position and each gain E[x f] / sigma^2 to the slope of
        # its odd function there (the central difference of the rows around zero): the linear gains
        rows.append([_slope_at_zero(x, funcs[c]) for c in GAIN_COLUMNS])
        sigmas = np.concatenate([[0.0], sigmas])
    for s in sigmas[1 if zero_row else 0:]:
        w = dens.pdf(x, s)
        mass = integrate.trapezoid(w, x)
        if 1.0 - mass > tail:
            raise ValueError(f"sigma = {s:g} in: {1 - mass:.2g} of the excursion density lies beyond the geometry "
                             f"table ({x[0]:g} to {x[-1]:g} in); extend the table or stop at a smaller sigma")
        den = integrate.trapezoid(x * x * w, x)
        rows.append([integrate.trapezoid(x * funcs[c] * w, x) / den for c in GAIN_COLUMNS])
    return GeometryGainTable(profile, dens.name if isinstance(pdf, Density) else pdf, sigmas, np.array(rows))
