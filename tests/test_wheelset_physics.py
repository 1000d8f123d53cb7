"""Physics checks on numbers from the derived equations: closed forms the levels must reproduce."""
import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

from railgen.derivation import symbols as S
from railgen.derivation.levels import derive

#: the symbolic derivation (cached in the process) is made once: the derivation's tests run on one xdist worker
pytestmark = pytest.mark.xdist_group("derivation")

Q = (S.y, S.psi)
QD = (S.ydot, S.psidot)
QDD = (S.yddot, S.psiddot)


def _matrices(residuals, values):
    """M, C, K of residuals linear in (q, qdot, qddot), at numeric parameter values."""
    res = [sp.expand(r.subs(values)) for r in residuals]
    jac = lambda vars_: np.array([[float(sp.diff(r, v)) for v in vars_] for r in res])  # noqa: E731
    for r in res:   # linear: nothing left once q, qdot, qddot are zero
        assert float(r.subs({v: 0 for v in Q + QD + QDD})) == 0.0
    return jac(QDD), jac(QD), jac(Q)


def _eigenvalues(M, C, K):
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    return np.linalg.eigvals(A)


def _free_conical(scale, a1):
    eqs = derive("conical")
    V = 1000.0
    values = {S.M: 30.0, S.I_wx: 16500.0, S.I_wy: 3600.0, S.a: 29.562, S.r0: 20.0, S.V: V, S.L_A: 56000.0,
              S.delta0: 0.0366, S.lam: 0.05, S.a1: a1, S.f11: 3.59e6 * scale, S.f33: 4.055e6 * scale, S.f12: 0,
              S.f22: 0, S.F_susp_y: 0, S.M_susp_z: 0, S.y_r: 0, S.y_rdot: 0}
    lam = _eigenvalues(*_matrices([eqs.lateral, eqs.yaw], values))
    oscillatory = lam[np.abs(lam.imag) > 1e-9]
    slow = oscillatory[np.argmin(np.abs(oscillatory))]
    return abs(slow.imag), values


@pytest.mark.parametrize("a1", [0.0, 0.05])
def test_klingel_frequency_in_the_large_creep_limit(a1):
    """Conical level, free wheelset: the kinematic oscillation tends to Klingel's omega = V sqrt(lambda/(a r0)).

    With roll (a1 != 0) the roll-rate creepage r0 phidot stretches the lateral kinematics by (1 + a1 r0/a), so the
    limit is omega^2 = V^2 lambda / (a r0 (1 + a1 r0 / a)) (a second closed form, derived by hand from A.8.21-22).
    """
    errors = []
    for scale in (1.0, 10.0, 100.0, 1000.0):
        omega, v = _free_conical(scale, a1)
        exact = v[S.V] * np.sqrt(v[S.lam] / (v[S.a] * v[S.r0] * (1 + a1 * v[S.r0] / v[S.a])))
        errors.append(abs(omega - exact) / exact)
    assert errors[-1] < 1e-7
    assert all(e1 > 10 * e2 for e1, e2 in zip(errors, errors[1:]))   # converging as the creep grows


def _spring_wheelset(V):
    eqs = derive("linear_profile")
    k_y, k_psi = 1e6, 2e6
    values = {S.M: 1500.0, S.I_wx: 1000.0, S.I_wy: 0.0, S.a: 0.75, S.r0: 0.45, S.V: V, S.L_A: 0.0, S.lam: 0.15,
              S.Delta: 0.0, S.a1: 0.0, S.f11: 8e6, S.f33: 12e6, S.f12: 0.0, S.f22: 0.0, S.y_r: 0.0, S.y_rdot: 0.0,
              S.F_susp_y: -k_y * S.y, S.M_susp_z: -k_psi * S.psi}
    res = [r.subs({S.r_m: S.r0, S.delta_m: 0}) for r in (eqs.lateral, eqs.yaw)]
    return np.max(_eigenvalues(*_matrices(res, values)).real)


def test_critical_speed_of_a_sprung_wheelset():
    """Linear profile level, couplings off: the eigenvalue crossing is the closed-form critical speed."""
    m, I, f11, f33, a, r0, lam, ky, kpsi = 1500.0, 1000.0, 8e6, 12e6, 0.75, 0.45, 0.15, 1e6, 2e6
    B = I * f11 + m * a**2 * f33
    Vc2 = 4 * a * r0 * B * (a**2 * f33 * ky + f11 * kpsi) / (4 * lam * B**2 - a * r0 * (m * kpsi - I * ky)**2)
    Vc = np.sqrt(Vc2)
    assert Vc == pytest.approx(53.3255, abs=5e-5)
    assert _spring_wheelset(0.9 * Vc) < 0 < _spring_wheelset(1.1 * Vc)
    crossing = brentq(_spring_wheelset, 0.9 * Vc, 1.1 * Vc, xtol=1e-12, rtol=1e-14)
    assert crossing == pytest.approx(Vc, rel=1e-6)
