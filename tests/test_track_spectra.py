"""ERRI B176 spectra, PSD tables, measured track files and synthesis (solvers/simulation/track_spectra.py, SI units)."""
import numpy as np
import pytest
from scipy import integrate, stats

from railgen.solvers.simulation.track_spectra import (erri_parameters, erri_spectrum, measured_track, psd_table_spectrum,
                                                      synthesize)

BAND = (0.5, 50.0)                                  # wavelengths [m] of the band-pass checks


def _band_mean_square(y, dx, wl_min, wl_max):
    """Mean square of y restricted (brick wall, by its own FFT) to a wavelength band."""
    n = len(y)
    Y = np.fft.rfft(y)
    W = 2 * np.pi * np.fft.rfftfreq(n, dx)
    keep = (W >= 2 * np.pi / wl_max) & (W <= 2 * np.pi / wl_min)
    return float(np.mean(np.fft.irfft(np.where(keep, Y, 0.0), n) ** 2))


# --- the coefficients and the closed forms -----------------------------------------------------------------------
def test_erri_coefficients_are_the_published_ones():
    """ORE B176 / ERRI values as reproduced by the public codes (railgen/data/erri_b176.csv)."""
    lo, hi = erri_parameters("low"), erri_parameters("high")
    assert (lo["A_a"], lo["A_v"], hi["A_a"], hi["A_v"]) == (2.119e-7, 4.032e-7, 6.125e-7, 1.080e-6)
    assert (lo["Omega_c"], lo["Omega_r"], lo["Omega_s"], lo["b"]) == (0.8246, 0.0206, 0.4380, 0.75)


def test_spectrum_formulas_written_out_again():
    """S_a and S_c against the published formulas typed in again, and the per-cycle and temporal conversions."""
    p = erri_parameters("high")
    s = erri_spectrum("high")
    W = np.geomspace(1e-3, 50, 101)
    Sa = p["A_a"] * p["Omega_c"] ** 2 / ((W**2 + p["Omega_r"] ** 2) * (W**2 + p["Omega_c"] ** 2))
    Sc = (p["A_v"] / p["b"] ** 2 * p["Omega_c"] ** 2 * W**2
          / ((W**2 + p["Omega_r"] ** 2) * (W**2 + p["Omega_c"] ** 2) * (W**2 + p["Omega_s"] ** 2)))
    np.testing.assert_allclose(s.spatial_psd(W), Sa, rtol=1e-13)
    np.testing.assert_allclose(s.spatial_psd(W, "cross_level"), Sc, rtol=1e-13)
    # per cycle/m: the same variance over the same band
    n1, n2 = 1 / 50, 1 / 0.5
    per_cycle = integrate.quad(lambda n: s.spatial_psd_per_cycle(n), n1, n2, epsabs=0, epsrel=1e-11)[0]
    assert per_cycle == pytest.approx(s.variance(*BAND), rel=1e-9)
    # in time at 50 m/s: the variance over the frequencies that the band maps to is the same number
    v = 50.0
    f1, f2 = v / 50, v / 0.5
    per_hz = integrate.quad(lambda f: s.temporal_psd_hz(f, v), f1, f2, epsabs=0, epsrel=1e-11)[0]
    per_rad_s = integrate.quad(lambda w: s.temporal_psd(w, v), 2 * np.pi * f1, 2 * np.pi * f2, epsabs=0,
                               epsrel=1e-11)[0]
    assert per_hz == pytest.approx(s.variance(*BAND), rel=1e-9)
    assert per_rad_s == pytest.approx(s.variance(*BAND), rel=1e-9)


@pytest.mark.parametrize("level", ["low", "high"])
@pytest.mark.parametrize("quantity", ["alignment", "cross_level"])
@pytest.mark.parametrize("band", [(0.5, 50.0), (3.0, 25.0), (0.0, np.inf)])
def test_closed_form_variance_against_quad(level, quantity, band):
    s = erri_spectrum(level)
    lo = 0.0 if np.isinf(band[1]) else 2 * np.pi / band[1]
    hi = np.inf if band[0] == 0 else 2 * np.pi / band[0]
    ref = integrate.quad(lambda W: s.spatial_psd(W, quantity), lo, hi, epsabs=0, epsrel=1e-12, limit=500)[0]
    assert s.variance(band[0], band[1], quantity) == pytest.approx(ref, rel=1e-9)


