"""Trace statistics: the confidence intervals cover the truth as often as they claim (on an AR(1) process)."""
import numpy as np

from railgen.solvers.simulation.statistics import psd, run_test, thesis_intervals, trace_statistics


def _ar1(n, phi, rng):
    e = rng.standard_normal(n)
    from scipy.signal import lfilter
    return lfilter([1.0], [1.0, -phi], e)


def test_batch_means_interval_covers_the_true_rms_about_90_percent():
    """For a correlated AR(1) trace (correlation time 50 samples) the 90 % interval of the rms holds the true value in
    close to 90 % of 300 independent realizations; the thesis's i.i.d. interval (3.4) covers far less often."""
    rng = np.random.default_rng(2024)
    phi = np.exp(-1 / 50)
    true_rms = np.sqrt(1 / (1 - phi**2))
    hits = thesis_hits = 0
    for _ in range(300):
        x = _ar1(40000, phi, rng)[2000:]
        s = trace_statistics(x, alpha=0.10, n_batches=20)
        hits += s.rms_ci[0] <= true_rms <= s.rms_ci[1]
        _, var, _, (lo, hi) = thesis_intervals(x)
        thesis_hits += lo <= true_rms**2 <= hi
    assert 0.8 < hits / 300 < 0.97
    assert thesis_hits / 300 < 0.5


def test_psd_band_holds_the_true_spectrum():
    rng = np.random.default_rng(7)
    fs, phi = 100.0, 0.9
    x = _ar1(200_000, phi, rng)
    f, S, lo, hi = psd(x, fs, segment_s=2.56, alpha=0.10)
    w = 2 * np.pi * f / fs
    true = 2 / fs / np.abs(1 - phi * np.exp(-1j * w)) ** 2          # one-sided per Hz
    inside = np.mean((lo[1:-1] <= true[1:-1]) & (true[1:-1] <= hi[1:-1]))
    assert inside > 0.8


def test_run_test():
    rng = np.random.default_rng(1)
    assert run_test(rng.standard_normal(200))
    assert not run_test(np.linspace(0, 1, 200) + 0.01 * rng.standard_normal(200))   # a trend is rejected


def test_a_trace_that_does_not_vary_has_no_gaussian_of_its_spread():
    """A constant trace (a locked centreplate's yaw rate) gives its histogram and a NaN Gaussian, without the
    division-by-zero warning ``reproduce --quick`` printed; a varying trace's Gaussian integrates to one."""
    import warnings

    from railgen.solvers.simulation.statistics import histogram_pdf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c, h, g = histogram_pdf(np.zeros(500))
    assert np.all(np.isnan(g)) and np.isclose(np.sum(h) * (c[1] - c[0]), 1.0)
    x = np.random.default_rng(0).normal(0.3, 2.0, 20000)
    c, h, g = histogram_pdf(x)
    assert np.isclose(np.sum(g) * (c[1] - c[0]), 1.0, atol=2e-3)
