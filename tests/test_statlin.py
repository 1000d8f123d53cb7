"""Statistical linearization of the generated half carbody: closed forms, exact covariance, Tables 5.1 and 5.2."""
import json

import numpy as np
import pytest

from railgen.cli import main
from railgen.models import load_model
from railgen.solvers.simulation.covariance import stationary_covariance
from railgen.solvers.sl.describing import (biased_coulomb_gain, biased_deadband_gain, biased_hardening_gain,
                                           coulomb_gain, deadband_force, deadband_gain, describing_gain,
                                           hardening_force, hardening_gain)
from railgen.solvers.sl.statlin import StatisticalLinearization, statlin
from railgen.solvers.simulation.track import alignment_psd, alignment_variance, track_class
from railgen.solvers.sl.wheel_rail_gains import geometry_gains

MODEL = load_model("sdp40_half_thesis")
# Tables 5.1, 5.2 of the seed, Gaussian SL row (visible numbers): excursions #1-3, lateral primary strokes #1-3
TABLE_5_1 = [0.12492, 0.09809, 0.05579, 0.16602, 0.18006, 0.22215]
TABLE_5_2 = [0.14887, 0.12900, 0.094359, 0.22224, 0.21657, 0.27831]
# Error budget of railgen against these two rows (Heumann, Gaussian, class 6, the thesis's grid: 0.4-10 Hz, 50 points
# equally spaced in log f, the trapezoidal rule), measured for issue 22 with the thesis level's generated model:
#
#   railgen / thesis - 1, per entry (excursion_1..3, lateral_stroke_1..3):
#     40 mph: +1.21 %, -1.34 %, +0.64 %, +1.35 %, +3.25 %, +3.61 %     (the three schemes agree to 2e-5)
#     60 mph: -4.23 %, -4.08 %, -7.70 %, -9.03 %, -6.18 %, -5.72 %     (every one below the thesis)
#
#   what the inputs we have (read from a scanned thesis) are worth, as the change of those ratios:
#   * rounding of the Appendix D tables (railgen/data/appendix_d_gain_tables.csv, 5 significant figures): every cell
#     moved at random by up to half its last digit, four draws: < 0.01 % at both speeds;
#   * the one repaired Heumann/Gaussian cell the solution reads (k_delta2 at 0.14 in, set to its neighbours'
#     midpoint 11.884; the scan's out-of-sequence 11.384 instead): 0 at 40 mph, up to 0.8 % (excursion_1) at 60 mph;
#   * the thesis's coarse grid (50 points over 0.4-10 Hz, a step of 6.8 % in frequency): the thesis's own model
#     differs slightly from ours (scanned parameters and tables), so its resonances sit elsewhere against the same
#     50 points. Shifting the grid by half a step moves the ratios by at most 0.4 % at 40 mph but by up to 4.7 %
#     (excursion_3) at 60 mph, where the kinematic mode is lightly damped and its peak is narrow against the
#     grid's step; the dense grid (0.05-40 Hz) moves them by up to 0.46 % at 40 mph and 2.4 % at 60 mph;
#   * the listing stops after a fixed 7 (40 mph) and 8 (60 mph) iterations of its scheme (Sections 5.2.1, 5.2.2);
#     railgen's implementation of that scheme, from railgen's start, has not converged at 60 mph after 300
#     (docs/stability.md), so Table 5.2 may not be a converged fixed point: not quantified (the thesis's start is
#     not known).
#
# Hence 40 mph: |error| < 5 % (the largest, 3.6 %, plus the grid's 0.46 % and a margin of 1 %); 60 mph: railgen is
# 4-9 % below the thesis in every entry, a bias of known sign that the grid's sampling of the narrow peak explains in
# size but not in sign; asserted as a band [-10 %, -3 %] (the measured -9.03 % to -4.08 %, widened by about 1 % each
# way, the repaired cell's 0.8 % plus the rounding), so that a drift of railgen in either direction fails, while the
# old |error| < 12 % is kept.
TABLE_5_1_TOLERANCE = 0.05
TABLE_5_2_BAND = (-0.10, -0.03)
NAMES = ["excursion_1", "excursion_2", "excursion_3", "lateral_stroke_1", "lateral_stroke_2", "lateral_stroke_3"]


