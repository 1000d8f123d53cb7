"""Time-domain simulation: a linear model's simulated rms agrees with its exact covariance; errors are named."""
import numpy as np
import pytest

from railgen.derivation.generate import generate
from railgen.derivation.description import parse_description
from railgen.models import load_model
from railgen.solvers.simulation.covariance import stationary_covariance
from railgen.solvers.simulation.simulate import linear_geometry_table, simulate
from railgen.solvers.simulation.statistics import trace_statistics
from railgen.solvers.simulation.track import MPH, track_class


@pytest.fixture
def linear_model(tmp_path, linear_suspension_raw):
    """The SDP40 half carbody at the linear_profile level with every suspension element linear."""
    raw = linear_suspension_raw({"lambda": 0.1, "Delta": 2.5, "a1": 0.04})
    (folder,) = generate(parse_description(raw, "test:linear"), ("half",), "linear_profile", tmp_path)
    return load_model(str(folder), check=False)


def test_linear_model_rms_inside_the_90_percent_interval_of_the_exact_value(linear_model):
    """Every nonlinearity input of the thesis model (excursions, primary strokes, bolster yaw rate), evaluated on the
    simulated states, has its exact rms (Lyapunov with the shaping filter and Pade delays, on the same linear
    equations) inside the simulation's confidence interval (batch means).  The ten intervals hold together with 90 %
    confidence (Bonferroni: 99 % each), so a correct simulation fails this test at most one time in ten; seed 0 is
    the only one run."""
    m = linear_model
    speed = 60.0
    V = speed * MPH
    p = m.parameters()
    table = linear_geometry_table(m, 0.1, 2.5, 0.04)
    n = 12
    A, B = (np.array(v) for v in m.rhs_jacobian()(np.zeros(24), np.zeros(6), p, V, table))   # CasADi AD
    assert np.all(np.isfinite(A)) and np.all(np.isfinite(B))
    K, C, B0, B1 = -A[n:, :n], -A[n:, n:], B[n:, :3], B[n:, 3:]
    z_model = load_model("sdp40_half_thesis")
    assert z_model.coordinates == m.coordinates
    Zx, Zu = (v.full() for v in z_model.z_maps()(z_model.parameters()))
    tau = np.array(m.delays(p, V)).ravel()
    exact = np.sqrt(stationary_covariance(np.eye(n), C, K, B0, B1, tau, Zx, Zu, V, track_class(6)))
    sim = simulate(m, table, speed, 6, 300.0, seed=0, save_every=1)
    u = np.zeros((6, len(sim.t)))
    # the inputs the simulation saw: recompute z from states and the excursions it reports
    ex = np.array([sim.z[f"excursion_{i}"] for i in (1, 2, 3)])
    u[:3] = sim.states[:, [0, 2, 4]].T - ex
    Z = Zx @ sim.states.T + Zu @ u                         # the rate part of Zu is zero for these inputs
    start = int(10.0 / sim.inputs["dt"])
    for k, name in enumerate(z_model.nonlinearity_inputs):
        st = trace_statistics(Z[k, start:], alpha=0.01)
        assert st.rms_ci[0] <= exact[k] <= st.rms_ci[1], (name, exact[k], st.rms, st.rms_ci)


def test_same_seed_same_traces_and_bad_input():
    m = load_model("sdp40_half_thesis")
    table = linear_geometry_table(m, 0.1, 2.5, 0.04)
    a = simulate(m, table, 40, 6, 2.0, seed=3)
    b = simulate(m, table, 40, 6, 2.0, seed=3)
    assert np.array_equal(a.states, b.states)
    with pytest.raises(ValueError, match="geometry table must be 201 x 5"):
        simulate(m, table[:, :4], 40, 6, 1.0, seed=0)
    with pytest.raises(ValueError, match="diverged"):
        simulate(m, table, 40, 6, 1.0, seed=0, dt=0.05)
    with pytest.raises(ValueError, match="unknown track class"):
        simulate(m, table, 40, 9, 1.0, seed=0)


def test_centreplate_locks_at_low_speed():
    m = load_model("sdp40_half_thesis")
    s = simulate(m, linear_geometry_table(m, 0.1, 2.5, 0.04), 40, 6, 5.0, seed=1)
    assert s.stuck_fraction > 0.5
    rate = s.states[:, m.states.index("psi_b1_dot")]
    assert np.mean(rate == 0.0) > 0.5          # locked to the (non-yawing) half carbody most of the time


def test_cvodes_and_rk4_agree_on_the_linear_model(linear_model):
    """The adaptive integrator and RK4 give the same trajectory on the same realization (linear model, so no
    stick/slip), to the RK4 step's accuracy."""
    m = linear_model
    table = linear_geometry_table(m, 0.1, 2.5, 0.04)
    a = simulate(m, table, 60, 6, 5.0, seed=2, dt=0.002, save_every=1)
    b = simulate(m, table, 60, 6, 5.0, seed=2, dt=0.002, save_every=1, method="cvodes")
    scale = np.abs(a.states).max(axis=0) + 1e-12
    assert np.max(np.abs(a.states - b.states) / scale) < 2e-3


def test_cvodes_refuses_coulomb_friction():
    m = load_model("sdp40_half_thesis")
    with pytest.raises(ValueError, match="without Coulomb friction"):
        simulate(m, linear_geometry_table(m, 0.1, 2.5, 0.04), 40, 6, 1.0, method="cvodes")


def test_stick_slip_converges_as_the_step_shrinks():
    """The centreplate treatment (stick as a constraint integrated by RK4, slip as Coulomb torque, reversal
    stopped by the friction impulse) gives the same statistics at 1 and 2 ms steps (the previous projection-only
    treatment moved the excursion rms by 3 % per halving).  Full carbody: two bolsters coupled by the carbody."""
    m = load_model("sdp40_full_thesis")
    table = linear_geometry_table(m, 0.1, 2.5, 0.04)
    a = simulate(m, table, 40, 6, 12.0, seed=1, dt=0.001, save_every=1)
    b = simulate(m, table, 40, 6, 12.0, seed=1, dt=0.002, save_every=1)
    for k in ("excursion_1", "excursion_4", "bolster_yaw_rate_1", "bolster_yaw_rate_2"):
        ra, rb = np.std(a.z[k][2000:]), np.std(b.z[k][1000:])
        assert abs(ra / rb - 1) < 0.01, (k, ra, rb)
    assert abs(a.stuck_fraction - b.stuck_fraction) < 0.01
    # while stuck, a bolster yaws with the carbody exactly
    i_b, i_c = m.states.index("psi_b1_dot"), m.states.index("psi_c_dot")
    locked = a.states[:, i_b] == a.states[:, i_c]
    assert 0.5 < locked.mean() and abs(locked.mean() - a.stuck_fraction) < 0.05
