"""Equivalent gains of multi-input elements under jointly Gaussian inputs (solvers/sl/gaussian_gains.py), against
closed forms and one-dimensional reductions computed with adaptive quadrature."""
import casadi as ca
import numpy as np
import pytest
from scipy import integrate
from scipy.special import erfc

from railgen.solvers.sl.gaussian_gains import GaussianGain, gauss_hermite_rule, gaussian_expectation

# correlated inputs (y, psi) with nonzero means
MU = np.array([0.3, -0.4])
S = np.array([[0.5, 0.2], [0.2, 0.7]])


def _gauss_1d(g, m, v):
    """E[g(s)] for s ~ N(m, v) by adaptive quadrature, tight tolerances (the reference)."""
    sd = np.sqrt(v)
    pdf = lambda s: np.exp(-0.5 * (s - m) ** 2 / v) / np.sqrt(2 * np.pi * v)
    val, err = integrate.quad(lambda s: g(s) * pdf(s), m - 40 * sd, m + 40 * sd, epsabs=1e-14, epsrel=1e-13,
                              limit=400, points=[m - sd, m, m + sd])
    assert err < 1e-11
    return val


def _conditional(g, mu, S):
    """E[g(y) psi] = E[g(y) (mu_psi + s_ypsi/s_yy (y - mu_y))] (psi given y is Gaussian)."""
    c = S[0, 1] / S[0, 0]
    return _gauss_1d(lambda y: g(y) * (mu[1] + c * (y - mu[0])), mu[0], S[0, 0])


def _sech2(y):
    return 1.0 / np.cosh(y) ** 2


# --- the rule ---------------------------------------------------------------------------------------------------

def test_rule_is_a_normalised_tensor_product_exact_to_degree_2n_minus_1():
    x, w = gauss_hermite_rule(3, 2)
    assert x.shape == (9, 2) and w.shape == (9,)
    assert w.sum() == pytest.approx(1.0, abs=1e-15) and np.all(w > 0)
    assert w @ (x[:, 0] ** 2 * x[:, 1] ** 4) == pytest.approx(3.0, abs=1e-13)   # degree 4 and 2 <= 5: exact
    assert w @ x[:, 0] ** 6 == pytest.approx(9.0, abs=1e-12)                   # degree 6 > 5: not 15
    assert gauss_hermite_rule(4, 1)[1] @ gauss_hermite_rule(4, 1)[0][:, 0] ** 6 == pytest.approx(15.0, abs=1e-12)


# --- closed forms -----------------------------------------------------------------------------------------------

def _y2psi(z):
    return z[:, 0] ** 2 * z[:, 1]


def _y2psi_jac(z):
    return np.stack([2 * z[:, 0] * z[:, 1], z[:, 0] ** 2], axis=1)


@pytest.mark.parametrize("method", ["jacobian", "stein"])
def test_polynomial_element_is_exact_at_low_order(method):
    """f = y^2 psi: E f = mu_psi (s_yy + mu_y^2) + 2 mu_y s_ypsi, K = [2 (s_ypsi + mu_y mu_psi), s_yy + mu_y^2].
    Order 3 integrates the Stein integrand (f (z - mu), degree 4 in y) exactly, so both orders agree."""
    g = gaussian_expectation(_y2psi, MU, S, order=3, method=method, jacobian=_y2psi_jac)
    (my, mp), syy, syp = MU, S[0, 0], S[0, 1]
    assert isinstance(g, GaussianGain) and g.mean_value.shape == (1,) and g.gain.shape == (1, 2)
    assert g.orders == (3, 7) and g.order == 7 and g.n_evaluations == 9 + 49
    assert g.mean_value[0] == pytest.approx(mp * (syy + my ** 2) + 2 * my * syp, abs=1e-12)
    np.testing.assert_allclose(g.gain[0], [2 * (syp + my * mp), syy + my ** 2], atol=1e-12, rtol=0)
    assert g.error_estimate < 1e-13
    assert g.to_dict()["gain"] == g.gain.tolist()


