"""Describing functions (equivalent gains) of scalar nonlinearities: K = E[x f(x)] / E[x^2] (4.17).

Densities are pluggable: a :class:`Density` gives p(x; sigma) and its support; :func:`describing_gain` integrates
(4.17) by adaptive quadrature for any nonlinearity and any registered density.  Closed forms for the Gaussian density
(4.53), (4.55), (4.58) are given separately and tested against the quadrature.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, NamedTuple

import numpy as np
from scipy import integrate, special

__all__ = ["Density", "GAUSSIAN", "DENSITIES", "register_density", "density", "describing_gain",
           "deadband_gain", "hardening_gain", "coulomb_gain", "deadband_force", "hardening_force",
           "BiasedGain", "biased_deadband_gain", "biased_hardening_gain", "biased_coulomb_gain",
           "trapezoid_shape", "trapezoidal_density", "trapezoidal_deadband_gain", "trapezoidal_hardening_table",
           "trapezoidal_hardening_gain", "speed_blend_weight"]


@dataclass(frozen=True)
class Density:
    """A one-parameter family of zero-mean densities of the input to a nonlinearity.

    Attributes
    ----------
    name : str
    pdf : callable
        ``pdf(x, sigma)`` -> density at x for rms sigma (vectorised in x).
    half_width : callable
        ``half_width(sigma)`` -> the support is [-w, w] (``numpy.inf`` for unbounded).
    breakpoints : callable
        ``breakpoints(sigma)`` -> points where the density has kinks (help the quadrature).
    """

    name: str
    pdf: Callable
    half_width: Callable
    breakpoints: Callable = lambda sigma: ()


GAUSSIAN = Density("gaussian", lambda x, s: np.exp(-0.5 * (np.asarray(x) / s) ** 2) / (np.sqrt(2 * np.pi) * s),
                   lambda s: 12.0 * s)
DENSITIES: dict[str, Density] = {"gaussian": GAUSSIAN}


def trapezoid_shape(sigma: float, a: float) -> tuple[float, float]:
    """Flat half-width c and support half-width b of the trapezoidal density of Figure 5.12 at rms ``sigma``.

    The fixed parameter is ``a`` (the axle clearance for excursions and primary strokes, Section 5.3); the variance of
    a trapezoid flat on [-c, c] and zero beyond +-b is (c^2 + b^2)/6 (5.2):

    * cases 1-2, sigma <= a/sqrt(6): triangle, c = 0, b = sqrt(6) sigma (5.4);
    * cases 3-4, a/sqrt(6) < sigma <= a/sqrt(3): support held at a, flat part c = sqrt(6 sigma^2 - a^2) (5.3);
    * case 5, sigma > a/sqrt(3): flat part held at a, support b = sqrt(6 sigma^2 - a^2) (5.3).
    """
    if not sigma > 0:
        raise ValueError(f"trapezoidal density: sigma must be positive, got {sigma}")
    if sigma <= a / np.sqrt(6.0):
        return 0.0, np.sqrt(6.0) * sigma
    r = np.sqrt(max(6.0 * sigma**2 - a**2, 0.0))
    return (r, a) if sigma <= a / np.sqrt(3.0) else (a, r)


def _trapezoid_pdf(x, sigma, a):
    c, b = trapezoid_shape(sigma, a)
    x = np.abs(np.asarray(x, dtype=float))
    h = 1.0 / (c + b)
    ramp = np.where(b > c, h * (b - x) / max(b - c, 1e-300), 0.0)
    return np.where(x <= c, h, np.where(x <= b, ramp, 0.0))


def trapezoidal_density(a: float) -> Density:
    """The trapezoidal family of Figure 5.12 with fixed parameter ``a`` (Section 5.3, (5.2)-(5.4))."""
    return Density(f"trapezoidal(a={a:g})", lambda x, s: _trapezoid_pdf(x, s, a),
                   lambda s: trapezoid_shape(s, a)[1], lambda s: tuple(v for v in trapezoid_shape(s, a) if v > 0))


def register_density(d: Density) -> None:
    """Add a density family to :data:`DENSITIES` (a user's own, or one of Section 5.3).

    Parameters
    ----------
    d : Density
        Its ``name`` becomes the name the solvers accept as ``pdf``.

    Returns
    -------
    None
    """
    DENSITIES[d.name] = d


def density(name: str) -> Density:
    """Look up a density by name; unknown names list the known ones."""
    try:
        return DENSITIES[name]
    except KeyError:
        raise ValueError(f"unknown density {name!r}; known densities: {', '.join(DENSITIES)}") from None


def describing_gain(f: Callable, sigma: float, pdf: str | Density = "gaussian", kinks=()) -> float:
    """Equivalent gain K = E[x f(x)] / E[x^2] of an odd nonlinearity (4.17), by adaptive quadrature.

    Parameters
    ----------
    f : callable
        The nonlinearity, vectorised, ``f(x)``.
    sigma : float
        rms of its input; must be positive.
    pdf : str or Density
    kinks : sequence of float
        Points where ``f`` has kinks (e.g. a clearance), passed to the quadrature.

    Returns
    -------
    float
    """
    if not sigma > 0:
        raise ValueError(f"describing_gain: sigma must be positive, got {sigma}")
    d = density(pdf) if isinstance(pdf, str) else pdf
    w = d.half_width(sigma)
    pts = sorted({abs(k) for k in kinks if 0 < abs(k) < w} | {b for b in d.breakpoints(sigma) if 0 < b < w})
    num = integrate.quad(lambda x: x * f(x) * d.pdf(x, sigma), 0.0, w, points=pts or None, limit=200,
                         epsabs=0, epsrel=1e-12)[0]
    den = integrate.quad(lambda x: x * x * d.pdf(x, sigma), 0.0, w, points=pts or None, limit=200,
                         epsabs=0, epsrel=1e-12)[0]
    return num / den


def deadband_force(x, k: float, clearance: float):
    """The primary lateral dead-band spring (2.6): k (|x| - d) sgn x outside the clearance, 0 inside."""
    x = np.asarray(x, dtype=float)
    return np.where(np.abs(x) > clearance, k * (np.abs(x) - clearance) * np.sign(x), 0.0)


def hardening_force(x, k1: float, k2: float, linear_range: float):
    """The primary yaw hardening spring (2.7): k1 x inside the linear range, then slope k2."""
    x = np.asarray(x, dtype=float)
    d = linear_range
    return np.where(np.abs(x) <= d, k1 * x, np.sign(x) * (k1 * d + k2 * (np.abs(x) - d)))


def deadband_gain(k, clearance, sigma):
    """Gaussian gain of the dead-band spring (4.53): k [1 - erf(d / (sqrt(2) sigma))]."""
    return k * (1.0 - special.erf(clearance / (np.sqrt(2.0) * sigma)))


def hardening_gain(k1, k2, linear_range, sigma):
    """Gaussian gain of the hardening spring (4.55): k1 + (k2 - k1) [1 - erf(d / (sqrt(2) sigma))]."""
    return k1 + (k2 - k1) * (1.0 - special.erf(linear_range / (np.sqrt(2.0) * sigma)))


def trapezoidal_deadband_gain(k, clearance, sigma):
    """Gain of the dead-band spring with the trapezoidal density whose fixed parameter is the clearance (5.6).

    Zero while the support stays inside the clearance (sigma <= d/sqrt(3), cases 1-4); beyond it (case 5, flat on
    [-d, d], ramps to +-b, b = sqrt(6 sigma^2 - d^2)) the integral (5.5) is

        K = k (b - d)^2 / (b^2 + d^2).

    The seed prints the denominator as (b^2 - d^2); integrating (5.5) gives E[x f(x)] = k (b - d)^2 / 6 and
    E[x^2] = (b^2 + d^2)/6, so the print is wrong (it agrees only as b -> infinity); the test shows it against
    quadrature.
    """
    sigma = np.asarray(sigma, dtype=float)
    b = np.sqrt(np.maximum(6.0 * sigma**2 - clearance**2, 0.0))
    return np.where(sigma <= clearance / np.sqrt(3.0), 0.0, k * (b - clearance) ** 2 / (b**2 + clearance**2))


def coulomb_gain(breakout, sigma, sigma_low=0.0):
    """Gaussian gain of ideal Coulomb friction T0 sgn(x) on a rate (4.58): sqrt(2/pi) T0 / sigma.

    The print of (4.58) divides by sigma^2; E[x T0 sgn x] / E[x^2] = T0 sqrt(2/pi) sigma / sigma^2 gives sigma (and a
    damping coefficient's units).  Below ``sigma_low`` the gain is held at its value there: the centreplate locks up
    and the gain C* stands for a stiff joint (Section 4.4, the listing's SIGLOW).
    """
    s = np.maximum(sigma, sigma_low)
    return np.sqrt(2.0 / np.pi) * breakout / s


class BiasedGain(NamedTuple):
    """The equivalent linearization of an element f about a biased Gaussian input z ~ N(mean, sigma^2):
    f(z) ~ mean_force + gain (z - mean), with mean_force = E[f(z)] and gain = E[f'(z)] (= dE[f]/dmean)."""

    mean_force: float
    gain: float


def _ramp(mean, sigma, t):
    """E[(z - t)^+] for z ~ N(mean, sigma^2), and its derivative in the mean, P(z > t)."""
    a = (mean - t) / sigma
    return (mean - t) * special.ndtr(a) + sigma * np.exp(-0.5 * a * a) / np.sqrt(2.0 * np.pi), special.ndtr(a)


def _dead_zone(mean, sigma, d):
    """E[D(z)] and dE[D]/dmean of the unit dead zone D(z) = (z - d)^+ - (-z - d)^+ (zero on [-d, d])."""
    up, p_up = _ramp(mean, sigma, d)
    down, p_down = _ramp(-mean, sigma, d)
    return up - down, p_up + p_down


def biased_deadband_gain(k, clearance, mean, sigma) -> BiasedGain:
    """Mean force and gain of the dead-band spring k D(z) (clearance d) for z ~ N(mean, sigma^2).

    E[k D(z)] = k (R(mean, d) - R(-mean, d)), R(m, t) = (m - t) Phi((m - t)/sigma) + sigma phi((m - t)/sigma), and
    the gain k [Phi((mean - d)/sigma) + Phi((-mean - d)/sigma)]; at zero mean the gain is (4.53).
    """
    value, slope = _dead_zone(mean, sigma, clearance)
    return BiasedGain(float(k * value), float(k * slope))


def biased_hardening_gain(k1, k2, linear_range, mean, sigma) -> BiasedGain:
    """Mean force and gain of the hardening spring k1 z + (k2 - k1) D(z) (D the unit dead zone of half-width
    ``linear_range``) for z ~ N(mean, sigma^2); at zero mean the gain is (4.55)."""
    value, slope = _dead_zone(mean, sigma, linear_range)
    return BiasedGain(float(k1 * mean + (k2 - k1) * value), float(k1 + (k2 - k1) * slope))


def biased_coulomb_gain(breakout, mean, sigma, sigma_low=0.0) -> BiasedGain:
    """Mean force and gain of Coulomb friction T0 sgn(z) for z ~ N(mean, sigma^2): T0 (2 Phi(mean/sigma) - 1) and
    2 T0 phi(mean/sigma) / sigma, sigma held at ``sigma_low`` from below as in :func:`coulomb_gain` (its value at zero
    mean, (4.58))."""
    s = max(float(sigma), sigma_low)
    a = mean / s
    return BiasedGain(float(breakout * (2.0 * special.ndtr(a) - 1.0)),
                      float(2.0 * breakout * np.exp(-0.5 * a * a) / (np.sqrt(2.0 * np.pi) * s)))


def speed_blend_weight(speed_mph, low_mph: float, high_mph: float):
    """Share of the trapezoidal gains in the ``trapezoidal_gaussian`` densities at a speed (Section 5.3.2).

    The seed: "use Gaussian density function at low speed, trapezoidal density function at high speed with a
    smoothing of the describing function table at intermediate speeds to avoid discontinuities".  The weight is 0
    up to ``low_mph``, 1 from ``high_mph``, and a cosine step between (continuous with its slope, so the SL branch
    in speed has no kink from the blend).

    Parameters
    ----------
    speed_mph : float or array_like
    low_mph, high_mph : float
        Where the Gaussian and the trapezoidal gains hold alone; ``low_mph < high_mph``.

    Returns
    -------
    float or numpy.ndarray
    """
    if not 0 < low_mph < high_mph:
        raise ValueError(f"the trapezoidal_gaussian blend needs 0 < low_mph < high_mph, got ({low_mph}, {high_mph})")
    t = np.clip((np.asarray(speed_mph, dtype=float) - low_mph) / (high_mph - low_mph), 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * t)


@lru_cache(maxsize=64)
def trapezoidal_hardening_table(k1: float, k2: float, d: float):
    """Gains of the hardening spring (2.7) under the trapezoidal density whose fixed parameter is its linear range d,
    by quadrature of (4.17) on 241 values of sigma uniform in log sigma over three decades each side of d.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        log sigma and the gains.
    """
    grid = np.exp(np.linspace(np.log(d) - 3 * np.log(10.0), np.log(d) + 3 * np.log(10.0), 241))
    dens = trapezoidal_density(d)
    vals = [describing_gain(lambda x: hardening_force(x, k1, k2, d), s_, dens, kinks=[d]) for s_ in grid]
    return np.log(grid), np.array(vals)


def trapezoidal_hardening_gain(k1: float, k2: float, d: float, sigma: float) -> float:
    """The hardening spring's trapezoidal-density gain at rms ``sigma``: :func:`trapezoidal_hardening_table`
    interpolated linearly in log sigma; outside the table is an error."""
    lg, vals = trapezoidal_hardening_table(float(k1), float(k2), float(d))
    ls = np.log(sigma)
    if not lg[0] <= ls <= lg[-1]:
        raise ValueError(f"yaw stroke rms {sigma:.3g} rad outside the trapezoidal gain table of the hardening spring "
                         f"({np.exp(lg[0]):.3g} to {np.exp(lg[-1]):.3g})")
    return float(np.interp(ls, lg, vals))
