"""EN 14363's normal method on railgen simulations: the track shifting force sum Y of every wheelset from the
generated ``wheel_rail_forces``, checked against Newton's second law through the generated rhs (issue 14)."""
import numpy as np
import pytest

from railgen.models import load_model
from railgen.solvers.standards.running_stability import (N_PER_LBF, simulation_running_stability, track_shifting_force_rms_limit,
                                                         track_shifting_forces)
from railgen.solvers.simulation.simulate import simulate
from railgen.studies.specs import geometry_from_spec

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("track_shifting_force")


@pytest.fixture(scope="module")
def half():
    m = load_model("sdp40_half_thesis")
    return m, geometry_from_spec(m, "heumann")[0]


@pytest.mark.parametrize("name", ["sdp40_half_thesis", "sdp40_full_thesis", "coach_full_thesis"])
def test_wheel_rail_force_is_the_wheelsets_mass_times_its_acceleration_without_primary_lateral_suspension(name):
    """A second route: with the primary lateral stiffness and damping set to zero nothing but the rails pushes a
    wheelset sideways (A.6.1), so the generated force equals the wheelset mass times the lateral acceleration the
    generated rhs gives, at random states and track inputs (to rounding).  And the signs: a wheelset moving to the
    left (y' > 0) is pushed back by its lateral creep force, one displaced to the left by the gravitational
    stiffness."""
    m = load_model(name)
    g = geometry_from_spec(m, "conical:0.15")[0] if name.startswith("coach") else geometry_from_spec(m, "heumann")[0]
    free = {n: 0.0 for n in m.parameter_names if n.startswith(("kpy", "cpy"))}
    assert free, "the primary lateral parameters are named kpy*, cpy* in these descriptions"
    p = m.parameters(**free)
    V = 60.0 * 17.6
    Mw = p[m.parameter_names.index(m.description_raw()["wheelset"]["mass"])]
    rng = np.random.default_rng(3)
    lateral_rates = [m.states.index(f"y_w{i}_dot") for i in range(1, m.n_axles + 1)]
    Y = m.function("wheel_rail_forces")
    for _ in range(4):
        x = rng.normal(size=len(m.states)) * 0.05
        u = rng.normal(size=len(m.manifest["inputs"])) * 0.05
        xdot = np.asarray(m.rhs(x, u, p, V, g)).ravel()
        np.testing.assert_allclose(np.asarray(Y(x, u, p, V, g)).ravel(), Mw * xdot[lateral_rates], rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(Mw * xdot[lateral_rates])))
    x = np.zeros(len(m.states))
    x[lateral_rates[0]] = 1.0
    assert np.asarray(Y(x, np.zeros(len(m.manifest["inputs"])), p, V, g)).ravel()[0] < 0
    x = np.zeros(len(m.states))
    x[m.states.index("y_w1")] = 0.1
    assert np.asarray(Y(x, np.zeros(len(m.manifest["inputs"])), p, V, g)).ravel()[0] < 0


def test_sum_y_of_a_simulation_is_the_generated_force_at_its_samples(half):
    """``track_shifting_forces`` reads every saved state with the track input the integration read: a sample
    evaluated by hand agrees, in N, with the sign of the force on the track."""
    m, g = half
    sim = simulate(m, g, 40.0, 6, 5.0, seed=2, save_every=10)
    Y = track_shifting_forces(m, sim, g)
    assert Y.shape == (len(sim.t), 3)
    k = len(sim.t) // 2
    by_hand = -np.asarray(m.function("wheel_rail_forces")(sim.states[k], sim.track[k], m.parameters(), 40.0 * 17.6,
                                                          g)).ravel() * N_PER_LBF
    np.testing.assert_allclose(Y[k], by_hand, rtol=1e-12)
    # the track input is the one of the excursions: u = y_w - excursion
    lat = [m.states.index(f"y_w{i}") for i in (1, 2, 3)]
    np.testing.assert_allclose(sim.track[:, :3], sim.states[:, lat] - np.column_stack(
        [sim.z[f"excursion_{i}"] for i in (1, 2, 3)]), atol=1e-12)


