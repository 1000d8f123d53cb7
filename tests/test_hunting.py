"""The nonlinear critical speed by time simulation: the judge of a motion, disturbed runs and the ramping method.

References independent of the code under test: exact exponential sinusoids for the judge, and for the ramp and the
disturbed runs the eigenvalues of a linear model (the SDP40 half carbody with every suspension element linear, on
a linear profile), whose motion grows above the eigenvalue critical speed and decays below it.
"""
import json

import numpy as np
import pytest
from scipy.optimize import brentq

from railgen.derivation.generate import generate
from railgen.derivation.description import parse_description
from railgen.models import load_model
from railgen.solvers.stability.hunting import (BifurcationDiagram, MotionVerdict, RampOutcome, cycles, hunting_speed,
                                               judge_motion, ramp_bifurcation)
from railgen.solvers.simulation.simulate import linear_geometry_table, simulate, simulate_varying_speed
from railgen.studies.specs import geometry_from_spec
from railgen.solvers.simulation.track import MPH

_CACHE = {}


@pytest.fixture
def linear_thesis_model(tmp_path_factory, linear_suspension_raw):
    """The SDP40 half carbody at the thesis level with every suspension element linear (so, on a linear profile,
    the whole model is linear); generated once per session."""
    if "linear" not in _CACHE:
        folder = tmp_path_factory.mktemp("linear_model")
        (f,) = generate(parse_description(linear_suspension_raw(), "test:linear"), ("half",), "thesis", folder)
        _CACHE["linear"] = load_model(str(f), check=False)
    return _CACHE["linear"]


def _least_damped(model, table, v):
    jac = model.rhs_jacobian()
    n = len(model.states)
    A = np.array(jac(np.zeros(n), np.zeros(len(model.manifest["inputs"])), model.parameters(), v * MPH, table)[0])
    e = np.linalg.eigvals(A)
    e = e[np.abs(e) > 1e-6]                    # rigid-body modes at rest are not instabilities
    return e[np.argmax(e.real)]


def _eigen_speeds(model, table, lo, hi, resolution):
    """The eigenvalue critical speed (Re s = 0) and the speed where the least damped mode decays by
    ``resolution`` per cycle (Re s / f = -resolution): what a judge with that tolerance can resolve."""
    crit = brentq(lambda v: _least_damped(model, table, v).real, lo, hi, xtol=1e-6)

    def per_cycle(v):
        s = _least_damped(model, table, v)
        return s.real / (abs(s.imag) / (2 * np.pi)) + resolution
    return crit, brentq(per_cycle, lo, crit, xtol=1e-6)


# --- the judge ------------------------------------------------------------------------------------------------
def _trace(b_per_cycle, f=1.7, duration=40.0, dt=0.002, harmonic=0.0):
    """exp(b f t) (sin + harmonic sin 3): every cycle is the previous one times e^b exactly."""
    t = np.arange(0.0, duration, dt)
    w = 2 * np.pi * f
    return t, np.exp(b_per_cycle * f * t) * (np.sin(w * t) + harmonic * np.sin(3 * w * t))


@pytest.mark.parametrize("b, verdict", [(-0.02, MotionVerdict.decaying), (0.02, MotionVerdict.growing),
                                        (-0.004, MotionVerdict.decaying), (0.0, MotionVerdict.limit_cycle)])
def test_judge_reads_the_trend_of_exact_exponential_sinusoids(b, verdict):
    t, y = _trace(b, harmonic=0.15)
    j = judge_motion(t, y)
    assert j.verdict is verdict
    assert j.trend_per_cycle == pytest.approx(b, abs=2e-4)
    assert j.frequency_hz == pytest.approx(1.7, rel=1e-3)
    assert j.n_cycles == pytest.approx(1.7 * 20.0, abs=1)       # the second half of 40 s


