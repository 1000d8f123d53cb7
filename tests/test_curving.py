"""Curved track (issue 25): the curving terms of the derivation, steady-state curving against closed forms and
hand-written equations, and the balance of the unbalanced centrifugal force."""
import tomllib
from importlib import resources

import numpy as np
import pytest
import sympy as sp

from railgen.derivation import symbols as S
from railgen.derivation.levels import derive
from railgen.solvers.simulation.route import Curve, balance_speed, cant_angle
from railgen.solvers.curving import CurvingStatus, steady_curving

# the derivation's tests share one worker (the symbolic derivation is cached in the process)
pytestmark = pytest.mark.xdist_group("derivation")


@pytest.mark.parametrize("level", ["conical", "linear_profile", "small_angle", "thesis", "linear_creep"])
def test_curved_equations_are_the_tangent_ones_at_zero_curvature_and_the_frame_rates_enter_as_the_wheelsets(level):
    """The terms the curve adds at every level: the frame's yaw rate V kappa enters the creep forces as the
    wheelset's own yaw rate psidot does (the coefficient of kappa is V times psidot's, the yaw inertia's I_wx psiddot
    aside), and the frame's roll rate phidot_se as the wheelset's roll rate phidot (where the level keeps phidot);
    the others are the closed forms M (V^2 kappa - g phi_se) and I_wx V kappadot, and nothing else is added.

    (The tangent track's equations are the curved ones at zero curve by construction, one derivation serving both;
    that they are the thesis's is tests/test_seed_equations.py, and the tangent functions generated from them were
    byte-identical to those generated before the curve was added, at every level and creep law.)"""
    tangent, curved = derive(level), derive(level, curving=True)
    for eq in ("lateral", "yaw"):
        t, c = sp.expand(getattr(tangent, eq)), sp.expand(getattr(curved, eq))
        extra = sp.expand(c - t)
        inertial = S.M * S.V**2 if eq == "lateral" else 0
        assert sp.simplify(extra.coeff(S.kappa) - S.V * t.coeff(S.psidot) - inertial) == 0
        assert sp.simplify(extra.coeff(S.phi_se) - (-S.M * S.g if eq == "lateral" else 0)) == 0
        assert sp.simplify(extra.coeff(S.kappadot) - (S.I_wx * S.V if eq == "yaw" else 0)) == 0
        if t.has(S.phidot):
            assert sp.simplify(extra.coeff(S.phidot_se) - t.coeff(S.phidot)) == 0
        rest = extra - sum(extra.coeff(v) * v for v in S.CURVE)
        assert sp.simplify(rest) == 0


def test_general_equations_gain_the_unbalanced_force_and_the_frames_inertia():
    """A.6.18-A.6.19 in the axes that follow the track: the lateral equation gains M (V^2 kappa - g phi_se), the
    yaw equation I_wx V kappadot and the gyroscopic I_wy (V/r0) phidot_se, the creepages' terms being in the creep
    force symbols."""
    from railgen.derivation.wheelset import general_equations
    t, c = general_equations(), general_equations(curving=True)
    assert sp.expand(c.lateral - t.lateral - S.M * (S.V**2 * S.kappa - S.g * S.phi_se)) == 0
    assert sp.expand(c.yaw - t.yaw - S.I_wx * S.V * S.kappadot - S.I_wy * S.V / S.r0 * S.phidot_se) == 0
    assert not t.lateral.has(*S.CURVE) and not t.yaw.has(*S.CURVE)


def test_curved_creepages_hold_the_gauge_spin_and_roll_rate_terms():
    """The longitudinal creepages gain -/+ a kappa (the wheels a from the centreline run paths shorter and longer by
    a kappa per unit length), the spins kappa cos(inclination) (V kappa about the vertical dotted with the contact
    normal), the lateral creepages r phidot_se cos(inclination) / V (the cant's rate rolls the wheelset as phidot
    does)."""
    from railgen.derivation.contact import gamma_L, gamma_R
    from railgen.derivation.kinematics import reduced_creepages
    t, c = reduced_creepages(), reduced_creepages(curving=True)
    expected = {"xi_xL": -S.a * S.kappa, "xi_xR": S.a * S.kappa,
                "xi_spL": S.kappa * sp.cos(gamma_L), "xi_spR": S.kappa * sp.cos(gamma_R),
                "xi_yL": S.phidot_se * S.r_L * sp.cos(gamma_L) / S.V,
                "xi_yR": S.phidot_se * S.r_R * sp.cos(gamma_R) / S.V}
    for k, e in expected.items():
        assert sp.simplify(c[k] - t[k] - e) == 0, k


