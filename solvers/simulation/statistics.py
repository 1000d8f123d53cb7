"""Processing of simulated time traces as Chapter 3 does (3.1)-(3.7), with honest confidence intervals.

The thesis's intervals (3.3), (3.4) take every sample as independent; samples of a simulation 0.002 s apart are not,
so those intervals are far too narrow (Chapter 3's variance interval 0.9927-1.0074 for 100 s).  They are given as
printed (``thesis_intervals``), and the defaults use the effective number of independent samples from batch means
(the trace cut into batches longer than its correlation time; the batch statistics are nearly independent).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal, stats

__all__ = ["TraceStatistics", "trace_statistics", "thesis_intervals", "run_test", "running_moments",
           "remove_transient", "psd", "histogram_pdf", "peak"]


@dataclass(frozen=True)
class TraceStatistics:
    """Sample mean, rms and their (1 - alpha) confidence intervals of one trace.

    Attributes
    ----------
    mean, rms : float
    mean_ci, rms_ci : tuple of float
        Confidence intervals (batch means: Student t for the mean, chi-square for the variance, with the batches'
        effective degrees of freedom).
    n_batches : int
    peak : float
        Largest |x|.
    stationary : bool
        The run test (3.2.1) on the batch mean squares does not reject stationarity at alpha.
    """

    mean: float
    rms: float
    mean_ci: tuple
    rms_ci: tuple
    n_batches: int
    peak: float
    stationary: bool

    def to_dict(self) -> dict:
        return {"mean": self.mean, "rms": self.rms, "mean_ci": list(self.mean_ci), "rms_ci": list(self.rms_ci),
                "n_batches": self.n_batches, "peak": self.peak, "stationary": self.stationary}


def thesis_intervals(x, alpha: float = 0.10):
    """(3.1)-(3.4) as printed: mean, variance and their intervals with N independent samples."""
    x = np.asarray(x, dtype=float)
    N = len(x)
    mean, var = x.mean(), x.var(ddof=1)                                 # (3.1), (3.2)
    t = stats.t.ppf(1 - alpha / 2, N - 1)
    mean_ci = (mean - np.sqrt(var) * t / np.sqrt(N), mean + np.sqrt(var) * t / np.sqrt(N))        # (3.3)
    n = N - 1
    var_ci = (var / (stats.chi2.ppf(1 - alpha / 2, n) / n), var / (stats.chi2.ppf(alpha / 2, n) / n))   # (3.4)
    return mean, var, mean_ci, var_ci


def run_test(values, alpha: float = 0.10) -> bool:
    """Runs above/below the median (Section 3.2.1): True when stationarity is not rejected."""
    v = np.asarray(values, dtype=float)
    above = v > np.median(v)
    n1, n2 = int(above.sum()), int((~above).sum())
    runs = 1 + int(np.sum(above[1:] != above[:-1]))
    mu = 2 * n1 * n2 / (n1 + n2) + 1
    var = 2 * n1 * n2 * (2 * n1 * n2 - n1 - n2) / ((n1 + n2) ** 2 * (n1 + n2 - 1))
    z = (runs - mu) / np.sqrt(var) if var > 0 else 0.0
    return bool(abs(z) <= stats.norm.ppf(1 - alpha / 2))


def running_moments(x, window: int):
    """Running mean and variance over ``window`` samples (the thesis's first check of stationarity)."""
    x = np.asarray(x, dtype=float)
    k = np.ones(window) / window
    m = np.convolve(x, k, mode="valid")
    m2 = np.convolve(x * x, k, mode="valid")
    return m, m2 - m * m


def remove_transient(t, x, seconds: float):
    """Drop the first ``seconds`` of a trace."""
    keep = np.asarray(t) >= t[0] + seconds
    return np.asarray(t)[keep], np.asarray(x)[..., keep]


def _batches(x, n_batches):
    L = len(x) // n_batches
    return np.asarray(x[:L * n_batches], dtype=float).reshape(n_batches, L)


def trace_statistics(x, alpha: float = 0.10, n_batches: int = 20) -> TraceStatistics:
    """Mean and rms with batch-means confidence intervals (see the module docstring).

    Parameters
    ----------
    x : array_like
        A stationary trace (transient removed).
    alpha : float
        1 - confidence level (0.10: 90 % intervals).
    n_batches : int
        Batches of the batch-means intervals.

    Returns
    -------
    TraceStatistics
        mean, rms (about the mean), their intervals, the peak ``|x|`` and the run test's verdict.
    """
    x = np.asarray(x, dtype=float)
    B = _batches(x, n_batches)
    bm, bv = B.mean(axis=1), (B**2).mean(axis=1)
    mean, ms = float(x.mean()), float(np.mean(x * x))
    tq = stats.t.ppf(1 - alpha / 2, n_batches - 1)
    se = bm.std(ddof=1) / np.sqrt(n_batches)
    mean_ci = (mean - tq * se, mean + tq * se)
    var = ms - mean**2
    # the variance estimate from n_batches nearly independent batch variances: chi-square with effective dof
    dof = 2 * (var**2) / (np.var(bv - bm**2, ddof=1) / n_batches) if np.var(bv - bm**2) > 0 else 1e9
    lo = var * dof / stats.chi2.ppf(1 - alpha / 2, dof)
    hi = var * dof / stats.chi2.ppf(alpha / 2, dof)
    return TraceStatistics(mean, float(np.sqrt(var)), tuple(map(float, mean_ci)),
                           (float(np.sqrt(lo)), float(np.sqrt(hi))), n_batches, float(np.max(np.abs(x))),
                           run_test(bv, alpha))


def psd(x, fs: float, segment_s: float = 2.048, taper: float = 0.2, alpha: float = 0.10, average: int = 1):
    """One-sided PSD per Hz by segment averaging with a cosine taper (Figure 3.3), optional averaging of
    ``average`` adjacent frequencies, and the chi-square (1 - alpha) band (3.5)-(3.7).

    Returns (f, S, lower, upper) with lower <= S_true <= upper at each frequency.
    """
    nper = int(round(segment_s * fs))
    f, S = signal.welch(x, fs=fs, window=("tukey", taper), nperseg=nper, noverlap=0, detrend="constant")
    q = len(x) // nper
    if average > 1:
        k = len(S) // average
        f, S = f[:k * average].reshape(k, average).mean(1), S[:k * average].reshape(k, average).mean(1)
    dof = 2 * q * average                                         # epsilon = 1/sqrt(q l) (3.7)
    lower = S * dof / stats.chi2.ppf(1 - alpha / 2, dof)
    upper = S * dof / stats.chi2.ppf(alpha / 2, dof)
    return f, S, lower, upper


def trace_psd(x, dt: float, f_max_hz: float = 15.0) -> dict:
    """The PSD of a simulated trace as the figures and studies show it: segments of 10.24 s (a quarter of the trace
    if shorter), two adjacent frequencies averaged (about 0.2 Hz bins), 0 < f <= ``f_max_hz``, with the 90 % band
    of :func:`psd`.

    Returns
    -------
    dict
        ``frequency_hz``, ``psd``, ``lower90``, ``upper90`` (arrays).
    """
    f, S, lo, hi = psd(x, 1.0 / dt, segment_s=min(10.24, len(x) * dt / 4), average=2)
    keep = (f > 0) & (f <= f_max_hz)
    return {"frequency_hz": f[keep], "psd": S[keep], "lower90": lo[keep], "upper90": hi[keep]}


def histogram_pdf(x, bins: int = 60):
    """Histogram density of a trace with the Gaussian of the same mean and standard deviation on the same bins.

    A trace that does not vary (a quantity held at one value throughout, e.g. a locked centreplate's yaw rate) has
    no Gaussian of its spread: its Gaussian is NaN on every bin, not a division by zero.
    """
    x = np.asarray(x, dtype=float)
    h, edges = np.histogram(x, bins=bins, density=True)
    c = 0.5 * (edges[1:] + edges[:-1])
    spread = x.std()
    gauss = stats.norm.pdf(c, x.mean(), spread) if spread > 0 else np.full_like(c, np.nan)
    return c, h, gauss


def peak(x) -> float:
    """The largest |x| of a trace."""
    return float(np.max(np.abs(x)))
