"""Statistical linearization at every level from the generated elements (issue 12): against the thesis's tables
route on the same geometry, against the exact linear covariance, and the quadrature against closed forms."""
import numpy as np
import pytest

from railgen.derivation.description import default_description
from railgen.derivation.generate import generate
from railgen.models import load_model
from railgen.solvers.simulation.covariance import stationary_covariance
from railgen.solvers.sl.element_sl import ElementStatisticalLinearization
from railgen.solvers.sl.gaussian_gains import gaussian_expectation
from railgen.solvers.sl.statlin import statlin
from railgen.studies.specs import geometry_from_spec

THESIS = load_model("sdp40_half_thesis")
HEUMANN, _ = geometry_from_spec(THESIS, "heumann")


def _model(description, level, tmp_path_factory, creep_law="linear_kalker", variant="half"):
    folder = tmp_path_factory.getbasetemp() / "element_models"
    name = f"{description.name}_{variant}_{level}" + ("_saturated" if creep_law == "heuristic_saturation" else "")
    if not (folder / name / "manifest.json").is_file():
        generate(description, (variant,), level, folder, creep_law=creep_law)
    return load_model(name, folder=folder)


@pytest.mark.parametrize("speed", [40.0, 60.0])
def test_thesis_level_elements_equal_tables_route(speed):
    """The element route (Gaussian gains of the generated wheel/rail functions by quadrature) reproduces the
    tables route (describing functions (4.47)-(4.51) of the same geometry) at the thesis level: every rms within
    0.5 % (measured: 0.03 %)."""
    tables = statlin(THESIS, speed_mph=speed, geometry=HEUMANN)
    elements = statlin(THESIS, speed_mph=speed, geometry=HEUMANN, route="elements")
    assert tables.status == elements.status == "stable"
    assert elements.inputs["route"] == "elements"
    for k, v in tables.rms.items():
        assert elements.rms[k] == pytest.approx(v, rel=5e-3), k
    # a mirror-symmetric geometry: every element is odd, the response has no mean
    assert max(abs(v) for v in elements.means.values()) < 1e-12
    # the quadrature reports its order and an error estimate per element
    for q in elements.gain_quadrature.values():
        assert q["order"] > 0 and 0 <= q["error_estimate"] < 0.01 * q["largest_gain"]


def test_element_form_linearized_at_rest_is_the_rhs_jacobian():
    """With each element's gains its exact Jacobian at the centred position (by AD of its generated function),
    the element form's matrices give the AD Jacobian of the nonlinear rhs (an independent route: the rhs is
    assembled from the nonlinear residuals, the element form from the terms the derivation identified)."""
    import casadi as ca
    m = THESIS
    sl = ElementStatisticalLinearization(m, HEUMANN, 60.0)
    p, V = m.parameters(), sl.V
    g = np.zeros(len(sl.gain_names))
    look = m.function("geometry_at")
    for e in sl.elements:
        f, coefficients = e["function"], e["coefficients"]
        z = ca.MX.sym("z", f.numel_in(0))
        jf = ca.Function("j", [z], [ca.jacobian(f(z, coefficients(look(z[0], HEUMANN), p, V)), z)])
        g[e["gains"]] = np.array(jf(np.zeros(f.numel_in(0))))
    # the suspension elements' gains: their slopes at rest (inside the dead band, the hardening spring's k1);
    # the Coulomb element has none, so the comparison leaves out its rows by giving it a zero gain on both sides
    for kind, iz, ig, pr in sl.suspension:
        g[ig] = {"deadband_spring": 0.0, "hardening_spring": pr.get("stiffness", 0.0), "coulomb": 0.0}[kind]
    M, C, K, B0, B1 = sl.matrices(g)
    A, _ = m.rhs_jacobian()(np.zeros(len(m.states)), np.zeros(len(m.manifest["inputs"])), p, V, HEUMANN)
    A = np.array(A)
    n = len(m.coordinates)
    Minv = np.linalg.inv(M)
    A_el = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    # the rhs at rest: the Coulomb centreplate's sign() has zero slope, as its zero gain here
    assert np.allclose(A_el, A, rtol=1e-9, atol=1e-9 * np.abs(A).max())


