"""Periodic orbits by shooting on the compiled RK4 step, continued in speed, against independent references.

* A normal form with a known fold of periodic orbits (r' = r (mu + 2 r^2 - r^4), theta' = omega): orbits at
  r^2 = 1 +- sqrt(1 + mu), the fold at mu = -1, r = 1.
* The SDP40 half carbody with a linear suspension but one dead-band spring (the first primary lateral spring,
  clearance delta), on a linear profile: harmonic balance with the sinusoidal-input describing function of the dead
  band, N(A) = k (1 - (2/pi) (asin(delta/A) + (delta/A) sqrt(1 - (delta/A)^2))), gives the limit cycle's stroke
  amplitude and frequency independently: the equivalent linear system (the spring's stiffness N) is neutral at the
  limit cycle.  The limit cycle vanishes where N = 0, at the eigenvalue critical speed of the model without that
  spring (the motion stays inside the clearance).
"""
import tomllib
from importlib import resources

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from railgen.derivation.generate import generate
from railgen.derivation.description import parse_description
from railgen.models import load_model
from railgen.solvers.stability.hunting import RampOutcome, ramp_bifurcation
from railgen.solvers.stability.periodic import OrbitBranchEnd, OrbitStatus, PeriodMap, continue_orbits, shoot
from railgen.solvers.simulation.simulate import linear_geometry_table, simulate
from railgen.studies.specs import geometry_from_spec
from railgen.solvers.simulation.track import MPH

_CACHE = {}
K, DELTA = 14400.0, 0.18756          # the first primary lateral spring [lb/in] and its clearance [in]


# --- a normal form with a fold of periodic orbits -----------------------------------------------------------------
def _bautin():
    x, V = ca.SX.sym("x", 2), ca.SX.sym("V")
    r2 = x[0] ** 2 + x[1] ** 2
    g = (V - 10.0) + 2 * r2 - r2 ** 2                     # mu = V - 10: the fold at V = 9
    w = 2 * np.pi
    return ca.Function("bautin", [x, V], [ca.vertcat(g * x[0] - w * x[1], g * x[1] + w * x[0])])


def test_shooting_and_continuation_find_the_exact_fold_of_a_normal_form():
    pm = PeriodMap.from_rhs(_bautin(), 0.01, section_index=1)
    xs, T = pm.settle(np.array([1.0, 0.0]), 9.5, 20.0)
    o = shoot(pm, xs, T, 9.5)
    r_outer = np.sqrt(1 + np.sqrt(0.5))
    assert o.status is OrbitStatus.converged and o.residual < 1e-9
    assert o.period_s == pytest.approx(1.0, rel=1e-6)
    assert o.amplitudes["x0"] == pytest.approx(r_outer, rel=1e-6)
    assert o.first_harmonic["x1"] == pytest.approx(r_outer, rel=1e-6)
    # the radial multiplier exp(T d(r g)/dr) = exp(4 r^2 (1 - r^2)), stable
    assert abs(o.multipliers[0]) == pytest.approx(np.exp(4 * r_outer ** 2 * (1 - r_outer ** 2)), rel=1e-3)
    assert o.stable
    b = continue_orbits(pm, o, 8.0, step=0.3)
    assert b.end is OrbitBranchEnd.fold
    assert b.fold_speed_mph == pytest.approx(9.0, abs=1e-4)
    for orb in b.orbits:          # both branches on the exact curve mu = r^4 - 2 r^2, stable outside r = 1
        r = orb.amplitudes["x1"]
        assert orb.speed_mph - 10.0 == pytest.approx(r ** 4 - 2 * r ** 2, abs=1e-5)     # RK4 at 0.01 s
        assert orb.stable == (r > 1.0)
    assert [orb.stable for orb in b.orbits] == sorted((orb.stable for orb in b.orbits), reverse=True)
    assert not b.orbits[-1].stable and b.orbits[0].stable
    assert b.to_dict()["end"] == "fold" and len(b.table) == len(b.orbits)


# --- the dead-band model --------------------------------------------------------------------------------------
@pytest.fixture
def deadband_model(tmp_path_factory):
    """The SDP40 half carbody, thesis level, suspension linear (the Coulomb centreplate a damper, the yaw springs
    linear) but the first primary lateral spring, a dead band of clearance DELTA (the others' clearance 0:
    linear springs)."""
    if "deadband" not in _CACHE:
        raw = tomllib.loads(resources.files("railgen").joinpath("data/sdp40.toml").read_text())
        raw["parameters"]["Ccp"] = "2.0e6 lbf*in*s"
        raw["parameters"]["delta_y"] = [f"{DELTA} in", "0 in", "0 in"]
        for e in raw["elements"]:
            if e["kind"] == "hardening_spring":
                e["kind"] = "spring"
                del e["stiffness_outside"], e["linear_range"]
            elif e["kind"] == "coulomb":
                e["kind"], e["damping"] = "damper", "Ccp"
                del e["breakout"]
        raw["vehicle"]["name"] = "sdp40_deadband"
        folder = tmp_path_factory.mktemp("deadband_model")
        (f,) = generate(parse_description(raw, "test:deadband"), ("half",), "thesis", folder)
        _CACHE["deadband"] = load_model(str(f), check=False)
    return _CACHE["deadband"]


