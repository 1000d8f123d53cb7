"""European track irregularity spectra (ERRI / ORE B176), user PSD tables, measured track geometry, synthesis.

Units: SI throughout -- distances and irregularities in m, the cross-level angle in rad, time in s, speeds in m/s,
spatial angular frequency (wavenumber) Omega in rad/m, temporal angular frequency omega in rad/s.  railgen works in
inches inside: a length in m times :data:`IN_PER_M` is in in, a wavenumber in rad/m times :data:`M_PER_IN` is in
rad/in, and a spatial PSD of a length in m^2/(rad/m) times ``IN_PER_M**3`` is in in^2/(rad/in) (the variance
scales by IN_PER_M^2, the frequency step by M_PER_IN).

Every PSD here is ONE-SIDED: the variance is the integral over non-negative frequencies only.  The suffixes say the
frequency unit: ``*_psd`` / ``per_rad`` is per rad/m (or per rad/s in time), ``*_per_cycle`` / ``_hz`` is per
cycle/m (or per Hz); S_per_cycle(n) = 2 pi S(2 pi n).

The ERRI B176 spectra (ORE B176 RP1, 1989; coefficients in ``railgen/data/erri_b176.csv`` with their sources)::

    S_a(Omega) = A_a Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))                        alignment [m^2/(rad/m)]
    S_c(Omega) = (A_v / b^2) Omega_c^2 Omega^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2)(Omega^2 + Omega_s^2))

S_c has the units rad^2/(rad/m) (A_v/b^2 is in rad/m): it is the PSD of the cross-level angle phi = dz/(2 b), dz the
height difference of the rails and b = 0.75 m half the distance between the contact points; dz = 2 b phi has the PSD
4 b^2 S_c (:func:`cross_level_height`).  Both are rational in Omega^2, so band variances have a closed form by partial
fractions: with u = Omega^2, u^m / prod_k (u + p_k^2) = sum_k c_k / (Omega^2 + p_k^2), c_k = (-p_k^2)^m /
prod_{j != k} (p_j^2 - p_k^2), and the integral of 1/(Omega^2 + p^2) is arctan(Omega/p)/p.

In time, at a forward speed v, Omega = omega / v and S_t(omega) d omega = S(Omega) d Omega, so the one-sided temporal
PSD per rad/s is S_t(omega) = S(omega / v) / v (and per Hz, 2 pi S(2 pi f / v) / v).

Synthesis (:func:`synthesize`) is a sum of cosines on the FFT grid Omega_k = 2 pi k / L, k = 1 .. n/2 - 1, evaluated by
one inverse real FFT: y(x) = sum_k A_k cos(Omega_k x + phi_k) with random phases phi_k; ``method="gaussian"`` (default)
draws complex normal coefficients (Rayleigh amplitudes, E[A_k^2] = 2 S(Omega_k) dOmega: a Gaussian process),
``method="random_phase"`` uses the fixed amplitudes A_k = sqrt(2 S(Omega_k) dOmega) (Shinozuka's form; the sample
spectrum is then exact).  The realization is periodic with period L.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from railgen.units import M_PER_IN

from .._checks import positive as _positive

__all__ = ["M_PER_IN", "IN_PER_M", "ERRI_LEVELS", "QUANTITIES", "erri_parameters", "RationalPSD", "TabulatedPSD",
           "TrackSpectrum", "erri_spectrum", "psd_table_spectrum", "SpatialPSDEstimate", "MeasuredTrack",
           "measured_track", "TrackRealization", "synthesize", "cross_level_height", "cross_level_angle"]

#: inches per metre
IN_PER_M = 1.0 / M_PER_IN
#: the two irregularity levels of ERRI B176
ERRI_LEVELS = ("low", "high")
#: the irregularity quantities a spectrum can carry
QUANTITIES = ("alignment", "cross_level")

_WAVENUMBER_HEADERS = {"wavenumber_rad_per_m": 1.0, "wavenumber_cycle_per_m": 2.0 * math.pi}
#: PSD column name -> (quantity, unit of the quantity)
_PSD_HEADERS = {"alignment_m2": ("alignment", "m"), "cross_level_rad2": ("cross_level", "rad"),
                "cross_level_m2": ("cross_level", "m")}
_MEASURED_HEADER = ("distance_m", "alignment_m", "cross_level_m")


# --- the ERRI coefficients ---------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def _erri_table() -> dict:
    text = resources.files("railgen").joinpath("data/erri_b176.csv").read_text()
    rows = list(csv.reader(line for line in text.splitlines() if line.strip() and not line.startswith("#")))
    head, body = rows[0], rows[1:]
    out = {}
    for r in body:
        d = dict(zip(head, r))
        out[(d["parameter"], d["level"])] = float(d["value"])
    return out


def erri_parameters(level: str) -> dict:
    """The ERRI B176 coefficients of one irregularity level (from ``railgen/data/erri_b176.csv``).

    Parameters
    ----------
    level : {"low", "high"}
        Irregularity level.

    Returns
    -------
    dict
        ``A_a``, ``A_v`` [m rad], ``Omega_c``, ``Omega_r``, ``Omega_s`` [rad/m] and ``b`` [m] (half the distance
        between the contact points).
    """
    if level not in ERRI_LEVELS:
        raise ValueError(f"unknown ERRI B176 level {level!r}; known levels: {', '.join(map(repr, ERRI_LEVELS))}")
    t = _erri_table()
    out = {"A_a": t[("A_a", level)], "A_v": t[("A_v", level)]}
    for name in ("Omega_c", "Omega_r", "Omega_s", "b"):
        out[name] = t[(name, "all")]
    return out


# --- PSD components ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RationalPSD:
    """A one-sided spatial PSD per rad/m, rational in Omega^2 (SI units).

    S(Omega) = gain * (Omega^2)^numerator_power / prod_k (Omega^2 + poles_k^2).

    Attributes
    ----------
    gain : float
        The constant factor (for ERRI alignment A_a Omega_c^2).
    numerator_power : int
        0 or 1 (the power of Omega^2 in the numerator); less than the number of poles.
    poles : tuple of float
        The distinct corner wavenumbers p_k [rad/m].
    quantity_unit : str
        Unit of the irregularity ("m" or "rad"); the PSD is in quantity_unit^2 / (rad/m).
    """

    gain: float
    numerator_power: int
    poles: tuple
    quantity_unit: str = "m"

    def psd(self, Omega) -> np.ndarray:
        """One-sided PSD per rad/m at the wavenumbers ``Omega`` [rad/m].

        Parameters
        ----------
        Omega : array_like
            Spatial angular frequency [rad/m], >= 0.

        Returns
        -------
        numpy.ndarray
            PSD [quantity_unit^2 / (rad/m)].
        """
        u = np.asarray(Omega, dtype=float) ** 2
        den = np.ones_like(u)
        for p in self.poles:
            den = den * (u + p * p)
        return self.gain * u ** self.numerator_power / den

    def _residues(self):
        q = np.asarray(self.poles, dtype=float) ** 2
        c = []
        for k, qk in enumerate(q):
            others = np.delete(q, k)
            c.append((-qk) ** self.numerator_power / np.prod(others - qk))
        return np.asarray(c)

    def _antiderivative(self, Omega: float) -> float:
        p = np.asarray(self.poles, dtype=float)
        at = np.pi / 2 * np.ones_like(p) if np.isinf(Omega) else np.arctan(Omega / p)
        return float(self.gain * np.sum(self._residues() * at / p))

    def variance(self, Omega_low: float, Omega_high: float) -> float:
        """Closed-form integral of the PSD between two wavenumbers (partial fractions, module docstring).

        Parameters
        ----------
        Omega_low, Omega_high : float
            Band [rad/m], 0 <= Omega_low <= Omega_high (``numpy.inf`` allowed).

        Returns
        -------
        float
            Variance [quantity_unit^2].
        """
        _check_band(Omega_low, Omega_high)
        return self._antiderivative(Omega_high) - self._antiderivative(Omega_low)

    def to_dict(self) -> dict:
        """The coefficients as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"form": "rational", "gain": self.gain, "numerator_power": self.numerator_power,
                "poles_rad_per_m": list(self.poles), "quantity_unit": self.quantity_unit}


