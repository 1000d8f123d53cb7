"""Describing functions (equivalent gains) of scalar nonlinearities: K = E[x f(x)] / E[x^2] (4.17).

Densities are pluggable: a :class:`Density` gives p(x; sigma) and its support; :func:`describing_gain` integrates
(4.17) by adaptive quadrature for any nonlinearity and any registered density.  Closed forms for the Gaussian density
(4.53), (4.55), (4.58) are given separately and tested against the quadrature.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy import integrate, special

__all__ = ["Density", "GAUSSIAN", "DENSITIES", "register_density", "density", "describing_gain",
           "deadband_gain", "hardening_gain", "coulomb_gain", "deadband_force", "hardening_force"]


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


def register_density(d: Density) -> None:
    """Add a density family to :data:`DENSITIES` (a user's own, or one of Section 5.3)."""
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


def coulomb_gain(breakout, sigma, sigma_low=0.0):
    """Gaussian gain of ideal Coulomb friction T0 sgn(x) on a rate (4.58): sqrt(2/pi) T0 / sigma.

    The print of (4.58) divides by sigma^2; E[x T0 sgn x] / E[x^2] = T0 sqrt(2/pi) sigma / sigma^2 gives sigma (and a
    damping coefficient's units).  Below ``sigma_low`` the gain is held at its value there: the centreplate locks up
    and the gain C* stands for a stiff joint (Section 4.4, the listing's SIGLOW).
    """
    s = np.maximum(sigma, sigma_low)
    return np.sqrt(2.0 / np.pi) * breakout / s
