"""Polach's creep force method (VSD 33 Suppl. 1999, 728-739; Wear 258, 2005, 992-1000), checked against its closed
form written out here, its limits, the heuristic saturation of A.9 and one generated model."""
import time
from importlib import resources

import numpy as np
import pytest
import sympy as sp
from scipy import optimize

from railgen.derivation import symbols as S
from railgen.derivation.creep import (POLACH_DRY, creep_law, polach_factor, polach_forces, polach_forces_numeric,
                                      polach_friction, polach_friction_numeric, saturated_forces_numeric, slip_norm)

#: its module-scoped fixtures and the symbolic derivation (cached in the process) are made once: the
#: derivation's tests run on one xdist worker
pytestmark = pytest.mark.xdist_group("derivation")

# one wheel of the SDP40 (railgen/data/sdp40.toml): Kalker coefficients [lbf, lbf in], normal load [lbf]
F11, F12, F33 = 3.59e6, 4.524e5, 4.055e6
Q = 28000.0
MPH = 17.6                                   # in/s per mph
S_PER_M = 0.0254                             # s/in per s/m: B [s/m] * 0.0254 = B [s/in]


def polach_closed_form(xi_x, xi_y, xi_sp, mu, k_A=1.0, k_S=1.0):
    """Polach's resultant F = 2 Q mu / pi (k_A eps / (1 + (k_A eps)^2) + arctan(k_S eps)) with eps from the linear
    Kalker resultant, eps = pi F' / (4 mu Q), and the components along the unlimited ones (written out from the
    papers, independently of railgen.derivation.creep)."""
    fx, fy = -F33 * xi_x, -F11 * xi_y - F12 * xi_sp
    f_lin = np.hypot(fx, fy)
    eps = np.pi * f_lin / (4 * mu * Q)
    F = 2 * Q * mu / np.pi * (k_A * eps / (1 + (k_A * eps)**2) + np.arctan(k_S * eps))
    return F * fx / f_lin, F * fy / f_lin


def law(xi_x, xi_y, xi_sp, mu, k_A=1.0, k_S=1.0):
    fx, fy = -F33 * np.asarray(xi_x, float), -F11 * np.asarray(xi_y, float) - F12 * np.asarray(xi_sp, float)
    return polach_forces_numeric(fx, fy, mu * Q, k_A, k_S)


# --- 1. the numeric law against the closed form -------------------------------------------------------------------
@pytest.mark.parametrize("k_A, k_S", [(1.0, 1.0), (POLACH_DRY["k_A"], POLACH_DRY["k_S"]), (0.3, 0.1)])
@pytest.mark.parametrize("xi", [(1e-4, 0.0, 0.0), (0.0, 2e-3, 0.0), (3e-3, -1e-3, 0.0), (-2e-3, 5e-4, 1e-2),
                                (0.0, 0.0, 0.05), (0.02, 0.01, 0.0), (0.5, -0.3, 0.1)])
def test_numeric_law_is_the_closed_form(xi, k_A, k_S):
    got = law(*xi, 0.3, k_A, k_S)
    want = polach_closed_form(*xi, 0.3, k_A, k_S)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)


def test_series_branch_joins_the_closed_form():
    """Below and above the series threshold (k_S eps)^2 = 1e-8 the law is the closed form to rounding."""
    mu, k_S = 0.3, 0.4
    eps = np.sqrt(1e-8) / k_S * np.array([0.01, 0.5, 0.999, 1.0, 1.001, 2.0, 100.0])
    xi = eps * 4 * mu * Q / (np.pi * F33)
    np.testing.assert_allclose(law(xi, 0 * xi, 0 * xi, mu, 1.0, k_S)[0],
                               polach_closed_form(xi, 0 * xi, 0 * xi, mu, 1.0, k_S)[0], rtol=1e-14)