def test_unknown_level_names_the_known_ones():
    with pytest.raises(ValueError, match=r"'medium'.*'low', 'high'"):
        erri_spectrum("medium")


# --- synthesis ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("quantity", ["alignment", "cross_level"])
def test_band_rms_of_a_gaussian_realization_matches_the_spectrum(quantity):
    """The realization band-passed to 0.5-50 m: its mean square is a sum of independent exponential component powers
    S(Omega_k) dOmega E_k, so its standard deviation is sqrt(sum (S_k dOmega)^2); the sample must lie within 3.3 of
    them (99.9 %) of the integral of the spectrum over the band.  A factor-2 slip (two- vs one-sided) is ~40 of
    them away."""
    s = erri_spectrum("high")
    L, dx = 20_000.0, 0.1
    r = synthesize(s, L, dx, seed=2024)
    y = r.alignment if quantity == "alignment" else r.cross_level
    ms = _band_mean_square(y, dx, *BAND)
    expected = s.variance(*BAND, quantity=quantity)
    n = len(y)
    W = 2 * np.pi * np.fft.rfftfreq(n, dx)
    dW = W[1]
    comp = (W >= 2 * np.pi / BAND[1]) & (W <= 2 * np.pi / BAND[0])
    P = s.spatial_psd(W[comp], quantity) * dW
    sd = np.sqrt(np.sum(P**2))
    assert abs(P.sum() - expected) < 0.05 * sd                     # the grid's own bias is negligible
    assert abs(ms - expected) < 3.3 * sd
    assert sd / expected < 0.05                                      # and the interval is a real constraint
    assert np.sqrt(ms) == pytest.approx(np.sqrt(expected), abs=1.7 * sd / expected * np.sqrt(expected))


def test_band_rms_over_several_seeds():
    """Twelve seeds: the mean of the band mean squares within its Student-t 99 % interval of the integral."""
    s = erri_spectrum("low")
    ms = [_band_mean_square(synthesize(s, 4000.0, 0.2, seed=k).alignment, 0.2, *BAND) for k in range(12)]
    m, se = np.mean(ms), np.std(ms, ddof=1) / np.sqrt(len(ms))
    assert abs(m - s.variance(*BAND)) < stats.t.ppf(0.995, len(ms) - 1) * se


def test_random_phase_realization_has_the_exact_discrete_spectrum():
    """With fixed amplitudes the band mean square is the Riemann sum of the spectrum on the FFT grid."""
    s = erri_spectrum("high")
    r = synthesize(s, 5000.0, 0.1, seed=3, method="random_phase")
    n = len(r.alignment)
    W = 2 * np.pi * np.fft.rfftfreq(n, 0.1)
    comp = (W >= 2 * np.pi / 50) & (W <= 2 * np.pi / 0.5)
    riemann = np.sum(s.spatial_psd(W[comp])) * W[1]
    assert _band_mean_square(r.alignment, 0.1, *BAND) == pytest.approx(riemann, rel=1e-10)
    assert riemann == pytest.approx(s.variance(*BAND), rel=0.01)


def test_same_seed_same_arrays_and_high_is_rougher_than_low():
    hi, lo = erri_spectrum("high"), erri_spectrum("low")
    a = synthesize(hi, 3000.0, 0.25, seed=9)
    b = synthesize(hi, 3000.0, 0.25, seed=9)
    c = synthesize(hi, 3000.0, 0.25, seed=10)
    assert np.array_equal(a.alignment, b.alignment) and np.array_equal(a.cross_level, b.cross_level)
    assert not np.allclose(a.alignment, c.alignment)
    d = synthesize(lo, 3000.0, 0.25, seed=9)
    for q in ("alignment", "cross_level"):
        assert np.std(getattr(a, q)) > np.std(getattr(d, q))
        assert hi.rms(*BAND, quantity=q) > lo.rms(*BAND, quantity=q)