def _sinpsi(z):
    return np.sin(z[:, 0]) * z[:, 1]


def _sinpsi_jac(z):
    return np.stack([np.cos(z[:, 0]) * z[:, 1], np.sin(z[:, 0])], axis=1)


@pytest.mark.parametrize("method", ["jacobian", "stein"])
def test_sin_times_state_matches_characteristic_function(method):
    """E[psi e^{iy}] = (mu_psi + i s_ypsi) e^{i mu_y - s_yy/2}: E[sin(y) psi] is its imaginary part, E[cos(y) psi]
    its real part; E[sin y] = e^{-s_yy/2} sin mu_y.  Adaptive order to tol = 1e-10."""
    (my, mp), syy, syp = MU, S[0, 0], S[0, 1]
    e = np.exp(-syy / 2)
    Ef = e * (mp * np.sin(my) + syp * np.cos(my))
    K = [e * (mp * np.cos(my) - syp * np.sin(my)), e * np.sin(my)]
    g = gaussian_expectation(_sinpsi, MU, S, order=2, method=method, jacobian=_sinpsi_jac, tol=1e-10)
    assert g.error_estimate <= 1e-10
    assert g.orders == (2, 5, 11, 23)          # the estimate at 11 (difference to 5) is still above tol
    assert abs(g.mean_value[0] - Ef) < 1e-12
    np.testing.assert_allclose(g.gain[0], K, atol=1e-12, rtol=0)
    # the estimate of a fixed low order is honest: it is at least the true error of the returned values
    g5 = gaussian_expectation(_sinpsi, MU, S, order=2, method=method, jacobian=_sinpsi_jac)
    true = max(abs(g5.mean_value[0] - Ef), np.abs(g5.gain[0] - K).max())
    assert g5.error_estimate >= true > 1e-8


def _tanhpsi(z):
    return np.tanh(z[:, 0]) * z[:, 1]


def _tanhpsi_jac(z):
    return np.stack([_sech2(z[:, 0]) * z[:, 1], np.tanh(z[:, 0])], axis=1)


@pytest.mark.parametrize("mu", [np.zeros(2), MU], ids=["zero_means", "nonzero_means"])
def test_tanh_times_state_stein_equals_jacobian_and_1d_reduction(mu):
    """f = tanh(y) psi: K = [E[sech^2(y) psi], E[tanh y]], E f = E[tanh(y) psi]; the psi factor is reduced by
    conditioning on y and the 1-D integrals done by adaptive quadrature.  With zero means K = 0 by symmetry."""
    gj = gaussian_expectation(_tanhpsi, mu, S, order=8, jacobian=_tanhpsi_jac, tol=1e-11)
    gs = gaussian_expectation(_tanhpsi, mu, S, order=8, method="stein", tol=1e-11)
    ref_f = _conditional(np.tanh, mu, S)
    ref_k = [_conditional(_sech2, mu, S), _gauss_1d(np.tanh, mu[0], S[0, 0])]
    for g in (gj, gs):
        assert abs(g.mean_value[0] - ref_f) < 1e-9
        np.testing.assert_allclose(g.gain[0], ref_k, atol=1e-9, rtol=0)
    np.testing.assert_allclose(gj.gain, gs.gain, atol=1e-9, rtol=0)
    assert ref_f > 0.05                                 # E[tanh(y) psi] = s_ypsi/s_yy E[y tanh y] > 0
    if not mu.any():
        np.testing.assert_allclose(gj.gain, 0.0, atol=1e-14)