def test_judge_tolerance_is_its_resolution_and_one_ratio_is_not_a_trend():
    t, y = _trace(-0.001)
    assert judge_motion(t, y).verdict is MotionVerdict.limit_cycle              # inside 0.002 per cycle
    assert judge_motion(t, y, tolerance=5e-4).verdict is MotionVerdict.decaying
    # a sustained motion whose cycles alternate 1.0 / 0.8 (period two) has no trend: a limit cycle, though any
    # ratio of two neighbouring envelopes says 0.8 or 1.25
    tt = np.arange(0.0, 40.0, 0.002)
    phase = 2 * np.pi * 1.5 * tt
    amp = np.where(np.floor(phase / (2 * np.pi)) % 2 == 0, 1.0, 0.8)
    j = judge_motion(tt, amp * np.sin(phase))
    assert j.verdict is MotionVerdict.limit_cycle and abs(j.trend_per_cycle) < 0.005


def test_cycles_and_the_judges_other_outcomes():
    t = np.arange(0.0, 10.0, 0.001)
    c = cycles(t, 0.3 * np.sin(2 * np.pi * 2.0 * t))
    assert np.allclose(c["amplitude"], 0.3, rtol=1e-5) and np.allclose(c["period"], 0.5, rtol=1e-6)
    assert len(c["amplitude"]) == 18                 # upward crossings at 0.5, 1.0, .., 9.5 s
    assert judge_motion(t, np.zeros_like(t)).verdict is MotionVerdict.decaying             # at rest
    assert judge_motion(t, np.sin(2 * np.pi * 0.3 * t)).verdict is MotionVerdict.undetermined   # 1.5 cycles
    assert MotionVerdict("limit_cycle").hunting and not MotionVerdict.decaying.hunting
    assert MotionVerdict.diverged.hunting and MotionVerdict.growing == "growing"
    with pytest.raises(ValueError, match="window_s"):
        judge_motion(t, t, window_s=20.0)
    with pytest.raises(ValueError, match="tolerance"):
        judge_motion(t, t, tolerance=0.0)


# --- a speed that varies with time ----------------------------------------------------------------------------
def test_varying_speed_is_the_simulation_step_at_each_speed():
    m = load_model("sdp40_half_thesis")
    table = linear_geometry_table(m, 0.1, 2.5, 0.04)
    x0 = np.zeros(len(m.states))
    x0[m.states.index("y_w1")] = 0.1
    a = simulate(m, table, 55.0, None, 2.0, 0, x0=x0, save_every=1)
    b = simulate_varying_speed(m, table, lambda t: np.full_like(t, 55.0), 2.0, x0=x0)
    assert np.array_equal(a.states, b.states) and np.all(b.speeds_mph == 55.0)
    # a ramp is piecewise the constant-speed step: two halves at two speeds = one run with a speed step
    steps = np.r_[np.full(500, 60.0), np.full(500, 40.0)]
    r = simulate_varying_speed(m, table, steps, 2.0, x0=x0)
    h1 = simulate(m, table, 60.0, None, 1.0, 0, x0=x0, save_every=1)
    h2 = simulate(m, table, 40.0, None, 1.0, 0, x0=h1.states[-1], save_every=1)
    assert np.array_equal(r.states[500:], h2.states) and r.speeds_mph[0] == 60.0 and r.speeds_mph[-1] == 40.0
    assert "speeds_mph" not in r.to_dict()
    with pytest.raises(ValueError, match="one speed per step"):
        simulate_varying_speed(m, table, [50.0, 40.0], 2.0)
    with pytest.raises(ValueError, match="positive"):
        simulate_varying_speed(m, table, lambda t: 50.0 - 40.0 * t, 2.0)