# --- steady-state curving of a two-axle bogie ------------------------------------------------------------------
def _flat_coach_raw() -> dict:
    """The built-in coach with every lateral element's heights at zero (its lateral and yaw statics then decouple
    from the roll, so that the hand-written equations below hold the whole curving problem)."""
    raw = tomllib.loads(resources.files("railgen").joinpath("data/coach.toml").read_text())
    raw["vehicle"]["name"] = "coach_flat"
    for e in raw["elements"]:
        if e.get("direction") == "lateral":
            e["heights"] = ["0", "0"]
    return raw


@pytest.fixture(scope="module")
def flat_coach(tmp_path_factory):
    """The flat coach's half-carbody model at the conical level (A.8.21-A.8.24), generated with its curved-track
    functions, and its linear-profile geometry."""
    from railgen.derivation.description import parse_description
    from railgen.derivation.generate import write_model
    from railgen.derivation.vehicle import assemble
    from railgen.models import load_model
    from railgen.solvers.simulation.simulate import linear_geometry_table
    folder = tmp_path_factory.mktemp("flat_coach")
    model = assemble(parse_description(_flat_coach_raw(), "coach_flat.toml"), "half", "conical")
    write_model(model, folder)
    m = load_model(model.name, folder=folder)
    P = dict(zip(m.parameter_names, m.parameters()))
    return m, linear_geometry_table(m, P["lambda"], 0.0, P["a1"]), P


def test_free_wheelset_rolls_at_the_pure_rolling_offset(flat_coach):
    """Closed form: a free conical wheelset (no primary suspension, no spin creep, no gravitational stiffness) in a
    curve at its balance speed rolls without longitudinal creep, lambda y / r0 + a kappa = 0, at y0 = -a r0 kappa /
    lambda (towards the outer rail), and without yaw."""
    m, geo, P = flat_coach
    zero = {"kpx": 0.0, "kpy": 0.0, "f12": 0.0, "f22": 0.0, "a1": 0.0, "delta0_1": 0.0, "delta0_2": 0.0}
    g = m.gravity()
    for radius_m, cant in ((1600.0, cant_angle(110.0, 1500.0)), (-600.0, -cant_angle(150.0, 1500.0))):
        curve = Curve.from_radius(radius_m / 0.0254, cant)
        v_mph = balance_speed(curve.curvature, curve.cant, g) / 17.6
        r = steady_curving(m, geo, v_mph, curve, parameters=zero)
        assert r.status == CurvingStatus.CONVERGED
        assert abs(r.unbalanced_acceleration_in_s2) < 1e-9 * g
        y0 = -P["a"] * P["r0"] * curve.curvature / P["lambda"]
        np.testing.assert_allclose(r.lateral_in, [y0, y0], rtol=1e-9)
        np.testing.assert_allclose(r.yaw_rad, [0.0, 0.0], atol=1e-12)


