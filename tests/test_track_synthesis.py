"""Track alignment synthesis: spectrum, band variance and reproducibility."""
import numpy as np
import pytest
from scipy import integrate, signal, stats

from railgen.solvers.simulation.track import spatial_psd, synthesize_alignment, track_class


@pytest.mark.parametrize("number", [4, 6])
def test_welch_psd_lies_in_its_90_percent_band(number):
    """Over the band the model uses (0.4-10 Hz at 40-130 mph: 0.013-1.1 rad/ft), the Welch estimate of a long
    realization lies in the chi-square 90 % band of (2.9) at close to 90 % of the frequencies, and on average on it."""
    cls = track_class(number)
    r = synthesize_alignment(400_000, 0.5, cls, seed=7)
    nper = 8192
    f, P = signal.welch(r.y, fs=1 / r.dx, nperseg=nper, window="hann")
    W = 2 * np.pi * f
    sel = (W > 0.013) & (W < 1.1)
    n_seg = 2 * len(r.y) // nper - 1                         # 50 % overlap
    dof = 2 * n_seg * 0.9                                     # Hann with 50 % overlap: equivalent dof ~ 1.8 per seg
    lo, hi = stats.chi2.ppf(0.05, dof) / dof, stats.chi2.ppf(0.95, dof) / dof
    ratio = P[sel] / spatial_psd(W[sel], cls)
    inside = np.mean((ratio > lo) & (ratio < hi))
    assert inside > 0.8
    assert np.mean(ratio) == pytest.approx(1.0, abs=0.05)


def test_band_variance_matches_the_closed_form():
    """Variance of the realization filtered to a wavelength band (30-300 ft) against the integral of (2.9)."""
    cls = track_class(6)
    r = synthesize_alignment(3_000_000, 1.0, cls, seed=3)
    lo, hi = 1 / 300.0, 1 / 30.0                              # cycles/ft
    sos = signal.butter(8, [lo, hi], btype="band", fs=1.0, output="sos")
    yb = signal.sosfiltfilt(sos, r.y)[20000:-20000]
    # the same band through the same filter's gain, applied to the closed-form spectrum
    n = np.linspace(lo / 3, hi * 3, 200001)
    _, h = signal.sosfreqz(sos, worN=n, fs=1.0)
    expected = integrate.trapezoid(np.abs(h) ** 4 * spatial_psd(2 * np.pi * n, cls), n)
    assert np.var(yb) == pytest.approx(expected, rel=0.02)


def test_same_seed_same_numbers_and_longer_runs_extend():
    cls = track_class(5)
    a = synthesize_alignment(5000, 1.0, cls, seed=11)
    b = synthesize_alignment(5000, 1.0, cls, seed=11)
    c = synthesize_alignment(8000, 1.0, cls, seed=11)
    d = synthesize_alignment(5000, 1.0, cls, seed=12)
    assert np.array_equal(a.y, b.y) and np.array_equal(a.y, c.y[:len(a.y)])
    assert not np.allclose(a.y, d.y)


def test_each_axle_sees_the_same_realization_delayed():
    """The trailing axle's input is the leading axle's, tau later: their cross-correlation peaks at the delay with
    correlation ~1 (independent noise per axle would give ~0)."""
    from railgen.solvers.simulation.track import axle_inputs
    r = synthesize_alignment(30000, 0.1, track_class(6), seed=5)
    V, tau = 60 * 17.6, np.array([0.0, 0.0772, 0.1574])
    t = np.arange(0, 25, 0.002)
    u, udot = axle_inputs(r, V, tau, t, lead_ft=100.0)
    lag = int(round(tau[2] / 0.002))
    c = np.corrcoef(u[lag:, 2], u[:-lag, 0])[0, 1]
    assert c > 0.9999
    assert abs(np.corrcoef(u[:, 2], u[:, 0])[0, 1]) < c
    # the rate is the time derivative of the alignment seen by the axle: its integral gives the alignment back
    from scipy.integrate import cumulative_trapezoid
    integral = cumulative_trapezoid(udot[:, 1], t, initial=0.0)
    w = 25                                                   # over short windows (the slope is rough: y'' is white)
    d_int, d_u = integral[w:] - integral[:-w], u[w:, 1] - u[:-w, 1]
    assert np.std(d_int - d_u) < 0.02 * np.std(d_u)
    with pytest.raises(ValueError, match="outside the realization"):
        r.at(30100.0)
