"""Creep laws: the A.9 saturation reduces to linear Kalker at small creepage and to mu N at large."""
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from railgen.derivation.creep import (creep_law, kalker_linear, saturated_forces, saturated_forces_numeric,
                                      saturation_factor)
from railgen.derivation import symbols as S


def test_kalker_linear_is_a8():
    xx, xy, xs = sp.symbols("xi_x xi_y xi_sp")
    Fx, Fy, Mz = kalker_linear(xx, xy, xs)
    assert sp.simplify(Fx + S.f33 * xx) == 0                      # A.8.2
    assert sp.simplify(Fy + S.f11 * xy + S.f12 * xs) == 0         # A.8.1
    assert sp.simplify(Mz - S.f12 * xy + S.f22 * xs) == 0         # A.8.3


@settings(max_examples=200, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(1e3, 1e5))
def test_small_creepage_is_linear(ux, uy, muN):
    """For |F| << mu N the limited force equals the unlimited one to first order: error ~ |F|/(3 mu N)."""
    Fx, Fy = 1e-6 * muN * ux, 1e-6 * muN * uy
    gx, gy = saturated_forces_numeric(Fx, Fy, muN)
    assert gx == pytest.approx(Fx, rel=1e-6, abs=1e-300)
    assert gy == pytest.approx(Fy, rel=1e-6, abs=1e-300)


@settings(max_examples=200, deadline=None)
@given(st.floats(-1, 1).filter(lambda v: abs(v) > 1e-3), st.floats(-1, 1), st.floats(3.0, 1e6), st.floats(1e3, 1e5))
def test_large_creepage_saturates_at_mu_N(ux, uy, excess, muN):
    """Beyond F' = 3 the resultant is exactly mu N and keeps the direction of the unlimited force."""
    norm = np.hypot(ux, uy)
    Fx, Fy = excess * muN * ux / norm, excess * muN * uy / norm
    gx, gy = saturated_forces_numeric(Fx, Fy, muN)
    assert np.hypot(gx, gy) == pytest.approx(muN, rel=1e-12)
    assert np.arctan2(gy, gx) == pytest.approx(np.arctan2(Fy, Fx), abs=1e-12)


def test_saturation_is_smooth_and_monotone():
    """The cubic of A.9.5 joins the limit at F' = 3 with value 1 and zero slope, and rises monotonically."""
    F = sp.Symbol("F", positive=True)
    cubic = sp.expand(F * (1 - F / 3 + F**2 / 27))
    assert cubic.subs(F, 3) == 1 and sp.diff(cubic, F).subs(F, 3) == 0
    assert sp.diff(cubic, F).subs(F, 0) == 1                      # slope 1: linear Kalker at the origin
    f = np.linspace(0, 6, 601)
    r = f * np.array([float(saturation_factor(sp.Float(v))) if v > 0 else 1.0 for v in f])
    assert np.all(np.diff(r) >= -1e-15) and r[-1] == pytest.approx(1.0)


def test_symbolic_and_numeric_saturation_agree():
    Fx, Fy, N = sp.symbols("F_x F_y N", positive=True)
    gx, gy = saturated_forces(Fx, Fy, N)
    for vals in [(10.0, 20.0, 100.0), (200.0, 100.0, 50.0), (1.0, 0.0, 1.0)]:
        sub = dict(zip((Fx, Fy, N), vals))
        nx, ny = saturated_forces_numeric(*vals)
        assert float(gx.subs(sub)) == pytest.approx(float(nx), rel=1e-13)
        assert float(gy.subs(sub)) == pytest.approx(float(ny), rel=1e-13)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="mu_N"):
        saturated_forces_numeric(1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="known creep laws: linear_kalker, heuristic_saturation, polach"):
        creep_law("fastsim")
