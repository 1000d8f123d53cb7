"""Validation cases of the statistical linearization: single-degree-of-freedom oscillators on white noise.

x'' + c x' + g(x) = w(t), w white with two-sided spectral density S0, so the linear oscillator (g = k1 x) has the
variance sigma0^2 = pi S0 / (c k1).  Its exact stationary density is Caughey's p ~ exp(-(c/(pi S0)) (v^2/2 + G(x))),
G' = g, so the exact variance is a quadrature.  The SL solver of :mod:`railgen.solvers.sl.statlin` runs on these
oscillators assembled as equivalent-linear systems, with Gaussian gains or with the family of the exact density
p_sigma ~ exp(-beta G(x)) (beta fixed by the variance sigma^2): with the exact family the fixed point must be the
exact variance (E[x g(x)] = pi S0 / c under Caughey's density).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy import integrate, optimize, special

from .describing import Density, describing_gain
from .statlin import EquivalentLinearization, StatlinResult

__all__ = ["Oscillator", "duffing", "clearance_spring", "exact_variance", "exact_density_family",
           "VERIFY_CASES", "verify_cases"]


@dataclass(frozen=True)
class Oscillator:
    """x'' + c x' + k1 x + f(x) = w with f the nonlinear part of the restoring force (normalised: k1 = 1).

    Attributes
    ----------
    name : str
    c, k1, S0 : float
    f : callable
        Nonlinear part of the restoring force, vectorised.
    potential : callable
        G(x) = integral of k1 x + f(x).
    gaussian_gain : callable
        Closed-form Gaussian gain of f at rms sigma (used by the Gaussian cases).
    kinks : tuple
    """

    name: str
    c: float
    k1: float
    S0: float
    f: Callable
    potential: Callable
    gaussian_gain: Callable
    kinks: tuple = ()

    @property
    def sigma0(self) -> float:
        """rms of the linear oscillator."""
        return float(np.sqrt(np.pi * self.S0 / (self.c * self.k1)))


def duffing(lam: float, zeta: float = 0.05) -> Oscillator:
    """x'' + 2 zeta w0 x' + w0^2 (x + eps x^3) = w with w0 = 1, sigma0 = 1, so eps = lambda (= eps sigma0^2)."""
    c = 2 * zeta
    return Oscillator(f"duffing(lambda={lam:g})", c, 1.0, c / np.pi, lambda x: lam * np.asarray(x) ** 3,
                      lambda x: np.asarray(x) ** 2 / 2 + lam * np.asarray(x) ** 4 / 4,
                      lambda s: 3.0 * lam * s**2)


def clearance_spring(k_ratio: float, d_ratio: float, zeta: float = 0.05) -> Oscillator:
    """k1 x + k2 (|x| - d) sgn x outside the gap |x| <= d; k1 = 1, sigma0 = 1, k2 = k_ratio, d = d_ratio."""
    c, k2, d = 2 * zeta, k_ratio, d_ratio
    f = lambda x: np.where(np.abs(x) > d, k2 * (np.abs(x) - d) * np.sign(x), 0.0)   # noqa: E731
    G = lambda x: np.asarray(x) ** 2 / 2 + np.where(np.abs(x) > d, k2 * (np.abs(x) - d) ** 2 / 2, 0.0)  # noqa
    return Oscillator(f"clearance(k2/k1={k_ratio:g}, d/sigma0={d_ratio:g})", c, 1.0, c / np.pi, f, G,
                      lambda s: k2 * (1 - special.erf(d / (np.sqrt(2) * s))), (d,))


def _moments(G, beta, kinks=()):
    w = lambda x: np.exp(-beta * G(x))   # noqa: E731
    upper = np.sqrt(140.0 / beta)          # G >= x^2/2: beyond this the weight is below e^-70
    pts = [k for k in kinks if 0 < k < upper] or None
    m0 = integrate.quad(w, 0, upper, points=pts, limit=400, epsabs=0, epsrel=1e-13)[0]
    m2 = integrate.quad(lambda x: x * x * w(x), 0, upper, points=pts, limit=400, epsabs=0, epsrel=1e-13)[0]
    return m0, m2, upper


def exact_variance(osc: Oscillator) -> float:
    """The exact stationary variance of x (Caughey's density, beta = c/(pi S0)), by quadrature."""
    m0, m2, _ = _moments(osc.potential, osc.c / (np.pi * osc.S0), osc.kinks)
    return m2 / m0


def exact_density_family(osc: Oscillator) -> Density:
    """The densities p_sigma ~ exp(-beta G(x)) of the oscillator's exact shape, beta chosen so the variance is
    sigma^2 (a one-parameter family, as the SL needs)."""
    cache: dict = {}

    def shape(sigma):
        """(beta, normalisation, support) of the member with rms sigma, computed once per sigma."""
        if sigma not in cache:
            g = lambda lb: (lambda m: m[1] / m[0])(_moments(osc.potential, np.exp(lb), osc.kinks)) - sigma**2  # noqa
            centre = -2.0 * np.log(sigma)      # beta ~ 1/sigma^2 for a near-Gaussian shape
            beta = float(np.exp(optimize.brentq(g, centre - 12.0, centre + 12.0, xtol=1e-14, rtol=1e-14)))
            m0, _, upper = _moments(osc.potential, beta, osc.kinks)
            cache[sigma] = (beta, m0, upper)
        return cache[sigma]

    def pdf(x, sigma):
        beta, m0, _ = shape(sigma)
        return np.exp(-beta * osc.potential(x)) / (2 * m0)

    def half_width(sigma):
        return shape(sigma)[2]

    return Density(f"exact({osc.name})", pdf, half_width, lambda s: tuple(osc.kinks))