@pytest.mark.parametrize("sigma", [0.02, 0.1, 0.3, 1.5])
def test_gaussian_closed_forms_match_quadrature(sigma):
    """(4.53), (4.55), (4.58) against K = E[x f(x)]/E[x^2] by quadrature (4.17)."""
    k, d = 14400.0, 0.18756
    assert deadband_gain(k, d, sigma) == pytest.approx(
        describing_gain(lambda x: deadband_force(x, k, d), sigma, kinks=[d]), rel=1e-9)
    k1, k2, dpsi = 1.872e8, 1.248e9, 4.74e-3
    s = sigma * 1e-2
    assert hardening_gain(k1, k2, dpsi, s) == pytest.approx(
        describing_gain(lambda x: hardening_force(x, k1, k2, dpsi), s, kinks=[dpsi]), rel=1e-9)
    T0 = 1e5
    assert coulomb_gain(T0, sigma) == pytest.approx(
        describing_gain(lambda x: T0 * np.sign(x), sigma, kinks=[]), rel=1e-9)


@pytest.mark.parametrize("mean,sigma", [(0.0, 0.1), (0.05, 0.1), (-0.3, 0.2), (0.4, 0.05), (1.0, 1.5)])
def test_biased_gains_match_quadrature(mean, sigma):
    """Mean force E[f] and gain E[f'] of the suspension elements for a biased Gaussian input, against scipy's
    adaptive quadrature of f and of its derivative over N(mean, sigma^2); at zero mean the gains are (4.53), (4.55),
    (4.58)."""
    from scipy import integrate
    pdf = lambda x: np.exp(-0.5 * ((x - mean) / sigma) ** 2) / (np.sqrt(2 * np.pi) * sigma)  # noqa: E731

    def expect(f, kinks):
        pts = sorted(set([mean - 8 * sigma, *kinks, mean + 8 * sigma]))
        return sum(integrate.quad(lambda x: f(x) * pdf(x), a, b, epsabs=1e-14, epsrel=1e-12)[0]
                   for a, b in zip(pts[:-1], pts[1:]) if b > a)
    k, d = 14400.0, 0.18756
    b = biased_deadband_gain(k, d, mean, sigma)
    inside = [x for x in (-d, d) if mean - 8 * sigma < x < mean + 8 * sigma]
    assert b.mean_force == pytest.approx(expect(lambda x: deadband_force(x, k, d), inside), rel=1e-9, abs=1e-9 * k)
    assert b.gain == pytest.approx(expect(lambda x: k * (np.abs(x) > d), inside), rel=1e-9, abs=1e-12 * k)
    k1, k2, a = 1.0e4, 6.0e4, 0.1
    h = biased_hardening_gain(k1, k2, a, mean, sigma)
    inside = [x for x in (-a, a) if mean - 8 * sigma < x < mean + 8 * sigma]
    assert h.mean_force == pytest.approx(expect(lambda x: hardening_force(x, k1, k2, a), inside), rel=1e-9)
    assert h.gain == pytest.approx(expect(lambda x: np.where(np.abs(x) < a, k1, k2), inside), rel=1e-9)
    T0 = 1e5
    c = biased_coulomb_gain(T0, mean, sigma)
    assert c.mean_force == pytest.approx(expect(lambda x: T0 * np.sign(x), [0.0] if abs(mean) < 8 * sigma else []),
                                         rel=1e-9, abs=1e-9 * T0)
    # the gain is d E[f] / d mean (the Gaussian's Stein identity), by central differences of the mean force
    step = 1e-6 * sigma
    assert c.gain == pytest.approx((biased_coulomb_gain(T0, mean + step, sigma).mean_force -
                                    biased_coulomb_gain(T0, mean - step, sigma).mean_force) / (2 * step), rel=1e-6,
                                   abs=1e-6 * T0 / sigma)
    if mean == 0.0:
        assert b.gain == pytest.approx(deadband_gain(k, d, sigma), rel=1e-12)
        assert h.gain == pytest.approx(hardening_gain(k1, k2, a, sigma), rel=1e-12)
        assert c.gain == pytest.approx(coulomb_gain(T0, sigma), rel=1e-12)
        assert b.mean_force == h.mean_force == c.mean_force == 0.0


def test_coulomb_lock_up_holds_the_gain():
    assert coulomb_gain(1e5, 1e-4, sigma_low=1e-3) == coulomb_gain(1e5, 1e-3)
    assert coulomb_gain(1e5, 2e-3, sigma_low=1e-3) < coulomb_gain(1e5, 1e-3)


def test_track_spectrum_integral_closed_form():
    cls, V = track_class(6), 40 * 17.6
    w = np.logspace(-3, 3, 200001)
    assert np.trapezoid(alignment_psd(w, V, cls), w) == pytest.approx(alignment_variance(w[0], w[-1], V, cls),
                                                                      rel=1e-6)


