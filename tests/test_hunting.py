"""The nonlinear critical speed by disturbed runs: on a linear model it is the eigenvalue critical speed."""
import numpy as np
import pytest

from railgen.derivation.generate import generate
from railgen.description import parse_description
from railgen.models import load_model
from railgen.solvers.hunting import hunting_speed
from railgen.solvers.simulate import linear_geometry_table, simulate
from railgen.solvers.track import MPH


@pytest.fixture
def linear_thesis_model(tmp_path, linear_suspension_raw):
    """The SDP40 half carbody at the thesis level with every suspension element linear (so, on a linear profile,
    the whole model is linear)."""
    raw = linear_suspension_raw()
    (folder,) = generate(parse_description(raw, "test:linear"), ("half",), "thesis", tmp_path)
    return load_model(str(folder), check=False)


def _rightmost(model, table, v):
    jac = model.rhs_jacobian()
    n = len(model.states)
    A = np.array(jac(np.zeros(n), np.zeros(len(model.manifest["inputs"])), model.parameters(), v * MPH, table)[0])
    e = np.linalg.eigvals(A)
    return np.max(e.real[np.abs(e) > 1e-6])


def test_hunting_speed_of_a_linear_model_is_its_eigenvalue_critical_speed(linear_thesis_model):
    m = linear_thesis_model
    table = linear_geometry_table(m, 0.2, 2.5, 0.05)
    speeds = np.arange(20.0, 201.0, 20.0)
    reals = [_rightmost(m, table, v) for v in speeds]
    k = next(i for i, r in enumerate(reals) if r > 0)
    from scipy.optimize import brentq
    v_lin = brentq(lambda v: _rightmost(m, table, v), speeds[k - 1], speeds[k], xtol=0.01)
    # a long run and threshold 1: the envelope at the end grows iff the least damped mode's real part is positive
    # (up to its share of the initial disturbance, ln(share)/T on the real part)
    h = hunting_speed(m, table, speeds, initial_excursion=0.01, duration_s=40.0, window_s=4.0, threshold=1.0,
                      xtol_mph=0.25)
    assert h.hunting_speed_mph == pytest.approx(v_lin, abs=2.0)
    assert not h.hunting[0] and h.hunting[-1]


def test_disturbed_runs_are_the_simulation_and_errors():
    m = load_model("sdp40_half_thesis")
    table = linear_geometry_table(m, 0.1, 2.5, 0.04)
    h = hunting_speed(m, table, [30.0, 60.0], initial_excursion=0.1, duration_s=4.0, window_s=1.0, xtol_mph=5)
    x0 = np.zeros(len(m.states))
    x0[[m.states.index(f"y_w{i}") for i in (1, 2, 3)]] = 0.1
    sim = simulate(m, table, 30.0, None, 4.0, 0, x0=x0, save_every=1)
    keep = sim.t >= sim.t[-1] - 1.0
    peak = max(np.max(np.abs(sim.z[f"excursion_{i}"][keep])) for i in (1, 2, 3))
    assert h.envelope_ratio[0] == pytest.approx(peak / 0.1, rel=1e-12)
    with pytest.raises(ValueError, match="speed range"):
        hunting_speed(m, table, [60.0, 30.0])