@dataclass(frozen=True, eq=False)
class TabulatedPSD:
    """A one-sided spatial PSD per rad/m given at points and interpolated log-log (SI units).

    Between two tabulated points the PSD is the power law through them (log-log interpolation); on a segment with a
    zero endpoint it is linear.  Outside the tabulated range the PSD is zero: a table defines its band.

    Attributes
    ----------
    wavenumber : numpy.ndarray
        Strictly increasing wavenumbers [rad/m], > 0.
    values : numpy.ndarray
        PSD [quantity_unit^2 / (rad/m)], >= 0.
    quantity_unit : str
        Unit of the irregularity ("m" or "rad").
    """

    wavenumber: np.ndarray
    values: np.ndarray
    quantity_unit: str = "m"

    def psd(self, Omega) -> np.ndarray:
        """One-sided PSD per rad/m at ``Omega`` [rad/m] (log-log interpolation, zero outside the table).

        Parameters
        ----------
        Omega : array_like
            Spatial angular frequency [rad/m].

        Returns
        -------
        numpy.ndarray
            PSD [quantity_unit^2 / (rad/m)].
        """
        W = np.atleast_1d(np.asarray(Omega, dtype=float))
        x, y = self.wavenumber, self.values
        out = np.zeros_like(W)
        inside = (W >= x[0]) & (W <= x[-1])
        Wi = W[inside]
        i = np.clip(np.searchsorted(x, Wi, side="right") - 1, 0, len(x) - 2)
        x0, x1, y0, y1 = x[i], x[i + 1], y[i], y[i + 1]
        t = (Wi - x0) / (x1 - x0)
        lin = y0 + t * (y1 - y0)
        pos = (y0 > 0) & (y1 > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            b = np.where(pos, np.log(np.where(pos, y1, 1.0) / np.where(pos, y0, 1.0)) / np.log(x1 / x0), 0.0)
            loglog = y0 * (Wi / x0) ** b
        out[inside] = np.where(pos, loglog, lin)
        return out.reshape(np.shape(Omega)) if np.ndim(Omega) else out[0]

    def variance(self, Omega_low: float, Omega_high: float) -> float:
        """Exact integral of the interpolated PSD between two wavenumbers (power law per segment).

        Parameters
        ----------
        Omega_low, Omega_high : float
            Band [rad/m]; clipped to the table's range.

        Returns
        -------
        float
            Variance [quantity_unit^2].
        """
        _check_band(Omega_low, Omega_high)
        x = self.wavenumber
        lo, hi = max(Omega_low, x[0]), min(Omega_high, x[-1])
        if hi <= lo:
            return 0.0
        pts = np.concatenate(([lo], x[(x > lo) & (x < hi)], [hi]))
        vals = self.psd(pts)
        total = 0.0
        for a, b_, ya, yb in zip(pts[:-1], pts[1:], vals[:-1], vals[1:]):
            if ya > 0 and yb > 0:
                e = math.log(yb / ya) / math.log(b_ / a)
                if abs(e + 1.0) < 1e-12:
                    total += ya * a * math.log(b_ / a)
                else:
                    total += ya * a / (e + 1.0) * ((b_ / a) ** (e + 1.0) - 1.0)
            else:
                total += 0.5 * (ya + yb) * (b_ - a)
        return float(total)

    def to_dict(self) -> dict:
        """The table as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"form": "table", "wavenumber_rad_per_m": self.wavenumber.tolist(), "psd": self.values.tolist(),
                "quantity_unit": self.quantity_unit}


def _check_band(lo, hi):
    if not (lo >= 0 and hi >= lo):
        raise ValueError(f"the wavenumber band must satisfy 0 <= low <= high, got {lo}, {hi} rad/m")


# --- the spectrum object -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TrackSpectrum:
    """Spatial spectra of the lateral alignment and (optionally) the cross level of one track (SI units).

    All PSDs are one-sided.  Alignment is in m; the cross level in the unit of its component (rad for ERRI B176: the
    cross-level angle, see the module docstring).

    Attributes
    ----------
    name : str
    alignment : RationalPSD or TabulatedPSD
    cross_level : RationalPSD or TabulatedPSD or None
    source : str
        Where the spectrum comes from (standard, file).
    half_contact_distance_m : float or None
        b [m], half the distance between the contact points, where the cross level is an angle (ERRI: 0.75 m).
    """

    name: str
    alignment: object
    cross_level: object = None
    source: str = ""
    half_contact_distance_m: float | None = None

    def component(self, quantity: str = "alignment"):
        """The PSD component of ``quantity``.

        Parameters
        ----------
        quantity : {"alignment", "cross_level"}

        Returns
        -------
        RationalPSD or TabulatedPSD
        """
        if quantity not in QUANTITIES:
            raise ValueError(f"unknown quantity {quantity!r}; known: {', '.join(map(repr, QUANTITIES))}")
        comp = getattr(self, quantity)
        if comp is None:
            raise ValueError(f"the spectrum {self.name!r} has no {quantity} component")
        return comp

    def spatial_psd(self, Omega, quantity: str = "alignment") -> np.ndarray:
        """One-sided spatial PSD per rad/m.

        Parameters
        ----------
        Omega : array_like
            Wavenumber [rad/m].
        quantity : {"alignment", "cross_level"}

        Returns
        -------
        numpy.ndarray
            PSD [unit^2/(rad/m)] (m^2/(rad/m) for alignment; times ``IN_PER_M**3`` for in^2/(rad/in) at the
            wavenumber ``Omega * M_PER_IN`` rad/in).
        """
        return self.component(quantity).psd(Omega)

    def spatial_psd_per_cycle(self, n, quantity: str = "alignment") -> np.ndarray:
        """One-sided spatial PSD per cycle/m: 2 pi S(2 pi n).

        Parameters
        ----------
        n : array_like
            Spatial frequency [cycle/m] (1 / wavelength).
        quantity : {"alignment", "cross_level"}

        Returns
        -------
        numpy.ndarray
            PSD [unit^2/(cycle/m)].
        """
        n = np.asarray(n, dtype=float)
        return 2.0 * np.pi * self.spatial_psd(2.0 * np.pi * n, quantity)

    def temporal_psd(self, omega, speed_m_s: float, quantity: str = "alignment") -> np.ndarray:
        """One-sided temporal PSD per rad/s seen at a forward speed: S_t(omega) = S(omega / v) / v.

        Parameters
        ----------
        omega : array_like
            Angular frequency [rad/s].
        speed_m_s : float
            Forward speed v [m/s], > 0.
        quantity : {"alignment", "cross_level"}

        Returns
        -------
        numpy.ndarray
            PSD [unit^2/(rad/s)].
        """
        v = _positive(speed_m_s, "speed_m_s")
        return self.spatial_psd(np.asarray(omega, dtype=float) / v, quantity) / v

    def temporal_psd_hz(self, f_hz, speed_m_s: float, quantity: str = "alignment") -> np.ndarray:
        """One-sided temporal PSD per Hz at a forward speed: 2 pi S(2 pi f / v) / v.

        Parameters
        ----------
        f_hz : array_like
            Frequency [Hz].
        speed_m_s : float
            Forward speed [m/s], > 0.
        quantity : {"alignment", "cross_level"}

        Returns
        -------
        numpy.ndarray
            PSD [unit^2/Hz].
        """
        return 2.0 * np.pi * self.temporal_psd(2.0 * np.pi * np.asarray(f_hz, dtype=float), speed_m_s, quantity)

    def variance(self, wavelength_min_m: float = 0.0, wavelength_max_m: float = np.inf,
                 quantity: str = "alignment") -> float:
        """Variance of the irregularity over a wavelength band (closed form for ERRI, exact for tables).

        Parameters
        ----------
        wavelength_min_m, wavelength_max_m : float
            The band [m]: Omega from 2 pi / wavelength_max_m to 2 pi / wavelength_min_m.
        quantity : {"alignment", "cross_level"}

        Returns
        -------
        float
            Variance [unit^2].
        """
        if not (wavelength_max_m >= wavelength_min_m >= 0):
            raise ValueError(f"need 0 <= wavelength_min_m <= wavelength_max_m, got {wavelength_min_m}, "
                             f"{wavelength_max_m}")
        lo = 0.0 if np.isinf(wavelength_max_m) else 2 * np.pi / wavelength_max_m
        hi = np.inf if wavelength_min_m == 0 else 2 * np.pi / wavelength_min_m
        return self.component(quantity).variance(lo, hi)

    def rms(self, wavelength_min_m: float = 0.0, wavelength_max_m: float = np.inf,
            quantity: str = "alignment") -> float:
        """Square root of :meth:`variance`.

        Parameters
        ----------
        wavelength_min_m, wavelength_max_m : float
            The band [m].
        quantity : {"alignment", "cross_level"}

        Returns
        -------
        float
            rms [unit].
        """
        return math.sqrt(self.variance(wavelength_min_m, wavelength_max_m, quantity))

    def to_dict(self) -> dict:
        """Name, source and the components as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"name": self.name, "source": self.source, "one_sided": True, "per": "rad/m",
                "half_contact_distance_m": self.half_contact_distance_m,
                "alignment": self.alignment.to_dict(),
                "cross_level": None if self.cross_level is None else self.cross_level.to_dict()}