# --- 2. the initial slope -------------------------------------------------------------------------------------------
def test_initial_slope_is_kalkers_times_the_mean_reduction():
    """dF/dxi at 0 = (2 Q mu / pi)(k_A + k_S) d eps/d xi = (k_A + k_S)/2 f33 (derived here by sympy from the closed
    form); Kalker's f33 for k_A = k_S = 1."""
    xi, mu_, q, f, kA, kS = sp.symbols("xi mu Q f k_A k_S", positive=True)
    eps = sp.pi * f * xi / (4 * mu_ * q)
    F = 2 * q * mu_ / sp.pi * (kA * eps / (1 + (kA * eps)**2) + sp.atan(kS * eps))
    slope = sp.simplify(sp.diff(F, xi).subs(xi, 0))
    assert sp.simplify(slope - (kA + kS) / 2 * f) == 0
    h = 1e-9
    for k_A, k_S in ((1.0, 1.0), (1.0, 0.4), (0.3, 0.1)):
        d = (law(h, 0, 0, 0.3, k_A, k_S)[0] - law(-h, 0, 0, 0.3, k_A, k_S)[0]) / (2 * h)
        assert d == pytest.approx(-float(slope.subs({kA: k_A, kS: k_S, f: F33})), rel=1e-6)
        d = (law(0, h, 0, 0.3, k_A, k_S)[1] - law(0, -h, 0, 0.3, k_A, k_S)[1]) / (2 * h)
        assert d == pytest.approx(-(k_A + k_S) / 2 * F11, rel=1e-6)


def test_zero_creepage_is_finite():
    fx, fy = polach_forces_numeric(0.0, 0.0, 1.0)
    assert fx == 0.0 and fy == 0.0


# --- 3. saturation ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("k_A, k_S", [(1.0, 1.0), (1.0, 0.4), (0.3, 0.1)])
def test_saturates_at_mu_Q(k_A, k_S):
    """With constant friction (A = 1) the resultant tends to mu Q: from arctan(x) = pi/2 - 1/x + O(x^-3),
    F / (mu Q) = 1 - (2/pi)(1/k_S - 1/k_A)/eps + O(eps^-3)."""
    mu = 0.3
    for xi in (0.1, 10.0, 1e3):
        fx, fy = law(0.6 * xi, 0.8 * xi, 0.0, mu, k_A, k_S)
        eps = np.pi * np.hypot(F33 * 0.6 * xi, F11 * 0.8 * xi) / (4 * mu * Q)
        gap = 1.0 - np.hypot(fx, fy) / (mu * Q)
        assert gap == pytest.approx(2 / np.pi * (1 / k_S - 1 / k_A) / eps, abs=2.0 / (k_S * eps)**3 + 1e-15)
        assert np.arctan2(fy, fx) == pytest.approx(np.arctan2(-F11 * 0.8, -F33 * 0.6), abs=1e-12)


def test_falling_friction_saturates_at_mu0_A():
    """mu = mu_0 ((1 - A) exp(-B w) + A): at a large slip velocity the force tends to mu_0 A Q."""
    p = POLACH_DRY
    B = p["B"] * S_PER_M
    V = 40 * MPH
    assert float(polach_friction_numeric(p["mu_0"], 0.0, p["A"], B)) == p["mu_0"]
    for xi in (1.0, 5.0):
        mu = polach_friction_numeric(p["mu_0"], V * xi, p["A"], B)
        F = np.hypot(*law(xi, 0.0, 0.0, mu, p["k_A"], p["k_S"]))
        assert F == pytest.approx(p["mu_0"] * p["A"] * Q, rel=2e-3)
    mu = polach_friction_numeric(p["mu_0"], V * 50.0, p["A"], B)
    assert np.hypot(*law(50.0, 0.0, 0.0, mu, p["k_A"], p["k_S"])) == pytest.approx(p["mu_0"] * p["A"] * Q, rel=1e-4)


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="mu_N"):
        polach_forces_numeric(1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="k_A, k_S"):
        polach_forces_numeric(1.0, 1.0, 1.0, k_S=0.0)
    with pytest.raises(ValueError, match="A and B"):
        polach_friction_numeric(0.3, 1.0, -0.1, 0.0)
    assert creep_law("polach").saturated


# --- 4. against the heuristic saturation of A.9 in the linear limit ---------------------------------------------------
def test_both_laws_tend_to_linear_kalker():
    """As the creepage goes to 0 both laws tend to linear Kalker.  Polach's relative deviation is second order,
    (2/3) eps^2 (k_A = k_S = 1); A.9's is first order, F'/(3 mu N) = 4 eps / (3 pi): so their difference is first
    order too, and vanishes with the creepage."""
    mu = 0.2
    direction = np.array([0.6, 0.8])
    devs = []
    for xi in (1e-4, 1e-5, 1e-6, 1e-7):            # eps = 0.053 ... 5.3e-5
        fx_lin, fy_lin = -F33 * direction[0] * xi, -F11 * direction[1] * xi
        lin = np.hypot(fx_lin, fy_lin)
        eps = np.pi * lin / (4 * mu * Q)
        p = np.hypot(*polach_forces_numeric(fx_lin, fy_lin, mu * Q))
        h = np.hypot(*saturated_forces_numeric(fx_lin, fy_lin, mu * Q))
        assert (lin - p) / lin / eps**2 == pytest.approx(2 / 3, rel=max(2 * eps**2, 1e-6))
        assert (lin - h) / lin / eps == pytest.approx(4 / (3 * np.pi), rel=2 * eps)
        devs.append(abs(p - h) / lin)
    assert np.all(np.diff(np.log10(devs)) < -0.95)           # |Polach - A.9| / F' falls as the creepage
    assert devs[-1] < 1e-4


