"""Critical speeds from the branch of SL fixed points (issue 10): the fixed point as a solved system, its branch in
speed, tracked modes, the critical speed as a crossing or a fold, and the checks against independent routes
(scipy's hybrid root finder on the same equations, the Lyapunov covariance, finite differences)."""
import numpy as np
import pytest
from scipy.optimize import root

from railgen.models import load_model
from railgen.solvers.simulation.covariance import stationary_covariance
from railgen.solvers.sl.describing import GAUSSIAN, DENSITIES, Density, register_density, speed_blend_weight
from railgen.solvers.sl.fixed_point import SLStatus, solve_fixed_point
from railgen.solvers.modes import track_modes
from railgen.solvers.sl.statlin import StatisticalLinearization, statlin
from railgen.solvers.stability.sweep import stability_sweep

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("branch")

HALF = load_model("sdp40_half_thesis")
FULL = load_model("sdp40_full_thesis")
SPEEDS = [float(v) for v in np.arange(30.0, 130.1, 5.0)]


@pytest.fixture(scope="module", params=["heumann", "new_aar"])
def branch(request):
    """The acceptance case: half carbody, trapezoidal, class 6, thesis grid, 30:130:5."""
    return request.param, stability_sweep(HALF, SPEEDS, request.param, "trapezoidal", 6, "thesis")


def _direct(profile, speed, sigma0, pdf="trapezoidal"):
    """scipy's hybrid root finder on log S(exp x) - x = 0 at one speed (an independent solver)."""
    sl = StatisticalLinearization(HALF, profile, pdf, speed, 6, "thesis")
    r = root(lambda x: np.log(sl.computed_sigma(np.exp(x))) - x, np.log(sigma0), method="hybr",
             options={"xtol": 1e-12})
    ok = r.success and np.max(np.abs(r.fun)) < 1e-8
    lam = sl.equivalent_modes(sl.gains(np.exp(r.x)))["eigenvalues"] if ok else None
    return ok, np.exp(r.x), lam


def _rms_at(sw, k):
    return np.array([sw.rms[z][k] for z in sw.rms])


def test_every_speed_has_a_fixed_point_and_the_kinematic_mode_crosses_zero(branch):
    profile, sw = branch
    assert set(sw.status) <= {"stable", "unstable", "fold", "out_of_table"}, sw.status
    assert sw.status[0] == "stable" and sw.status[-1] == "unstable"
    kin = sw.modes["kinematic_truck_1"]["real"]
    assert kin[0] < 0 < kin[-1]
    assert sw.critical["mode"] == "kinematic_truck_1"
    b = sw.branch["modes"]["kinematic_truck_1"]["real"]
    assert min(b) < 0 < max(b)


def test_the_critical_speed_is_where_direct_solves_change(branch):
    """0.25 mph below the branch's critical speed an independent root finder finds a stable fixed point; 0.25 mph
    above it finds none that is stable: past a crossing the fixed point next to the stable one is unstable, past a
    fold there is no fixed point next to the stable one and the one the solution jumps to is unstable."""
    profile, sw = branch
    c = sw.critical
    vc = c["speed_mph"]
    k = max(i for i, v in enumerate(SPEEDS) if v < vc)
    ok, _, lam = _direct(profile, vc - 0.25, _rms_at(sw, k))
    assert ok and lam.real.max() < 0
    ok, _, lam = _direct(profile, vc + 0.25, _rms_at(sw, k))
    if c["kind"] == "crossing":
        assert ok and lam.real.max() > 0
        top = lam[np.argmax(lam.real)]
        assert abs(top.imag) / (2 * np.pi) == pytest.approx(c["frequency_hz"], rel=0.05)
    else:
        assert c["kind"] == "fold" and c["jump_to"]["status"] == "unstable"
        assert not ok or lam.real.max() > 0
        ok_up, _, lam_up = _direct(profile, vc + 0.25, _rms_at(sw, k + 1))     # from the branch it jumps to
        assert ok_up and lam_up.real.max() > 0