def erri_spectrum(level: str) -> TrackSpectrum:
    """The ERRI / ORE B176 alignment and cross-level spectra of one irregularity level.

    S_a and S_c as in the module docstring (one-sided, per rad/m); coefficients from ``railgen/data/erri_b176.csv``.

    Parameters
    ----------
    level : {"low", "high"}
        Irregularity level; anything else is a ValueError naming the known levels.

    Returns
    -------
    TrackSpectrum
        alignment [m], cross level as the cross-level angle [rad], b = 0.75 m.
    """
    p = erri_parameters(level)
    wc, wr, ws, b = p["Omega_c"], p["Omega_r"], p["Omega_s"], p["b"]
    alignment = RationalPSD(p["A_a"] * wc**2, 0, (wr, wc), "m")
    cross = RationalPSD(p["A_v"] / b**2 * wc**2, 1, (wr, wc, ws), "rad")
    return TrackSpectrum(f"ERRI B176 {level}", alignment, cross, "ORE B176 RP1 (1989), railgen/data/erri_b176.csv", b)


def cross_level_height(angle_rad, half_contact_distance_m: float = 0.75):
    """Rail height difference from the cross-level angle: dz = 2 b phi.

    Parameters
    ----------
    angle_rad : array_like
        Cross-level angle phi [rad].
    half_contact_distance_m : float
        b [m] (ERRI B176: 0.75 m).

    Returns
    -------
    numpy.ndarray
        dz [m].
    """
    return 2.0 * half_contact_distance_m * np.asarray(angle_rad, dtype=float)