def test_linear_model_equals_lyapunov(tmp_path_factory):
    """The SDP40 at the conical level (profile constants of a cone added to its description) with its suspension
    made linear (no dead band, no hardening, no centreplate friction) on a conical geometry is a linear system:
    the element route's SL is then its linear response, and its variances equal the exact stationary covariance
    (Lyapunov, shaping filter, Pade delays)."""
    from railgen.derivation.description import parse_description
    from railgen.models import builtin_description_raw
    raw = builtin_description_raw("sdp40")
    raw["parameters"].update({"lambda": 0.05, "Delta": 0.0, "a1": 0.05})
    m = _model(parse_description(raw, "sdp40 with a cone"), "conical", tmp_path_factory)
    P = dict(zip(THESIS.parameter_names, THESIS.parameters()))
    linear = {"delta_y_1": 0.0, "delta_y_2": 0.0, "delta_y_3": 0.0, "Tcp": 0.0,
              **{f"kpsi2_{i}": P[f"kpsi1_{i}"] for i in (1, 2, 3)}}
    sl = ElementStatisticalLinearization(m, geometry_from_spec(m, "conical:0.05")[0], 60.0, parameters=linear,
                                         grid=np.logspace(-4, 2.5, 30001))
    res = sl.solve()
    assert res.status == "stable"
    M, C, K, B0, B1 = sl.matrices(sl.gains(res_unknowns(sl, res)))
    var_l = stationary_covariance(M, C, K, B0, B1, sl.tau, sl.Zx, sl.Zu, sl.V, sl.track, pade_sections=8)
    got = np.array([res.rms[k] for k in sl.z_names]) ** 2
    # the vehicle's responses; the alignment's own rate (an input of the roll element) has a spectrum that falls
    # as 1/omega^2 only, so 0.8 % of its variance lies above the grid's 316 Hz
    vehicle = [k for k, z in enumerate(sl.z_names) if not z.startswith("u_")]
    assert np.allclose(got[vehicle], var_l[vehicle], rtol=5e-4)
    assert np.max(np.abs(got[vehicle] / var_l[vehicle] - 1)[:9]) < 1e-6      # displacements and strokes


def res_unknowns(sl, res):
    """The solver's unknowns of a result: its rms values and correlations."""
    C = np.diag([res.rms[z] ** 2 for z in sl.z_names])
    for (a, b) in sl.pairs:
        C[a, b] = C[b, a] = res.correlations[f"{sl.z_names[a]},{sl.z_names[b]}"] * np.sqrt(C[a, a] * C[b, b])
    return sl.unknowns(C)


# Every level's rms at 40 mph against the thesis level's (tables route, the same Heumann geometry), measured for
# issue 22 as level / thesis - 1, largest |difference| per group of nonlinearity inputs:
#
#   level          excursions and lateral strokes        yaw strokes and bolster yaw rate
#   general        0.11 % (excursion_1)                  0.23 % (yaw_stroke_1)
#   linear_creep   0.12 % (excursion_3)                  0.23 % (yaw_stroke_1)
#   small_angle    2.77 % (excursion_1)                  6.46 % (yaw_stroke_1)
#
# The general and linear_creep levels differ from the thesis level by their wheel/rail terms only (on the tread, a
# few tenths of a per cent; the element and tables routes themselves agree to 0.03 %,
# test_thesis_level_elements_equal_tables_route); the small_angle level's small-contact-angle assumptions
# (docs/levels.md) show most in the leading wheelset (its excursion +2.8 %, its yaw stroke +6.5 %).  Tolerance:
# about twice the largest measured difference of the level and group, rounded up, with a floor of 0.5 % (the
# element/tables routes' tolerance): 0.5 % (0.23 %), 6 % (2.77 %), 13 % (6.46 %).
LEVEL_TOLERANCE = {"general": {"lateral": 0.005, "yaw": 0.005},
                   "linear_creep": {"lateral": 0.005, "yaw": 0.005},
                   "small_angle": {"lateral": 0.06, "yaw": 0.13}}