def _hand_curving_equations(P, kappa, a_n):
    """The steady curving of the flat coach's half carbody written out by hand (the conical level, A.8.21-A.8.24,
    with the curve's terms; rates zero): unknowns y1, psi1, y2, psi2, y_t, psi_t, y_c.  Each body's coordinates are
    relative to the track at its own centre, so a primary stroke at axle x_i holds the versine kappa x_i^2 / 2 and
    the chord angle kappa x_i, the secondary one the carbody's at the bogie centre L.  Returns (A, b): A u = b."""
    a, r0, lam, a1 = P["a"], P["r0"], P["lambda"], P["a1"]
    f11, f12, f22, f33, LA = P["f11"], P["f12"], P["f22"], P["f33"], P["LA"]
    kpy, kpx, b1, ksy, ksx, b2, L = 2 * P["kpy"], P["kpx"], P["b1"], 2 * P["ksy"], P["ksx"], P["b2"], P["L"]
    Mw, Mt, Mc = P["Mw"], P["Mt"], P["Mc"]
    kyaw, ksyaw = 2 * kpx * b1**2, 2 * ksx * b2**2
    x = (P["l1"], -P["l1"])
    A, b = np.zeros((7, 7)), np.zeros(7)
    # columns: 0 y1, 1 psi1, 2 y2, 3 psi2, 4 y_t, 5 psi_t, 6 y_c
    for i, xi in enumerate(x):
        d0 = P[f"delta0_{i + 1}"]
        ry, rp = 2 * i, 2 * i + 1
        # lateral: gravitational stiffness, lateral creep, spin creep, the unbalanced force, the primary spring on
        # the stroke y_i - y_t - x_i psi_t + kappa x_i^2 / 2
        A[ry, 2 * i] += LA * a1 / a + kpy
        A[ry, 2 * i + 1] += -2 * f11
        A[ry, 4] += -kpy
        A[ry, 5] += -kpy * xi
        b[ry] = -(Mw * a_n + 2 * f12 * kappa + kpy * kappa * xi**2 / 2)
        # yaw: gravitational moment, the longitudinal creep of the rolling radii and of the path difference, spin
        # creep, the primary yaw stiffness on psi_i - psi_t + kappa x_i
        A[rp, 2 * i + 1] += -LA * a * d0 + 2 * f12 + kyaw
        A[rp, 2 * i] += 2 * a * f33 * lam / r0
        A[rp, 5] += -kyaw
        b[rp] = -(2 * a**2 * f33 * kappa + 2 * f22 * kappa + kyaw * kappa * xi)
    # the bogie frame: lateral (primary reactions, the secondary stroke y_t - y_c + kappa L^2 / 2) and yaw (the
    # primary lateral springs' moments, the primary yaw springs, the secondary yaw on psi_t + kappa L)
    for i, xi in enumerate(x):
        A[4, 2 * i] += -kpy
        A[4, 4] += kpy
        A[4, 5] += kpy * xi
        A[5, 2 * i] += -kpy * xi
        A[5, 4] += kpy * xi
        A[5, 5] += kpy * xi**2
        A[5, 2 * i + 1] += -kyaw
        A[5, 5] += kyaw
    b[4] = -(Mt * a_n - sum(kpy * kappa * xi**2 / 2 for xi in x) + ksy * kappa * L**2 / 2)
    A[4, 4] += ksy
    A[4, 6] += -ksy
    b[5] = -(-sum(kpy * xi * kappa * xi**2 / 2 + kyaw * kappa * xi for xi in x) + ksyaw * kappa * L)
    A[5, 5] += ksyaw
    # the half carbody: its unbalanced force on the secondary spring
    A[6, 6] += ksy
    A[6, 4] += -ksy
    b[6] = -(Mc / 2 * a_n - ksy * kappa * L**2 / 2)
    return A, b


@pytest.mark.parametrize("radius_m,cant_mm,speed_mph", [(1600.0, 110.0, 100.0), (800.0, 0.0, 60.0),
                                                        (-1200.0, -60.0, 80.0)])
def test_bogie_steady_curving_equals_the_hand_written_equations(flat_coach, radius_m, cant_mm, speed_mph):
    """A two-axle bogie with linear elements at the conical level: the lateral displacements and angles of attack
    of steady curving equal those of the linear steady-curving equations written out by hand (to 1e-8)."""
    m, geo, P = flat_coach
    curve = Curve.from_radius(radius_m / 0.0254, cant_angle(cant_mm, 1500.0))
    r = steady_curving(m, geo, speed_mph, curve)
    assert r.status == CurvingStatus.CONVERGED
    A, b = _hand_curving_equations(P, curve.curvature, r.unbalanced_acceleration_in_s2)
    u = np.linalg.solve(A, b)
    np.testing.assert_allclose(r.lateral_in, [u[0], u[2]], rtol=1e-8)
    np.testing.assert_allclose(r.yaw_rad, [u[1], u[3]], rtol=1e-8)
    np.testing.assert_allclose([r.body_states["y_t1"], r.body_states["psi_t1"], r.body_states["y_c"]], [u[4], u[5], u[6]], rtol=1e-8)