def cross_level_angle(height_m, half_contact_distance_m: float = 0.75):
    """Cross-level angle from the rail height difference: phi = dz / (2 b).

    Parameters
    ----------
    height_m : array_like
        Height difference dz of the rails [m].
    half_contact_distance_m : float
        b [m] (ERRI B176: 0.75 m).

    Returns
    -------
    numpy.ndarray
        phi [rad].
    """
    return np.asarray(height_m, dtype=float) / (2.0 * half_contact_distance_m)


# --- user PSD tables ---------------------------------------------------------------------------------------------
def _data_lines(path: Path):
    """(line number, cells) of the non-empty, non-comment lines of a CSV file."""
    text = path.read_text()
    for number, line in enumerate(text.splitlines(), start=1):
        if line.strip() and not line.lstrip().startswith("#"):
            yield number, [c.strip() for c in next(csv.reader([line]))]


def _number(cell, path, line, column, fix):
    try:
        v = float(cell)
    except ValueError:
        raise ValueError(f"{path}: line {line}, column {column!r}: {cell!r} is not a number; {fix}") from None
    if not math.isfinite(v):
        raise ValueError(f"{path}: line {line}, column {column!r}: {cell!r} is not finite; {fix}")
    return v


def psd_table_spectrum(path, name: str | None = None) -> TrackSpectrum:
    """A track spectrum from a PSD table file (CSV), interpolated log-log.

    The file: optional ``#`` comment lines, a header, then one row per wavenumber.  The header's first column names
    the wavenumber and its unit, ``wavenumber_rad_per_m`` or ``wavenumber_cycle_per_m``; the other columns are
    one-sided PSDs per that unit, ``alignment_m2`` [m^2 per unit] and optionally ``cross_level_rad2`` (cross-level
    angle) or ``cross_level_m2`` (rail height difference).  Per cycle/m tables are converted to per rad/m
    (Omega = 2 pi n, S_Omega = S_n / (2 pi)).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.
    name : str, optional
        Name of the spectrum (default: the file name).

    Returns
    -------
    TrackSpectrum
        With :class:`TabulatedPSD` components (zero outside the table's range).

    Raises
    ------
    ValueError
        A malformed header, fewer than 2 rows, a non-numeric cell, a non-positive or non-increasing wavenumber or a
        negative PSD, naming the file, the line and the fix.
    """
    path = Path(path)
    lines = list(_data_lines(path))
    if not lines:
        raise ValueError(f"{path}: no header; the first line must be e.g. 'wavenumber_rad_per_m,alignment_m2'")
    head_line, head = lines[0]
    known = ", ".join(_PSD_HEADERS)
    if head[0] not in _WAVENUMBER_HEADERS:
        raise ValueError(f"{path}: line {head_line}: the first column is {head[0]!r}; name it "
                         f"'wavenumber_rad_per_m' or 'wavenumber_cycle_per_m' (the unit of the wavenumber)")
    cols = head[1:]
    if not cols:
        raise ValueError(f"{path}: line {head_line}: no PSD column; add one of {known}")
    for c in cols:
        if c not in _PSD_HEADERS:
            raise ValueError(f"{path}: line {head_line}: unknown column {c!r}; PSD columns are {known}")
    quantities = [_PSD_HEADERS[c][0] for c in cols]
    if len(set(quantities)) != len(quantities) or len(set(cols)) != len(cols):
        raise ValueError(f"{path}: line {head_line}: a quantity appears twice ({', '.join(cols)}); keep one column "
                         f"per quantity")
    if "alignment" not in quantities:
        raise ValueError(f"{path}: line {head_line}: no 'alignment_m2' column; add the alignment PSD")
    body = lines[1:]
    if len(body) < 2:
        raise ValueError(f"{path}: {len(body)} data row(s); a PSD table needs at least 2 rows to interpolate")
    scale = _WAVENUMBER_HEADERS[head[0]]
    W, data = [], {c: [] for c in cols}
    for line, cells in body:
        if len(cells) != len(head):
            raise ValueError(f"{path}: line {line}: {len(cells)} cells for {len(head)} columns ({','.join(head)}); "
                             f"give every row one value per column")
        w = _number(cells[0], path, line, head[0], "give the wavenumber as a number")
        if w <= 0:
            raise ValueError(f"{path}: line {line}: wavenumber {w} is not positive; wavenumbers must be > 0 (drop "
                             f"the zero-frequency row)")
        if W and w * scale <= W[-1]:
            raise ValueError(f"{path}: line {line}: wavenumber {w} does not increase (previous "
                             f"{W[-1] / scale}); sort the rows by increasing wavenumber and remove duplicates")
        W.append(w * scale)
        for c, cell in zip(cols, cells[1:]):
            s = _number(cell, path, line, c, "give the PSD as a number")
            if s < 0:
                raise ValueError(f"{path}: line {line}, column {c!r}: PSD {s} is negative; a PSD is >= 0 (check "
                                 f"the sign or the column)")
            data[c].append(s / scale)
    W = np.asarray(W)
    comps = {}
    for c in cols:
        q, unit = _PSD_HEADERS[c]
        comps[q] = TabulatedPSD(W, np.asarray(data[c]), unit)
    return TrackSpectrum(name or path.name, comps["alignment"], comps.get("cross_level"), str(path), None)


