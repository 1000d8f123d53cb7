"""EN 12299 weightings and comfort index, Sperling's Wz (solvers/standards/comfort.py, SI units)."""
import math

import numpy as np
import pytest
from scipy import signal, stats

from railgen.solvers.standards.comfort import (lateral_comfort_index, lateral_comfort_index_from_psd,
                                               mean_comfort_index, sperling_from_psd, sperling_from_trace,
                                               sperling_weighting, weighted_rms_from_psd, weighted_rms_from_trace,
                                               weighting_response, weighting_sos)

# The constants typed in again from the EN 12299 table (as given by comfpy's filters.py; Wd as in ISO 2631-1).
EN12299 = {
    "Wd": dict(f1=0.4, f2=100.0, Q1=1 / math.sqrt(2), f3=2.0, f4=2.0, Q2=0.63),
    "Wb": dict(f1=0.4, f2=100.0, Q1=1 / math.sqrt(2), f3=16.0, f4=16.0, Q2=0.63, f5=2.5, f6=4.0, Q3=0.8, Q4=0.8,
               K=0.4),
}

# ISO 2631-1:1997 Table 3, Wd weighting factors (x 1000 in the standard) at the one-third-octave bands 0.1-80 Hz,
# as transcribed in a public ISO 2631-1 weighting module; EN 12299's Wd is the same function.  The standard computes
# them at the exact band frequencies 10^(k/10) Hz.
ISO_WD = [0.0624, 0.0987, 0.155, 0.242, 0.368, 0.533, 0.710, 0.854, 0.944, 0.991, 1.011, 1.007, 0.971, 0.891,
          0.773, 0.640, 0.514, 0.408, 0.323, 0.255, 0.202, 0.160, 0.127, 0.100, 0.0796, 0.0630, 0.0496, 0.0387,
          0.0295, 0.0213]


def _magnitude_by_hand(f, c):
    """|W(f)|, each section's magnitude written out in real arithmetic (a second implementation)."""
    r1, r2 = f / c["f1"], f / c["f2"]
    hp = r1**2 / np.sqrt((1 - r1**2) ** 2 + (r1 / c["Q1"]) ** 2)
    lp = 1 / np.sqrt((1 - r2**2) ** 2 + (r2 / c["Q1"]) ** 2)
    r4 = f / c["f4"]
    tr = np.sqrt(1 + (f / c["f3"]) ** 2) / np.sqrt((1 - r4**2) ** 2 + (r4 / c["Q2"]) ** 2)
    step = 1.0
    if "f5" in c:
        r5, r6 = f / c["f5"], f / c["f6"]
        step = c["K"] * np.sqrt((1 - r5**2) ** 2 + (r5 / c["Q3"]) ** 2) / np.sqrt((1 - r6**2) ** 2
                                                                               + (r6 / c["Q4"]) ** 2)
    return hp * lp * tr * step


def _gaussian_trace(f, S, fs, n, seed):
    """A Gaussian trace with the one-sided PSD S on the FFT grid f (complex normal coefficients)."""
    rng = np.random.default_rng(seed)
    c = np.sqrt(S * f[1]) * (rng.standard_normal(len(f)) + 1j * rng.standard_normal(len(f)))
    c[0] = c[-1] = 0.0
    return np.fft.irfft(c * n / 2, n), c


@pytest.mark.parametrize("name", ["Wd", "Wb"])
def test_weightings_against_the_formula_written_out_again(name):
    f = 10 ** (np.arange(-10, 21) / 10)                        # one-third octaves 0.1-100 Hz
    np.testing.assert_allclose(np.abs(weighting_response(name, f)), _magnitude_by_hand(f, EN12299[name]),
                               rtol=1e-12)


def test_wd_against_the_tabulated_iso_2631_values():
    f = 10 ** (np.arange(-10, 20) / 10)                        # 0.1 .. 80 Hz
    np.testing.assert_allclose(np.abs(weighting_response("Wd", f)), ISO_WD, rtol=5e-3)


@pytest.mark.parametrize("name", ["Wd", "Wb", "Wc", "band_limiting"])
@pytest.mark.parametrize("fs", [100.0, 400.0, 1000.0])
def test_digital_filter_follows_the_analog_weighting(name, fs):
    """Bilinear with prewarped sections: within 1 % below fs/20, 0.2 % below fs/50 (the warping estimate
    (pi f / fs)^2 / 3 is 0.8 % and 0.13 % there)."""
    sos = weighting_sos(name, fs)
    for frac, tol in ((20, 0.01), (50, 0.002)):
        f = np.geomspace(0.1, fs / frac, 120)
        _, h = signal.sosfreqz(sos, worN=f, fs=fs)
        np.testing.assert_allclose(np.abs(h), np.abs(weighting_response(name, f)), rtol=tol)