def test_frequency_integral_equals_lyapunov_covariance():
    """The variances of every z from the frequency integral (exact delays) equal the stationary covariance of the
    state space with the shaping filter (2.13)-(2.15) and Pade delays, at the SL-converged gains."""
    sl = StatisticalLinearization(MODEL, speed_mph=40, grid=np.logspace(-4, 2.5, 30001))
    res = sl.solve()
    assert res.converged
    g = np.array([res.gains[k] for k in MODEL.gain_names])
    var_f = sl.sigma_of(g) ** 2
    M, C, K, B0, B1 = sl.matrices(g)
    var_l = stationary_covariance(M, C, K, B0, B1, sl.tau, sl.Zx, sl.Zu, sl.V, sl.track, pade_sections=8)
    assert np.allclose(var_l, var_f, rtol=2e-4)
    # and the SL result itself is self-consistent: its rms values are the Lyapunov ones at its own gains
    sigma = np.array([res.rms[k] for k in MODEL.nonlinearity_inputs])
    assert np.allclose(sigma**2, var_l, rtol=1e-3)


@pytest.mark.parametrize("scheme", ["newton", "anderson", "thesis"])
def test_table_5_1_at_40_mph(scheme):
    res = statlin(MODEL, profile="heumann", pdf="gaussian", speed_mph=40, track_class=6, grid="thesis",
                  scheme=scheme, max_iterations=100)
    assert res.converged and res.stable and res.status == "stable"
    got = np.array([res.rms[k] for k in NAMES])
    assert np.all(np.abs(got / TABLE_5_1 - 1) < TABLE_5_1_TOLERANCE), got / TABLE_5_1 - 1     # the budget above
    if scheme != "thesis":           # the listing's scheme is slower from railgen's start (docs/stability.md)
        assert res.iterations <= 15


def test_table_5_2_at_60_mph():
    """Every entry of Table 5.2 computed below the thesis's, by 3-10 % (the error budget above TABLE_5_1)."""
    res = statlin(MODEL, profile="heumann", pdf="gaussian", speed_mph=60, track_class=6, grid="thesis")
    assert res.converged and res.stable
    got = np.array([res.rms[k] for k in NAMES])
    assert np.all(np.abs(got / TABLE_5_2 - 1) < 0.12), got
    err = got / TABLE_5_2 - 1
    low, high = TABLE_5_2_BAND
    assert np.all((err > low) & (err < high)), {k: f"{100 * e:+.2f} %" for k, e in zip(NAMES, err)}