# --- 5. the published shape: an adhesion limit, then a falling branch -------------------------------------------------
def test_dry_curve_has_a_maximum_then_falls():
    """With Polach's dry parameters (Wear 2005, Table 2) at 40 mph the longitudinal creep force peaks (the adhesion
    limit) and falls beyond; the peak is where an independent scipy optimisation of the closed form puts it."""
    p = POLACH_DRY
    B = p["B"] * S_PER_M
    V = 40 * MPH

    def closed(xi):
        mu = p["mu_0"] * ((1 - p["A"]) * np.exp(-B * V * xi) + p["A"])
        return np.hypot(*polach_closed_form(xi, 0.0, 0.0, mu, p["k_A"], p["k_S"]))

    xi = np.geomspace(1e-4, 0.2, 4001)                          # B V xi up to 2.1
    mu = polach_friction_numeric(p["mu_0"], V * xi, p["A"], B)
    F = np.hypot(*law(xi, 0 * xi, 0 * xi, mu, p["k_A"], p["k_S"]))
    k = int(np.argmax(F))
    assert 0 < k < len(xi) - 1
    assert np.all(np.diff(F[:k + 1]) > 0) and np.all(np.diff(F[k:]) < 0)
    assert F[-1] < 0.75 * F[k]                                  # the falling branch, down towards mu_0 A Q
    best = optimize.minimize_scalar(lambda x: -closed(x), bounds=(1e-4, 0.2), method="bounded",
                                    options={"xatol": 1e-9})
    assert best.success
    assert xi[k] == pytest.approx(best.x, rel=3e-3)             # the grid's spacing
    assert F[k] == pytest.approx(-best.fun, rel=1e-6)
    assert F[k] < p["mu_0"] * Q                                 # the adhesion limit is below mu_0 Q


# --- 6. the sympy expressions equal the numpy ones ------------------------------------------------------------------
def test_symbolic_law_equals_numeric():
    fx, fy, muN, kA, kS, mu0, w, A, B = sp.symbols("F_x F_y muN k_A k_S mu_0 w A B", real=True)
    gx, gy = polach_forces(fx, fy, muN, kA, kS)
    f = sp.lambdify((fx, fy, muN, kA, kS), (gx, gy), "numpy")
    rng = np.random.default_rng(7)
    for _ in range(50):
        args = (rng.normal() * 10**rng.uniform(-6, 6), rng.normal() * 10**rng.uniform(-6, 6),
                10**rng.uniform(2, 5), rng.uniform(0.3, 1.0), rng.uniform(0.05, 1.0))
        np.testing.assert_allclose(f(*args), polach_forces_numeric(*args), rtol=1e-12, atol=1e-300)
    mu = sp.lambdify((mu0, w, A, B), polach_friction(mu0, w, A, B), "numpy")
    assert mu(0.55, 30.0, 0.4, 0.015) == pytest.approx(float(polach_friction_numeric(0.55, 30.0, 0.4, 0.015)),
                                                      rel=1e-14)
    k = polach_factor(sp.Symbol("e2", nonnegative=True), kA, kS)
    assert sp.simplify(k.subs(sp.Symbol("e2", nonnegative=True), 0) - (kA + kS) / 2) == 0


