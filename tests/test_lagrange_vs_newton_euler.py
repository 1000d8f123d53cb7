"""Newton-Euler (angular momentum rate) and Lagrange (kinetic energy) give the same inertial and gyroscopic terms."""
import pytest
import sympy as sp

from railgen.derivation import lagrange as L
from railgen.derivation import symbols as S
from railgen.derivation.axes import axes as ax
from railgen.derivation.kinematics import angular_momentum_rate, betadot
from railgen.derivation.ordering import SMALL_ANGLES, truncate
from railgen.derivation.wheelset import general_equations

#: the symbolic derivation (cached in the process) is made once: the derivation's tests run on one xdist worker
pytestmark = pytest.mark.xdist_group("derivation")

H_RATE = angular_momentum_rate()


def test_generalised_inertia_equals_momentum_rate_exactly():
    """Q_q = dH/dt . d(omega)/d(q_dot): the yaw rate enters omega along k''', the roll rate along i''."""
    Q = L.generalised_inertia()
    assert sp.simplify(Q["yaw"] - H_RATE.dot(ax.k3)) == 0
    assert sp.simplify(Q["roll"] - H_RATE.dot(ax.i2)) == 0


def test_small_angle_form_is_a35():
    """Both routes, truncated to first order in yaw and roll, give A.3.5 (transcribed here from the seed):
    dH/dt = (I_wx phi'' - I_wy Omega psi') i''' + I_wy beta'' j''' + (I_wy Omega phi' + I_wx psi'') k'''."""
    Omega = S.V / S.r0
    a35_roll = S.I_wx * S.phiddot - S.I_wy * Omega * S.psidot
    a35_yaw = S.I_wy * Omega * S.phidot + S.I_wx * S.psiddot
    Q = L.generalised_inertia()
    nominal = {betadot: 0}
    for lagrange, newton, printed in ((Q["roll"], H_RATE[0], a35_roll), (Q["yaw"], H_RATE[2], a35_yaw)):
        assert sp.simplify(truncate(lagrange.subs(nominal), SMALL_ANGLES) - printed) == 0
        assert sp.simplify(truncate(newton.subs(nominal), SMALL_ANGLES) - printed) == 0


def test_constrained_lagrange_matches_projected_newton_euler():
    """With phi = Phi(dy), z = Z(dy) the excursion's generalised inertia is Newton's lateral + z' vertical + Phi' roll."""
    Qc = L.constrained_generalised_inertia()
    rates = L.constraint_rates()
    Hc = H_RATE.subs(rates)
    dPhi, dZ = sp.diff(L.Phi, S.dy), sp.diff(L.Z, S.dy)
    projected = S.M * S.dyddot + S.M * rates[S.zddot] * dZ + dPhi * Hc.dot(ax.i2.subs(rates))
    assert sp.simplify(Qc["lateral"] - projected) == 0
    assert sp.simplify(Qc["yaw"] - Hc.dot(ax.k3)) == 0


def test_general_level_inertia_is_the_lagrangian_one_to_thesis_order():
    """The yaw gyroscopic coupling I_wy (V/r0) phidot and the lateral inertia M y'' of A.6.18-19 are what the
    constrained Lagrangian gives at first order in yaw and roll (the roll-inertia terms are second order)."""
    Qc = L.constrained_generalised_inertia()
    small = SMALL_ANGLES + (L.Phi,)
    g = general_equations()
    inertial_yaw = sum(t for t in sp.Add.make_args(g.yaw) if t.has(S.psiddot, S.phidot))
    inertial_lat = sum(t for t in sp.Add.make_args(g.lateral) if t.has(S.yddot))
    rates = L.constraint_rates()
    q_yaw = truncate(Qc["yaw"].subs(betadot, 0), small)
    q_lat = truncate(Qc["lateral"].subs(betadot, 0).xreplace({L.Z: 0}).doit(), small)
    assert sp.simplify(q_yaw - inertial_yaw.subs(rates)) == 0
    assert sp.simplify(q_lat - inertial_lat.subs(S.yddot, S.dyddot)) == 0