def test_lyapunov_cross_check_of_the_rms(branch):
    """At three speeds, the last within 2 mph below the critical speed, the frequency-domain SL on a grid that
    resolves the response (1e-3 to 100 Hz, 8001 points) and the SL whose variances come from the Lyapunov equation
    of the state space (shaping filter, Pade delays: :mod:`railgen.solvers.simulation.covariance`) have the same fixed point.

    The thesis grid integrates 0.4-10 Hz on 50 points: at 40 mph its rms lie within a few per cent of the resolved
    ones (the band), but near the critical speed it does not resolve the lightly damped kinematic mode, whose
    resolved response is several times larger (docs/stability.md)."""
    profile, sw = branch
    vc = sw.critical_speed_mph
    fine = np.logspace(-3, 2, 8001)
    ratios = []
    for v in (40.0, 60.0, vc - 1.5):
        s_thesis = statlin(HALF, profile, "trapezoidal", v, 6, "thesis")
        s0 = np.array([s_thesis.rms[z] for z in HALF.nonlinearity_inputs])
        slf = StatisticalLinearization(HALF, profile, "trapezoidal", v, 6, fine)
        fp = slf.fixed_point(s0)
        assert fp.converged, fp.message

        def F(x):
            M, C, K, B0, B1 = slf.matrices(slf.gains(np.exp(x)))
            var = stationary_covariance(M, C, K, B0, B1, slf.tau, slf.Zx, slf.Zu, slf.V, slf.track,
                                        pade_sections=8)
            return 0.5 * np.log(var) - x

        ly = root(F, np.log(fp.sigma), method="hybr", options={"xtol": 1e-12})
        assert np.max(np.abs(ly.fun)) < 1e-9          # (hybr may flag slow progress at a converged point)
        assert np.allclose(np.exp(ly.x), fp.sigma, rtol=1e-4)
        ratios.append(np.max(np.abs(s0 / fp.sigma - 1)))
    assert ratios[0] < 0.05


def test_95_mph_new_aar_half_and_full_are_stable():
    """Section 6.1 compares the two models at 95 mph, both stable, the full carbody slightly more stable."""
    rh = statlin(HALF, "new_aar", "trapezoidal", 95.0, 6, "thesis")
    rf = statlin(FULL, "new_aar", "trapezoidal", 95.0, 6, "thesis")
    assert rh.status == SLStatus.STABLE and rf.status == SLStatus.STABLE
    assert rh.residual < 1e-8 and rf.residual < 1e-8
    assert rf.least_damped["damping_ratio"] > 0 and rh.least_damped["damping_ratio"] > 0
    zh = min(-e.real / abs(e) for e in rh.eigenvalues if e.imag > 1.0)
    zf = min(-e.real / abs(e) for e in rf.eigenvalues if e.imag > 1.0)
    assert zf > zh


@pytest.mark.parametrize("speed", [50.0, 93.0, 100.0])
def test_statlin_and_stability_agree(speed):
    """statlin at one speed is the sweep's first passage, also inside the hysteresis (two fixed points coexist at
    93 mph on the new AAR branch) and past the fold."""
    sw = stability_sweep(HALF, [30.0, speed], "new_aar", "trapezoidal", 6, "thesis")
    res = statlin(HALF, "new_aar", "trapezoidal", speed, 6, "thesis")
    assert str(res.status) == sw.status[1]
    assert np.allclose([res.rms[z] for z in HALF.nonlinearity_inputs], _rms_at(sw, 1), rtol=1e-6)


def test_a_fold_is_reported_with_its_jump_and_hysteresis():
    sw = stability_sweep(HALF, SPEEDS, "new_aar", "trapezoidal", 6, "thesis")
    c = sw.critical
    assert c["kind"] == "fold" and c["jump_to"]["status"] == "unstable"
    low, high = c["hysteresis_mph"]
    assert low < high == pytest.approx(c["speed_mph"])
    assert any(f["turns"] == "back" and f["speed_mph"] == pytest.approx(c["speed_mph"]) for f in sw.folds)
    # inside the hysteresis two fixed points coexist: the stable first passage, and the one the jump lands on
    v = 0.5 * (low + high)
    first = statlin(HALF, "new_aar", "trapezoidal", v, 6, "thesis")
    k_up = next(i for i, s in enumerate(SPEEDS) if s > high)
    ok, other, lam = _direct("new_aar", v, _rms_at(sw, k_up))
    s_first = np.array([first.rms[z] for z in HALF.nonlinearity_inputs])
    assert first.status == SLStatus.STABLE and ok
    assert np.max(np.abs(other / s_first - 1)) > 1e-3


def test_past_the_critical_speed_the_fixed_point_is_unstable_and_says_so():
    res = statlin(HALF, "heumann", "gaussian", 100.0, 6, "thesis")
    assert res.status == SLStatus.UNSTABLE and res.converged and not res.stable
    assert res.rms and res.residual < 1e-8 and "not a stationary response" in res.message