# --- PSD tables --------------------------------------------------------------------------------------------------
def _write_table(path, header, rows, comments=("# a PSD table",)):
    lines = list(comments) + [header] + [",".join(f"{v:.17g}" for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("unit", ["rad", "cycle"])
def test_psd_table_round_trip(tmp_path, unit):
    """ERRI high written as a table (per rad/m or per cycle/m) and read back: the PSD between the points and the band
    variance agree with the closed forms (log-log interpolation error ~ h^2/8 |d2 log S / d log W^2| < 1e-3)."""
    s = erri_spectrum("high")
    W = np.geomspace(5e-3, 50.0, 400)
    Sa, Sc = s.spatial_psd(W), s.spatial_psd(W, "cross_level")
    if unit == "rad":
        rows = np.column_stack([W, Sa, Sc])
    else:
        rows = np.column_stack([W / (2 * np.pi), 2 * np.pi * Sa, 2 * np.pi * Sc])
    path = _write_table(tmp_path / "erri.csv", f"wavenumber_{unit}_per_m,alignment_m2,cross_level_rad2", rows)
    t = psd_table_spectrum(path)
    mid = np.sqrt(W[1:] * W[:-1])
    np.testing.assert_allclose(t.spatial_psd(mid), s.spatial_psd(mid), rtol=1e-3)
    np.testing.assert_allclose(t.spatial_psd(mid, "cross_level"), s.spatial_psd(mid, "cross_level"), rtol=1e-3)
    np.testing.assert_allclose(t.spatial_psd(W), Sa, rtol=1e-12)
    for q in ("alignment", "cross_level"):
        assert t.variance(*BAND, quantity=q) == pytest.approx(s.variance(*BAND, quantity=q), rel=1e-3)
    assert t.spatial_psd(1e-4) == 0.0 and t.spatial_psd(100.0) == 0.0      # zero outside the table


def test_table_variance_is_the_integral_of_its_interpolant(tmp_path):
    path = _write_table(tmp_path / "t.csv", "wavenumber_rad_per_m,alignment_m2",
                        [[0.1, 1e-4], [1.0, 1e-6], [2.0, 0.0], [5.0, 3e-7]])
    t = psd_table_spectrum(path)
    ref = integrate.quad(lambda W: t.spatial_psd(W), 0.1, 5.0, points=[1.0, 2.0], epsabs=0, epsrel=1e-10)[0]
    assert t.variance(2 * np.pi / 5.0, 2 * np.pi / 0.1) == pytest.approx(ref, rel=1e-8)


@pytest.mark.parametrize("header, rows, where, fix", [
    ("frequency,psd", [[0.1, 1.0], [0.2, 1.0]], "line 2", "wavenumber_rad_per_m"),
    ("wavenumber_rad_per_m,psd", [[0.1, 1.0], [0.2, 1.0]], "line 2", "alignment_m2"),
    ("wavenumber_rad_per_m", [[0.1], [0.2]], "line 2", "add one of"),
    ("wavenumber_rad_per_m,alignment_m2", [[0.1, 1.0]], "1 data row", "at least 2 rows"),
    ("wavenumber_rad_per_m,alignment_m2", [[0.1, 1.0], [0.2, 1.0], [0.15, 1.0]], "line 5", "sort the rows"),
    ("wavenumber_rad_per_m,alignment_m2", [[0.1, 1.0], [0.1, 1.0]], "line 4", "remove duplicates"),
    ("wavenumber_rad_per_m,alignment_m2", [[0.0, 1.0], [0.2, 1.0]], "line 3", "must be > 0"),
    ("wavenumber_rad_per_m,alignment_m2", [[-1.0, 1.0], [0.2, 1.0]], "line 3", "must be > 0"),
    ("wavenumber_rad_per_m,alignment_m2", [[0.1, 1.0], [0.2, -1e-9]], "line 4, column 'alignment_m2'", "negative"),
])
def test_psd_table_errors_name_file_row_and_fix(tmp_path, header, rows, where, fix):
    path = _write_table(tmp_path / "bad.csv", header, rows)
    with pytest.raises(ValueError) as e:
        psd_table_spectrum(path)
    msg = str(e.value)
    assert str(path) in msg and where in msg and fix in msg, msg


def test_psd_table_non_numeric_cell(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("wavenumber_rad_per_m,alignment_m2\n0.1,1e-6\n0.2,abc\n")
    with pytest.raises(ValueError, match=r"bad.csv: line 3, column 'alignment_m2': 'abc' is not a number"):
        psd_table_spectrum(path)


# --- measured track ----------------------------------------------------------------------------------------------
def test_measured_track_psd_recovers_the_spectrum(tmp_path):
    """A synthesized ERRI track written as a 'measurement' (non-uniform every 5th point removed), read, resampled and
    Welch-estimated: over 0.5-50 m the estimate averages to the spectrum (mean ratio 1 within its 99.9 % band)."""
    s = erri_spectrum("high")
    r = synthesize(s, 8000.0, 0.1, seed=5)
    keep = np.ones(len(r.distance_m), bool)
    keep[7::50] = False                                          # a few missing samples: non-uniform
    height = 2 * 0.75 * r.cross_level
    path = tmp_path / "track.csv"
    rows = np.column_stack([r.distance_m[keep], r.alignment[keep], height[keep]])
    path.write_text("# measured\ndistance_m,alignment_m,cross_level_m\n"
                    + "\n".join(",".join(f"{v:.17g}" for v in row) for row in rows) + "\n")
    m = measured_track(path)
    assert not m.uniform and m.resample(0.1).uniform
    est = m.psd("alignment", dx_m=0.1, segment_m=256.0)
    sel = (est.wavenumber > 2 * np.pi / 50) & (est.wavenumber < 2 * np.pi / 0.5)
    ratio = est.psd[sel] / s.spatial_psd(est.wavenumber[sel])
    # bins 1/256 cycle/m apart, ~60 half-overlapping Hann segments: each bin ~ chi2 with ~2*0.9*60 dof; neighbouring
    # bins correlate (Hann), so the mean over K bins has sd <= sqrt(2/dof) / sqrt(K/2)
    dof = 2 * 0.9 * est.n_segments
    sd_mean = np.sqrt(2 / dof) / np.sqrt(sel.sum() / 2)
    assert abs(np.mean(ratio) - 1) < 3.3 * sd_mean
    est_c = m.psd("cross_level", dx_m=0.1, segment_m=256.0)
    ratio_c = est_c.psd[sel] / (4 * 0.75**2 * s.spatial_psd(est_c.wavenumber[sel], "cross_level"))
    assert abs(np.mean(ratio_c) - 1) < 3.3 * sd_mean


def test_measured_track_distance_must_increase(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("distance_m,alignment_m,cross_level_m\n0,0,0\n1,0.001,0\n1,0.002,0\n")
    with pytest.raises(ValueError, match=r"m.csv: line 4: distance 1.0 m is not greater than the previous 1.0 m"):
        measured_track(path)


@pytest.mark.parametrize("text, match", [
    ("distance,alignment_m,cross_level_m\n0,0,0\n1,0,0\n", "line 1: header"),
    ("distance_m,alignment_m,cross_level_m\n0,0,0\n", "at least 2 rows"),
    ("distance_m,alignment_m,cross_level_m\n0,0,0\n1,x,0\n", "line 3, column 'alignment_m'"),
    ("distance_m,alignment_m,cross_level_m\n0,0,0\n1,0\n", "line 3: 2 cells"),
])
def test_measured_track_format_errors(tmp_path, text, match):
    path = tmp_path / "m.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        measured_track(path)