@pytest.mark.parametrize("level", ["general", "linear_creep", "small_angle"])
def test_every_level_converges(level, tmp_path_factory):
    """SL converges at the levels whose wheel/rail terms are products of even and odd functions and the motion,
    and stays near the thesis level at 40 mph (the levels differ little on a tread contact): every rms (all
    nonlinearity inputs) within the level's tolerance (LEVEL_TOLERANCE, from the measured differences)."""
    m = _model(default_description(), level, tmp_path_factory)
    res = statlin(m, speed_mph=40.0)
    assert res.status == "stable" and res.inputs["route"] == "elements"
    ref = statlin(THESIS, speed_mph=40.0, geometry=HEUMANN)
    assert res.rms["excursion_1"] == pytest.approx(ref.rms["excursion_1"], rel=0.1)
    assert set(m.nonlinearity_inputs) == set(THESIS.nonlinearity_inputs)      # the same inputs to compare
    tol = LEVEL_TOLERANCE[level]
    off = {}
    for k in THESIS.nonlinearity_inputs:
        group = "lateral" if k.startswith(("excursion_", "lateral_stroke_")) else "yaw"
        if abs(res.rms[k] / ref.rms[k] - 1) >= tol[group]:
            off[k] = f"{100 * (res.rms[k] / ref.rms[k] - 1):+.3f} % (tolerance {100 * tol[group]:g} %)"
    assert not off, off
    assert res.rms["excursion_1"] == pytest.approx(ref.rms["excursion_1"], rel=tol["lateral"])   # the 10 % tightened


def test_two_input_element_closed_form():
    """tanh(y) psi with (y, psi) jointly Gaussian: E[d/dy] = E[sech^2(y) psi] and E[d/dpsi] = E[tanh y] have closed
    forms through the conditional mean of psi given y, reduced to 1-D integrals done by scipy's adaptive quad; the
    quadrature with psi exact (order 2) matches to 1e-8, and reports its order and estimate."""
    from scipy import integrate
    S = np.array([[0.3, 0.12], [0.12, 0.5]])
    mu = np.array([0.2, -0.1])
    f = lambda z: np.tanh(z[:, 0]) * z[:, 1]  # noqa: E731
    g = gaussian_expectation(f, mu, S, 40, method="stein", exact_inputs=[1], exact_degree=1, tol=1e-10)
    s = np.sqrt(S[0, 0])
    pdf = lambda y: np.exp(-0.5 * ((y - mu[0]) / s) ** 2) / (np.sqrt(2 * np.pi) * s)  # noqa: E731
    cond = lambda y: mu[1] + S[0, 1] / S[0, 0] * (y - mu[0])  # noqa: E731
    d_y = integrate.quad(lambda y: (1 - np.tanh(y) ** 2) * cond(y) * pdf(y), -np.inf, np.inf, epsabs=1e-13)[0]
    d_p = integrate.quad(lambda y: np.tanh(y) * pdf(y), -np.inf, np.inf, epsabs=1e-13)[0]
    assert g.gain[0] == pytest.approx([d_y, d_p], abs=1e-8)
    assert g.order >= 40 and g.error_estimate <= 1e-10


def test_table_knot_rule_is_exact_for_a_piecewise_linear_table():
    """On a table's knots the rule integrates a piecewise-linear function as the trapezoid on the knots does:
    the gain of an odd table equals the trapezoidal describing function (4.17) on the same knots."""
    knots = np.linspace(-1, 1, 201)
    table = np.where(np.abs(knots) < 0.3, 0.05 * knots, np.sign(knots) * (0.015 + 0.4 * (np.abs(knots) - 0.3)))
    f = lambda z: np.interp(z[:, 0], knots, table)  # noqa: E731
    s = 0.2
    g = gaussian_expectation(f, [0.0], [[s * s]], 8, method="stein", table_input=0, table_knots=knots)
    w = np.exp(-0.5 * (knots / s) ** 2)
    ref = np.trapezoid(knots * table * w, knots) / np.trapezoid(knots * knots * w, knots)
    assert g.gain[0, 0] == pytest.approx(ref, rel=1e-12)
    assert g.error_estimate > 0


def _diameter_difference(geometry, dr):
    """The geometry of a wheelset whose left wheel's rolling radius is ``dr`` larger than the right's (a wheel
    diameter difference: not mirror-symmetric, so the response has a mean)."""
    g = geometry.copy()
    g[:, 0] += dr / 2
    g[:, 1] -= dr / 2
    return g


