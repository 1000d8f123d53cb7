"""Wheel/rail geometry gains from the Appendix D tables: lambda, k_phi, k_g, k_Delta1, k_Delta2 against sigma.

The tables (``railgen/data/appendix_d_gain_tables.csv``, cells repaired from the scan are marked there) give the
five equivalent gains of (4.42)-(4.46) for the Heumann and new AAR wheels on new AAR rail, Gaussian (D.1, D.3) and
trapezoidal (D.2, D.4) densities, at sigma = 0 .. 0.40 in.  Between rows the gains are interpolated linearly in
sigma; outside the table is an error (nothing is clamped).
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

__all__ = ["GeometryGainTable", "geometry_gains", "OutOfTableError", "PROFILES", "GAIN_COLUMNS"]

PROFILES = ("heumann", "new_aar")
#: the table columns, in the order of the generated models' per-wheelset gains
GAIN_COLUMNS = ("lambda", "k_phi", "k_g", "k_delta1", "k_delta2")


class OutOfTableError(ValueError):
    """An rms value outside the range of a gain table: the equivalent gain is not known there (nothing is clamped).

    Attributes
    ----------
    value : float
        The rms value asked for.
    low, high : float
        The table's range.
    """

    def __init__(self, message: str, value: float, low: float, high: float):
        super().__init__(message)
        self.value, self.low, self.high = float(value), float(low), float(high)


@dataclass(frozen=True)
class GeometryGainTable:
    """One Appendix D table.

    Attributes
    ----------
    profile, pdf : str
    sigma : numpy.ndarray
        Strictly increasing rms excursions [in].
    gains : numpy.ndarray
        Shape (len(sigma), 5), columns :data:`GAIN_COLUMNS`.
    """

    profile: str
    pdf: str
    sigma: np.ndarray
    gains: np.ndarray

    def __call__(self, sigma) -> np.ndarray:
        """Gains at rms excursion(s) ``sigma`` [in]: shape (..., 5).  Outside the table is an error."""
        s = np.asarray(sigma, dtype=float)
        lo, hi = self.sigma[0], self.sigma[-1]
        if np.any(~np.isfinite(s)) or np.any(s < lo) or np.any(s > hi):
            bad = s[(~np.isfinite(s)) | (s < lo) | (s > hi)].ravel()[0]
            if np.isfinite(bad) and bad < lo:
                raise OutOfTableError(f"rms excursion {bad:.6g} in is below the {self.profile}/{self.pdf} gain "
                                      f"table, which starts at {lo:g} in: the track input is too small for the "
                                      "tabulated describing functions (a geometry's Gaussian describing functions "
                                      "extend to a vanishing rms, where they are the linear gains; the linear "
                                      "analysis itself is railgen.solvers.stability.linear_stability)", bad, lo, hi)
            raise OutOfTableError(f"rms excursion {bad:.4g} in is outside the {self.profile}/{self.pdf} gain table "
                                  f"({lo:g} to {hi:g} in): the wheelset runs beyond the tabulated flange range "
                                  "(the equivalent system is hunting or the input is too rough)", bad, lo, hi)
        k = np.clip(np.searchsorted(self.sigma, s, side="right") - 1, 0, len(self.sigma) - 2)
        w = ((s - self.sigma[k]) / (self.sigma[k + 1] - self.sigma[k]))[..., None]
        return self.gains[k] * (1.0 - w) + self.gains[k + 1] * w          # all columns at once, linear in sigma


@lru_cache(maxsize=None)
def _tables() -> dict:
    text = resources.files("railgen").joinpath("data/appendix_d_gain_tables.csv").read_text()
    rows = list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))
    out = {}
    for key in {(r["profile"], r["pdf"]) for r in rows}:
        sel = [r for r in rows if (r["profile"], r["pdf"]) == key]
        sigma = np.array([float(r["sigma_in"]) for r in sel])
        gains = np.array([[float(r[c]) for c in GAIN_COLUMNS] for r in sel])
        if np.any(np.diff(sigma) <= 0):
            raise ValueError(f"appendix_d_gain_tables.csv: the sigma column of {key[0]}/{key[1]} is not strictly "
                             "increasing")
        out[key] = GeometryGainTable(key[0], key[1], sigma, gains)
    return out


def tables_wheelset() -> dict:
    """The wheelsets Appendix D was computed for: ``half_gauge_in`` (half the distance between the contact points)
    and ``rolling_radius_in``, from the data file's header."""
    text = resources.files("railgen").joinpath("data/appendix_d_gain_tables.csv").read_text()
    out = {}
    for line in text.splitlines():
        for key in ("half_gauge_in", "rolling_radius_in"):
            if line.startswith(f"# {key} ="):
                out[key] = float(line.split("=", 1)[1].split(":", 1)[0])
    if len(out) != 2:
        raise ValueError("appendix_d_gain_tables.csv: the '# half_gauge_in = ...' and '# rolling_radius_in = ...' "
                         "header lines are missing")
    return out


def check_tables_fit(half_gauge_in: float, rolling_radius_in: float, profile: str) -> None:
    """Refuse the Appendix D tables for wheelsets of another half gauge or rolling radius (more than 1 % off): their
    gains are the describing functions of one wheel/rail pair.

    Raises
    ------
    ValueError
        Naming both wheelsets and the fix (a geometry of the model's own wheels).
    """
    w = tables_wheelset()
    if (abs(half_gauge_in - w["half_gauge_in"]) > 0.01 * w["half_gauge_in"]
            or abs(rolling_radius_in - w["rolling_radius_in"]) > 0.01 * w["rolling_radius_in"]):
        raise ValueError(f"the Appendix D gain tables ({profile}) are for wheelsets of half gauge "
                         f"{w['half_gauge_in']:g} in and rolling radius {w['rolling_radius_in']:g} in; this model's "
                         f"are {half_gauge_in:.4g} in and {rolling_radius_in:.4g} in: give a wheel/rail geometry of its "
                         "own wheels (geometry=..., --geometry, e.g. pair:WHEEL,RAIL or conical:LAMBDA)")


def geometry_gains(profile: str, pdf: str) -> GeometryGainTable:
    """The Appendix D table for a profile (``heumann``, ``new_aar``) and density (``gaussian``, ``trapezoidal``)."""
    tables = _tables()
    if profile not in PROFILES:
        raise ValueError(f"unknown profile {profile!r}; known profiles: {', '.join(PROFILES)}")
    pdfs = sorted({p for (pr, p) in tables if pr == profile})
    if (profile, pdf) not in tables:
        raise ValueError(f"no {profile} geometry gains for density {pdf!r}; tabulated densities: {', '.join(pdfs)}")
    return tables[(profile, pdf)]