# --- the built-in vehicles: balance, and the run into the curve -------------------------------------------------
def _vehicle_case(name, vehicle):
    from railgen.derivation.description import builtin_description
    from railgen.models import load_model
    from railgen.studies.specs import geometry_from_spec
    m = load_model(name)
    geo, _ = geometry_from_spec(m, builtin_description(vehicle).geometry or "heumann")
    return m, geo


@pytest.mark.parametrize("name,vehicle,radius_m,cant_mm,speed_mph", [
    ("sdp40_half_thesis", "sdp40", 600.0, 0.0, 50.0),
    ("sdp40_full_thesis", "sdp40", -1600.0, -110.0, 60.0),
    ("coach_half_thesis", "coach", 1600.0, 110.0, 100.0),
    ("cooperrider_half_general_saturated", "cooperrider", 600.0, 0.0, 50.0),
])
def test_the_rails_carry_the_unbalanced_centrifugal_force(name, vehicle, radius_m, cant_mm, speed_mph):
    """In steady curving the rails' lateral forces on the vehicle sum to m (V^2 kappa - g phi_se), m the mass of
    the bodies with a lateral coordinate (every suspension force is internal), to 1e-9; the mass is the
    description's (the half carbody's half, a truck, its wheelsets)."""
    from railgen.derivation.description import builtin_description
    m, geo = _vehicle_case(name, vehicle)
    curve = Curve.from_radius(radius_m / 0.0254, cant_angle(cant_mm, 1500.0))
    r = steady_curving(m, geo, speed_mph, curve)
    assert r.status == CurvingStatus.CONVERGED, r.status
    assert abs(r.balance) < 1e-9
    d = builtin_description(vehicle)
    P = dict(zip(m.parameter_names, m.parameters()))
    half = 0.5 if "_half_" in name else 1.0
    n_trucks = 1 if "_half_" in name else 2
    mass = (half * P[d.carbody["mass"]] + n_trucks * P[d.truck["mass"]]
            + n_trucks * len(d.truck["axles"]) * P[d.wheelset["mass"]])
    assert r.lateral_mass_lbf_s2_in == pytest.approx(mass, rel=1e-12)
    g = P[d.gravity] if d.gravity else 9.80665 / 0.0254
    V = speed_mph * 17.6
    assert r.unbalanced_acceleration_in_s2 == pytest.approx(V**2 * curve.curvature - g * curve.cant, rel=1e-12)
    # the outer rail is on the curve's outside: the leading wheelset moves towards it
    assert np.sign(r.lateral_in[0]) == -np.sign(curve.curvature)
    # at the general level each wheel's forces: their lateral forces sum to the wheelset's (the contact points at
    # the table's positions: the lateral equation's normal forces exact), the loads to the axle load, and the creep
    # work is positive; the thesis level has no wheel alone
    if "general" in name:
        load = P[d.wheelset["axle_load"]]
        for w, Y in zip(r.wheels, r.wheel_rail_force_lbf):
            assert w["Y_L_lbf"] + w["Y_R_lbf"] == pytest.approx(Y, rel=1e-10)
            assert w["Q_L_lbf"] + w["Q_R_lbf"] == pytest.approx(load, rel=1e-10)
            assert w["Y_over_Q_L"] == pytest.approx(w["Y_L_lbf"] / w["Q_L_lbf"], rel=1e-12)
            assert w["T_gamma_L_lbf"] > 0 and w["T_gamma_R_lbf"] > 0
    else:
        assert r.wheels == []


