"""Ride comfort: the EN 12299 frequency weightings and comfort index N_MV, and Sperling's ride index Wz (SI units).

Units: SI throughout -- accelerations in m/s^2, frequencies in Hz, time in s; PSDs are ONE-SIDED per Hz
[(m/s^2)^2/Hz].  railgen reports accelerations in g: multiply by :data:`STANDARD_GRAVITY` (9.80665 m/s^2 per g) to
get m/s^2; an acceleration in in/s^2 times :data:`M_PER_IN` is in m/s^2 (railgen's g of 386.4 in/s^2 is 9.8146
m/s^2, 0.08 % above the standard gravity: convert from g with STANDARD_GRAVITY, from in/s^2 with M_PER_IN).

EN 12299 (2009) weightings, as products of second-order sections in s = j 2 pi f, omega_i = 2 pi f_i::

    band limiting    H_h = s^2 / (s^2 + omega_1 s / Q_1 + omega_1^2)         (high pass, f1)
                     H_l = omega_2^2 / (s^2 + omega_2 s / Q_1 + omega_2^2)    (low pass, f2)
    a-v transition   H_t = (1 + s / omega_3) / (1 + s / (Q_2 omega_4) + s^2 / omega_4^2)
    upward step      H_s = K (1 + s / (Q_3 omega_5) + s^2 / omega_5^2) / (1 + s / (Q_4 omega_6) + s^2 / omega_6^2)

with (Hz and -): Wb (vertical) f1 0.4, f2 100, Q1 1/sqrt 2, f3 16, f4 16, Q2 0.63, f5 2.5, f6 4, Q3 0.8, Q4 0.8,
K 0.4; Wc (seat back) f3 = f4 = 8, Q2 0.63, K 1, no step; Wd (horizontal) f3 = f4 = 2, Q2 0.63, K 1, no step.
Source of the numbers: the standard itself was not accessible; they are those of the public EN 12299 implementation
comfpy (filters.py, citing EN 12299:2009) and, for Wc and Wd, identical to ISO 2631-1:1997's (the public
whole_body_filter.m, and ISO 2631-1 Table 3's tabulated Wd, which these formulas reproduce to 0.4 % at the exact
one-third-octave frequencies 10^(k/10) Hz).  No second source of the Wb constants and no tabulated Wb was found.

Comfort index, standard method (EN 12299): N_MV = 6 sqrt((a_XP95^Wd)^2 + (a_YP95^Wd)^2 + (a_ZP95^Wb)^2), a_P95 the
95th percentile of the rms values of the weighted floor acceleration over consecutive 5 s blocks (the standard takes
60 blocks, 5 min).  The lateral part is 6 a_YP95^Wd.  From a PSD the 5-s rms values are not available; for a
stationary Gaussian process the 5-s mean square is close to a scaled chi-square with the mean and the exact variance
of a 5-s mean square (:func:`lateral_comfort_index_from_psd`, ``block_model="finite"``), or, for blocks much longer
than the correlation time, with nu = 2 B_e T degrees of freedom (B_e = (int S_w df)^2 / int S_w^2 df the statistical
bandwidth of the weighted PSD S_w = abs(W)^2 S, T = 5 s; Bendat & Piersol; ``"asymptotic"``); so a_P95 = sigma_w
sqrt(chi2_nu^-1(0.95) / nu).  ``"none"`` takes a_P95 = sigma_w, the weighted rms (the approximation that the 5-s
values scatter little).

Sperling's ride index for random vibration (the spectral form of Sperling's Wz = 0.896 (b^3 F(f) / f)^(1/10))::

    Wz = (2 int_{0.5 Hz}^{30 Hz} B(f)^2 S_a(f) df)^(1/6.67),    S_a one-sided in (cm/s^2)^2/Hz,
    B_vertical(f) = 0.588 sqrt((1.911 f^2 + (0.25 f^2)^2) / ((1 - 0.277 f^2)^2 + (1.563 f - 0.0368 f^3)^2)),
    B_lateral = 1.25 B_vertical.

The factor 2 makes a sinusoid of amplitude b give (b B(f))^0.3 (Sperling's amplitude form); equivalently
Wz = 4.42 a_w^0.3 with a_w the rms of the B-weighted acceleration in m/s^2 ((2e4)^0.15 = 4.417).  Three public
sources agree on this form and constants: janiex/SimulinkMatlab sperling.m (lateral factor printed as 0.737, the
integral with 2 Pxx, 1e4 for cm, exponent 1/6.67, 0.5-30 Hz), comfpy wz.py/filters.py (0.588, lateral 1.25x,
exponent 0.15 of 2 int) and a Python module citing Forstberg ("Ride comfort in tilting trains", eq. 3.1:
4.42 a_w^0.3) and Gangadharan (eqs. 7-8: 0.588 and 1.25x).  The lateral constant used is 1.25 x 0.588 = 0.735 (two
sources; 0.737 differs by 0.3 %).  Sperling's original combination of separate frequency components,
Wz = (sum Wz_i^10)^(1/10), is a different rule for multi-component signals and is not used here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal as sps
from scipy import stats

from railgen.units import G_IN_S2, M_PER_IN

from .._checks import positive as _positive

__all__ = ["STANDARD_GRAVITY", "G_IN_S2", "M_PER_IN", "WEIGHTINGS", "WeightingParameters", "weighting_parameters",
           "weighting_response", "weighting_sos", "weight_trace", "weighted_rms_from_psd", "weighted_rms_from_trace",
           "block_rms", "BLOCK_MODELS", "ComfortIndex", "lateral_comfort_index", "lateral_comfort_index_from_psd",
           "mean_comfort_index", "SPERLING_BAND_HZ", "sperling_weighting", "SperlingIndex", "sperling_from_psd",
           "sperling_from_trace"]

#: m/s^2 per g (standard gravity)
STANDARD_GRAVITY = 9.80665
#: Sperling's frequency range [Hz]
SPERLING_BAND_HZ = (0.5, 30.0)
_SPERLING_VERTICAL = 0.588
_SPERLING_LATERAL_FACTOR = 1.25


@dataclass(frozen=True)
class WeightingParameters:
    """The constants of one EN 12299 frequency weighting (frequencies in Hz; None: the section is absent).

    Attributes
    ----------
    name : str
    f1, f2 : float
        High-pass and low-pass corners of the band limiting [Hz].
    Q1 : float
        Their quality factor (1/sqrt(2): Butterworth).
    f3, f4, Q2 : float or None
        Acceleration-velocity transition.
    f5, f6, Q3, Q4 : float or None
        Upward step.
    K : float
        Gain of the upward step (1 where there is none).
    """

    name: str
    f1: float
    f2: float
    Q1: float
    f3: float | None = None
    f4: float | None = None
    Q2: float | None = None
    f5: float | None = None
    f6: float | None = None
    Q3: float | None = None
    Q4: float | None = None
    K: float = 1.0

    def to_dict(self) -> dict:
        """The constants as a dict.

        Returns
        -------
        dict
        """
        return dict(self.__dict__)


_Q1 = 1.0 / math.sqrt(2.0)
#: EN 12299 weightings by name (see the module docstring for the sources)
WEIGHTINGS = {
    "band_limiting": WeightingParameters("band_limiting", 0.4, 100.0, _Q1),
    "Wb": WeightingParameters("Wb", 0.4, 100.0, _Q1, 16.0, 16.0, 0.63, 2.5, 4.0, 0.8, 0.8, 0.4),
    "Wc": WeightingParameters("Wc", 0.4, 100.0, _Q1, 8.0, 8.0, 0.63),
    "Wd": WeightingParameters("Wd", 0.4, 100.0, _Q1, 2.0, 2.0, 0.63),
}


def weighting_parameters(name: str) -> WeightingParameters:
    """The constants of a weighting.

    Parameters
    ----------
    name : {"Wb", "Wc", "Wd", "band_limiting"}

    Returns
    -------
    WeightingParameters
    """
    try:
        return WEIGHTINGS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown weighting {name!r}; known: {', '.join(map(repr, WEIGHTINGS))}") from None


def _sections(p: WeightingParameters):
    """(b, a, f_warp) of each analog second-order section, coefficients in descending powers of s."""
    w1, w2 = 2 * np.pi * p.f1, 2 * np.pi * p.f2
    out = [([1.0, 0.0, 0.0], [1.0, w1 / p.Q1, w1**2], p.f1),
           ([0.0, 0.0, w2**2], [1.0, w2 / p.Q1, w2**2], p.f2)]
    if p.f3 is not None:
        w3, w4 = 2 * np.pi * p.f3, 2 * np.pi * p.f4
        out.append(([0.0, 1.0 / w3, 1.0], [1.0 / w4**2, 1.0 / (p.Q2 * w4), 1.0], p.f4))
    if p.f5 is not None:
        w5, w6 = 2 * np.pi * p.f5, 2 * np.pi * p.f6
        out.append(([p.K / w5**2, p.K / (p.Q3 * w5), p.K], [1.0 / w6**2, 1.0 / (p.Q4 * w6), 1.0],
                    math.sqrt(p.f5 * p.f6)))
    elif p.K != 1.0:
        out.append(([0.0, 0.0, p.K], [0.0, 0.0, 1.0], None))
    return out


def weighting_response(name: str, f_hz) -> np.ndarray:
    """Complex frequency response H(j 2 pi f) of an EN 12299 weighting (the analog definition).

    Parameters
    ----------
    name : {"Wb", "Wc", "Wd", "band_limiting"}
    f_hz : array_like
        Frequencies [Hz].

    Returns
    -------
    numpy.ndarray
        H (complex, dimensionless), the product of the band-limiting, transition and step sections.
    """
    s = 2j * np.pi * np.asarray(f_hz, dtype=float)
    H = np.ones_like(s)
    for b, a, _ in _sections(weighting_parameters(name)):
        H = H * np.polyval(b, s) / np.polyval(a, s)
    return H


def weighting_sos(name: str, fs: float) -> np.ndarray:
    """The weighting as a digital filter (second-order sections) for traces sampled at ``fs``.

    Each analog section goes through the bilinear transform prewarped at its own characteristic frequency (f1, f2,
    f4, sqrt(f5 f6)), so each corner is exact; a corner at or above 0.45 fs is not prewarped (the low pass at 100 Hz
    when fs < 222 Hz) and is then moved by the transform's warping f_d = (fs / pi) arctan(pi f / fs).  Away from the
    corners the warping compresses the frequency axis by about (pi f / fs)^2 / 3, so a section's slope is off by
    that fraction: below fs / 20 the digital response is within 1 % of :func:`weighting_response`, below fs / 50
    within 0.2 % (tests/test_comfort.py); sample well above the band of interest.

    Parameters
    ----------
    name : {"Wb", "Wc", "Wd", "band_limiting"}
    fs : float
        Sampling rate [Hz], > 0.

    Returns
    -------
    numpy.ndarray
        ``sos`` array for :func:`scipy.signal.sosfilt`.
    """
    fs = _positive(fs, "fs")
    rows = []
    for b, a, f_warp in _sections(weighting_parameters(name)):
        b, a = np.asarray(b, float), np.asarray(a, float)
        if f_warp is not None and f_warp < 0.45 * fs:
            wp = 2 * np.pi * f_warp
            alpha = wp / (2 * fs * math.tan(wp / (2 * fs)))
            scale = alpha ** np.arange(2, -1, -1)             # s -> alpha s, descending powers
            b, a = b * scale, a * scale
        bz, az = sps.bilinear(b, a, fs)
        bz, az = np.pad(bz, (3 - len(bz), 0)), np.pad(az, (3 - len(az), 0))
        rows.append(np.concatenate([bz / az[0], az / az[0]]))
    return np.vstack(rows)


def _trace(x, name="signal"):
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or len(x) < 2:
        raise ValueError(f"{name} must be a one-dimensional trace with at least 2 samples")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} has non-finite values")
    return x


def weight_trace(signal, fs: float, name: str) -> np.ndarray:
    """A trace filtered by a weighting (causal, :func:`weighting_sos`).

    Parameters
    ----------
    signal : array_like
        Acceleration [m/s^2] sampled at ``fs``.
    fs : float
        Sampling rate [Hz].
    name : {"Wb", "Wc", "Wd", "band_limiting"}

    Returns
    -------
    numpy.ndarray
        The weighted acceleration [m/s^2] (the first seconds carry the filter's start transient).
    """
    x = _trace(signal, "signal")
    return sps.sosfilt(weighting_sos(name, fs), x)


def weighted_rms_from_psd(f_hz, psd, name: str) -> float:
    """Weighted rms from a one-sided acceleration PSD: sqrt(int abs(W(f))^2 S(f) df) (trapezoidal rule on the grid).

    Parameters
    ----------
    f_hz : array_like
        Increasing frequencies [Hz].
    psd : array_like
        One-sided PSD [(m/s^2)^2/Hz] at ``f_hz``.
    name : {"Wb", "Wc", "Wd", "band_limiting"}

    Returns
    -------
    float
        Weighted rms [m/s^2].
    """
    f, S = _psd_arrays(f_hz, psd)
    return math.sqrt(float(np.trapezoid(np.abs(weighting_response(name, f)) ** 2 * S, f)))


def _psd_arrays(f_hz, psd):
    f, S = np.asarray(f_hz, dtype=float), np.asarray(psd, dtype=float)
    if f.shape != S.shape or f.ndim != 1 or len(f) < 2:
        raise ValueError("f_hz and psd must be one-dimensional arrays of the same length (at least 2)")
    if np.any(np.diff(f) <= 0) or f[0] < 0:
        raise ValueError("f_hz must be non-negative and strictly increasing")
    if np.any(S < 0):
        raise ValueError("psd has negative values; a PSD is >= 0")
    return f, S


def weighted_rms_from_trace(signal, fs: float, name: str, *, discard_s: float = 0.0) -> float:
    """Weighted rms of a trace: the rms of :func:`weight_trace` after ``discard_s`` seconds.

    Parameters
    ----------
    signal : array_like
        Acceleration [m/s^2].
    fs : float
        Sampling rate [Hz].
    name : {"Wb", "Wc", "Wd", "band_limiting"}
    discard_s : float
        Seconds dropped from the start (the filter's transient; the 0.4 Hz high pass settles in a few seconds).

    Returns
    -------
    float
        rms [m/s^2] (about zero, not about the mean).
    """
    y = weight_trace(signal, fs, name)
    start = int(round(discard_s * fs))
    if start >= len(y):
        raise ValueError(f"discard_s = {discard_s} s drops the whole trace ({len(y) / fs:.3g} s)")
    return float(np.sqrt(np.mean(y[start:] ** 2)))


def block_rms(x, fs: float, block_s: float = 5.0) -> np.ndarray:
    """rms values over consecutive non-overlapping blocks (EN 12299: 5 s); an incomplete last block is dropped.

    Parameters
    ----------
    x : array_like
        Trace sampled at ``fs``.
    fs : float
        Sampling rate [Hz].
    block_s : float
        Block length [s].

    Returns
    -------
    numpy.ndarray
        One rms per block.
    """
    x = _trace(x, "x")
    n = int(round(_positive(block_s, "block_s") * _positive(fs, "fs")))
    m = len(x) // n
    if m < 1:
        raise ValueError(f"the trace ({len(x) / fs:.3g} s) is shorter than one block of block_s = {block_s} s")
    return np.sqrt(np.mean(x[:m * n].reshape(m, n) ** 2, axis=1))


@dataclass(frozen=True, eq=False)
class ComfortIndex:
    """An EN 12299 comfort index (standard method) and its ingredients (SI units).

    Attributes
    ----------
    index : float
        N (6 times the root sum of squares of the a_P95 values).
    a95_m_s2 : dict
        a_P95 [m/s^2] by axis ("x", "y", "z").
    weightings : dict
        The weighting used for each axis.
    method : str
        "trace" or "psd".
    block_s : float
        Block length [s] (5 s).
    percentile : float
        95.
    n_blocks : int or None
        Number of blocks of the trace route (EN 12299: 60); None for the PSD route.
    approximation : str
        How a_P95 was obtained from a PSD (empty for traces).
    block_rms_m_s2 : dict
        The block rms values by axis (trace route).
    """

    index: float
    a95_m_s2: dict
    weightings: dict
    method: str
    block_s: float = 5.0
    percentile: float = 95.0
    n_blocks: int | None = None
    approximation: str = ""
    block_rms_m_s2: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays as lists).

        Returns
        -------
        dict
        """
        return {"index": self.index, "a95_m_s2": dict(self.a95_m_s2), "weightings": dict(self.weightings),
                "method": self.method, "block_s": self.block_s, "percentile": self.percentile,
                "n_blocks": self.n_blocks, "approximation": self.approximation,
                "block_rms_m_s2": {k: np.asarray(v).tolist() for k, v in self.block_rms_m_s2.items()}}


def _percentile(p):
    p = float(p)
    if not 0 < p < 100:
        raise ValueError(f"percentile must lie between 0 and 100, got {p}")
    return p


def _a95_trace(x, fs, name, block_s, percentile, discard_s):
    percentile = _percentile(percentile)
    y = weight_trace(x, fs, name)
    y = y[int(round(discard_s * fs)):]
    r = block_rms(y, fs, block_s)
    return float(np.percentile(r, percentile)), r


def lateral_comfort_index(signal, fs: float, *, block_s: float = 5.0, percentile: float = 95.0,
                          discard_s: float = 0.0) -> ComfortIndex:
    """Lateral part of the EN 12299 comfort index from a trace: 6 a_YP95^Wd.

    The lateral floor acceleration is weighted with Wd (causal digital filter), cut into consecutive 5 s blocks, and
    a_YP95 is the 95th percentile of the block rms values (numpy's linear interpolation between order statistics).

    Parameters
    ----------
    signal : array_like
        Lateral acceleration [m/s^2] sampled at ``fs`` (EN 12299 evaluates 5 min = 60 blocks).
    fs : float
        Sampling rate [Hz].
    block_s : float
        Block length [s].
    percentile : float
        Percentile of the block rms values.
    discard_s : float
        Seconds dropped after filtering (the filter's start transient).

    Returns
    -------
    ComfortIndex
    """
    a95, r = _a95_trace(signal, fs, "Wd", block_s, percentile, discard_s)
    return ComfortIndex(6.0 * a95, {"y": a95}, {"y": "Wd"}, "trace", block_s, percentile, len(r), "", {"y": r})


#: the models of the 5-s block rms from a PSD (:func:`lateral_comfort_index_from_psd`)
BLOCK_MODELS = ("finite", "asymptotic", "none")


def _a95_psd(f_hz, psd, name, block_s, percentile, block_model):
    if block_model not in BLOCK_MODELS:
        raise ValueError(f"unknown block_model {block_model!r}; known: {', '.join(map(repr, BLOCK_MODELS))}")
    percentile = _percentile(percentile)
    f, S = _psd_arrays(f_hz, psd)
    Sw = np.abs(weighting_response(name, f)) ** 2 * S
    var = float(np.trapezoid(Sw, f))
    sigma = math.sqrt(var)
    T = block_s
    if block_model == "none" or var == 0:
        return sigma, "a_P95 = weighted rms (5-s rms taken as the rms)"
    if block_model == "asymptotic":
        Be = var**2 / float(np.trapezoid(Sw**2, f))
        nu = 2.0 * Be * T
        return (sigma * math.sqrt(stats.chi2.ppf(percentile / 100.0, nu) / nu),
                f"a_P95 = sigma_w sqrt(chi2^-1({percentile / 100:g}, nu)/nu), nu = 2 B_e T = {nu:.4g} (stationary "
                "Gaussian, blocks much longer than the correlation time)")
    df = min(float(np.min(np.diff(f))), 1.0 / (20.0 * T))
    df = max(df, f[-1] / 4e6)                                         # at most 4e6 points
    fu = np.arange(0.0, f[-1] + 0.5 * df, df)
    Su = np.interp(fu, f, Sw, left=0.0, right=0.0)
    c = Su * df
    c[0] *= 0.5
    c[-1] *= 0.5
    N = 1 << int(np.ceil(np.log2(max(len(c), 1000.0 / (T * df)))))  # tau step 1/(N df) <= T/1000
    R = N * np.fft.ifft(c, n=N).real                                  # R(j / (N df)) = sum c_k cos(2 pi f_k tau)
    tau = np.arange(N) / (N * df)
    inside = tau <= T
    var_ms = 4.0 / T * float(np.trapezoid((1.0 - tau[inside] / T) * R[inside] ** 2, tau[inside]))
    nu = 2.0 * var**2 / var_ms
    return (sigma * math.sqrt(stats.chi2.ppf(percentile / 100.0, nu) / nu),
            f"a_P95 = sigma_w sqrt(chi2^-1({percentile / 100:g}, nu)/nu), nu = 2 sigma^4 / Var(ms_T) = {nu:.4g} "
            f"(exact variance of the {T:g} s mean square, stationary Gaussian)")


def lateral_comfort_index_from_psd(f_hz, psd, *, block_s: float = 5.0, percentile: float = 95.0,
                                   block_model: str = "finite") -> ComfortIndex:
    """Lateral part of the EN 12299 comfort index from a one-sided lateral acceleration PSD.

    The 5-s rms values of a stationary Gaussian response scatter around the weighted rms sigma_w; a_YP95 is the
    95th percentile of a model of them.

    For a stationary Gaussian response the mean square of the Wd-weighted acceleration over a block of T = 5 s has
    the mean sigma_w^2 and the variance (exact for any T)::

        Var(ms_T) = (4 / T) int_0^T (1 - tau / T) R(tau)^2 dtau,    R(tau) = int S_w(f) cos(2 pi f tau) df,

    S_w = abs(Wd)^2 S.  ``finite`` (default) takes ms_T as a scaled chi-square with the same mean and this variance
    (nu = 2 sigma_w^4 / Var(ms_T), Satterthwaite), so a_P95 = sigma_w sqrt(chi2^-1(0.95, nu) / nu).
    ``asymptotic``: nu = 2 B_e T, the limit of the same variance for T much longer than the correlation time,
    Var -> sigma_w^4 / (B_e T).  For
    a carbody's narrow-band sway (nu of 2-10 in 5 s) that limit is too small a nu and puts a_P95 3-10 % high
    (tests/test_ride_comfort.py, docs/ride_comfort.md).  ``none``: a_P95 = sigma_w.

    R is formed on a uniform grid (the PSD interpolated linearly, step at most the finest step of ``f_hz`` and
    1 / (20 T)) by FFT.

    Parameters
    ----------
    f_hz : array_like
        Increasing frequencies [Hz].
    psd : array_like
        One-sided PSD of the lateral acceleration [(m/s^2)^2/Hz].
    block_s : float
        Block length [s] (EN 12299: 5 s).
    percentile : float
        Percentile of the block rms values (EN 12299: 95).
    block_model : {"finite", "asymptotic", "none"}

    Returns
    -------
    ComfortIndex
        ``index`` = 6 a_YP95; ``approximation`` names the model and its nu.
    """
    a95, how = _a95_psd(f_hz, psd, "Wd", _positive(block_s, "block_s"), percentile, block_model)
    return ComfortIndex(6.0 * a95, {"y": a95}, {"y": "Wd"}, "psd", block_s, percentile, None, how)


def mean_comfort_index(ax_m_s2, ay_m_s2, az_m_s2, fs: float, *, block_s: float = 5.0, percentile: float = 95.0,
                       discard_s: float = 0.0) -> ComfortIndex:
    """The EN 12299 comfort index, standard method: N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2).

    x and y weighted with Wd, z with Wb; 5 s blocks, 95th percentile (see :func:`lateral_comfort_index`).

    Parameters
    ----------
    ax_m_s2, ay_m_s2, az_m_s2 : array_like
        Floor accelerations [m/s^2], longitudinal, lateral, vertical, sampled at ``fs``.
    fs : float
        Sampling rate [Hz].
    block_s, percentile, discard_s : float
        As for :func:`lateral_comfort_index`.

    Returns
    -------
    ComfortIndex
    """
    a95, blocks = {}, {}
    names = {"x": "Wd", "y": "Wd", "z": "Wb"}
    for axis, x in zip("xyz", (ax_m_s2, ay_m_s2, az_m_s2)):
        a95[axis], blocks[axis] = _a95_trace(x, fs, names[axis], block_s, percentile, discard_s)
    n = min(len(b) for b in blocks.values())
    index = 6.0 * math.sqrt(sum(v * v for v in a95.values()))
    return ComfortIndex(index, a95, names, "trace", block_s, percentile, n, "", blocks)


# --- Sperling ----------------------------------------------------------------------------------------------------
def sperling_weighting(f_hz, direction: str = "lateral") -> np.ndarray:
    """Sperling's weighting B(f) (module docstring; 0.588 vertical, 1.25 times that lateral).

    Parameters
    ----------
    f_hz : array_like
        Frequencies [Hz].
    direction : {"lateral", "vertical"}

    Returns
    -------
    numpy.ndarray
        B(f) (dimensionless).
    """
    if direction not in ("lateral", "vertical"):
        raise ValueError(f"unknown direction {direction!r}; known: 'lateral', 'vertical'")
    f = np.asarray(f_hz, dtype=float)
    f2 = f * f
    B = _SPERLING_VERTICAL * np.sqrt((1.911 * f2 + (0.25 * f2) ** 2)
                                     / ((1 - 0.277 * f2) ** 2 + (1.563 * f - 0.0368 * f * f2) ** 2))
    return B * (_SPERLING_LATERAL_FACTOR if direction == "lateral" else 1.0)


@dataclass(frozen=True)
class SperlingIndex:
    """Sperling's ride index Wz (SI inputs; the formula's cm/s^2 handled inside).

    Attributes
    ----------
    wz : float
        Ride index.
    weighted_rms_m_s2 : float
        rms of the B-weighted acceleration over the band [m/s^2] (Wz = 4.417 of it ^ 0.3).
    direction : str
    band_hz : tuple of float
        The integration band used [Hz].
    method : str
        "psd" or "trace".
    """

    wz: float
    weighted_rms_m_s2: float
    direction: str
    band_hz: tuple
    method: str

    def to_dict(self) -> dict:
        """JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"wz": self.wz, "weighted_rms_m_s2": self.weighted_rms_m_s2, "direction": self.direction,
                "band_hz": list(self.band_hz), "method": self.method}


def sperling_from_psd(f_hz, psd, direction: str = "lateral", *,
                      band_hz: tuple = SPERLING_BAND_HZ, method: str = "psd") -> SperlingIndex:
    """Sperling's Wz from a one-sided acceleration PSD: (2 int B^2 S df)^(1/6.67), S in (cm/s^2)^2/Hz.

    Parameters
    ----------
    f_hz : array_like
        Increasing frequencies [Hz].
    psd : array_like
        One-sided PSD [(m/s^2)^2/Hz].
    direction : {"lateral", "vertical"}
    band_hz : tuple of float
        Integration band [Hz] (Sperling: 0.5-30 Hz); grid points inside it are integrated (trapezoidal rule).
    method : str
        Label stored in the result.

    Returns
    -------
    SperlingIndex
    """
    f, S = _psd_arrays(f_hz, psd)
    lo, hi = band_hz
    sel = (f >= lo) & (f <= hi)
    if sel.sum() < 2:
        raise ValueError(f"fewer than 2 PSD frequencies in the band {lo}-{hi} Hz; refine the PSD grid")
    ms = float(np.trapezoid(sperling_weighting(f[sel], direction) ** 2 * S[sel], f[sel]))   # (m/s^2)^2
    wz = (2.0 * 1e4 * ms) ** (1.0 / 6.67)
    return SperlingIndex(wz, math.sqrt(ms), direction, (float(f[sel][0]), float(f[sel][-1])), method)


def sperling_from_trace(signal, fs: float, direction: str = "lateral", *, segment_s: float = 10.0,
                        band_hz: tuple = SPERLING_BAND_HZ) -> SperlingIndex:
    """Sperling's Wz from a trace via its Welch PSD (Hann window, 50 % overlap, mean removed).

    Parameters
    ----------
    signal : array_like
        Acceleration [m/s^2] sampled at ``fs``.
    fs : float
        Sampling rate [Hz]; above 60 Hz to cover Sperling's 30 Hz (otherwise the band stops at the last bin).
    direction : {"lateral", "vertical"}
    segment_s : float
        Welch segment length [s] (10 s: 0.1 Hz bins, a railgen choice; shortened to the trace).
    band_hz : tuple of float
        Integration band [Hz].

    Returns
    -------
    SperlingIndex
    """
    x = _trace(signal, "signal")
    fs = _positive(fs, "fs")
    nper = min(len(x), int(round(_positive(segment_s, "segment_s") * fs)))
    f, S = sps.welch(x, fs=fs, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")
    return sperling_from_psd(f, S, direction, band_hz=band_hz, method="trace")