def test_beyond_the_gain_tables_is_out_of_table():
    res = statlin(HALF, "heumann", "gaussian", 80.0, 1, "thesis")
    assert res.status == SLStatus.OUT_OF_TABLE and not res.converged and res.rms == {}
    sw = stability_sweep(HALF, [40.0, 80.0], "heumann", "gaussian", 1, "thesis")
    assert "out_of_table" in sw.status


def test_the_newton_jacobian_is_exact():
    for model, pdf in ((HALF, "trapezoidal"), (HALF, "gaussian"), (FULL, "trapezoidal_gaussian")):
        sl = StatisticalLinearization(model, "heumann", pdf, 50.0, 6, "thesis")
        x = np.log(sl.initial_sigma() * 1.3)
        _, J = sl.log_jacobian(x)
        h = 1e-6
        for k in range(len(x)):
            e = np.zeros_like(x)
            e[k] = h
            fd = (np.log(sl.computed_sigma(np.exp(x + e))) - (x + e)
                  - np.log(sl.computed_sigma(np.exp(x - e))) + (x - e)) / (2 * h)
            assert np.allclose(J[:, k], fd, atol=1e-6 * max(1.0, np.abs(J).max()))


class _Affine:
    """sigma_c = a sigma + b, one input: the listing's scheme needs two evaluations for its secant."""

    def __init__(self, a, b):
        self.a, self.b = a, b

    def computed_sigma(self, s):
        return self.a * np.asarray(s) + self.b


@pytest.mark.parametrize("a,b", [(0.5, 0.3), (1.6, -0.3)])
def test_the_thesis_scheme_is_the_listing(a, b):
    """First step 1.1 sigma; then SP = 1/(1 - d sigma_c/d sigma) with its sign (negative for a > 1, where the plain
    iteration diverges), so an affine map is solved at the third evaluation when |SP| is within the bounds; with
    the listing's bounds (|SP| <= EPS = 1) it takes longer but gets there."""
    exact = b / (1 - a)
    fp = solve_fixed_point(_Affine(a, b), [1.0], "thesis", tol=1e-12, thesis_bounds=(0.01, 10.0))
    assert fp.converged and fp.iterations == 3 and fp.sigma[0] == pytest.approx(exact, rel=1e-12)
    listing = solve_fixed_point(_Affine(a, b), [1.0], "thesis", tol=1e-12)
    assert listing.converged and listing.iterations > 3 and listing.sigma[0] == pytest.approx(exact, rel=1e-10)


def test_the_thesis_scheme_reaches_newtons_fixed_point():
    th = statlin(HALF, "heumann", "gaussian", 40.0, 6, "thesis", scheme="thesis", max_iterations=200)
    nw = statlin(HALF, "heumann", "gaussian", 40.0, 6, "thesis", start_mph=None)
    assert th.converged and nw.converged
    assert np.allclose([th.rms[z] for z in th.rms], [nw.rms[z] for z in th.rms], rtol=3e-4)


def test_a_registered_density_works_in_statlin_stability_and_studies():
    """The Gaussian registered under another name: its gains come by quadrature of (4.17), so the SL equals the
    closed-form Gaussian SL on the same geometry."""
    from railgen import studies as S
    from railgen.solvers.simulation.simulate import linear_geometry_table
    name = "gaussian_by_quadrature"
    register_density(Density(name, GAUSSIAN.pdf, GAUSSIAN.half_width))
    try:
        geo = linear_geometry_table(HALF, 0.1, 2.5, 0.04)
        ref = statlin(HALF, pdf="gaussian", speed_mph=40.0, geometry=geo)
        res = statlin(HALF, pdf=name, speed_mph=40.0, geometry=geo)
        assert res.status == SLStatus.STABLE
        assert np.allclose([res.rms[z] for z in ref.rms], [ref.rms[z] for z in ref.rms], rtol=2e-3)
        sw = stability_sweep(HALF, [40.0, 60.0], pdf=name, geometry=geo)
        assert sw.status[0] == "stable"
        st = S.speed_sweep(HALF, [40.0, 60.0], "custom", name, 6, "thesis", workers=1, sweep=sw)
        assert st.table[0]["status"] == "stable"
        with pytest.raises(ValueError, match="give a geometry"):
            statlin(HALF, pdf=name, speed_mph=40.0)
    finally:
        DENSITIES.pop(name, None)


