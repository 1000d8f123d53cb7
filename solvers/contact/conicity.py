"""Equivalent conicity by EN 15302 (2008+A1:2010), Annex B: integration of the nonlinear kinematic equation.

The kinematic (Klingel) motion of a free wheelset with a rolling-radius difference Delta r(y) = r_L - r_R is

    d^2 y / dx^2 = - Delta r(y) / (2 e r0)                                          (Annex B, step c)

(x the distance run, e half the distance between the contact points, r0 the nominal rolling radius); for a cone,
Delta r = 2 lambda y, it is Klingel's oscillation of wavelength 2 pi sqrt(e r0 / lambda).  Multiplied by dy/dx and
integrated once (steps b, d, e),

    (dy/dx)^2 = (S - s(y)) / (e r0),        s(y) = integral of Delta r dy,

so the wheelset oscillates between two turning points y1 < y2 with s(y1) = s(y2) = S inside the potential well of s,
and half a wavelength is sqrt(e r0) * integral_{y1}^{y2} dy / sqrt(S - s(y)).  The equivalent conicity is the
conicity of the cone with the same wavelength (step f, Klingel's formula):

    tan gamma_e = e r0 (2 pi / lambda)^2 = pi^2 / (integral_{y1}^{y2} dy / sqrt(S - s(y)))^2,

independent of e and r0.  The amplitude of an oscillation is half its peak-to-peak, (y2 - y1) / 2.  This is also the
standard's treatment of an offset (asymmetric) oscillation: for unequal wheel radii (E5-E8) or different wheels
(E9) the well of s lies where Delta r changes sign, away from y = 0, and the oscillation is centred there,
(y1 + y2) / 2, not on the track centre line.  A Delta r that is zero over an interval (wheel I, E4) has a flat well:
oscillations inside it have an infinite wavelength and zero equivalent conicity.

Numerics: Delta r is interpolated linearly between its samples (the standard's 0.1 mm grid), so s is piecewise
quadratic and the turning points are exact roots; the integral is taken with the substitution
y = y1 + (y2 - y1)(1 - cos theta)/2, which removes the inverse square-root singularities at the turning points, and
Gauss-Legendre quadrature on every grid interval.  With the EN 15302 reference functions (Annex E) this reproduces
the reference conicities of Annex F to 0.001 (E5 to 0.007) wherever the functions reach the amplitude.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["EquivalentConicity", "ConicityReport", "equivalent_conicity", "conicity_report",
           "DEFAULT_AMPLITUDES_MM"]

#: the amplitudes of EN 15302 Annex F: 1 to 7.5 mm by 0.1 mm
DEFAULT_AMPLITUDES_MM = np.round(np.arange(1.0, 7.5 + 1e-9, 0.1), 10)
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)


@dataclass(frozen=True)
class EquivalentConicity:
    """Equivalent conicity against the amplitude of the kinematic oscillation.

    Attributes
    ----------
    amplitude_mm : numpy.ndarray
        Half the peak-to-peak lateral displacement of the oscillation [mm].
    equivalent_conicity : numpy.ndarray
        tan(gamma_e) (NaN for amplitudes beyond the Delta r function's range, with ``out_of_range="nan"``).
    wavelength_mm : numpy.ndarray
        Wavelength of the kinematic oscillation [mm] (inf where the conicity is 0).
    y_min_mm, y_max_mm : numpy.ndarray
        Turning points of the oscillation [mm].
    centre_mm : numpy.ndarray
        (y_min + y_max) / 2 [mm]: the oscillation's centre (offset from 0 for asymmetric cases).
    inputs : dict
        r0, e and the range of the Delta r function.
    """

    amplitude_mm: np.ndarray
    equivalent_conicity: np.ndarray
    wavelength_mm: np.ndarray
    y_min_mm: np.ndarray
    y_max_mm: np.ndarray
    centre_mm: np.ndarray
    inputs: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """Arrays as lists (non-finite values as None) and the inputs."""
        keys = ("amplitude_mm", "equivalent_conicity", "wavelength_mm", "y_min_mm", "y_max_mm", "centre_mm")
        return {**{k: _jsonable(getattr(self, k)) for k in keys}, "inputs": dict(self.inputs)}

    def at(self, amplitude_mm: float) -> float:
        """The equivalent conicity at one of the computed amplitudes (e.g. 3 mm, EN 14363)."""
        i = np.nonzero(np.isclose(self.amplitude_mm, amplitude_mm, atol=1e-9))[0]
        if len(i) == 0:
            raise ValueError(f"amplitude {amplitude_mm} mm was not computed; computed: "
                             f"{self.amplitude_mm.min():g}..{self.amplitude_mm.max():g} mm")
        return float(self.equivalent_conicity[i[0]])


def _jsonable(a) -> list:
    return [float(v) if math.isfinite(v) else None for v in np.asarray(a, float).ravel()]


def _potential(y: np.ndarray, dr: np.ndarray) -> np.ndarray:
    """s(y) = integral of Delta r dy, exact for the linearly interpolated Delta r (s = 0 at the first sample)."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (dr[1:] + dr[:-1]) * np.diff(y))])


def _s_at(y, dr, s, x):
    """s at points x (piecewise quadratic)."""
    k = np.clip(np.searchsorted(y, x) - 1, 0, len(y) - 2)
    t = x - y[k]
    m = (dr[k + 1] - dr[k]) / (y[k + 1] - y[k])
    return s[k] + dr[k] * t + 0.5 * m * t * t


def _segment_root(y, dr, s, a: int, S: float, want_last: bool) -> float:
    """The root of s(x) = S in [y[a], y[a+1]] (the first, or the last with ``want_last``), numerically stable."""
    h = y[a + 1] - y[a]
    c2 = 0.5 * (dr[a + 1] - dr[a]) / h
    c1 = dr[a]
    c0 = s[a] - S
    disc = max(c1 * c1 - 4.0 * c2 * c0, 0.0)
    q = -0.5 * (c1 + math.copysign(math.sqrt(disc), c1))
    roots = []
    if q != 0.0:
        roots.append(c0 / q)
    if c2 != 0.0:
        roots.append(q / c2)
    roots = [min(max(t, 0.0), h) for t in roots if -1e-9 * h <= t <= h * (1 + 1e-9)]
    if not roots:
        return float(y[a + 1] if not want_last else y[a])
    return float(y[a] + (max(roots) if want_last else min(roots)))


class _Well:
    """The potential well of s about its minimum: turning points for an energy level S."""

    def __init__(self, y, dr):
        self.y, self.dr = y, dr
        self.s = _potential(y, dr)
        self.ic = int(np.argmin(self.s))
        n = len(y)
        if self.ic in (0, n - 1):
            raise ValueError("the Delta r function does not change sign from negative to positive in its range "
                             f"({y[0]:g}..{y[-1]:g} mm): there is no kinematic oscillation (no potential well)")
        # running maxima of s from the bottom outwards: the first sample at or above a level S
        self.right = np.maximum.accumulate(self.s[self.ic:])
        self.left = np.maximum.accumulate(self.s[self.ic::-1])
        self.S_max = float(min(self.right[-1], self.left[-1]))

    def turning_points(self, S: float) -> tuple[float, float]:
        y, dr, s, ic = self.y, self.dr, self.s, self.ic
        j = int(np.searchsorted(self.right, S, side="left"))        # s[ic + j] >= S, first such j
        j = min(max(j, 1), len(self.right) - 1)
        y2 = _segment_root(y, dr, s, ic + j - 1, S, want_last=False)
        i = int(np.searchsorted(self.left, S, side="left"))
        i = min(max(i, 1), len(self.left) - 1)
        y1 = _segment_root(y, dr, s, ic - i, S, want_last=True)
        return y1, y2

    def integral(self, y1: float, y2: float, S: float) -> float:
        """integral_{y1}^{y2} dy / sqrt(S - s(y)) (inf if s reaches S inside)."""
        y, dr, s = self.y, self.dr, self.s
        span = y2 - y1
        if span <= 0:
            return math.inf
        nodes = y[(y > y1 + 1e-6) & (y < y2 - 1e-6)]
        edges = np.concatenate([[0.0], np.arccos(np.clip(1.0 - 2.0 * (nodes - y1) / span, -1.0, 1.0)), [math.pi]])
        a, b = edges[:-1], edges[1:]
        th = 0.5 * (b - a)[:, None] * _GL_NODES[None, :] + 0.5 * (a + b)[:, None]
        w = 0.5 * (b - a)[:, None] * _GL_WEIGHTS[None, :]
        x = y1 + span * (1.0 - np.cos(th)) / 2.0
        q = S - _s_at(y, dr, s, x)
        if np.any(q <= 0.0):
            return math.inf
        return float(np.sum(w * (span / 2.0) * np.sin(th) / np.sqrt(q)))


def equivalent_conicity(y_mm, delta_r_mm, amplitudes_mm=DEFAULT_AMPLITUDES_MM, r0_mm: float = 460.0,
                        e_mm: float = 750.0, *, out_of_range: str = "raise") -> EquivalentConicity:
    """Equivalent conicity of a Delta r function by EN 15302 Annex B (integration of the nonlinear equation).

    The oscillation of every amplitude is the kinematic motion y'' = -Delta r(y) / (2 e r0) between two turning
    points of equal s(y) = integral Delta r dy, centred in the well of s (offset from 0 for asymmetric pairs); its
    wavelength converted with Klingel's formula gives tan(gamma_e) (see the module docstring).

    Parameters
    ----------
    y_mm : array_like
        Lateral displacements [mm], strictly increasing (EN 15302 samples every 0.1 mm).
    delta_r_mm : array_like
        Rolling-radius difference r_L - r_R at ``y_mm`` [mm], with y positive towards the left wheel (the mirror
        image, y and Delta r both towards the right wheel, gives the same conicity).
    amplitudes_mm : array_like
        Amplitudes (half peak-to-peak) [mm]; default 1-7.5 mm by 0.1 mm (Annex F).
    r0_mm : float
        Nominal rolling radius [mm] (only the wavelength depends on it).
    e_mm : float
        Half the distance between the contact points [mm] (only the wavelength depends on it).
    out_of_range : {"raise", "nan"}
        An amplitude the function's range cannot hold (a turning point beyond the data): raise a ValueError naming
        the largest reachable amplitude, or return NaN for it.

    Returns
    -------
    EquivalentConicity

    Raises
    ------
    ValueError
        Bad input (lengths, non-increasing y, non-finite values, no sign change of Delta r) or, with
        ``out_of_range="raise"``, an amplitude beyond the range.
    """
    y = np.asarray(y_mm, dtype=float).ravel()
    dr = np.asarray(delta_r_mm, dtype=float).ravel()
    amps = np.atleast_1d(np.asarray(amplitudes_mm, dtype=float)).ravel()
    if out_of_range not in ("raise", "nan"):
        raise ValueError(f"out_of_range {out_of_range!r}: use 'raise' or 'nan'")
    if y.shape != dr.shape or len(y) < 3:
        raise ValueError(f"y_mm and delta_r_mm must be equally long arrays of at least 3 samples "
                         f"({len(y)} and {len(dr)})")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(dr)) and np.all(np.isfinite(amps))):
        raise ValueError("y_mm, delta_r_mm and amplitudes_mm must be finite")
    if np.any(np.diff(y) <= 0):
        raise ValueError("y_mm must be strictly increasing")
    if np.any(amps <= 0):
        raise ValueError("amplitudes must be positive")
    if not (r0_mm > 0 and e_mm > 0):
        raise ValueError("r0_mm and e_mm must be positive")
    well = _Well(y, dr)
    y1m, y2m = well.turning_points(well.S_max)
    a_max = 0.5 * (y2m - y1m)
    if out_of_range == "raise" and np.any(amps > a_max + 1e-9):
        raise ValueError(f"amplitude {amps.max():g} mm is beyond the reach of the Delta r function "
                         f"({y[0]:g}..{y[-1]:g} mm, centred at {y[well.ic]:g} mm): its largest oscillation has an "
                         f"amplitude of {a_max:.3f} mm; give Delta r over a wider range or use out_of_range='nan'")
    s0 = float(well.s[well.ic])
    n = len(amps)
    gam = np.full(n, np.nan)
    lam = np.full(n, np.nan)
    y1s = np.full(n, np.nan)
    y2s = np.full(n, np.nan)
    for k, A in enumerate(amps):
        if A > a_max + 1e-9:
            continue
        lo, hi = s0, well.S_max
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            t1, t2 = well.turning_points(mid)
            if 0.5 * (t2 - t1) < A:
                lo = mid
            else:
                hi = mid
        S = hi
        t1, t2 = well.turning_points(S)
        integral = well.integral(t1, t2, S)
        gam[k] = 0.0 if math.isinf(integral) else math.pi ** 2 / integral ** 2
        lam[k] = 2.0 * math.sqrt(e_mm * r0_mm) * integral
        y1s[k], y2s[k] = t1, t2
    return EquivalentConicity(amplitude_mm=amps, equivalent_conicity=gam, wavelength_mm=lam, y_min_mm=y1s,
                              y_max_mm=y2s, centre_mm=0.5 * (y1s + y2s),
                              inputs={"r0_mm": float(r0_mm), "e_mm": float(e_mm), "y_range_mm": [y[0], y[-1]],
                                      "largest_amplitude_mm": float(a_max),
                                      "method": "EN 15302 Annex B: integration of the nonlinear kinematic equation"})


