"""Track inputs beyond the FRA classes (issue 14): the ERRI B176 spectra, PSD tables and measured traces as the SL's
input spectrum and the simulation's realization, selected by one --track option."""
import numpy as np
import pytest
from scipy import integrate

from railgen.cli import main
from railgen.models import load_model
from railgen.solvers.sl.statlin import StatisticalLinearization, statlin
from railgen.solvers.simulation.track import MPH, track_class, track_input

MODEL = load_model("sdp40_half_thesis")
M_PER_IN = 0.0254


def test_fra_spec_is_the_track_class():
    a, b = statlin(MODEL, speed_mph=40.0, track_class=6), statlin(MODEL, speed_mph=40.0, track_class="fra:6")
    assert a.rms == b.rms
    assert b.inputs["track"] == "fra:6" and b.inputs["track_class"] == 6


def test_erri_input_spectrum_is_the_published_formula_in_inches():
    """The SL's input PSD on erri:low is S_a(omega / v) / v of ERRI B176's alignment spectrum (A_a 2.119e-7 m rad,
    Omega_c 0.8246 and Omega_r 0.0206 rad/m), written out here again and converted from m^2 s/rad to in^2 s/rad."""
    sl = StatisticalLinearization(MODEL, "heumann", "gaussian", 60.0, track_class="erri:low")
    v = sl.V * M_PER_IN                                             # m/s
    Om = sl.omega / v
    ref = 2.119e-7 * 0.8246**2 / ((Om**2 + 0.0206**2) * (Om**2 + 0.8246**2)) / v / M_PER_IN**2
    assert np.allclose(sl.S, ref, rtol=1e-12)
    # the variance outside the band is the spectrum's own integral (closed form) against quadrature of the PSD
    track = track_input("erri:low")
    lo, hi = sl.omega[0], sl.omega[-1]
    band = integrate.quad(lambda w: track.temporal_psd(np.array([w]), sl.V)[0], lo, hi, limit=200)[0]
    assert track.variance(lo, hi, sl.V) == pytest.approx(band, rel=1e-8)


def test_erri_high_is_rougher_than_low_in_the_sl():
    """At 40 mph (stable on both) the strokes, the truck and carbody accelerations and the leading excursion are
    larger on erri:high than on erri:low.  The trailing excursion is not: on the smoother track the equivalent
    conicity is higher and the kinematic mode nearly undamped (damping ratio 0.016 against 0.046), a nonlinear
    effect the SL shows and a linear model would not."""
    low, high = (statlin(MODEL, speed_mph=40.0, track_class=t) for t in ("erri:low", "erri:high"))
    assert low.status == high.status == "stable"
    for z in ("excursion_1", "lateral_stroke_1", "lateral_stroke_2", "lateral_stroke_3", "yaw_stroke_1"):
        assert high.rms[z] > low.rms[z], z
    for b in ("truck_1", "carbody"):
        assert high.acceleration_rms_g[b] > low.acceleration_rms_g[b], b
    assert high.rms["excursion_3"] < low.rms["excursion_3"]
    assert low.least_damped["damping_ratio"] < 0.5 * high.least_damped["damping_ratio"]


def test_psd_table_of_the_erri_spectrum_gives_the_same_sl(tmp_path):
    """A PSD table written from erri:high (wavenumber in rad/m, 400 log points) read back as psd:FILE gives the
    same SL rms within 1e-3 (the table is interpolated log-log)."""
    from railgen.solvers.simulation.track_spectra import erri_spectrum
    Om = np.logspace(-3, 2, 400)
    S = erri_spectrum("high").spatial_psd(Om)
    path = tmp_path / "erri_high.csv"
    path.write_text("wavenumber_rad_per_m,alignment_m2\n" + "".join(f"{a:.17g},{b:.17g}\n" for a, b in zip(Om, S)))
    ref = statlin(MODEL, speed_mph=40.0, track_class="erri:high")
    got = statlin(MODEL, speed_mph=40.0, track_class=f"psd:{path}")
    for z, v in ref.rms.items():
        assert got.rms[z] == pytest.approx(v, rel=1e-3), z


def test_spectrum_realization_for_the_simulation():
    """The simulation's realization of erri:high: its slope is the FFT derivative of its alignment (checked
    against central differences where those are accurate), its rms over 3-60 m wavelengths matches the
    spectrum's within the sampling spread, and the simulation runs on it from the CLI."""
    track = track_input("erri:high")
    r = track.realization(20000.0, 0.25, seed=3)
    fd = np.gradient(r.y, r.dx)
    assert np.corrcoef(r.slope[10:-10], fd[10:-10])[0, 1] > 0.99
    n = len(r.y)
    k = 2 * np.pi * np.fft.rfftfreq(n, d=r.dx * 12 * M_PER_IN)        # rad/m
    Y = np.fft.rfft(r.y)
    keep = (k > 2 * np.pi / 60.0) & (k < 2 * np.pi / 3.0)
    rms_band = np.sqrt(2 * np.sum(np.abs(Y[keep]) ** 2)) / n                       # in
    ref = np.sqrt(track.spectrum.variance(3.0, 60.0)) / M_PER_IN
    assert rms_band == pytest.approx(ref, rel=0.05)
    assert main(["simulate", "--speed-mph", "40", "--geometry", "conical:0.05", "--track", "erri:low",
                 "--duration", "2", "--transient", "0.5"]) == 0


def test_bad_track_is_a_clear_error(capsys, tmp_path):
    assert main(["statlin", "--speed-mph", "40", "--track", "erri:medium"]) == 2
    assert "erri" in capsys.readouterr().err
    assert main(["statlin", "--speed-mph", "40", "--track", "rough"]) == 2
    assert "known: fra:N, erri:low" in capsys.readouterr().err
    with pytest.raises(ValueError, match="unknown track"):
        track_input("class 6")
    assert track_input(track_class(4)).number == 4 and MPH == 17.6