def _equivalent_mode(model, table, v, N):
    """Least damped eigenvalue and eigenvector of the equivalent linear system: the dead band replaced by a spring
    N (clearance 0), the rhs Jacobian (CasADi AD) at a tiny state where every spring stroke is nonzero (a spring
    of clearance 0 is k s for s != 0)."""
    xs = 1e-6 * np.random.default_rng(0).standard_normal(len(model.states))
    p = model.parameters(kpy_1=N, delta_y_1=0.0)
    A = np.array(model.rhs_jacobian()(xs, np.zeros(len(model.manifest["inputs"])), p, v * MPH, table)[0])
    e, vec = np.linalg.eig(A)
    keep = np.abs(e) > 1e-6
    k = np.flatnonzero(keep)[np.argmax(e[keep].real)]
    return e[k], vec[:, k]


def _describing_function(A):
    r = DELTA / A
    return K * (1 - 2 / np.pi * (np.arcsin(r) + r * np.sqrt(1 - r * r)))


def _harmonic_balance(model, table, v):
    """(stroke amplitude, frequency, mode shape): N* makes the equivalent system neutral, A from N(A) = N*."""
    N = brentq(lambda n: _equivalent_mode(model, table, v, n)[0].real, 0.0, K, xtol=1e-9)
    A = brentq(lambda a: _describing_function(a) - N, DELTA * (1 + 1e-12), 1e3, xtol=1e-12)
    s, shape = _equivalent_mode(model, table, v, N)
    return A, abs(s.imag) / (2 * np.pi), shape


def test_harmonic_balance_of_the_dead_band_against_shooting(deadband_model):
    """The describing function keeps the first harmonic only: the orbit's stroke departs from a sinusoid by a few
    per cent (its half peak-to-peak value against its first harmonic, asserted below 4 %), so harmonic balance
    must give the stroke's first-harmonic amplitude to 3 % and the frequency to 0.3 %."""
    m = deadband_model
    table = linear_geometry_table(m, 0.2, 2.5, 0.05)
    pm = PeriodMap.from_model(m, table, dt=0.002)
    x0 = np.zeros(len(m.states))
    x0[[m.states.index(f"y_w{i}") for i in (1, 2, 3)]] = 0.3
    Zx = m.z_maps()(m.parameters())[0].full()
    names = m.nonlinearity_inputs
    for v in (74.0, 80.0):
        A_hb, f_hb, shape = _harmonic_balance(m, table, v)
        xs, T = pm.settle(x0, v, 20.0)
        o = shoot(pm, xs, T, v)
        assert o.status is OrbitStatus.converged and o.stable
        A1 = o.first_harmonic["lateral_stroke_1"]
        assert o.amplitudes["lateral_stroke_1"] / A1 - 1 < 0.04
        assert A1 == pytest.approx(A_hb, rel=0.03)
        assert o.frequency_hz == pytest.approx(f_hb, rel=0.003)
        # the wheelset excursions in the HB mode's proportions
        ratio = abs((Zx @ shape)[names.index("excursion_1")] / (Zx @ shape)[names.index("lateral_stroke_1")])
        assert o.first_harmonic["excursion_1"] == pytest.approx(A_hb * ratio, rel=0.03)
    # the orbit is the simulation's limit cycle: one period of the simulation returns to the orbit's state
    sim = simulate(m, table, 80.0, None, 30.0, 0, x0=x0, save_every=1)
    late = sim.t >= 25.0
    amp = 0.5 * (sim.z["excursion_1"][late].max() - sim.z["excursion_1"][late].min())
    assert amp == pytest.approx(o.amplitudes["excursion_1"], rel=1e-4)


def test_dead_band_branch_ends_at_the_critical_speed_inside_the_clearance(deadband_model):
    """Continued down in speed, the limit cycle shrinks to the clearance and vanishes at the eigenvalue critical
    speed of the model without the first primary lateral spring (N = 0), at that mode's frequency; no fold."""
    m = deadband_model
    table = linear_geometry_table(m, 0.2, 2.5, 0.05)
    v0 = brentq(lambda v: _equivalent_mode(m, table, v, 0.0)[0].real, 40.0, 88.0, xtol=1e-9)
    f0 = abs(_equivalent_mode(m, table, v0, 0.0)[0].imag) / (2 * np.pi)
    pm = PeriodMap.from_model(m, table, dt=0.002)
    x0 = np.zeros(len(m.states))
    x0[[m.states.index(f"y_w{i}") for i in (1, 2, 3)]] = 0.3
    xs, T = pm.settle(x0, v0 + 2.0, 30.0)
    o = shoot(pm, xs, T, v0 + 2.0)
    b = continue_orbits(pm, o, v0 - 5.0, step=1.0, max_step=3.0)
    assert b.end is OrbitBranchEnd.vanished and b.fold_speed_mph is None
    assert b.lowest_speed_mph == pytest.approx(v0, abs=1e-3)
    assert b.orbits[-1].frequency_hz == pytest.approx(f0, rel=1e-3)
    strokes = [orb.amplitudes["lateral_stroke_1"] for orb in b.orbits]
    assert np.all(np.diff(strokes) < 0) and strokes[-1] < DELTA