def test_the_normal_method_on_the_sdp40_flags_80_mph_and_passes_25_mph(half):
    """EN 14363's normal method (sum Y, band pass f0 +- 2 Hz, 100 m sliding rms) on the SDP40 half carbody
    (Heumann, class 6, 30 s after a 5 s start): above the nonlinear critical speed (38.3 mph,
    docs/nonlinear_critical_speed.md), at 80 mph, the worst wheelset exceeds (10 + P0/3)/2 kN; well below it, at
    25 mph, every wheelset passes.  P0 is the description's axle load LA = 56000 lbf."""
    m, g = half
    slow = simulation_running_stability(m, simulate(m, g, 25.0, 6, 35.0, seed=1, save_every=5), method="normal",
                                        geometry=g, start_s=5.0)
    fast = simulation_running_stability(m, simulate(m, g, 80.0, 6, 35.0, seed=1, save_every=5), method="normal",
                                        geometry=g, start_s=5.0)
    P0 = 56000.0 * N_PER_LBF
    assert slow.limit == pytest.approx(track_shifting_force_rms_limit(P0)) == pytest.approx(
        (10e3 + P0 / 3) / 2, rel=1e-12)
    assert str(slow.status) == "stable" and slow.max_rms < 0.2 * slow.limit
    assert str(fast.status) == "unstable" and fast.max_rms > fast.limit
    assert fast.location.startswith("wheelset ") and "normal method" in fast.criterion
    assert fast.to_dict()["location"] == fast.location


def test_the_normal_method_needs_the_geometry_and_a_single_speed(half):
    m, g = half
    sim = simulate(m, g, 40.0, 6, 3.0, seed=0, save_every=5)
    with pytest.raises(ValueError, match="geometry"):
        simulation_running_stability(m, sim, method="normal")
    with pytest.raises(ValueError, match="unknown method 'fast'"):
        simulation_running_stability(m, sim, method="fast")
    with pytest.raises(ValueError, match="wheelsets 1-3, not 4"):
        simulation_running_stability(m, sim, method="normal", geometry=g, wheelset=4)


def test_sl_sum_y_equals_the_generated_forces_linearized_on_a_linear_geometry():
    """Two routes to the SL's sum Y spectrum, on a cone (conical:0.05, where the wheel/rail forces are linear in the
    motion and the SL's geometry gains are the cone's constants): (1) the equivalent linear system's wheelset rows
    with the wheelsets' suspension removed (:func:`sl_track_shifting_force_psd`); (2) the generated
    ``wheel_rail_forces``' own Jacobians in x and u (CasADi AD) applied to the SL's state response [H; jw H] and
    the input [e; jw e].  Then the normal method from the SL at 40 mph passes, far inside the limit, and the SDP40
    at 60 mph on the Heumann geometry lies between its 40 mph value and the limit."""
    import casadi as ca

    from railgen.solvers.standards.running_stability import sl_running_stability, sl_track_shifting_force_psd
    from railgen.solvers.sl.sl_response import coordinate_response
    from railgen.solvers.sl.statlin import statlin
    m = load_model("sdp40_half_thesis")
    g = geometry_from_spec(m, "conical:0.05")[0]
    res = statlin(m, speed_mph=40.0, geometry=g, grid="dense")
    f, psd = sl_track_shifting_force_psd(m, res)
    H, w, S, mats = coordinate_response(m, res)
    F = m.function("wheel_rail_forces")
    x, u = ca.MX.sym("x", F.size1_in(0)), ca.MX.sym("u", F.size1_in(1))
    y = F(x, u, mats["p"], mats["V"], g)
    J = ca.Function("J", [x, u], [ca.jacobian(y, x), ca.jacobian(y, u)])
    Jx, Ju = (np.asarray(v) for v in J(np.zeros(F.size1_in(0)), np.zeros(F.size1_in(1))))
    jw = 1j * w[:, None]
    X = np.hstack([H, jw * H])                      # the SDP40's states: coordinates, then their rates
    U = np.hstack([mats["e"], jw * mats["e"]])
    psd2 = 2 * np.pi * np.abs(X @ Jx.T + U @ Ju.T) ** 2 * S[:, None] * N_PER_LBF ** 2
    np.testing.assert_allclose(psd, psd2, rtol=1e-6, atol=1e-9 * psd.max())
    np.testing.assert_allclose(f, res.frequencies_hz, rtol=1e-14)
    r = sl_running_stability(m, res, method="normal")
    assert r.stable and r.unit == "N" and r.location.startswith("wheelset ") and r.rms < 0.2 * r.limit
    heumann = geometry_from_spec(m, "heumann")[0]
    slow = sl_running_stability(m, statlin(m, speed_mph=40.0, geometry=heumann, grid="dense"), method="normal")
    fast = sl_running_stability(m, statlin(m, speed_mph=60.0, geometry=heumann, grid="dense"), method="normal")
    assert slow.rms < fast.rms < fast.limit