class OscillatorSL(EquivalentLinearization):
    """The SL iteration on an oscillator, assembled as an equivalent-linear system M x'' + C x' + K(g) x = w."""

    def __init__(self, osc: Oscillator, pdf: str = "gaussian", scheme: str = "anderson", tol: float = 1e-10,
                 max_iterations: int = 100, n_freq: int = 4001):
        self.osc, self.pdf = osc, pdf
        w0 = np.sqrt(osc.k1)
        self.omega = np.concatenate([[0.0], np.logspace(np.log10(w0) - 4, np.log10(w0) + 4, n_freq)])
        self.f_hz, self.grid = self.omega / (2 * np.pi), "custom"
        self.S = np.full_like(self.omega, 2 * osc.S0)              # one-sided white noise per rad/s
        self.tau = np.zeros(1)
        self.Zx, self.Zu = np.array([[1.0, 0.0]]), np.zeros((1, 2))
        self.n, self.m = 1, 1
        self.z_names, self.coordinate_names, self.gain_names = ["x"], ["x"], ["k_eq"]
        self.scheme, self.tol, self.max_iterations = scheme, tol, max_iterations
        self._density = exact_density_family(osc) if pdf == "exact" else None

    def gains(self, sigma):
        s = float(sigma[0])
        if self.pdf == "gaussian":
            return np.array([self.osc.gaussian_gain(s)])
        return np.array([describing_gain(self.osc.f, s, self._density, kinks=self.osc.kinks)])

    def matrices(self, gains):
        o = self.osc
        return [np.array([[1.0]]), np.array([[o.c]]), np.array([[o.k1 + gains[0]]]), np.array([[1.0]]),
                np.zeros((1, 1))]

    def initial_sigma(self):
        return np.array([self.osc.sigma0])

    def case(self):
        return {"oscillator": self.osc.name, "pdf": self.pdf}

    def _integrate(self, H2):
        # the white-noise tail beyond the grid: |H|^2 ~ 1/w^4, so its integral is y_end * w_end / 3
        y = H2 * self.S[:, None]
        return np.trapezoid(y, self.omega, axis=0) + y[-1] * self.omega[-1] / 3.0


def solve_oscillator(osc: Oscillator, pdf: str = "gaussian") -> StatlinResult:
    """SL of an oscillator; ``pdf`` is ``gaussian`` or ``exact`` (the oscillator's exact density family)."""
    return OscillatorSL(osc, pdf).solve()


def _gaussian_duffing_reference(lam):
    """Gaussian SL of the Duffing oscillator in closed form: r (1 + 3 lambda r) = 1, r = sigma^2/sigma0^2."""
    return (-1 + np.sqrt(1 + 12 * lam)) / (6 * lam)


def _gaussian_clearance_reference(k_ratio, d_ratio):
    """Gaussian SL of the clearance spring as a scalar root: r = 1 / (1 + k2 (1 - erf(d / sqrt(2 r))))."""
    g = lambda r: r * (1 + k_ratio * (1 - special.erf(d_ratio / np.sqrt(2 * r)))) - 1   # noqa: E731
    return optimize.brentq(g, 1e-6, 1.0, xtol=1e-15)


VERIFY_CASES = {
    **{f"duffing_gaussian_lambda_{lam:g}": (lambda lam=lam: (duffing(lam), "gaussian",
                                                              _gaussian_duffing_reference(lam)))
       for lam in (0.1, 1, 10)},
    **{f"duffing_exact_pdf_lambda_{lam:g}": (lambda lam=lam: (duffing(lam), "exact", None)) for lam in (0.1, 1, 10)},
    "clearance_gaussian_k10_d1": lambda: (clearance_spring(10, 1), "gaussian", _gaussian_clearance_reference(10, 1)),
    "clearance_exact_pdf_k10_d1": lambda: (clearance_spring(10, 1), "exact", None),
}


def verify_cases(tolerance: float = 1e-5) -> list[dict]:
    """Run the built-in validation cases: {name, computed, reference, tolerance, passed} each, the value being
    sigma^2 / sigma0^2 computed by the SL solver; references are the closed-form Gaussian SL (Duffing), a scalar
    root (clearance, Gaussian) and the exact stationary variance by quadrature (exact-density cases)."""
    out = []
    for name, make in VERIFY_CASES.items():
        osc, pdf, ref = make()
        res = solve_oscillator(osc, pdf)
        computed = res.rms["x"] ** 2 / osc.sigma0**2 if res.converged else None
        if ref is None:
            ref = exact_variance(osc) / osc.sigma0**2
        passed = computed is not None and abs(computed - ref) <= tolerance * abs(ref)
        out.append({"name": name, "computed": computed, "reference": float(ref), "tolerance": tolerance,
                    "passed": bool(passed), "iterations": res.iterations})
    return out