# --- the linear model: eigenvalue critical speed ------------------------------------------------------------------
def test_ramp_of_a_linear_model_finds_its_eigenvalue_critical_speed(linear_thesis_model):
    """Ramped down through the eigenvalue critical speed, the linear model's motion stops growing there; the ramp
    (collapse where the trend falls below -0.005 per cycle) and its refinement by constant-speed runs (judge
    tolerance 5e-4 per cycle) land between the speed where the least damped mode decays by the judge's tolerance
    per cycle and the eigenvalue critical speed.  Halving the ramp rate leaves the refined speed unchanged."""
    m = linear_thesis_model
    table = linear_geometry_table(m, 0.2, 2.5, 0.05)
    v_eig, v_res = _eigen_speeds(m, table, 20.0, 200.0, 5e-4)
    v_collapse_bound = _eigen_speeds(m, table, 20.0, 200.0, 0.005)[1]
    assert 80.0 < v_eig < 100.0 and v_eig - v_res < 0.1
    out = []
    for rate in (0.5, 0.25):
        d = ramp_bifurcation(m, table, v_eig + 3.0, v_eig - 4.0, rate, initial_excursion=0.002, settle_s=0.0,
                             refine_s=60.0, xtol_mph=0.05)
        assert d.outcome is RampOutcome.critical_speed
        assert v_res - 0.05 <= d.critical_speed_mph <= v_eig + 0.05
        # the ramp's own collapse lags (a lower bound), near where the mode decays by 0.005 per cycle
        assert v_collapse_bound - 0.5 < d.collapse_speed_mph < d.critical_speed_mph
        out.append(d)
    assert abs(out[0].critical_speed_mph - out[1].critical_speed_mph) <= 0.05
    # the diagram: growth above, decay below, at the hunting mode's frequency (eigenvalue at the critical speed)
    f_eig = abs(_least_damped(m, table, v_eig).imag) / (2 * np.pi)
    rows = out[0].table
    near = [r for r in rows if abs(r["speed_mph"] - v_eig) < 1.0]
    assert near and all(r["frequency_hz_1"] == pytest.approx(f_eig, rel=0.01) for r in near)
    assert rows[0]["verdict"] == "decaying" and rows[-1]["verdict"] == "growing"
    d = out[0]
    json.dumps(d.to_dict())
    assert isinstance(d, BifurcationDiagram) and len(d.to_dict(cycles=True)["cycles"]["excursion_1"]["speed_mph"])
    assert d.to_xarray()["amplitude_excursion_1"].dims == ("speed_mph",)


def test_disturbed_runs_of_a_linear_model_judge_growth_and_decay(linear_thesis_model):
    """Disturbed runs judged by the trend: decaying below the eigenvalue critical speed, growing above, and the
    bisected hunting speed within the judge's resolution (Re s / f = -0.002) of the eigenvalue critical speed."""
    m = linear_thesis_model
    table = linear_geometry_table(m, 0.2, 2.5, 0.05)
    v_eig, v_res = _eigen_speeds(m, table, 20.0, 200.0, 0.002)
    h = hunting_speed(m, table, [v_eig - 6.0, v_eig - 2.0, v_eig + 2.0, v_eig + 6.0], initial_excursion=0.01,
                      duration_s=40.0, xtol_mph=0.1)
    assert h.verdicts[:2] == ["decaying", "decaying"] and h.verdicts[2] in ("growing", "diverged")
    assert h.hunting == [False, False, True, True]
    assert v_res - 0.1 <= h.hunting_speed_mph <= v_eig + 0.1
    assert h.trend_per_cycle[1] < -0.002
    assert h.verdicts[3] == "diverged" and h.envelope_ratio[3] > 1e6       # left the wheel/rail table: hunting
    assert "judge" in h.method and json.dumps(h.to_dict())
    with pytest.raises(ValueError, match="speed range"):
        hunting_speed(m, table, [60.0, 30.0])


def test_the_reported_60_mph_run_is_a_limit_cycle_not_a_decay():
    """`railgen study hunting --geometry new_aar --duration 20` at 60 mph: the final envelope is 0.72 of the
    disturbance, and the motion is a limit cycle.  The judge says so from the trend; a three times longer run
    (an independent check) ends at the same amplitude."""
    m = load_model("sdp40_half_thesis")
    table, _ = geometry_from_spec(m, "new_aar")
    h = hunting_speed(m, table, [40.0, 60.0], duration_s=20.0, xtol_mph=20.0)
    assert h.verdicts == ["decaying", "limit_cycle"] and abs(h.trend_per_cycle[1]) < 1e-4
    assert h.envelope_ratio[1] == pytest.approx(0.72, abs=0.01)
    x0 = np.zeros(len(m.states))
    x0[[m.states.index(f"y_w{i}") for i in (1, 2, 3)]] = 0.2
    long = simulate(m, table, 60.0, None, 60.0, 0, x0=x0, save_every=1)
    late = long.t >= 50.0
    amp = max(0.5 * (np.max(long.z[k][late]) - np.min(long.z[k][late])) for k in ("excursion_1", "excursion_2",
                                                                                  "excursion_3"))
    assert amp == pytest.approx(h.amplitude_in[1], rel=2e-3)