def test_past_the_critical_speed_the_cli_reports_the_unstable_fixed_point(capsys):
    assert main(["statlin", "--speed-mph", "100", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "unstable" and out["converged"] is True and out["stable"] is False
    assert set(NAMES) <= set(out["rms"]) and out["residual"] < 1e-8
    assert "not a stationary response" in out["message"]


def test_statlin_json_fields(capsys):
    assert main(["statlin", "--vehicle", "half", "--profile", "heumann", "--pdf", "gaussian", "--speed-mph", "40",
                 "--track-class", "6", "--thesis-grid", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["inputs"]["speed_mph"] == 40 and out["converged"] and out["iterations"] > 0
    assert out["status"] == "stable" and out["residual"] < 1e-8 and out["inputs"]["band_hz"] == [0.4, 10.0]
    assert out["branch"]["start_mph"] == 30.0
    assert set(NAMES) <= set(out["rms"])
    assert {"real", "imag", "damping_ratio", "frequency_hz"} <= set(out["least_damped"])
    assert "NaN" not in json.dumps(out)


@pytest.mark.parametrize("argv,needle", [
    (["statlin", "--speed-mph", "40", "--profile", "worn"], "unknown profile 'worn'; known profiles: heumann"),
    (["statlin", "--speed-mph", "40", "--pdf", "cauchy"], "unknown density 'cauchy'"),
    (["statlin", "--speed-mph", "0"], "positive speed"),
    (["statlin", "--speed-mph", "40", "--track-class", "9"], "unknown track class 9"),
    (["stability", "--speeds-mph", "90:30:5"], "empty or invalid speed range"),
])
def test_bad_input_is_a_clear_error(argv, needle, capsys):
    assert main(argv) == 2
    assert needle in capsys.readouterr().err


def test_sigma_outside_the_gain_table_is_an_error():
    table = geometry_gains("heumann", "gaussian")
    with pytest.raises(ValueError, match="outside the heumann/gaussian gain table"):
        table(0.45)
    assert table(0.005)[0] == pytest.approx(0.088869)


def test_stability_json_gives_statuses_tracked_modes_the_crossing_and_the_branch(capsys):
    assert main(["stability", "--speeds-mph", "40:100:10", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["speeds_mph"] == [40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0]
    assert out["status"][0] == "stable" and out["status"][-1] == "unstable"
    crit = out["critical"]
    assert crit["kind"] in ("crossing", "fold") and crit["mode"].startswith("kinematic")
    assert out["critical_speed_mph"] == crit["speed_mph"]
    # the crossing lies between the last stable and the first unstable requested speed, and the tracked mode's
    # real part changes sign there
    k = out["status"].index("unstable")
    assert out["speeds_mph"][k - 1] < crit["speed_mph"] < out["speeds_mph"][k]
    re = out["modes"][crit["mode"]]["real"]
    assert re[k - 1] < 0 < re[k]
    b = out["branch"]
    assert len(b["speed_mph"]) == len(b["rms"]["excursion_1"]) == len(b["modes"][crit["mode"]]["real"])


def test_stability_text_names_the_critical_mode(capsys):
    assert main(["stability", "--speeds-mph", "50:80:10"]) == 0
    text = capsys.readouterr().out
    assert "critical speed:" in text and "kinematic_truck_1" in text


def test_solvers_do_not_import_sympy():
    import subprocess
    import sys
    code = ("import sys; from railgen.models import load_model; from railgen.solvers.sl.statlin import statlin; "
            "statlin(load_model('sdp40_half_thesis'), speed_mph=40, grid='thesis'); print('sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_trapezoidal_deadband_closed_form_against_quadrature_and_the_print():
    """(5.6) with the denominator b^2 + d^2 is the quadrature of (5.5); the printed b^2 - d^2 is not."""
    from railgen.solvers.sl.describing import trapezoidal_deadband_gain, trapezoidal_density
    k, d = 14400.0, 0.18756
    for sigma in (0.05, 0.1, 0.12, 0.2, 0.4, 1.0):
        quad = describing_gain(lambda x: deadband_force(x, k, d), sigma, trapezoidal_density(d), kinks=[d])
        assert float(trapezoidal_deadband_gain(k, d, sigma)) == pytest.approx(quad, rel=1e-9, abs=1e-9)
        if sigma > d / np.sqrt(3) * 1.1 and sigma < 0.5:
            b = np.sqrt(6 * sigma**2 - d**2)
            printed = k * (b - d) ** 2 / (b**2 - d**2)
            assert abs(printed - quad) > 0.05 * quad


def test_trapezoidal_density_cases_of_figure_5_12():
    from scipy.integrate import quad
    from railgen.solvers.sl.describing import trapezoid_shape, trapezoidal_density
    d = 0.18756
    dens = trapezoidal_density(d)
    for sigma, case in ((0.05, (0.0, np.sqrt(6) * 0.05)), (d / np.sqrt(6), (0.0, d)), (d / np.sqrt(3), (d, d))):
        assert np.allclose(trapezoid_shape(sigma, d), case)
    for sigma in (0.03, 0.09, 0.1, 0.3):
        w = dens.half_width(sigma)
        pts = [p for p in dens.breakpoints(sigma) if 0 < p < w] or None
        assert 2 * quad(lambda x: dens.pdf(x, sigma), 0, w, points=pts)[0] == pytest.approx(1.0, rel=1e-12)
        assert 2 * quad(lambda x: x * x * dens.pdf(x, sigma), 0, w, points=pts)[0] == pytest.approx(sigma**2,
                                                                                                  rel=1e-12)


def test_result_objects_have_grids_plots_and_spectra(tmp_path):
    res = statlin(MODEL, speed_mph=40, grid="thesis")
    ds = res.to_xarray()
    assert ds["psd_excursion_1"].shape == (50,) and float(ds.frequency_hz[0]) == pytest.approx(0.4)
    # the PSD integrates back to the variance, and |H|^2 S is the PSD
    var = np.trapezoid(res.psd["excursion_1"], res.frequencies_hz)
    assert var == pytest.approx(res.rms["excursion_1"] ** 2, rel=1e-9)
    d = res.to_dict(spectra=True)
    assert len(d["eigenvalues"]) == 24 and len(d["transfer_functions"]["excursion_1"][0]) == 50
    ax = res.plot()
    ax.figure.savefig(tmp_path / "psd.png")
    assert (tmp_path / "psd.png").stat().st_size > 1000
    from railgen.solvers.stability.sweep import stability_sweep
    sw = stability_sweep(MODEL, [40, 50, 60, 70, 80], grid="thesis")
    ds = sw.to_xarray()
    assert ds["damping_ratio"].shape == (5,) and list(ds["status"].values[:2]) == ["stable", "stable"]
    sw.plot()[0].figure.savefig(tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").stat().st_size > 1000