def test_general_creep_forces_polach_equal_numeric():
    """levels.general_creep_forces("polach") at a random state equals the numpy law applied to the linear Kalker forces
    of the same creepages, with mu = mu_0 ((1 - A) exp(-B V |xi|) + A) and N = n / cos(inclination)."""
    from railgen.derivation import contact as ct
    from railgen.derivation.kinematics import reduced_creepages
    from railgen.derivation.levels import general_creep_forces
    from railgen.derivation.wheelset import general_equations

    forces = general_creep_forces("polach")
    linear = general_creep_forces("linear_kalker")
    xi = reduced_creepages(small_contact_angles=False)
    n_L, n_R = general_equations().normal_load_static
    rng = np.random.default_rng(3)
    funcs = {f: sp.Symbol(f"_{f.func.__name__}", real=True) for f in S.GEOMETRY_FUNCTIONS}
    for trial in range(4):
        values = {S.r0: 20.0, S.a: 29.562, S.f11: F11, S.f12: F12, S.f22: 5.886e4, S.f33: F33, S.L_A: 56000.0,
                  S.mu: 0.55, S.k_A: 1.0, S.k_S: 0.4, S.A_mu: 0.4, S.B_mu: 0.6 * S_PER_M, S.V: 40 * MPH,
                  S.y: rng.normal(0, 0.1), S.dy: rng.normal(0, 0.1), S.ydot: rng.normal(0, 2.0),
                  S.psi: rng.normal(0, 2e-3), S.psidot: rng.normal(0, 0.05), S.phidot: rng.normal(0, 0.01),
                  funcs[S.r_L]: 20.0 + rng.normal(0, 0.01), funcs[S.r_R]: 20.0 + rng.normal(0, 0.01),
                  funcs[S.delta_L]: 0.0366 + rng.normal(0, 0.01), funcs[S.delta_R]: 0.0366 + rng.normal(0, 0.01),
                  funcs[S.phi]: rng.normal(0, 1e-3), funcs[S.s_L]: 0.0, funcs[S.s_R]: 0.0, funcs[S.z]: 0.0}
        if trial == 0:                                   # at rest: only the spin creepage of the contact angles
            values.update({S.ydot: 0.0, S.psi: 0.0, S.psidot: 0.0, S.phidot: 0.0})

        def num(e):
            return float(sp.sympify(e).xreplace(funcs).xreplace(values).evalf(30))

        for side, (fx, fy, mz), n in (("L", (S.F_Lx, S.F_Ly, S.M_Lz), n_L), ("R", (S.F_Rx, S.F_Ry, S.M_Rz), n_R)):
            gamma = ct.gamma_L if side == "L" else ct.gamma_R
            N = num(n / sp.cos(gamma))
            slip = np.hypot(num(xi[f"xi_x{side}"]), num(xi[f"xi_y{side}"]))
            mu = polach_friction_numeric(0.55, 40 * MPH * slip, 0.4, 0.6 * S_PER_M)
            want = polach_forces_numeric(num(linear[fx]), num(linear[fy]), mu * N, 1.0, 0.4)
            assert num(forces[fx]) == pytest.approx(float(want[0]), rel=1e-6, abs=1e-6)
            assert num(forces[fy]) == pytest.approx(float(want[1]), rel=1e-6, abs=1e-6)
            assert num(forces[mz]) == pytest.approx(num(linear[mz]), rel=1e-12)      # the spin moment stays linear


def test_slip_norm_is_smooth_at_zero():
    x, y = sp.symbols("x y", real=True)
    s = slip_norm(x, y)
    assert s.subs({x: 0, y: 0}) == 0
    assert sp.diff(s, x).subs({x: 0, y: 0}) == 0
    assert float(s.subs({x: 3e-3, y: 4e-3})) == pytest.approx(5e-3, abs=1e-8)


def test_linear_levels_refuse_polach():
    from railgen.cli import main
    from railgen.derivation.levels import derive
    with pytest.raises(ValueError, match="needs level 'general'"):
        derive("thesis", "polach")
    assert main(["generate", "--vehicle", "half", "--level", "thesis", "--creep-law", "polach"]) == 2
    assert main(["generate", "--vehicle", "half", "--level", "general", "--creep-law", "fastsim"]) == 2


# --- 7. one generated model -------------------------------------------------------------------------------------
def _dry_description_toml() -> str:
    """The built-in SDP40 with Polach's dry reduction factors and falling friction (Wear 2005, Table 2) named in
    [wheelset]; mu stays the SDP40's 0.2 (mu_0)."""
    text = resources.files("railgen").joinpath("data/sdp40.toml").read_text()
    text = text.replace('name = "sdp40"', 'name = "sdp40_dry"', 1)
    import re
    text, n1 = re.subn(r"^\[parameters\]\n", '[parameters]\nkA = 1.0\nkS = 0.4\nA_fall = 0.4\nB_fall = "0.6 s/m"\n',
                       text, count=1, flags=re.M)
    # after the friction line, whatever its comment says
    text, n2 = re.subn(r'^(friction = "mu".*)$', '\\1\npolach_k_A = "kA"\npolach_k_S = "kS"\npolach_A = "A_fall"\n'
                       'polach_B = "B_fall"', text, count=1, flags=re.M)
    assert n1 == 1 and n2 == 1, "the SDP40 description changed: the Polach entries were not written"
    return text