def test_en14363_is_a_judge_of_the_hunting_study():
    """EN 14363 judges every disturbed run of the scan beside the motion judge (SDP40 half carbody, Heumann):
    at 30 mph the motion decays and both methods pass; at 80 mph the vehicle hunts in a large limit cycle and the
    criterion flags it.  Bisected by EN 14363 (``judge="en14363"``), the speed where it first flags lies above the
    motion judge's hunting speed: the criterion is a limit on the rms of sum Y and of the frame acceleration, and a
    small limit cycle (0.13 in at 45 mph) stays under it.  Each bisection run EN 14363 flags is one the motion
    judge calls hunting."""
    m = load_model("sdp40_half_thesis")
    table, _ = geometry_from_spec(m, "heumann")
    h = hunting_speed(m, table, [30.0, 80.0], duration_s=30.0, xtol_mph=10.0, judge="en14363")
    assert [e["status"] for e in h.en14363] == ["stable", "unstable"]
    assert h.verdicts == ["decaying", "limit_cycle"]
    assert h.en14363[1]["ratio"] > 1.0 > 0.01 > h.en14363[0]["ratio"]
    assert "EN 14363" in h.en14363[1]["criterion"] and h.en14363[1]["location"]
    assert h.hunting_speed_mph == h.en14363_speed_mph and h.judge == "en14363"
    # the bracketing evidence, not the scan's ends (any bisected value lies inside 30..80): the bisection is the
    # one its verdicts dictate (each midpoint of the bracket left by the verdicts before it), every speed EN 14363
    # passes lies below every speed it flags, and the reported speed is the midpoint of the final bracket
    # [last passed, first flagged], no wider than xtol
    lo, hi = 30.0, 80.0
    for v, status in h.bisection:
        assert v == 0.5 * (lo + hi) and status in ("stable", "unstable"), h.bisection
        lo, hi = (lo, v) if status == "unstable" else (v, hi)
    runs = [*zip(h.speeds_mph, (e["status"] for e in h.en14363)), *h.bisection]
    passed = [v for v, s in runs if s == "stable"]
    flagged = [v for v, s in runs if s == "unstable"]
    assert max(passed) == lo < h.hunting_speed_mph < hi == min(flagged) and hi - lo <= 10.0
    assert h.hunting_speed_mph == 0.5 * (lo + hi)
    # ... and the bracket's ends are what EN 14363 says there, rerun on their own (no bisection: hi - lo < xtol):
    # the criterion's ratio to its limit crosses 1 between them, and the motion judge calls the flagged run hunting
    ends = hunting_speed(m, table, [lo, hi], duration_s=30.0, xtol_mph=10.0, judge="en14363")
    assert [e["status"] for e in ends.en14363] == ["stable", "unstable"] and ends.bisection == []
    assert ends.en14363[0]["ratio"] < 1.0 < ends.en14363[1]["ratio"]
    assert ends.hunting_speed_mph == h.hunting_speed_mph and ends.hunting[1]
    motion = hunting_speed(m, table, [30.0, 80.0], duration_s=30.0, xtol_mph=10.0)
    assert motion.hunting_speed_mph < h.hunting_speed_mph
    assert motion.en14363_speed_mph == 80.0                 # by the motion judge: EN's lowest scanned flag
    assert [r["en14363"] for r in h.table] == ["stable", "unstable"]
    with pytest.raises(ValueError, match="unknown judge 'amplitude'"):
        hunting_speed(m, table, [30.0, 80.0], judge="amplitude")


def test_ramp_input_errors():
    m = load_model("sdp40_half_thesis")
    table = linear_geometry_table(m, 0.1, 2.5, 0.04)
    with pytest.raises(ValueError, match="ramp runs down"):
        ramp_bifurcation(m, table, 40.0, 60.0)
    with pytest.raises(ValueError, match="rate_mph_per_s"):
        ramp_bifurcation(m, table, 60.0, 40.0, 0.0)
