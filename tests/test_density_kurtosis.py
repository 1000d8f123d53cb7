"""Kurtosis of the trapezoidal density (closed form against quadrature) and the seed's Section 3.4 statement ("at low
speeds the wheelset excursions have PDF closer to the Gaussian density function", quoted in Section 5.3.2) against
the simulation of the half carbody on the recovered Heumann geometry, class 6 (docs/density_blend.md).

The helpers are those of ``docs/scripts/density_kurtosis.py`` (the script that prints the tables of the docs).
"""
import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

from railgen.models import load_model
from railgen.solvers.sl.describing import trapezoid_shape, trapezoidal_density
from railgen.studies.specs import geometry_from_spec

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("density_kurtosis")

_spec = importlib.util.spec_from_file_location(
    "railgen_docs_density_kurtosis",
    Path(__file__).resolve().parents[1] / "docs" / "scripts" / "density_kurtosis.py")
dk = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(dk)

MODEL = load_model("sdp40_half_thesis")
CLEARANCE = dict(zip(MODEL.parameter_names, MODEL.parameters()))["delta_y_1"]
SEEDS = range(8)


def _moments(pdf, sigma, a):
    c, b = trapezoid_shape(sigma, a)
    pts = [p for p in (c,) if 0 < p < b]
    m = [2 * integrate.quad(lambda x: x**k * pdf(x, sigma), 0, b, points=pts or None, epsabs=0,
                            epsrel=1e-13, limit=200)[0] for k in (0, 2, 4)]
    return m


# every case of Figure 5.12 with the axle clearance as the fixed parameter: triangle (cases 1-2), support held at
# the clearance (3-4), the uniform density at a/sqrt(3), flat part held at the clearance (5)
SIGMAS = [f * CLEARANCE for f in (0.1, 1 / np.sqrt(6), 0.5, 0.55, 1 / np.sqrt(3), 0.7, 1.0, 3.0, 20.0)]


@pytest.mark.parametrize("sigma", SIGMAS)
def test_trapezoid_kurtosis_against_quadrature(sigma):
    """kappa_T of the closed form (sum of two uniform variables) against E[x^4]/E[x^2]^2 by quadrature of the
    density the SL integrates (mass 1 and variance sigma^2 checked too)."""
    m0, m2, m4 = _moments(trapezoidal_density(CLEARANCE).pdf, sigma, CLEARANCE)
    assert m0 == pytest.approx(1.0, rel=1e-10)
    assert m2 == pytest.approx(sigma**2, rel=1e-10)
    assert dk.trapezoid_kurtosis(sigma, CLEARANCE) == pytest.approx(m4 / m2**2, rel=1e-10)


@pytest.mark.parametrize("w", [0.0, 0.3, 1.0])
def test_mixture_kurtosis_gives_the_share(w):
    """A mixture (1 - w) Gaussian + w trapezoid of equal variance has kurtosis (1 - w) 3 + w kappa_T (quadrature),
    so w = (3 - kappa)/(3 - kappa_T) recovers the share."""
    sigma = 0.5 * CLEARANCE
    trap = trapezoidal_density(CLEARANCE).pdf
    gauss = lambda x: np.exp(-0.5 * (x / sigma) ** 2) / (np.sqrt(2 * np.pi) * sigma)      # noqa: E731
    mix = lambda x, s: (1 - w) * gauss(x) + w * trap(x, s)                                  # noqa: E731
    m2, m4 = (2 * integrate.quad(lambda x: x**k * mix(x, sigma), 0, 12 * sigma, points=[CLEARANCE],
                                 epsabs=0, epsrel=1e-12, limit=200)[0] for k in (2, 4))
    kT = dk.trapezoid_kurtosis(sigma, CLEARANCE)
    assert m4 / m2**2 == pytest.approx((1 - w) * 3 + w * kT, rel=1e-9)
    assert (3 - m4 / m2**2) / (3 - kT) == pytest.approx(w, abs=1e-9)


@pytest.fixture(scope="module")
def measured():
    table, _ = geometry_from_spec(MODEL, "heumann")
    return dk.measure(MODEL, table, (40.0, 60.0), SEEDS)


def test_leading_excursion_is_closer_to_gaussian_at_40_than_at_60_mph(measured):
    """Section 3.4 holds for the leading wheelset: |3 - kappa| is smaller at 40 than at 60 mph by more than the
    90 % interval of the difference (Welch, over the seeds)."""
    d, half = dk.distance_difference(measured, "excursion_1", 40.0, 60.0)
    assert d > half, (d, half)


def test_middle_excursion_shows_no_difference_between_40_and_60_mph(measured):
    """... but not for the middle wheelset: its difference is inside its own 90 % interval of zero."""
    d, half = dk.distance_difference(measured, "excursion_2", 40.0, 60.0)
    assert abs(d) < half, (d, half)


def test_excursions_at_40_mph_are_not_gaussian(measured):
    """"Closer to the Gaussian" is relative: at 40 mph every excursion's kurtosis interval lies below 3 (lighter
    tails: the flange), and its share of the trapezoid w = (3 - kappa)/(3 - kappa_T) lies above zero."""
    rows = [r for r in dk.summarize(MODEL, measured) if r["speed_mph"] == 40.0 and r["input"].startswith("exc")]
    assert len(rows) == 3
    for r in rows:
        assert r["kappa_ci"][1] < 3.0, r
        assert r["w_ci"][0] > 0.0, r


def test_yaw_strokes_have_heavier_tails_than_gaussian(measured):
    """The primary yaw strokes are leptokurtic at both speeds (kurtosis interval above 3): no mixture of the
    Gaussian and the trapezoid (kappa <= 3) describes them; their rms lies inside the hardening spring's linear
    range, where the density does not change the gain."""
    fixed = dk.fixed_parameters(MODEL)
    for r in dk.summarize(MODEL, measured):
        if r["input"].startswith("yaw"):
            assert r["kappa_ci"][0] > 3.0, r
            assert r["rms"] < fixed[r["input"]], r