def test_saturation_of_two_inputs_matches_1d_reduction():
    """f = (tanh(a z1 + b z2), z1 z2): s = a z1 + b z2 ~ N(a.mu, a^T S a), so E f1 = E[tanh s],
    K1 = E[sech^2 s] (a, b); and E[z1 z2] = s12 + mu1 mu2, K2 = (mu2, mu1)."""
    a = np.array([1.3, -0.8])

    def f(z):
        return np.stack([np.tanh(z @ a), z[:, 0] * z[:, 1]], axis=1)

    def jac(z):
        return np.stack([_sech2(z @ a)[:, None] * a, np.stack([z[:, 1], z[:, 0]], axis=1)], axis=1)

    m, v = a @ MU, a @ S @ a
    ref_mean = [_gauss_1d(np.tanh, m, v), S[0, 1] + MU[0] * MU[1]]
    ref_gain = np.array([_gauss_1d(_sech2, m, v) * a, MU[::-1]])
    for method in ("jacobian", "stein"):
        g = gaussian_expectation(f, MU, S, order=8, method=method, jacobian=jac, tol=1e-11)
        assert g.gain.shape == (2, 2)
        np.testing.assert_allclose(g.mean_value, ref_mean, atol=1e-9, rtol=0)
        np.testing.assert_allclose(g.gain, ref_gain, atol=1e-9, rtol=0)


def test_singular_covariance():
    """psi = 2 y exactly (cov of rank 1): the Jacobian form still gives E[df/dz] (the closed form holds for a
    singular S); Stein's form gives the minimum-norm gain, equal to it on the range of S and 0 on its null space."""
    mu, s = np.array([0.3, 0.6]), 0.4
    Sg = s * np.array([[1.0, 2.0], [2.0, 4.0]])
    gj = gaussian_expectation(_y2psi, mu, Sg, order=3, jacobian=_y2psi_jac)
    gs = gaussian_expectation(_y2psi, mu, Sg, order=3, method="stein")
    (my, mp), syy, syp = mu, Sg[0, 0], Sg[0, 1]
    np.testing.assert_allclose(gj.gain[0], [2 * (syp + my * mp), syy + my ** 2], atol=1e-12, rtol=0)
    assert gj.mean_value[0] == pytest.approx(mp * (syy + my ** 2) + 2 * my * syp, abs=1e-12)
    np.testing.assert_allclose(gs.gain @ Sg, gj.gain @ Sg, atol=1e-12, rtol=0)
    assert abs(gs.gain[0] @ np.array([2.0, -1.0])) < 1e-12       # nothing on the null space
    # a degenerate (zero) covariance: the mean value and Jacobian at the mean
    g0 = gaussian_expectation(_y2psi, mu, np.zeros((2, 2)), order=1, jacobian=_y2psi_jac)
    np.testing.assert_allclose(g0.gain[0], _y2psi_jac(mu[None])[0], atol=1e-15)


# --- an element with kinks (d = 1) ------------------------------------------------------------------------------

def _deadband(k, c):
    def f(z):
        x = z[:, 0]
        return np.where(x > c, k * (x - c), np.where(x < -c, k * (x + c), 0.0))

    def jac(z):
        return np.where(np.abs(z[:, 0]) > c, k, 0.0)[:, None]
    return f, jac


def test_deadband_spring_gain_stein_and_jacobian_forms():
    """Dead-band spring under N(0, sigma^2): K = k erfc(c / (sqrt 2 sigma)).  Gauss-Hermite nodes do not sit at
    the kinks, so the error falls slowly and irregularly: Stein's form (integrating f) reaches about 1e-3
    relative at order 287 here, the Jacobian form (integrating a jump) a few percent, and neither reaches a
    tight tol.  The estimate of each has the size of its true error."""
    k, c, sigma = 14400.0, 0.18756, 0.3               # the thesis's primary lateral clearance
    f, jac = _deadband(k, c)
    exact = k * erfc(c / (np.sqrt(2) * sigma))
    gs = gaussian_expectation(f, 0.0, sigma ** 2, order=143, method="stein")
    gj = gaussian_expectation(f, 0.0, sigma ** 2, order=143, jacobian=jac)
    assert gs.order == gj.order == 287
    err_s, err_j = abs(gs.gain[0, 0] - exact), abs(gj.gain[0, 0] - exact)
    assert err_s / exact < 2e-3                                  # 9.5e-4
    assert 1e-2 < err_j / exact < 1e-1                           # 3.0e-2
    assert gs.error_estimate >= 0.3 * err_s and gj.error_estimate >= 0.3 * err_j   # 1.12, 0.33 x
    assert abs(gs.mean_value[0]) < 1e-9 * k                      # an odd element, zero mean input
    # a smooth element at the same tolerance converges; the dead band does not and says so
    # (a softening spring of stiffness k at 0 saturating at 2 k c; it converges geometrically, if slowly, as its
    # poles at +-i pi c lie within 2 sigma of the real axis)
    w = 2 * c
    spring, stiffness = (lambda z: k * w * np.tanh(z / w)), (lambda z: k * _sech2(z / w))
    smooth = gaussian_expectation(spring, 0.0, sigma ** 2, order=8, jacobian=stiffness, tol=1e-6 * k)
    assert smooth.error_estimate <= 1e-6 * k and smooth.orders == (8, 17, 35, 71)
    for method in ("jacobian", "stein"):
        with pytest.raises(ValueError, match=r"tol = .* not reached: at order 300 .* estimate is"):
            gaussian_expectation(f, 0.0, sigma ** 2, order=8, method=method, jacobian=jac, tol=1e-6 * k)
    smooth_143 = gaussian_expectation(spring, 0.0, sigma ** 2, order=143, jacobian=stiffness)
    assert smooth_143.error_estimate < 1e-14 * k < 1e-9 * gj.error_estimate