def test_prewarped_corner_is_exact():
    """At fs = 400 Hz the 100 Hz low pass (fs/4, where the plain bilinear transform would move it by 27 %) is
    prewarped: the digital band limiting is -3 dB x the high pass's (~1) gain there, as the analog one."""
    _, h = signal.sosfreqz(weighting_sos("band_limiting", 400.0), worN=[100.0], fs=400.0)
    assert abs(h[0]) == pytest.approx(abs(weighting_response("band_limiting", 100.0)), rel=1e-6)
    assert abs(h[0]) == pytest.approx(1 / math.sqrt(2), rel=1e-4)


@pytest.mark.parametrize("name", ["Wd", "Wb"])
@pytest.mark.parametrize("f0", [0.5, 1.0, 2.0, 4.0, 8.0, 16.0])
def test_sinusoid_gives_amplitude_over_root_two_times_the_weighting(name, f0):
    """A sin(2 pi f0 t) through the digital weighting, rms after the 0.4 Hz high pass has settled (20 s: its slowest
    pole decays as exp(-1.78 t)), over a whole number of periods: A/sqrt(2) |W(f0)| to the filter's warping error
    ((pi f0/fs)^2/3 < 0.1 % at 16 Hz, fs = 1 kHz)."""
    fs, A = 1000.0, 0.7
    t = np.arange(int(60 * fs)) / fs
    rms = weighted_rms_from_trace(A * np.sin(2 * np.pi * f0 * t), fs, name, discard_s=20.0)
    assert rms == pytest.approx(A / math.sqrt(2) * _magnitude_by_hand(np.array(f0), EN12299[name]), rel=2e-3)


def test_weighted_rms_psd_route_of_a_pure_tone_psd():
    f = np.linspace(0, 50, 50001)
    S = np.where(np.abs(f - 3.0) < 0.05, 1.0, 0.0)            # 0.1 (m/s^2)^2 in a narrow band at 3 Hz
    expect = math.sqrt(np.trapezoid(_magnitude_by_hand(f, EN12299["Wd"]) ** 2 * S, f))
    assert weighted_rms_from_psd(f, S, "Wd") == pytest.approx(expect, rel=1e-9)
    assert expect == pytest.approx(math.sqrt(0.1) * _magnitude_by_hand(np.array(3.0), EN12299["Wd"]), rel=1e-3)


# --- comfort index: PSD route against the trace route ------------------------------------------------------------
FS, T = 100.0, 3000.0                                          # 600 blocks of 5 s


def _lateral_psd(f):
    """A carbody-like lateral acceleration PSD: a 1.2 Hz resonance and a broadband floor to 20 Hz [(m/s^2)^2/Hz]."""
    return 0.02 / (1 + ((f - 1.2) / 0.3) ** 2) + 0.002 * (f < 20)


def test_lateral_comfort_index_psd_route_agrees_with_the_trace_route():
    """On a 3000 s Gaussian trace of known PSD: the trace's a_YP95 (95th percentile of 600 block rms values) against
    the PSD route's chi-square model.  The interval is the sampling sd of a 95th percentile of n blocks,
    sqrt(p(1-p)/n) / pdf(q) (on the block mean square, chi-square with nu = 2 B_e T dof), 3.3 of them, plus 1 % for
    the digital filter (fs/20 = 5 Hz, where Wd is already down to 0.4) and the chi-square model.  The uncorrected
    PSD route (a_P95 = sigma_w) lies far outside: the interval can tell them apart."""
    n = int(T * FS)
    f = np.fft.rfftfreq(n, 1 / FS)
    S = _lateral_psd(f)
    x, _ = _gaussian_trace(f, S, FS, n, seed=11)
    tr = lateral_comfort_index(x, FS)
    ps = lateral_comfort_index_from_psd(f, S, block_model="asymptotic")
    plain = lateral_comfort_index_from_psd(f, S, block_model="none")
    assert tr.n_blocks == 600 and tr.method == "trace" and ps.method == "psd"
    nu = float(ps.approximation.split("nu = 2 B_e T = ")[1].split()[0])
    sigma2 = plain.a95_m_s2["y"] ** 2
    q = stats.chi2.ppf(0.95, nu)
    pdf_ms = stats.chi2.pdf(q, nu) * nu / sigma2
    sd_ms = math.sqrt(0.95 * 0.05 / tr.n_blocks) / pdf_ms
    a95 = ps.a95_m_s2["y"]
    sd_index = 6 * sd_ms / (2 * a95)
    assert abs(tr.index - ps.index) < 3.3 * sd_index + 0.01 * ps.index
    assert abs(tr.index - plain.index) > 3.3 * sd_index + 0.01 * ps.index
    # and the weighted rms of the whole trace against the PSD (relative sd 1/sqrt(B_e T_total) ~ 0.3 %)
    rms_t = weighted_rms_from_trace(x, FS, "Wd", discard_s=10.0)
    assert rms_t == pytest.approx(weighted_rms_from_psd(f, S, "Wd"), rel=0.02)