def _static_equilibrium(model, geometry, V, q0, parameters):
    """The nonlinear model's own rest position: the coordinates at which its rhs (zero rates, zero track input)
    has zero accelerations, by scipy's root finder on the generated rhs (not on the element form)."""
    from scipy import optimize
    n, nx = len(model.coordinates), len(model.states)
    p, u = model.parameters(**parameters), np.zeros(len(model.manifest["inputs"]))

    def accelerations(q):
        x = np.zeros(nx)
        x[:n] = q
        return np.asarray(model.rhs(x, u, p, V, geometry)).ravel()[n:2 * n]
    sol = optimize.least_squares(accelerations, q0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.max(np.abs(accelerations(sol.x))) < 1e-9 * max(1.0, np.max(np.abs(accelerations(q0 * 0))))
    return sol.x


def _linear_suspension(model):
    """Parameters that make the SDP40's suspension linear: no dead band, no hardening, no centreplate friction."""
    P = dict(zip(model.parameter_names, model.parameters()))
    return {"delta_y_1": 0.0, "delta_y_2": 0.0, "delta_y_3": 0.0, "Tcp": 0.0,
            **{f"kpsi2_{i}": P[f"kpsi1_{i}"] for i in (1, 2, 3)}}


def test_mean_response_of_an_asymmetric_geometry_tends_to_the_static_equilibrium():
    """A wheel diameter difference (1/100 in of rolling radius) on the Heumann geometry gives the response a mean.
    On a track a million times smoother than class 6 the fluctuation is a thousandth of the usual, and the SL mean
    must be the nonlinear model's static equilibrium (solved on the generated rhs, an independent route), to
    O(sigma^2).  The suspension is made linear: at such amplitudes the dead bands are open and the vehicle hunts.
    The excursion's Gaussian (rms 1e-4 in) is then far narrower than the table's knot spacing (0.01 in): the rule
    adds nodes between the knots."""
    import dataclasses
    from railgen.solvers.simulation.track import track_class
    geometry = _diameter_difference(HEUMANN, 0.01)
    smooth = dataclasses.replace(track_class(6), A_a=track_class(6).A_a * 1e-6)
    linear = _linear_suspension(THESIS)
    sl = ElementStatisticalLinearization(THESIS, geometry, 40.0, track_class=smooth, parameters=linear)
    res = sl.solve()
    assert res.status == "stable"
    assert abs(res.means["excursion_1"]) > 100 * res.rms["excursion_1"]         # a mean well above the noise
    q = _static_equilibrium(THESIS, geometry, sl.V, np.array(list(res.mean_states.values())), linear)
    Zq = sl._z_split()[0]
    mz = Zq @ q
    for k, z in enumerate(sl.z_names):
        if z in THESIS.nonlinearity_inputs:
            assert res.means[z] == pytest.approx(mz[k], rel=1e-3, abs=1e-6 * np.max(np.abs(mz))), z


def test_geometry_between_knots_is_the_generated_lookup():
    """The element route reads the geometry between the table's knots (a narrow Gaussian's nodes) by linear
    interpolation of the generated lookup on the knots and the cells' midpoints; that equals the lookup itself."""
    sl = ElementStatisticalLinearization(THESIS, HEUMANN, 40.0)
    dy = np.random.default_rng(1).uniform(-0.99, 0.99, 500)
    f = THESIS.function("geometry_at")
    ref = np.asarray(f.map(len(dy))(dy[None, :], HEUMANN)).T
    assert np.allclose(sl.geometry_at(dy), ref, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("degree", [1, 2])
def test_polynomial_element_closed_form_equals_the_quadrature(degree):
    """An element read from a table in its first input and a polynomial of degree <= 2 in three others (random
    coefficients on the knots): the closed form gives the quadrature's mean value and gain (the rule evaluated on
    all its nodes, a second route) to 1e-12 relative, and its forward-mode derivatives in the covariance and the
    mean match central differences of itself to 1e-6."""
    from railgen.solvers.sl.gaussian_gains import polynomial_table_expectation
    rng = np.random.default_rng(7)
    knots = np.linspace(-0.5, 0.5, 101)
    r, m = 3, 2
    a = rng.normal(size=(len(knots), m))
    B = rng.normal(size=(len(knots), m, r))
    Q = rng.normal(size=(len(knots), m, r, r)) if degree == 2 else None
    if Q is not None:
        Q = Q + Q.transpose(0, 1, 3, 2)

    def element(Z):                                 # h = a(y) + B(y) v + v^T Q(y) v / 2, on the knots
        k = np.searchsorted(knots, Z[:, 0] - 1e-12)
        v = Z[:, 1:]
        h = a[k] + np.einsum("nir,nr->ni", B[k], v)
        if Q is not None:
            h = h + 0.5 * np.einsum("nr,nirs,ns->ni", v, Q[k], v)
        return h

    def taylor(y):
        k = np.searchsorted(knots, y - 1e-12)
        return (a[k], B[k], None if Q is None else Q[k]) if np.allclose(knots[k], y, atol=1e-12) else None

    A = rng.normal(size=(4, 4))
    S = A @ A.T * 0.01 + np.diag([0.01, 0.02, 0.03, 0.04])
    mu = np.array([0.02, 0.1, -0.2, 0.05])
    ref = gaussian_expectation(element, mu, S, 8, method="stein", table_input=0, table_knots=knots,
                               exact_inputs=[1, 2, 3], exact_degree=degree, estimate=False)
    dS = rng.normal(size=(3, 4, 4)) * 1e-3
    dS = dS + dS.transpose(0, 2, 1)
    dmu = rng.normal(size=(3, 4)) * 1e-2
    got, dEf, dK = polynomial_table_expectation(taylor, mu, S, knots, exact_degree=degree, directions=(dS, dmu))
    assert got.n_evaluations == ref.n_evaluations
    np.testing.assert_allclose(got.mean_value, ref.mean_value, rtol=1e-12, atol=1e-12 * np.abs(ref.mean_value).max())
    np.testing.assert_allclose(got.gain, ref.gain, rtol=1e-12, atol=1e-12 * np.abs(ref.gain).max())
    h = 1e-6
    for k in range(3):
        up = polynomial_table_expectation(taylor, mu + h * dmu[k], S + h * dS[k], knots, exact_degree=degree)
        down = polynomial_table_expectation(taylor, mu - h * dmu[k], S - h * dS[k], knots, exact_degree=degree)
        np.testing.assert_allclose(dK[k], (up.gain - down.gain) / (2 * h), rtol=1e-6, atol=1e-6 * np.abs(dK[k]).max())
        np.testing.assert_allclose(dEf[k], (up.mean_value - down.mean_value) / (2 * h), rtol=1e-6,
                                   atol=1e-6 * np.abs(dEf[k]).max())
    # nodes off the knots (a Gaussian narrower than the knot spacing): the caller integrates the element itself
    narrow = S.copy()
    narrow[0, :] *= 1e-3
    narrow[:, 0] *= 1e-3
    assert polynomial_table_expectation(taylor, mu, narrow, knots, exact_degree=degree) is None


@pytest.mark.parametrize("level", ["thesis", "general"])
def test_exact_jacobian_of_the_element_condition_equals_differences(level, tmp_path_factory):
    """The element route's exact Jacobian of F(x) = log S(exp x) - x (forward-mode through the closed-form
    expectations, the transfer functions' sensitivity and the Cholesky factor's derivative) equals the forward
    differences of F, step 1e-6, to 1e-5 of its largest entry; F itself equals the computed one to 1e-12."""
    model = THESIS if level == "thesis" else _model(default_description(), level, tmp_path_factory)
    sl = ElementStatisticalLinearization(model, HEUMANN, speed_mph=50.0)
    x = np.log(sl.initial_sigma())
    F, J = sl._exact_log_jacobian(x)
    F0 = np.log(sl.computed_sigma(np.exp(x))) - x
    Jd = sl._difference_jacobian(x, F0, 0)
    assert np.max(np.abs(F - F0)) < 1e-12
    assert np.max(np.abs(J - Jd)) < 1e-5 * np.max(np.abs(Jd))
    # log_jacobian takes it (no difference Jacobian kept for a Broyden update)
    F1, J1 = sl.log_jacobian(x)
    assert np.array_equal(J1, J) and "_broyden" not in sl.__dict__