def test_ramp_of_the_dead_band_model(deadband_model):
    """The ramp follows the branch (its amplitude at 74 mph within 1 % of the shooting orbit's, 3 % of harmonic
    balance's) and the limit cycle disappears at the critical speed inside the clearance, to the judge's
    resolution (the inner mode decaying by 5e-4 per cycle)."""
    m = deadband_model
    table = linear_geometry_table(m, 0.2, 2.5, 0.05)
    v0 = brentq(lambda v: _equivalent_mode(m, table, v, 0.0)[0].real, 40.0, 88.0, xtol=1e-9)

    def per_cycle(v):
        s = _equivalent_mode(m, table, v, 0.0)[0]
        return s.real / (abs(s.imag) / (2 * np.pi)) + 5e-4
    v_res = brentq(per_cycle, v0 - 5.0, v0, xtol=1e-9)
    d = ramp_bifurcation(m, table, 76.0, v0 - 4.0, 0.1, initial_excursion=0.3, settle_s=20.0, refine_s=60.0,
                         xtol_mph=0.05)
    assert d.outcome is RampOutcome.critical_speed and d.start_verdict == "limit_cycle"
    assert v_res - 0.05 <= d.critical_speed_mph <= v0 + 0.05
    pm = PeriodMap.from_model(m, table, dt=0.002)
    x0 = np.zeros(len(m.states))
    x0[[m.states.index(f"y_w{i}") for i in (1, 2, 3)]] = 0.3
    xs, T = pm.settle(x0, 74.0, 20.0)
    o = shoot(pm, xs, T, 74.0)
    c = d.cycles["excursion_1"]
    near = np.abs(c["speed_mph"] - 74.0) < 0.2
    assert np.mean(c["amplitude_in"][near]) == pytest.approx(o.amplitudes["excursion_1"], rel=0.01)
    A_hb, f_hb, shape = _harmonic_balance(m, table, 74.0)
    Zx = m.z_maps()(m.parameters())[0].full()
    names = m.nonlinearity_inputs
    ratio = abs((Zx @ shape)[names.index("excursion_1")] / (Zx @ shape)[names.index("lateral_stroke_1")])
    assert np.mean(c["amplitude_in"][near]) == pytest.approx(A_hb * ratio, rel=0.03)
    assert np.mean(c["frequency_hz"][near]) == pytest.approx(f_hb, rel=0.005)


def test_shooting_on_the_sdp40_with_a_stuck_centreplate():
    """On the SDP40 (Coulomb centreplate, dead bands, hardening yaw springs, the recovered Heumann table) an orbit
    whose centreplate stays stuck is found by shooting: it is the simulation's limit cycle, and the stuck bolster
    makes it one of a family (a multiplier 1: the bolster holds at any angle)."""
    m = load_model("sdp40_half_thesis")
    table, _ = geometry_from_spec(m, "heumann")
    pm = PeriodMap.from_model(m, table, dt=0.002, threads=2)
    x0 = np.zeros(len(m.states))
    x0[[m.states.index(f"y_w{i}") for i in (1, 2, 3)]] = 0.2
    xs, T = pm.settle(x0, 45.0, 40.0)
    o = shoot(pm, xs, T, 45.0)
    assert o.status is OrbitStatus.converged and o.residual < 1e-9
    assert abs(abs(o.multipliers[0]) - 1) < 1e-6 and o.stable
    sim = simulate(m, table, 45.0, None, 60.0, 0, x0=x0, save_every=1)
    late = sim.t >= 50.0
    amp = 0.5 * (sim.z["excursion_1"][late].max() - sim.z["excursion_1"][late].min())
    assert amp == pytest.approx(o.amplitudes["excursion_1"], rel=1e-4)
    assert np.all(sim.states[late, m.states.index("psi_b1_dot")] == 0.0)      # stuck all along


def test_periodic_input_errors():
    pm = PeriodMap.from_rhs(_bautin(), 0.01, section_index=1)
    with pytest.raises(ValueError, match="period_guess"):
        shoot(pm, np.array([1.0, 0.0]), 0.0, 9.5)
    with pytest.raises(ValueError, match="x0 must hold"):
        shoot(pm, np.zeros(3), 1.0, 9.5)
    with pytest.raises(ValueError, match="section_index"):
        PeriodMap.from_rhs(_bautin(), 0.01, section_index=5)
    o = shoot(pm, np.array([0.0, 0.0]), 1.0, 9.5)          # the equilibrium: no return to the section
    assert o.status is OrbitStatus.no_return
    with pytest.raises(ValueError, match="converged orbit"):
        continue_orbits(pm, o, 8.0)