def test_trapezoidal_gaussian_blends_by_speed():
    """Section 5.3.2: Gaussian wheel/rail tables at low speed, trapezoidal at high, a smooth step between; the dead
    band trapezoidal at every speed (Section 3.4)."""
    sigma = None
    for v in (35.0, 50.0, 65.0):
        tg = StatisticalLinearization(HALF, "heumann", "trapezoidal_gaussian", v, 6, "thesis")
        g_ = StatisticalLinearization(HALF, "heumann", "gaussian", v, 6, "thesis")
        t_ = StatisticalLinearization(HALF, "heumann", "trapezoidal", v, 6, "thesis")
        sigma = tg.initial_sigma() * 1.4 if sigma is None else sigma
        w = float(speed_blend_weight(v, 40.0, 60.0))
        i_geo = [HALF.gain_names.index(f"k_g_{i}") for i in (1, 2, 3)]
        i_dead = [HALF.gain_names.index(f"k_lateral_stroke_{i}") for i in (1, 2, 3)]
        gt, gg, gtr = tg.gains(sigma), g_.gains(sigma), t_.gains(sigma)
        assert np.allclose(gt[i_geo], (1 - w) * gg[i_geo] + w * gtr[i_geo], rtol=1e-12)
        assert np.allclose(gt[i_dead], gtr[i_dead], rtol=1e-12)
    assert speed_blend_weight(35.0, 40.0, 60.0) == 0.0 and speed_blend_weight(65.0, 40.0, 60.0) == 1.0


def test_modes_are_tracked_by_shape_not_by_order():
    """Two modes whose eigenvalues trade places between points keep their identities (their shapes)."""
    a, b = np.array([1.0, 0.0, 0.2]), np.array([0.0, 1.0, -0.1])
    lam0 = np.array([-1 + 5j, -2 + 3j])
    lam1 = np.array([-1.5 + 4.1j, -1.4 + 3.9j])        # closer in value the other way round
    shapes0 = np.column_stack([a, b])
    shapes1 = np.column_stack([b * 1j, a * -1])          # the order of the columns swapped, phases changed
    order = track_modes([lam0, lam1[[1, 0]]], [shapes0, shapes1])
    assert list(order[1]) == [1, 0]


def test_full_carbody_names_both_trucks_kinematic_modes():
    sw = stability_sweep(FULL, [30.0, 60.0, 90.0], "new_aar", "trapezoidal", 6, "thesis")
    names = set(sw.modes)
    assert {"kinematic_truck_1", "kinematic_truck_2", "carbody_lateral"} <= names


def test_a_crossing_past_the_jump_of_a_stable_fold_is_found():
    """With a small leading clearance and a large middle one the Heumann Gaussian branch is S-shaped: stable folds
    at 70.5 and 74.1 mph, then the kinematic mode crosses zero at 74.5 mph on the part of the branch the vehicle
    lands on after the jump at 74.1 mph.  The sweep reports that crossing; Brent's method on direct solves
    warm-started from it locates the same speed (the rightmost eigenvalue's real part through zero)."""
    from scipy.optimize import brentq
    from railgen.solvers.modes import modes
    case = {"delta_y_1": 0.05803516672546247, "delta_y_2": 0.4, "delta_y_3": 0.10464483327453694}
    sw = stability_sweep(HALF, np.arange(40.0, 111.0, 10.0), "heumann", "gaussian", parameters=case)
    assert any(f["stable"] for f in sw.folds)
    assert sw.critical is not None and sw.critical["kind"] == "crossing"
    v = sw.critical_speed_mph
    assert v > max(f["speed_mph"] for f in sw.folds if f["stable"])
    br = sw.branch
    k = [j for j, s in enumerate(br["speed_mph"]) if abs(s - v) < 0.5][-1]      # on the stretch that crosses
    guess = {"s": np.array([br["rms"][z][k] for z in br["rms"]])}

    def real(V):
        sl = StatisticalLinearization(HALF, "heumann", "gaussian", V, parameters=case, tol=1e-12)
        fp = sl.fixed_point(guess["s"])
        assert fp.converged
        guess["s"] = fp.sigma
        M, C, K = sl.matrices(sl.gains(fp.sigma))[:3]
        return modes(M, C, K)["eigenvalues"].real.max()
    assert brentq(real, v - 0.2, v + 0.2, xtol=1e-9) == pytest.approx(v, abs=2e-3)