def test_a_run_through_a_transition_settles_onto_the_steady_state():
    """Dynamic curving: the coach run from a straight through a clothoid into DYTSI's 1600 m curve with its cant
    (no irregularities) settles onto the steady-state curving answer, every wheelset within 1 % of its steady
    lateral displacement and yaw, 100 m after the transition."""
    from railgen.solvers.simulation.route import curve_route
    from railgen.solvers.simulation.simulate import simulate
    m, geo = _vehicle_case("coach_half_thesis", "coach")
    speed = 100.0
    V = speed * 17.6
    R, phi = 1600.0 / 0.0254, cant_angle(110.0, 1500.0)
    straight, transition, curve_len = 20 / 0.0254, 100 / 0.0254, 400 / 0.0254
    route = curve_route(R, phi, transition, curve_len, straight)
    settle = straight + transition + 100 / 0.0254
    sim = simulate(m, geo, speed, None, (straight + transition + curve_len) / V * 0.99, method="rk4_python",
                   route=route, save_every=10)
    steady = steady_curving(m, geo, speed, Curve.from_radius(R, phi))
    lat = m.wheelset_lateral_indices()
    yaw = [m.state_index("wheelset", "yaw", i) for i in range(1, m.n_axles + 1)]
    after = sim.t >= settle / V
    assert np.any(after)
    for k, ref in zip(lat + yaw, steady.lateral_in + steady.yaw_rad):
        err = np.max(np.abs(sim.states[after, k] - ref))
        assert err <= 0.01 * abs(ref), (m.states[k], err, ref)
    # and in the straight, before the transition, nothing moves
    assert np.max(np.abs(sim.states[sim.t < straight / V][:, lat])) < 1e-12


