"""EN 14363 running stability: sliding rms, band pass f0 +- 2 Hz, limits (solvers/standards/running_stability.py, SI units)."""
import json
import math

import numpy as np
import pytest
from scipy import signal

from railgen.solvers.standards.running_stability import (RunningStabilityStatus, StabilityQuantity,
                                                         bogie_acceleration_rms_limit, estimate_instability_frequency,
                                                         running_stability, sliding_rms, stability_bandpass_sos,
                                                         track_shifting_force_rms_limit)

FS, V = 200.0, 40.0                        # Hz, m/s: a 100 m window is 2.5 s = 500 samples, a 10 m step 50


def _composite(A, f0, seconds=60.0):
    """A sinusoid of amplitude A at f0 plus a quasi-static offset, a 0.3 Hz swing and a 25 Hz component."""
    t = np.arange(int(seconds * FS)) / FS
    others = [(8.0 * A, 0.3), (0.7 * A, 25.0)]
    x = A * np.sin(2 * np.pi * f0 * t) + 5.0 * A + sum(a * np.sin(2 * np.pi * f * t + 0.4) for a, f in others)
    return t, x, others


def test_sliding_rms_matches_a_window_by_window_loop_and_the_sinusoid_rms():
    """Against a plain loop over the windows (to rounding), and each window of a sinusoid against A/sqrt 2: the
    mean of cos(2 w t_n + phi) over the N samples of a window is at most m = 1/(N sin(w dt)) (Dirichlet kernel;
    ~ 1/(w T)), so |rms - A/sqrt 2| <= A/sqrt 2 (1 - sqrt(1 - m))."""
    A, f = 3.0, 4.3
    t = np.arange(int(40 * FS)) / FS
    x = A * np.sin(2 * np.pi * f * t + 0.2)
    s = sliding_rms(x, FS, V)
    N, S = s.window_samples, s.step_samples
    assert (N, S, s.window_m, s.step_m) == (500, 50, 100.0, 10.0)
    loop = [np.sqrt(np.mean(x[i:i + N] ** 2)) for i in range(0, len(x) - N + 1, S)]
    np.testing.assert_allclose(s.rms, loop, rtol=1e-10)
    np.testing.assert_allclose(s.position_m, (np.arange(len(loop)) * S + N / 2) / FS * V)
    bound = A / math.sqrt(2) * (1 - math.sqrt(1 - 1 / (N * math.sin(2 * math.pi * f / FS))))
    assert np.max(np.abs(s.rms - A / math.sqrt(2))) <= bound
    assert np.max(np.abs(s.rms - A / math.sqrt(2))) > 0.2 * bound           # the bound is not vacuous


@pytest.mark.parametrize("f0", [3.0, 4.5, 7.0])
def test_running_stability_recovers_the_hunting_amplitude(f0):
    """Sum Y = A sin(2 pi f0 t) + offset + 0.3 Hz and 25 Hz content: after the filter's start transient (windows
    starting after 2 s; the slowest pole decays as exp(-4.8 t)), every sliding rms equals A |H(f0)| / sqrt 2 within
    (i) the window bound 1 - sqrt(1 - 1/(N sin(w dt))) of the sinusoid (previous test) and (ii) the out-of-band leakage sum_i a_i |H(f_i)| (triangle
    inequality on the rms), both computed from the design."""
    A = 2000.0
    t, x, others = _composite(A, f0)
    r = running_stability(x, FS, V, axle_load_n=180e3, f0_hz=f0)
    assert r.band_hz == (f0 - 2.0, f0 + 2.0) and not r.f0_estimated
    sos = stability_bandpass_sos(f0, FS)
    _, h = signal.sosfreqz(sos, worN=[f0] + [f for _, f in others], fs=FS)
    target = A * abs(h[0]) / math.sqrt(2)
    leak = sum(a * abs(g) for (a, _), g in zip(others, h[1:])) / math.sqrt(2)
    N = r.sliding.window_samples
    tol = target * (1 - math.sqrt(1 - 1 / (N * math.sin(2 * math.pi * f0 / FS)))) + leak
    late = (r.sliding.position_m - r.sliding.window_m / 2) / V > 2.0
    assert np.max(np.abs(r.sliding.rms[late] - target)) <= tol
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-3) and tol < 0.05 * target