# --- measured track geometry -------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SpatialPSDEstimate:
    """A Welch estimate of a one-sided spatial PSD per rad/m (SI units).

    Attributes
    ----------
    wavenumber : numpy.ndarray
        Omega [rad/m] (the zero-frequency bin excluded).
    psd : numpy.ndarray
        PSD [unit^2/(rad/m)].
    quantity : str
    unit : str
        Unit of the quantity.
    segment_m : float
        Length of the Welch segments [m].
    n_segments : int
        Number of (50 % overlapping) segments averaged.
    """

    wavenumber: np.ndarray
    psd: np.ndarray
    quantity: str
    unit: str
    segment_m: float
    n_segments: int

    def to_dict(self) -> dict:
        """Arrays as lists.

        Returns
        -------
        dict
        """
        return {"wavenumber_rad_per_m": self.wavenumber.tolist(), "psd": self.psd.tolist(), "one_sided": True,
                "quantity": self.quantity, "unit": f"{self.unit}^2/(rad/m)", "segment_m": self.segment_m,
                "n_segments": self.n_segments}


@dataclass(frozen=True, eq=False)
class MeasuredTrack:
    """Measured track geometry: alignment and cross level against distance (SI units).

    Attributes
    ----------
    distance_m : numpy.ndarray
        Strictly increasing distance [m].
    alignment_m : numpy.ndarray
        Lateral alignment [m].
    cross_level_m : numpy.ndarray
        Cross level, the height difference of the rails [m] (:func:`cross_level_angle` gives the angle).
    source : str
        The file read.
    """

    distance_m: np.ndarray
    alignment_m: np.ndarray
    cross_level_m: np.ndarray
    source: str = ""

    @property
    def uniform(self) -> bool:
        """True when the distances are equally spaced (to 1e-6 of the mean step)."""
        d = np.diff(self.distance_m)
        return bool(np.all(np.abs(d - d.mean()) <= 1e-6 * d.mean()))

    def resample(self, dx_m: float) -> "MeasuredTrack":
        """The traces linearly interpolated on a uniform grid from the first distance, step ``dx_m``.

        Parameters
        ----------
        dx_m : float
            Spacing [m], > 0.

        Returns
        -------
        MeasuredTrack
            Uniformly sampled copy (up to the last measured distance).
        """
        dx = _positive(dx_m, "dx_m")
        x0, x1 = self.distance_m[0], self.distance_m[-1]
        grid = x0 + dx * np.arange(int(np.floor((x1 - x0) / dx + 1e-9)) + 1)
        return MeasuredTrack(grid, np.interp(grid, self.distance_m, self.alignment_m),
                             np.interp(grid, self.distance_m, self.cross_level_m), self.source)

    def psd(self, quantity: str = "alignment", dx_m: float | None = None,
            segment_m: float | None = None) -> SpatialPSDEstimate:
        """Welch estimate of the one-sided spatial PSD per rad/m (Hann window, 50 % overlap, mean removed).

        Parameters
        ----------
        quantity : {"alignment", "cross_level"}
            The trace (cross level as the rail height difference, m).
        dx_m : float, optional
            Resampling step [m]; default the median spacing (non-uniform traces are resampled first).
        segment_m : float, optional
            Welch segment length [m]; default the largest power-of-two number of samples not above an eighth of the
            record (a railgen choice: about 15 averaged segments, not a standard's value).

        Returns
        -------
        SpatialPSDEstimate
        """
        from scipy import signal
        if quantity not in QUANTITIES:
            raise ValueError(f"unknown quantity {quantity!r}; known: {', '.join(map(repr, QUANTITIES))}")
        dx = float(np.median(np.diff(self.distance_m))) if dx_m is None else _positive(dx_m, "dx_m")
        track = self if (self.uniform and dx_m is None) else self.resample(dx)
        y = track.alignment_m if quantity == "alignment" else track.cross_level_m
        n = len(y)
        if segment_m is None:
            nper = max(8, 2 ** int(np.floor(np.log2(max(n // 8, 8)))))
        else:
            nper = int(round(_positive(segment_m, "segment_m") / dx))
        nper = min(nper, n)
        f, S = signal.welch(y, fs=1.0 / dx, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")
        keep = f > 0
        n_seg = 1 + (n - nper) // (nper - nper // 2)
        return SpatialPSDEstimate(2 * np.pi * f[keep], S[keep] / (2 * np.pi), quantity, "m", nper * dx, n_seg)

    def spectrum(self, dx_m: float | None = None, segment_m: float | None = None) -> TrackSpectrum:
        """The Welch estimates of both traces as a tabulated :class:`TrackSpectrum` (cross level in m).

        Parameters
        ----------
        dx_m, segment_m : float, optional
            As for :meth:`psd`.

        Returns
        -------
        TrackSpectrum
        """
        a = self.psd("alignment", dx_m, segment_m)
        c = self.psd("cross_level", dx_m, segment_m)
        return TrackSpectrum(f"Welch estimate of {self.source or 'measured track'}",
                             TabulatedPSD(a.wavenumber, a.psd, "m"), TabulatedPSD(c.wavenumber, c.psd, "m"),
                             self.source, None)

    def to_dict(self) -> dict:
        """Traces as lists.

        Returns
        -------
        dict
        """
        return {"distance_m": self.distance_m.tolist(), "alignment_m": self.alignment_m.tolist(),
                "cross_level_m": self.cross_level_m.tolist(), "source": self.source}


def measured_track(path) -> MeasuredTrack:
    """Read measured track geometry from a CSV file: ``distance_m,alignment_m,cross_level_m`` (SI units).

    Optional ``#`` comment lines, then that header (the three names, in any order), then one row per point.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    MeasuredTrack

    Raises
    ------
    ValueError
        A wrong header, fewer than 2 rows, a non-numeric cell or a distance that does not increase, naming the
        file and the line.
    """
    path = Path(path)
    lines = list(_data_lines(path))
    need = ",".join(_MEASURED_HEADER)
    if not lines:
        raise ValueError(f"{path}: no header; the first line must be {need!r}")
    head_line, head = lines[0]
    if sorted(head) != sorted(_MEASURED_HEADER):
        raise ValueError(f"{path}: line {head_line}: header {','.join(head)!r}; it must name the columns {need!r} "
                         f"(SI units: metres)")
    body = lines[1:]
    if len(body) < 2:
        raise ValueError(f"{path}: {len(body)} data row(s); a measured track needs at least 2 rows")
    cols = {name: [] for name in head}
    for line, cells in body:
        if len(cells) != len(head):
            raise ValueError(f"{path}: line {line}: {len(cells)} cells for 3 columns; give every row "
                             f"distance, alignment and cross level")
        for name, cell in zip(head, cells):
            cols[name].append(_number(cell, path, line, name, "give the value in metres as a number"))
        d = cols["distance_m"]
        if len(d) > 1 and d[-1] <= d[-2]:
            raise ValueError(f"{path}: line {line}: distance {d[-1]} m is not greater than the previous {d[-2]} m; "
                             f"distances must be strictly increasing (sort the rows, remove duplicates)")
    return MeasuredTrack(np.asarray(cols["distance_m"]), np.asarray(cols["alignment_m"]),
                         np.asarray(cols["cross_level_m"]), str(path))


# --- synthesis ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class TrackRealization:
    """One realization of a track spectrum on a uniform grid from x = 0 (SI units; periodic with period length_m).

    Attributes
    ----------
    distance_m : numpy.ndarray
        x = k dx [m].
    alignment : numpy.ndarray
        Alignment [m].
    cross_level : numpy.ndarray or None
        Cross level in the unit of the spectrum's component (rad for ERRI: the angle; :func:`cross_level_height`).
    dx_m, length_m : float
    seed : int
    method : str
        "gaussian" or "random_phase".
    wavenumber_band : tuple of float
        The first and last wavenumber synthesized [rad/m].
    spectrum : str
        Name of the spectrum.
    """

    distance_m: np.ndarray
    alignment: np.ndarray
    cross_level: np.ndarray | None
    dx_m: float
    length_m: float
    seed: int
    method: str
    wavenumber_band: tuple
    spectrum: str = ""

    def to_dict(self) -> dict:
        """Traces as lists with the synthesis settings.

        Returns
        -------
        dict
        """
        return {"distance_m": self.distance_m.tolist(), "alignment_m": self.alignment.tolist(),
                "cross_level": None if self.cross_level is None else self.cross_level.tolist(),
                "dx_m": self.dx_m, "length_m": self.length_m, "seed": self.seed, "method": self.method,
                "wavenumber_band_rad_per_m": list(self.wavenumber_band), "spectrum": self.spectrum}


_SYNTHESIS_METHODS = ("gaussian", "random_phase")


def synthesize(spectrum: TrackSpectrum, length_m: float, dx_m: float, seed: int, *, method: str = "gaussian",
               wavelength_min_m: float | None = None, wavelength_max_m: float | None = None) -> TrackRealization:
    """A realization of the alignment (and cross level) by a sum of cosines on the FFT grid (inverse real FFT).

    n = round(length_m / dx_m) points, Omega_k = 2 pi k / (n dx), dOmega = 2 pi / (n dx); components k = 1 .. n/2 - 1
    (no mean, no Nyquist term), restricted to the wavelength band if given.  The random numbers come from
    ``numpy.random.default_rng(seed)``, alignment first, then cross level (independent: ERRI gives no cross
    spectrum), so the same seed gives identical arrays.

    Parameters
    ----------
    spectrum : TrackSpectrum
        One-sided spatial spectra per rad/m.
    length_m : float
        Length of the realization [m] (its period).
    dx_m : float
        Spacing [m]; the shortest wavelength synthesized is 2 dx_m (raised by ``wavelength_min_m``).
    seed : int
        Seed of the random phases (and amplitudes).
    method : {"gaussian", "random_phase"}
        Complex normal coefficients (a Gaussian process; E[A_k^2] = 2 S dOmega), or fixed amplitudes
        sqrt(2 S dOmega) with uniform phases (the sample spectrum is exact).
    wavelength_min_m, wavelength_max_m : float, optional
        Synthesize only this wavelength band [m].

    Returns
    -------
    TrackRealization
    """
    L, dx = _positive(length_m, "length_m"), _positive(dx_m, "dx_m")
    if method not in _SYNTHESIS_METHODS:
        raise ValueError(f"unknown method {method!r}; known: {', '.join(map(repr, _SYNTHESIS_METHODS))}")
    n = int(round(L / dx))
    if n < 4:
        raise ValueError(f"length_m / dx_m = {L / dx:.3g}: need at least 4 points")
    k = np.arange(n // 2 + 1)
    dW = 2 * np.pi / (n * dx)
    W = k * dW
    keep = (k > 0) & (k < n / 2)
    if wavelength_min_m is not None:
        keep &= W <= 2 * np.pi / _positive(wavelength_min_m, "wavelength_min_m") * (1 + 1e-12)
    if wavelength_max_m is not None:
        keep &= W >= 2 * np.pi / _positive(wavelength_max_m, "wavelength_max_m") * (1 - 1e-12)
    if not np.any(keep):
        raise ValueError("no Fourier component falls in the requested wavelength band; lengthen the realization or "
                         "widen the band")
    rng = np.random.default_rng(seed)

    def one(component):
        S = np.where(keep, component.psd(W), 0.0)
        amp = np.sqrt(S * dW)
        if method == "gaussian":
            g = rng.standard_normal(len(W)) + 1j * rng.standard_normal(len(W))
            c = amp * g
        else:
            c = np.sqrt(2.0) * amp * np.exp(1j * rng.uniform(0.0, 2 * np.pi, len(W)))
        c[~keep] = 0.0
        return np.fft.irfft(c * (n / 2.0), n)

    y = one(spectrum.alignment)
    cross = None if spectrum.cross_level is None else one(spectrum.cross_level)
    band = (float(W[keep][0]), float(W[keep][-1]))
    return TrackRealization(np.arange(n) * dx, y, cross, dx, n * dx, seed, method, band, spectrum.name)
