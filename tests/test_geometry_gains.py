"""Describing-function tables from a geometry table, against independent quadratures of the derived functions."""
import numpy as np
import pytest
import sympy as sp
from scipy import integrate

from railgen.derivation import symbols as S
from railgen.derivation.levels import named_definitions
from railgen.models import load_model
from railgen.solvers.sl.geometry_gains import describing_table
from railgen.solvers.simulation.simulate import linear_geometry_table
from railgen.solvers.sl.statlin import statlin

#: the symbolic derivation (cached in the process) is made once: the derivation's tests run on one xdist worker
pytestmark = pytest.mark.xdist_group("derivation")

MODEL = load_model("sdp40_half_thesis")
A = dict(zip(MODEL.parameter_names, MODEL.parameters()))["a"]


def _flanged_geometry(x):
    """A tread of conicity 0.05 and a flange that steepens the contact angle beyond 0.3 in (an analytic profile)."""
    d0 = 0.0366
    ramp = lambda v: np.where(v > 0.3, 1.5 * (v - 0.3) ** 2, 0.0)   # noqa: E731   (48 degrees at 1 in)
    rL, rR = 20 + 0.05 * x + 0.5 * ramp(x), 20 - 0.05 * x + 0.5 * ramp(-x)
    dL, dR = d0 + 0.06 * x + ramp(x), d0 - 0.06 * x + ramp(-x)
    phi = (rL - rR) / (2 * A)
    return np.column_stack([rL, rR, dL, dR, phi])


def test_linear_profile_gains_are_its_constants():
    t = describing_table(MODEL, linear_geometry_table(MODEL, 0.1, 2.5, 0.04), "gaussian")
    assert np.allclose(t.gains[:, 0], 0.1, rtol=1e-12) and np.allclose(t.gains[:, 1], 0.04, rtol=1e-12)


@pytest.mark.parametrize("sigma", [0.05, 0.15, 0.3])
def test_gaussian_gains_match_quadrature_of_the_derived_functions(sigma):
    """k_g, k_Delta1, k_Delta2 of a flanged analytic profile: the generated geometry functions on the table against
    scipy quadrature of the sympy definitions (lambdified) of Delta_L, Delta_1, Delta_2."""
    x = MODEL.geometry_grid()
    table = describing_table(MODEL, _flanged_geometry(x), "gaussian", sigmas=[sigma])
    defs = named_definitions()
    prim = (S.r_L, S.r_R, S.delta_L, S.delta_R, S.phi)
    dummies = sp.symbols("rl rr dl dr ph")
    for col, func in ((2, S.Delta_L), (3, S.Delta_1), (4, S.Delta_2)):
        f = sp.lambdify(dummies, defs[func].subs(S.a, A).xreplace(dict(zip(prim, dummies))), "numpy")
        g = lambda v: f(*_flanged_geometry(np.atleast_1d(v)).T)[0]   # noqa: E731
        w = lambda v: np.exp(-0.5 * (v / sigma) ** 2)                 # noqa: E731
        num = integrate.quad(lambda v: v * g(v) * w(v), -1, 1, points=[-0.3, 0.3], limit=200)[0]
        den = integrate.quad(lambda v: v * v * w(v), -1, 1, limit=200)[0]
        assert table.gains[0, col] == pytest.approx(A * num / den, rel=2e-4)


def test_statlin_runs_on_a_user_geometry():
    x = MODEL.geometry_grid()
    res = statlin(MODEL, speed_mph=40, grid="thesis", geometry=_flanged_geometry(x))
    assert res.converged and res.inputs["profile"] == "custom geometry"
    lam = res.gains["lambda_1"]
    table = describing_table(MODEL, _flanged_geometry(x), "gaussian")
    assert lam == pytest.approx(float(table(res.rms["excursion_1"])[0]), rel=1e-3)