@pytest.fixture(scope="module")
def polach_model(tmp_path_factory):
    """The half carbody at level general with creep law polach, generated once by the CLI (about 15 s)."""
    from railgen.cli import main
    from railgen.models import load_model
    folder = tmp_path_factory.mktemp("polach")
    path = folder / "sdp40_dry.toml"
    path.write_text(_dry_description_toml())
    t0 = time.perf_counter()
    assert main(["generate", "--vehicle", str(path), "--carbody", "half", "--level", "general", "--creep-law",
                 "polach", "--out", str(folder)]) == 0
    print(f"generated sdp40_dry_half_general_polach in {time.perf_counter() - t0:.1f} s")
    return load_model("sdp40_dry_half_general_polach", folder=folder)


def test_generated_polach_model(polach_model):
    from railgen.solvers.simulation.simulate import linear_geometry_table, simulate
    m = polach_model
    assert m.manifest["creep_law"] == "polach" and m.manifest["level"] == "general"
    p = dict(zip(m.parameter_names, m.parameters()))
    assert p["B_fall"] == pytest.approx(0.6 * S_PER_M) and p["kS"] == 0.4
    n = len(m.states)
    x, u = np.zeros(n), np.zeros(len(m.manifest["inputs"]))
    V = 40 * MPH
    for delta0 in (None, 0.0):          # delta0 = 0: no spin creepage at rest, every creepage exactly zero
        table = linear_geometry_table(m, 0.1, 2.5, 0.04, delta0=delta0)
        for params in (m.parameters(), m.parameters(A_fall=1.0, kS=1.0)):
            xdot = np.array(m.rhs(x, u, params, V, table)).ravel()
            A, B = (np.array(v) for v in m.rhs_jacobian()(x, u, params, V, table))
            assert np.all(np.isfinite(xdot)) and np.allclose(xdot, 0.0, atol=1e-9)
            assert np.all(np.isfinite(A)) and np.all(np.isfinite(B))
            assert np.abs(A).max() > 0
    sim = simulate(m, linear_geometry_table(m, 0.1, 2.5, 0.04), speed_mph=40.0, track_class=6, duration_s=2.0,
                   seed=1)
    assert np.all(np.isfinite(sim.states)) and sim.states.shape[0] > 10
    assert 0 < np.abs(sim.z["excursion_1"]).max() < 1.0


def _flat_table(m):
    """A linear-profile table with zero contact angle at the centre (delta0 = 0) and no geometric roll (phi = 0),
    so that the centred wheelset's creepages are the plain ones, xi_y = ydot / V (no roll-rate term r phi')."""
    from railgen.solvers.simulation.simulate import linear_geometry_table
    table = np.array(linear_geometry_table(m, 0.1, 2.5, 0.04, delta0=0.0), dtype=float)
    table[:, 4] = 0.0                                         # columns r_L, r_R, delta_L, delta_R, phi
    return table


def _wheelset_force(m, params, ydot, psidot, table):
    """Y of the rails on the leading wheelset, centred (y = psi = 0) with lateral velocity ydot and yaw rate psidot,
    everything else at rest."""
    x = np.zeros(len(m.states))
    x[m.states.index("y_w1_dot")], x[m.states.index("psi_w1_dot")] = ydot, psidot
    u = np.zeros(len(m.manifest["inputs"]))
    Y = np.array(m.function("wheel_rail_forces")(x, u, params, 40 * MPH, table)).ravel()
    assert np.all(Y[1:] == 0.0)                # the other wheelsets roll without creep
    return Y[0]