def test_mean_comfort_index_combines_the_three_axes():
    n = int(300 * FS)
    t = np.arange(n) / FS
    ax, ay, az = 0.1 * np.sin(2 * np.pi * 1.0 * t), 0.2 * np.sin(2 * np.pi * 1.5 * t), 0.3 * np.sin(2 * np.pi * 6 * t)
    r = mean_comfort_index(ax, ay, az, FS, discard_s=10.0)
    expect = {k: a / math.sqrt(2) * _magnitude_by_hand(np.array(fr), EN12299[w]) for k, a, fr, w in
              (("x", 0.1, 1.0, "Wd"), ("y", 0.2, 1.5, "Wd"), ("z", 0.3, 6.0, "Wb"))}
    for k in "xyz":
        assert r.a95_m_s2[k] == pytest.approx(expect[k], rel=0.01)     # fs/16.7 at 6 Hz: warping ~1.2 % on Wb's slope
    assert r.index == pytest.approx(6 * math.sqrt(sum(v**2 for v in r.a95_m_s2.values())), rel=1e-12)
    assert r.n_blocks == 58 and r.weightings == {"x": "Wd", "y": "Wd", "z": "Wb"}
    assert set(r.to_dict()) >= {"index", "a95_m_s2", "n_blocks", "block_rms_m_s2"}


# --- Sperling ----------------------------------------------------------------------------------------------------
def test_sperling_weighting_written_out_again():
    f = np.array([0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0, 30.0])
    num = 1.911 * f**2 + 0.0625 * f**4
    den = (1 - 0.277 * f**2) ** 2 + (1.563 * f - 0.0368 * f**3) ** 2
    np.testing.assert_allclose(sperling_weighting(f, "vertical"), 0.588 * np.sqrt(num / den), rtol=1e-13)
    np.testing.assert_allclose(sperling_weighting(f, "lateral"), 0.735 * np.sqrt(num / den), rtol=1e-13)


@pytest.mark.parametrize("f0", [1.0, 2.0, 5.0, 10.0])
def test_sperling_of_a_sinusoid_is_amplitude_form(f0):
    """b sin(2 pi f0 t): Wz = (b[cm/s^2] B(f0))^0.3 = 4.42 (b B / sqrt 2)^0.3 (Forstberg's form); the Welch route
    spreads the tone over 3 bins of 0.1 Hz where B changes by < 0.5 %."""
    fs, b = 200.0, 0.4
    t = np.arange(int(120 * fs)) / fs
    B = sperling_weighting(f0, "lateral")
    r = sperling_from_trace(b * np.sin(2 * np.pi * f0 * t), fs)
    assert r.wz == pytest.approx((100 * b * B) ** 0.3, rel=2e-3)
    assert r.wz == pytest.approx(4.42 * (b * B / math.sqrt(2)) ** 0.3, rel=2e-3)


def test_sperling_psd_route_agrees_with_the_trace_route():
    """The Welch route estimates the sample's weighted mean square, whose relative sd over the synthesized
    components is sqrt(sum (B^2 S df)^2) / sum B^2 S df; Wz goes as its 0.15 power."""
    n = int(T * FS)
    f = np.fft.rfftfreq(n, 1 / FS)
    S = _lateral_psd(f)
    x, _ = _gaussian_trace(f, S, FS, n, seed=4)
    band = (f >= 0.5) & (f <= 30.0)
    P = sperling_weighting(f[band]) ** 2 * S[band] * f[1]
    rel_sd_wz = 0.15 * math.sqrt(np.sum(P**2)) / np.sum(P)
    tr, ps = sperling_from_trace(x, FS), sperling_from_psd(f, S)
    assert ps.method == "psd" and tr.method == "trace" and tr.band_hz[1] <= 30.0
    assert abs(tr.wz / ps.wz - 1) < 3.3 * rel_sd_wz + 1e-3
    assert ps.wz == pytest.approx((2e4 * ps.weighted_rms_m_s2**2) ** (1 / 6.67), rel=1e-12)


def test_bad_inputs():
    with pytest.raises(ValueError, match="unknown weighting 'Wx'"):
        weighting_response("Wx", 1.0)
    with pytest.raises(ValueError, match="fs must be positive"):
        weighting_sos("Wd", -1.0)
    with pytest.raises(ValueError, match="shorter than one block"):
        lateral_comfort_index(np.zeros(100), 100.0)
    with pytest.raises(ValueError, match="unknown direction"):
        sperling_weighting(1.0, "roll")