def test_deadband_error_estimate_over_clearances():
    """How often the estimate is at least 0.3 x the true error, over 30 clearances and 5 orders (measured: 96 %
    for Stein's form, 86 % for the Jacobian form; the worst cases underestimate ~30x: kinks alias)."""
    hits = {"stein": [], "jacobian": []}
    top = []
    for c in np.linspace(0.05, 1.5, 30):
        f, jac = _deadband(2.0, c)
        exact = 2.0 * erfc(c / np.sqrt(2))
        for n in (8, 17, 35, 71, 143):
            for method in hits:
                g = gaussian_expectation(f, 0.0, 1.0, order=n, method=method, jacobian=jac)
                err = abs(g.gain[0, 0] - exact)
                hits[method].append(g.error_estimate >= 0.3 * err)
                if method == "stein" and g.order == 287:
                    top.append(err / exact)
    assert np.mean(hits["stein"]) >= 0.9 and np.mean(hits["jacobian"]) >= 0.8
    assert max(top) < 1e-2 and np.median(top) < 2e-3                 # Stein at order 287: 6e-3 worst, 1e-3 median


# --- casadi -----------------------------------------------------------------------------------------------------

def test_casadi_function_by_ad_equals_numpy_with_explicit_jacobian():
    z = ca.SX.sym("z", 2)
    F = ca.Function("sin_psi", [z], [ca.sin(z[0]) * z[1]])
    gc = gaussian_expectation(F, MU, S, order=8)
    gn = gaussian_expectation(_sinpsi, MU, S, order=8, jacobian=_sinpsi_jac)
    assert (gc.order, gc.n_evaluations) == (gn.order, gn.n_evaluations)
    np.testing.assert_allclose(gc.mean_value, gn.mean_value, atol=1e-14, rtol=0)
    np.testing.assert_allclose(gc.gain, gn.gain, atol=1e-14, rtol=0)
    assert gc.error_estimate == pytest.approx(gn.error_estimate, rel=1e-6, abs=1e-15)
    # two outputs, a row-shaped input and a fixed parameter input
    zr, p = ca.SX.sym("z", 1, 2), ca.SX.sym("p", 2)
    G = ca.Function("sat", [zr, p], [ca.vertcat(p[0] * ca.tanh(p[1] * zr[0]) * zr[1], zr[0] * zr[1])])
    gc2 = gaussian_expectation(G, MU, S, order=8, args=[[2.0, 1.5]])
    f2 = lambda q: np.stack([2 * np.tanh(1.5 * q[:, 0]) * q[:, 1], q[:, 0] * q[:, 1]], axis=1)
    j2 = lambda q: np.stack([np.stack([3 * _sech2(1.5 * q[:, 0]) * q[:, 1], 2 * np.tanh(1.5 * q[:, 0])], 1),
                             np.stack([q[:, 1], q[:, 0]], 1)], axis=1)
    gn2 = gaussian_expectation(f2, MU, S, order=8, jacobian=j2)
    np.testing.assert_allclose(gc2.gain, gn2.gain, atol=1e-14, rtol=0)
    np.testing.assert_allclose(gc2.mean_value, gn2.mean_value, atol=1e-14, rtol=0)
    gs2 = gaussian_expectation(G, MU, S, order=8, args=[[2.0, 1.5]], method="stein")
    gns2 = gaussian_expectation(f2, MU, S, order=8, method="stein")
    np.testing.assert_allclose(gs2.gain, gns2.gain, atol=1e-14, rtol=0)
    np.testing.assert_allclose(gs2.gain, gn2.gain, atol=2 * gs2.error_estimate, rtol=0)  # 6e-6 at order 17