def test_curving_command_tables_json_units_and_errors(capsys):
    """``railgen curving``: the table, the JSON in SI (the keys name their units), and clear errors naming the
    option for a zero radius, a cant without a unit, speeds that are not positive, and --cant without --radius in
    the linear analysis."""
    import json
    from railgen.cli import main
    assert main(["curving", "--vehicle", "coach", "--radius", "1600m", "--cant", "110mm", "--speeds", "160km/h"]) == 0
    text = capsys.readouterr().out
    assert "steady-state curving" in text and "newton" in text
    assert main(["curving", "--vehicle", "coach", "--radius", "1600m,-800m", "--cant", "0.0734rad",
                 "--speeds", "100,160km/h", "--json", "--units", "si"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["units_system"] == "si" and len(out["cases"]) == 4
    case = out["cases"][0]
    assert {"lateral_m", "wheel_rail_force_N", "unbalanced_acceleration_m_s2", "lateral_mass_kg"} <= set(case)
    assert case["inputs"]["curve"]["radius_m"] == pytest.approx(1600.0, rel=1e-12)
    assert case["lateral_mass_kg"] == pytest.approx(14000 + 3000 + 2 * 2400, rel=1e-9)   # half carbody, bogie, 2 axles
    right = out["cases"][2]                                      # the curve to the right: the mirror image
    assert right["inputs"]["curve"]["radius_m"] == pytest.approx(-800.0, rel=1e-12)
    assert right["inputs"]["curve"]["cant_rad"] == pytest.approx(-0.0734, rel=1e-12)
    for argv, needle in ((["--radius", "0m", "--speeds-mph", "60"], "--radius"),
                         (["--radius", "1600m", "--cant", "110", "--speeds-mph", "60"], "--cant"),
                         (["--radius", "1600m", "--speeds-mph", "-5"], "--speeds-mph")):
        assert main(["curving", "--vehicle", "coach", *argv]) == 2
        assert needle in capsys.readouterr().err
    assert main(["stability", "--linear", "--vehicle", "coach", "--cant", "110mm", "--speeds", "100,200km/h"]) == 2
    assert "--cant needs --radius" in capsys.readouterr().err


def test_simulate_command_runs_into_a_curve(capsys):
    """``railgen simulate --radius``: the run goes along a straight and a clothoid into the curve (the route in its
    JSON, in SI), its excursions' means there are the steady-curving offsets' (to 10 % on ERRI low track), and an
    option of the curve without --radius is refused, naming it."""
    import json
    from railgen.cli import main
    argv = ["simulate", "--vehicle", "coach", "--speed", "160km/h", "--track", "erri:low", "--duration", "10",
            "--transient", "6", "--radius", "1600m", "--cant", "110mm", "--transition", "100m", "--straight", "20m"]
    assert main(argv + ["--json", "--units", "si"]) == 0
    out = json.loads(capsys.readouterr().out)
    kinds = [sg["kind"] for sg in out["inputs"]["route"]["segments"]]
    assert kinds == ["straight", "transition", "curve"]
    assert out["inputs"]["route"]["segments"][1]["length_m"] == pytest.approx(100.0, rel=1e-12)
    m, geo = _vehicle_case("coach_half_thesis", "coach")
    steady = steady_curving(m, geo, 160 / 1.609344, Curve.from_radius(1600 / 0.0254, cant_angle(110.0, 1500.0)))
    for i, y in enumerate(steady.lateral_in, start=1):
        assert out["mean"][f"excursion_{i}"] == pytest.approx(y * 0.0254, rel=0.1)
    assert main(["simulate", "--vehicle", "coach", "--speed", "160km/h", "--duration", "2", "--cant", "110mm"]) == 2
    assert "--cant needs --radius" in capsys.readouterr().err


def test_curving_sensitivities_equal_differences_of_the_re_solved_steady_state():
    """The exact sensitivities of steady curving (implicit function theorem, CasADi AD) equal central differences of
    the steady state solved again at perturbed parameters (the coach in R 600 m at 80 km/h), to 1e-5; the wheelsets'
    displacements do not depend on the secondary lateral stiffness, and the exact derivative says so."""
    from railgen.solvers.curving import curving_sensitivity
    m, geo = _vehicle_case("coach_half_thesis", "coach")
    curve, v = Curve.from_radius(600 / 0.0254), 80 / 1.609344
    P = dict(zip(m.parameter_names, m.parameters()))
    exact = curving_sensitivity(m, geo, v, curve, ["kpx", "kpy", "ksy"])
    for name in ("kpx", "kpy", "ksy"):
        h = 1e-4 * P[name]
        up, down = (steady_curving(m, geo, v, curve, parameters={name: P[name] + s * h}) for s in (1, -1))
        for key in ("lateral_in", "angle_of_attack_rad", "wheel_rail_force_lbf"):
            fd = (np.array(getattr(up, key)) - np.array(getattr(down, key))) / (2 * h)
            # (a quantity that does not depend on the parameter: compared at a millionth of its own size per
            # unit of the parameter's own size)
            scale = 1e-6 * np.max(np.abs(getattr(up, key))) / P[name]
            np.testing.assert_allclose(exact[name][key], fd, rtol=1e-5, atol=scale)
    with pytest.raises(ValueError, match="unknown parameters"):
        curving_sensitivity(m, geo, v, curve, ["no_such_parameter"])


def test_a_steady_state_lost_by_a_large_speed_step_is_continued_in_smaller_ones():
    """The linear stability in a curve continues the steady state in speed: from the Cooperrider car's steady state at
    110 m/s in DYTSI's curve (on its flanges), Newton alone does not reach the one at 130 m/s, while the speed steps
    halved until each converges do, and what they reach is a steady state (Newton from it stays there)."""
    from railgen.solvers.curving.steady import _continued_in_speed
    from railgen.solvers.stability.linear_stability import _Linearizer
    m, geo = _vehicle_case("cooperrider_full_general_saturated", "cooperrider")
    curve = Curve.from_radius(1600 / 0.0254, cant_angle(110.0, 1500.0))
    start = steady_curving(m, geo, 110 / 0.44704, curve)
    assert start.converged
    lin = _Linearizer(m, geo, None, curve.inputs())
    V = 130 / 0.44704 * 17.6
    assert not lin.equilibrium(V, start.state)[1]
    x, ok, res = _continued_in_speed(lin, 110 / 0.44704 * 17.6, start.state, V)
    assert ok and res < 1e-10
    again = steady_curving(m, geo, 130 / 0.44704, curve, x0=x)
    assert again.converged and abs(again.balance) < 1e-9
    np.testing.assert_allclose(again.state, x, atol=1e-12)