def test_filter_gain_at_the_corners_is_minus_3_db_and_the_skirts_are_fourth_order():
    """Butterworth band pass: -3.0103 dB at f0 +- 2 Hz; elsewhere |H| = 1/sqrt(1 + nu^8), nu = (W^2 - W0^2)/(W B)
    in the prewarped analog frequencies W = 2 fs tan(pi f / fs) (the lowpass-to-bandpass map of order 4)."""
    for f0 in (3.0, 5.5, 9.0):
        sos = stability_bandpass_sos(f0, FS)
        _, h = signal.sosfreqz(sos, worN=[f0 - 2, f0 + 2], fs=FS)
        np.testing.assert_allclose(20 * np.log10(np.abs(h)), -10 * np.log10(2), atol=1e-9)
        f = np.array([0.5, f0 - 1.0, f0, f0 + 1.0, f0 + 4.0, 30.0])
        _, h = signal.sosfreqz(sos, worN=f, fs=FS)
        W = 2 * FS * np.tan(np.pi * f / FS)
        W1, W2 = 2 * FS * np.tan(np.pi * np.array([f0 - 2, f0 + 2]) / FS)
        nu = (W**2 - W1 * W2) / (W * (W2 - W1))
        np.testing.assert_allclose(np.abs(h), 1 / np.sqrt(1 + nu**8), rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("factor, status", [(1.3, RunningStabilityStatus.UNSTABLE),
                                            (0.7, RunningStabilityStatus.STABLE)])
def test_track_shifting_force_above_the_limit_is_unstable(factor, status):
    P0 = 200e3
    limit = track_shifting_force_rms_limit(P0)
    A = factor * limit * math.sqrt(2)
    _, x, _ = _composite(A, 5.0)
    r = running_stability(x, FS, V, quantity="track_shifting_force", axle_load_n=P0)
    assert r.status is status and r.stable == (status is RunningStabilityStatus.STABLE)
    assert r.ratio == pytest.approx(factor, rel=0.02)
    assert r.f0_estimated and r.f0_hz == pytest.approx(5.0, abs=0.05)
    json.dumps(r.to_dict())


@pytest.mark.parametrize("factor, stable", [(1.25, False), (0.75, True)])
def test_bogie_acceleration_above_the_limit_is_unstable(factor, stable):
    m = 2800.0
    limit = bogie_acceleration_rms_limit(m)
    t = np.arange(int(40 * FS)) / FS
    rng = np.random.default_rng(8)
    x = factor * limit * math.sqrt(2) * np.sin(2 * np.pi * 6.2 * t) + 0.2 * rng.standard_normal(len(t))
    r = running_stability(x, FS, V, quantity="bogie_acceleration", bogie_mass_kg=m, f0_hz=6.2)
    assert r.stable is stable and r.quantity is StabilityQuantity.BOGIE_ACCELERATION and r.unit == "m/s^2"
    assert str(r.status) == ("stable" if stable else "unstable")


def test_limits_by_hand():
    # P0 = 200 kN (Q0 = 100 kN): (10 + 2*100/3)/2 = 38.333 kN; m+ = 3 t: (12 - 3/5)/2 = 5.7 m/s^2
    assert track_shifting_force_rms_limit(200e3) == pytest.approx((10 + 2 * 100 / 3) / 2 * 1e3, rel=1e-14)
    assert track_shifting_force_rms_limit(200e3) == pytest.approx(38333.333333, rel=1e-9)
    assert bogie_acceleration_rms_limit(3000.0) == pytest.approx(5.7, rel=1e-14)


def test_instability_frequency_from_the_spectrum_peak():
    rng = np.random.default_rng(3)
    t = np.arange(int(60 * FS)) / FS
    x = np.sin(2 * np.pi * 5.33 * t) + 2.0 + 3 * np.sin(2 * np.pi * 0.4 * t) + 0.5 * rng.standard_normal(len(t))
    assert estimate_instability_frequency(x, FS) == pytest.approx(5.33, abs=0.03)    # bins of 0.1 Hz, refined


@pytest.mark.parametrize("call, name", [
    (lambda x: sliding_rms(x, FS, -3.0), "speed_m_s"),
    (lambda x: sliding_rms(x, FS, 0.0), "speed_m_s"),
    (lambda x: running_stability(x, FS, -40.0, axle_load_n=1e5, f0_hz=5.0), "speed_m_s"),
    (lambda x: sliding_rms(x, FS, V, window_m=1000.0), "window_m"),
    (lambda x: running_stability(x, FS, V, axle_load_n=1e5, f0_hz=5.0, window_m=1000.0), "window_m"),
    (lambda x: sliding_rms(x, FS, V, step_m=-1.0), "step_m"),
    (lambda x: sliding_rms(x, -FS, V), "fs"),
    (lambda x: running_stability(x, FS, V, quantity="wheel_force", axle_load_n=1e5), "quantity"),
    (lambda x: running_stability(x, FS, V, quantity="track_shifting_force"), "axle_load_n"),
    (lambda x: running_stability(x, FS, V, axle_load_n=-1.0, f0_hz=5.0), "axle_load_n"),
    (lambda x: running_stability(x, FS, V, quantity="bogie_acceleration", f0_hz=5.0), "bogie_mass_kg"),
    (lambda x: running_stability(x, FS, V, quantity="bogie_acceleration", bogie_mass_kg=70e3, f0_hz=5.0),
     "bogie_mass_kg"),
    (lambda x: running_stability(x, FS, V, axle_load_n=1e5, f0_hz=1.5), "f0_hz"),
])
def test_bad_inputs_name_the_parameter(call, name):
    x = np.sin(np.arange(int(10 * FS)) / FS * 2 * np.pi * 5.0)          # 10 s = 400 m at 40 m/s
    with pytest.raises(ValueError, match=name):
        call(x)


def test_the_simplified_criterion_on_the_sdp40_simulation():
    """EN 14363's simplified method on the SDP40 half carbody (Heumann geometry, class 6, 30 s): the run at 80 mph,
    above the nonlinear critical speed (38.3 mph, docs/nonlinear_critical_speed.md), is flagged, the run at 25
    mph well below it passes.  The bogie mass of the limit is the truck frame's and its three wheelsets' masses
    (Appendix C: Mt + 3 Mw, in lb s^2/in), converted to tonnes."""
    from railgen.models import load_model
    from railgen.solvers.standards.running_stability import KG_PER_LBF_S2_PER_IN, simulation_running_stability
    from railgen.solvers.simulation.simulate import simulate
    from railgen.studies.specs import geometry_from_spec
    m = load_model("sdp40_half_thesis")
    g, _ = geometry_from_spec(m, "heumann")
    P = dict(zip(m.parameter_names, m.parameters()))
    slow = simulation_running_stability(m, simulate(m, g, 25.0, 6, 30.0, seed=1, save_every=1))
    fast = simulation_running_stability(m, simulate(m, g, 80.0, 6, 30.0, seed=1, save_every=1))
    mass_t = (P["Mt"] + 3 * P["Mw"]) * KG_PER_LBF_S2_PER_IN / 1000.0
    assert slow.limit == pytest.approx((12.0 - mass_t / 5.0) / 2.0, rel=1e-9)
    assert str(slow.status) == "stable" and slow.max_rms < 0.5 * slow.limit
    assert str(fast.status) == "unstable" and fast.max_rms > fast.limit


def test_spectral_route_equals_the_trace_route_on_a_gaussian_signal():
    """A stationary Gaussian signal of known PSD (a resonance at 4 Hz on a floor), synthesized over 2000 s: the
    mean of the sliding rms of its band-passed trace equals the rms that bandpassed_rms_from_psd integrates from
    the PSD, within 2 % (the spread of 400-odd 100 m windows' mean)."""
    from railgen.solvers.standards.running_stability import bandpassed_rms_from_psd, running_stability
    fs, T, f0 = 200.0, 2000.0, 4.0
    f = np.fft.rfftfreq(int(fs * T), 1 / fs)
    S = 0.02 + 1.0 / (1.0 + ((f - f0) / 0.5) ** 2)                  # one-sided [(m/s^2)^2/Hz]
    rng = np.random.default_rng(7)
    df = f[1] - f[0]
    n = int(fs * T)
    # x = (2/n) Re sum X_k e^(...): X_k = n sqrt(S df) (a + i b) / 2 gives each component the variance S df
    X = (rng.standard_normal(len(f)) + 1j * rng.standard_normal(len(f))) * np.sqrt(S * df) / 2 * n
    X[0] = 0.0
    x = np.fft.irfft(X, n)
    assert np.std(x) ** 2 == pytest.approx(np.trapezoid(S, f), rel=0.03)          # the synthesis is right
    r = running_stability(x, fs, 30.0, quantity="bogie_acceleration", bogie_mass_kg=20000.0, f0_hz=f0)
    ref = bandpassed_rms_from_psd(f[1:], S[1:], f0)
    assert np.sqrt(np.mean(np.asarray(r.sliding.rms) ** 2)) == pytest.approx(ref, rel=0.02)


def test_sl_route_on_the_sdp40():
    """From the SL at 40 and 60 mph (Heumann geometry): stationary, both well below the limit of the same bogie
    mass as the simulation route; the band is centred on the truck acceleration spectrum's peak."""
    from railgen.models import load_model
    from railgen.solvers.standards.running_stability import sl_running_stability
    from railgen.solvers.sl.statlin import statlin
    from railgen.studies.specs import geometry_from_spec
    m = load_model("sdp40_half_thesis")
    g, _ = geometry_from_spec(m, "heumann")
    for V in (40.0, 60.0):
        res = statlin(m, speed_mph=V, geometry=g)
        s = sl_running_stability(m, res)
        assert s.stable and s.rms < 0.2 * s.limit
        f = np.asarray(res.frequencies_hz)
        band = (f >= 2.5) & (f <= 20)
        assert s.f0_hz == f[band][np.argmax(np.asarray(res.acceleration_psd_g["truck_1"])[band])]
    with pytest.raises(ValueError, match="no lateral acceleration of truck_3"):
        sl_running_stability(m, res, truck=3)