# --- bad inputs -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    (dict(mean=MU, cov=[[1.0, 2.0], [2.0, 1.0]]), "cov must be positive semidefinite"),
    (dict(mean=MU, cov=[[1.0, 0.2], [0.1, 1.0]]), "cov must be symmetric"),
    (dict(mean=MU, cov=np.eye(3)), r"cov must have shape \(2, 2\)"),
    (dict(mean=[[0.1, 0.2]], cov=S), "mean must be"),
    (dict(mean=MU, cov=[[np.nan, 0], [0, 1]]), "cov must be finite"),
    (dict(mean=MU, cov=S, order=0), "order must be >= 1"),
    (dict(mean=MU, cov=S, order=2.5), "order must be an integer"),
    (dict(mean=MU, cov=S, order=10, max_order=10), "order must be below max_order"),
    (dict(mean=MU, cov=S, max_order=400), "max_order must be <= 300"),
    (dict(mean=MU, cov=S, method="monte_carlo"), "method must be one of"),
    (dict(mean=MU, cov=S, tol=-1.0), "tol must be a positive"),
    (dict(mean=MU, cov=S, jacobian=None), "jacobian is required"),
    (dict(mean=MU, cov=S, jacobian=lambda z: np.zeros((len(z), 2, 2))), r"jacobian must return .*\(N, m, d\)"),
    (dict(mean=MU, cov=S, args=[1.0]), "args is only for a casadi Function"),
])
def test_bad_inputs_name_the_parameter(kwargs, match):
    kwargs.setdefault("jacobian", _y2psi_jac)
    with pytest.raises(ValueError, match=match):
        gaussian_expectation(_y2psi, **kwargs)


def test_bad_element_outputs_and_unreached_tol():
    with pytest.raises(ValueError, match=r"func must return an array of shape \(N, m\)"):
        gaussian_expectation(lambda z: np.zeros((3, 1)), MU, S, method="stein")
    with pytest.raises(ValueError, match="non-finite values"):
        with np.errstate(over="ignore"):
            gaussian_expectation(lambda z: np.exp(z[:, 0] ** 4), MU, S, order=20, method="stein")
    z = ca.SX.sym("z", 3)
    with pytest.raises(ValueError, match="func's first input has 3 entries"):
        gaussian_expectation(ca.Function("f", [z], [z[0]]), MU, S)
    with pytest.raises(ValueError, match="args must give the 0 further inputs"):
        gaussian_expectation(ca.Function("f", [z[:2]], [z[0]]), MU, S, args=[1.0])
    with pytest.raises(ValueError, match=r"tol = 1e-12 not reached: at order 40 \(max_order = 40\) the error "
                                         r"estimate is [0-9.e-]+"):
        f, jac = _deadband(1.0, 0.5)
        gaussian_expectation(f, 0.0, 1.0, order=4, jacobian=jac, tol=1e-12, max_order=40)
    with pytest.raises(ValueError, match="order must be >= 1"):
        gauss_hermite_rule(0, 2)
    with pytest.raises(ValueError, match="needs .* nodes, more than MAX_NODES"):
        gauss_hermite_rule(100, 4)