def _polach_Y(m, params, ydot, psidot):
    """Y from Polach's closed form above, written out per wheel: centred wheelset, zero contact angle (a geometry
    with delta0 = 0), so both wheels carry N = L_A / 2 and have the creepages xi_x = -+ a psidot / V,
    xi_y = ydot / V, xi_sp = psidot / V; the friction falls with the slip velocity w = V |(xi_x, xi_y)|."""
    p = dict(zip(m.parameter_names, params))
    V = 40 * MPH
    xi_x, xi_y, xi_sp = p["a"] * psidot / V, ydot / V, psidot / V
    f11, f12, f33, N = p["f11"], p["f12"], p["f33"], p["LA"] / 2
    Y = 0.0
    for sx in (1.0, -1.0):                    # left wheel, right wheel
        fx, fy = -f33 * sx * xi_x, -f11 * xi_y - f12 * xi_sp
        f_lin = np.hypot(fx, fy)
        w = V * np.hypot(xi_x, xi_y)
        mu = p["mu"] * ((1 - p["A_fall"]) * np.exp(-p["B_fall"] * w) + p["A_fall"])
        eps = np.pi * f_lin / (4 * mu * N)
        F = 2 * N * mu / np.pi * (p["kA"] * eps / (1 + (p["kA"] * eps)**2) + np.arctan(p["kS"] * eps))
        Y += F * fy / f_lin
    return Y


def test_generated_polach_forces_are_the_law(polach_model):
    """The generated model's wheel/rail force at random creepages is Polach's law of the papers (closed form
    above, per wheel), with the description's k_A = 1, k_S = 0.4 and falling friction and with other values;
    as mu grows it is linear Kalker's, -2 (f11 xi_y + f12 xi_sp)."""
    m = polach_model
    table = _flat_table(m)
    rng = np.random.default_rng(11)
    cases = [m.parameters(), m.parameters(kA=0.3, kS=0.1), m.parameters(kA=1.0, kS=1.0, A_fall=1.0),
             m.parameters(kA=0.5, kS=0.9, A_fall=0.2, B_fall=2.0 * S_PER_M)]
    checked = 0
    for params in cases:
        for _ in range(6):
            ydot, psidot = rng.normal(0, 0.5) * 10**rng.uniform(-3, 0), rng.normal(0, 0.02) * 10**rng.uniform(-3, 0)
            got = _wheelset_force(m, params, ydot, psidot, table)
            # to 1e-7: the generated law smooths |xi| as sqrt(|xi|^2 + s0^2) - s0, s0 = 1e-8 (README, creep laws)
            assert got == pytest.approx(_polach_Y(m, params, ydot, psidot), rel=1e-7), (ydot, psidot)
            checked += 1
    assert checked == 24
    p = dict(zip(m.parameter_names, m.parameters()))
    big = m.parameters(mu=1e9, kA=1.0, kS=1.0)
    for ydot, psidot in ((0.3, 0.0), (-0.05, 0.01), (0.0, -0.004)):
        linear = -2 * (p["f11"] * ydot + p["f12"] * psidot) / (40 * MPH)
        assert _wheelset_force(m, big, ydot, psidot, table) == pytest.approx(linear, rel=1e-9)


def test_generated_polach_rest_jacobian_is_kalkers_times_the_mean_reduction(polach_model):
    """At rest every creep force's slope is (k_A + k_S)/2 times Kalker's: the rhs Jacobian is J0 + s C with
    s = (k_A + k_S)/2, so J(1, 1) - J(1, 0.4) = 0.3 C and J(1, 1) - J(0.3, 0.1) = 0.8 C; and the wheelset's
    lateral force slope dY/dydot = -2 s f11 / V."""
    m = polach_model
    table = _flat_table(m)
    x, u = np.zeros(len(m.states)), np.zeros(len(m.manifest["inputs"]))
    J = {}
    for kA, kS in ((1.0, 1.0), (1.0, 0.4), (0.3, 0.1)):
        J[kA, kS] = np.array(m.rhs_jacobian()(x, u, m.parameters(kA=kA, kS=kS), 40 * MPH, table)[0])
    C = J[1.0, 1.0] - J[1.0, 0.4]
    assert np.abs(C).max() > 0
    np.testing.assert_allclose(0.8 * C, 0.3 * (J[1.0, 1.0] - J[0.3, 0.1]), rtol=1e-9, atol=1e-9 * np.abs(C).max())
    p = dict(zip(m.parameter_names, m.parameters()))
    h = 1e-7
    for kA, kS in ((1.0, 0.4), (0.3, 0.1)):
        params = m.parameters(kA=kA, kS=kS)
        slope = (_wheelset_force(m, params, h, 0.0, table) - _wheelset_force(m, params, -h, 0.0, table)) / (2 * h)
        assert slope == pytest.approx(-2 * (kA + kS) / 2 * p["f11"] / (40 * MPH), rel=1e-6)