# --- from profiles -------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ConicityReport:
    """Delta r function and equivalent conicity of a wheelset on a track (EN 15302).

    Attributes
    ----------
    y_mm : numpy.ndarray
        Lateral displacements [mm], positive to the left, on a regular grid within the range of rigid contact.
    delta_r : numpy.ndarray
        r_L - r_R [mm].
    amplitude_mm, equivalent_conicity, wavelength_mm : numpy.ndarray
        The conicity function (:class:`EquivalentConicity`).
    y_range_mm : tuple of float
        The range of rigid contact the Delta r function covers.
    conicity : EquivalentConicity
    inputs : dict
    """

    y_mm: np.ndarray
    delta_r: np.ndarray
    amplitude_mm: np.ndarray
    equivalent_conicity: np.ndarray
    wavelength_mm: np.ndarray
    y_range_mm: tuple
    conicity: EquivalentConicity = field(repr=False)
    inputs: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready: ``y_mm``, ``delta_r``, ``amplitude_mm``, ``equivalent_conicity``, ``wavelength_mm``,
        ``y_range_mm``, ``centre_mm`` and ``inputs`` (non-finite values as None)."""
        return {"y_mm": _jsonable(self.y_mm), "delta_r": _jsonable(self.delta_r),
                "amplitude_mm": _jsonable(self.amplitude_mm),
                "equivalent_conicity": _jsonable(self.equivalent_conicity),
                "wavelength_mm": _jsonable(self.wavelength_mm), "centre_mm": _jsonable(self.conicity.centre_mm),
                "y_range_mm": list(self.y_range_mm), "inputs": dict(self.inputs)}

    def plot(self, axes=None):
        """Delta r against y and the equivalent conicity against the amplitude.

        Drawn by :func:`railgen.plots.plot_conicity` (through :func:`railgen.solvers._plotting.face_plot`).

        Parameters
        ----------
        axes : pair of matplotlib.axes.Axes, optional
            Drawn into (default: a new figure's).

        Returns
        -------
        numpy.ndarray of matplotlib.axes.Axes
        """
        from .._plotting import face_plot
        return face_plot("plot_conicity", self, axes=axes)


def conicity_report(wheel, rail, gauge_mm: float = 1435.0, rolling_radius_mm=460.0, *, wheel_right=None,
                    amplitudes_mm=DEFAULT_AMPLITUDES_MM, y_step_mm: float = 0.1, e_mm: float | None = None,
                    include_roll: bool = False, limit: str = "flange_tip", out_of_range: str = "nan",
                    **options) -> ConicityReport:
    """Delta r function of a profile pair and its equivalent conicity (EN 15302).

    Delta r is computed by :func:`railgen.solvers.contact.profile_contact.contact_geometry` on a ``y_step_mm`` grid over the
    range of rigid contact (``limit="flange_tip"``: until a contact passes a flange tip, so the flange may be
    climbed; offset oscillations of 7.5 mm, E5-E9, reach beyond the steepest flange point), at most
    +-(2 max(amplitude) + 3 mm), and converted by :func:`equivalent_conicity`.  The defaults are EN 15302's
    reference procedure: the roll is neglected in the contact search, which reproduces the standard's Annex E
    functions.

    Parameters
    ----------
    wheel : str, os.PathLike or Profile
        The (left) wheel profile, both wheels unless ``wheel_right`` is given.
    rail : str, os.PathLike or Profile
        The rail profile (both rails).
    gauge_mm : float
        Track gauge [mm] between the gauge points (14 mm below the rails' datum).
    rolling_radius_mm : float or (float, float)
        Nominal rolling radius, or (left, right) for unequal diameters [mm].
    wheel_right : str, os.PathLike or Profile, optional
        A different right wheel (EN 15302 case E9).
    amplitudes_mm : array_like
        Amplitudes of the conicity function (default 1-7.5 mm by 0.1 mm).
    y_step_mm : float
        Step of the Delta r function [mm] (0.1 as in the standard).
    e_mm : float, optional
        Half the distance between the contact points for the wavelength (default half the taping-line distance).
    include_roll : bool
        Contact search of a rigid wheelset with roll (True) or with the roll neglected (False, the standard's).
    limit : {"flange_tip", "flange_climb"}
        What ends the Delta r function's range: a contact passing a flange tip (derailment) or the steepest point
        of a flange (flange climb).
    out_of_range : {"nan", "raise"}
        Amplitudes the range cannot hold: NaN or an error.
    **options
        Further options of :func:`railgen.solvers.contact.profile_contact.contact_geometry` (``rail_inclination``,
        ``taping_line_distance_mm``, ``gauge_datum``, ...).

    Returns
    -------
    ConicityReport

    Raises
    ------
    ValueError
        (:class:`railgen.solvers.contact.profile_contact.ProfileError` for the profiles) bad files, profiles that never
        touch, or amplitudes out of range with ``out_of_range="raise"``.
    """
    from .profile_contact import _range, _result, _setup

    step = float(y_step_mm)
    if not 0.005 <= step <= 1.0:
        raise ValueError(f"y_step_mm {y_step_mm!r}: use 0.005-1 mm")
    st = _setup(wheel, rail, wheel_right=wheel_right, gauge_mm=gauge_mm, rolling_radius_mm=rolling_radius_mm,
                include_roll=include_roll, limit=limit, **options)
    amps = np.atleast_1d(np.asarray(amplitudes_mm, dtype=float))
    reach = 2.0 * float(np.max(amps)) + 3.0 if len(amps) else 10.0
    lo, hi = _range(st, y_search=reach)
    k0, k1 = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
    y = np.round(np.arange(k0, k1 + 1) * step, 10)
    geo = _result(st, y)
    e = st.tl / 2.0 if e_mm is None else float(e_mm)
    r0 = 0.5 * (st.wheels[0].r0 + st.wheels[1].r0)
    con = equivalent_conicity(y, geo.delta_r, amplitudes_mm, r0_mm=r0, e_mm=e, out_of_range=out_of_range)
    inputs = {**st.inputs, "y_step_mm": step, "e_mm": e, "r0_mm": r0,
              "method": con.inputs["method"], "largest_amplitude_mm": con.inputs["largest_amplitude_mm"]}
    return ConicityReport(y_mm=y, delta_r=geo.delta_r, amplitude_mm=con.amplitude_mm,
                          equivalent_conicity=con.equivalent_conicity, wavelength_mm=con.wavelength_mm,
                          y_range_mm=(lo, hi), conicity=con, inputs=inputs)
