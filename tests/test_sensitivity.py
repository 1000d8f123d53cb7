"""Design sensitivities through the SL fixed point (issue 13): every derivative against central differences of
full SL solves, the critical speed's against differences of located crossings, and the seed's stated directions."""
import numpy as np
import pytest
from scipy.optimize import brentq

from railgen.models import load_model
from railgen.solvers.design.sensitivity import critical_speed_sensitivity, sl_sensitivity
from railgen.solvers.modes import least_damped_mode, modes
from railgen.solvers.sl.statlin import StatisticalLinearization

MODEL = load_model("sdp40_half_thesis")
NAMES = MODEL.parameter_names
P = dict(zip(NAMES, MODEL.parameters()))
#: the relative step of the central differences (the truncation error falls as its square: 1e-5 leaves about 1e-8)
STEP = 1e-5


def _solve(pdf, speed, sigma0=None, track=6, blend=(40.0, 60.0), **overrides):
    """A full SL solve: the rms values, the lateral accelerations [g] and the least damped mode's real part and
    frequency, in the sensitivity's output order."""
    sl = StatisticalLinearization(MODEL, "heumann", pdf, speed, track_class=track, parameters=overrides, tol=1e-13,
                                  blend_speeds_mph=blend)
    fp = sl.fixed_point(sigma0)
    assert fp.converged, fp.message
    Y, _, (M, C, K, _, _) = sl.response(sl.gains(fp.sigma))
    acc = [np.sqrt(sl._integrate(np.abs(sl.omega[:, None] ** 2 * Y[:, [k]]) ** 2)[0]) / 386.4
           for k, _ in sl.acceleration_outputs()]
    ld = least_damped_mode(modes(M, C, K))
    return sl, np.concatenate([fp.sigma, acc, [ld["real"], ld["frequency_hz"]]])


@pytest.mark.parametrize("pdf", ["gaussian", "trapezoidal"])
def test_every_derivative_at_60_mph_equals_differences_of_full_solves(pdf):
    """d rms / dp of every nonlinearity input, of the trucks' and the carbody's lateral acceleration rms, and
    d(real part, frequency) / dp of the least damped mode, for every parameter of the SDP40 half carbody at 60 mph
    and the track amplitude A_a, against central differences (relative step 1e-5) of SL solves converged to 1e-13:
    within 1e-3 relative (measured: 2.5e-4 at worst), or within 1e-4 in the normalized sensitivity p/y dy/dp where
    the derivative is that small."""
    import dataclasses
    from railgen.solvers.simulation.track import track_class
    sl, y0 = _solve(pdf, 60.0)
    n = len(sl.z_names)
    sens = sl_sensitivity(sl, y0[:n])
    assert sens.outputs[:n] == [f"rms:{z}" for z in sl.z_names]
    assert sens.outputs[n:n + 2] == ["acceleration_rms_g:truck_1", "acceleration_rms_g:carbody"]
    assert np.allclose(sens.values, y0, rtol=1e-9)
    six = track_class(6)
    for name in NAMES + ["track:A_a"]:
        value = six.A_a if name == "track:A_a" else P[name]
        h = STEP * (abs(value) or 1.0)
        if name == "track:A_a":
            up, down = ({"track": dataclasses.replace(six, A_a=six.A_a + d)} for d in (h, -h))
        else:
            up, down = {name: P[name] + h}, {name: P[name] - h}
        fd = (_solve(pdf, 60.0, y0[:n], **up)[1] - _solve(pdf, 60.0, y0[:n], **down)[1]) / (2 * h)
        ad = sens.derivatives[:, sens.parameters.index(name)]
        scale = np.abs(y0) / (abs(value) or 1.0)                   # |y| / |p|: normalized sensitivity one
        ok = np.abs(ad - fd) <= np.maximum(1e-3 * np.abs(fd), 1e-4 * scale)
        assert ok.all(), (name, [sens.outputs[k] for k in np.flatnonzero(~ok)], ad[~ok], fd[~ok])


def test_blended_density_speeds_and_a_clearance_between_the_blend_speeds():
    """The trapezoidal_gaussian density at 50 mph (its gains half way between Gaussian and trapezoidal): the
    derivatives with respect to the blend's two speeds (density parameters) and the first axle clearance against
    central differences of full solves."""
    sl, y0 = _solve("trapezoidal_gaussian", 50.0)
    n = len(sl.z_names)
    sens = sl_sensitivity(sl, y0[:n])
    for name, k in (("density:blend_low_mph", 0), ("density:blend_high_mph", 1), ("delta_y_1", None)):
        if k is None:
            h = STEP * P[name]
            up, down = {name: P[name] + h}, {name: P[name] - h}
        else:
            h = STEP * (40.0, 60.0)[k]
            up, down = ({"blend": tuple(v + (d if j == k else 0.0) for j, v in enumerate((40.0, 60.0)))}
                        for d in (h, -h))
        fd = (_solve("trapezoidal_gaussian", 50.0, y0[:n], **up)[1] -
              _solve("trapezoidal_gaussian", 50.0, y0[:n], **down)[1]) / (2 * h)
        ad = sens.derivatives[:, sens.parameters.index(name)]
        assert np.allclose(ad, fd, rtol=1e-3, atol=1e-5 * np.abs(y0) / sens.parameter_values[
            sens.parameters.index(name)]), name


def _critical_speed(V0, sigma0, half_width=0.5, **overrides):
    """The speed where the rightmost eigenvalue of the SL fixed point crosses zero, by Brent's method on direct
    solves within ``half_width`` mph of ``V0`` (independent of the sensitivity's Newton polish)."""
    guess = {"s": sigma0}

    def real(V):
        sl = StatisticalLinearization(MODEL, "heumann", "gaussian", V, parameters=overrides, tol=1e-13)
        fp = sl.fixed_point(guess["s"])
        assert fp.converged, fp.message
        guess["s"] = fp.sigma
        M, C, K = sl.matrices(sl.gains(fp.sigma))[:3]
        return modes(M, C, K)["eigenvalues"].real.max()
    return brentq(real, V0 - half_width, V0 + half_width, xtol=1e-11)


def test_critical_speed_derivatives_equal_differences_of_located_crossings():
    """dV_cr/dp (implicit differentiation of Re lambda = 0 along the branch) against central differences of the
    crossing located by Brent's method, for the three axle clearances, the breakout torque and the yaw and lateral
    primary stiffnesses: within 1e-3 relative (measured: 1e-7)."""
    sens = critical_speed_sensitivity(MODEL, np.arange(40.0, 91.0, 10.0), "heumann", "gaussian")
    n = len(MODEL.nonlinearity_inputs)
    V0, s0 = sens.values[-1], sens.values[:n]
    assert abs(sens.values[sens.outputs.index("mode_real")]) < 1e-8
    assert V0 == pytest.approx(_critical_speed(V0, s0), abs=1e-8)
    checked = ("delta_y_1", "delta_y_2", "delta_y_3", "Tcp", "kpsi1_1", "kpy_1")
    # every one is checked: a renamed or missing parameter is a failure, not a silently skipped comparison
    assert [n for n in checked if n not in P] == [], f"not parameters of {MODEL.name}"
    assert [n for n in checked if n not in sens.parameters] == [], "not in the sensitivity's parameters"
    for name in checked:
        h = 1e-4 * P[name]
        fd = (_critical_speed(V0, s0, **{name: P[name] + h}) - _critical_speed(V0, s0, **{name: P[name] - h})) / (2 * h)
        assert sens.derivative("critical_speed_mph", name) == pytest.approx(fd, rel=1e-3, abs=1e-6 * V0 / P[name]), name


def test_a_crossing_beside_the_folds_of_an_s_shaped_branch():
    """A case the optimizer met (clearances 0.1685 and 0.1730 in on the leading and trailing axles): the branch
    folds three times below its crossing, so it passes 67.6 mph on three sheets.  The polish starts on the sheet
    whose rightmost mode is at the imaginary axis; a start interpolated by speed alone paired points of different
    sheets and did not converge.  The crossing and its derivatives agree with Brent's method on direct solves
    within 0.008 mph of it (the sheet folds back about 0.015 mph below the crossing)."""
    over = {"delta_y_1": 0.16852114200276624, "delta_y_3": 0.1730091195620025}
    sens = critical_speed_sensitivity(MODEL, np.arange(50.0, 91.0, 10.0), "heumann", "gaussian",
                                      model_parameters=over, parameters=["delta_y_1", "delta_y_3"])
    n = len(MODEL.nonlinearity_inputs)
    V0, s0 = sens.values[-1], sens.values[:n]
    assert 67.0 < V0 < 68.0 and abs(sens.values[sens.outputs.index("mode_real")]) < 1e-8
    assert V0 == pytest.approx(_critical_speed(V0, s0, 0.008, **over), abs=1e-8)
    for name in over:
        h = 1e-4 * over[name]
        up, down = _critical_speed(V0, s0, 0.008, **{**over, name: over[name] + h}), \
            _critical_speed(V0, s0, 0.008, **{**over, name: over[name] - h})
        assert sens.derivative("critical_speed_mph", name) == pytest.approx((up - down) / (2 * h), rel=1e-3), name


def test_directions_stated_in_chapter_6():
    """Section 6.2.3: a smaller first axle clearance raises the critical speed (dV_cr/d delta_y_1 < 0).  Section
    6.2.4: lowering the breakout torque from 100,000 to 10,000 lb in lowers it; over that range the derivative is
    positive (at 1e4 and 5e4 lb in) and V_cr(1e4) < V_cr(1e5).  At the nominal 1e5 itself the derivative is
    near zero (-3e-7 mph per lb in: the normalized sensitivity is -5e-4)."""
    speeds = np.arange(30.0, 111.0, 10.0)
    nominal = critical_speed_sensitivity(MODEL, speeds, "heumann", "gaussian", parameters=["delta_y_1", "Tcp"])
    assert nominal.derivative("critical_speed_mph", "delta_y_1") < 0
    low = critical_speed_sensitivity(MODEL, speeds, "heumann", "gaussian", model_parameters={"Tcp": 1e4},
                                     parameters=["Tcp"])
    mid = critical_speed_sensitivity(MODEL, speeds, "heumann", "gaussian", model_parameters={"Tcp": 5e4},
                                     parameters=["Tcp"])
    assert low.derivative("critical_speed_mph", "Tcp") > 0 and mid.derivative("critical_speed_mph", "Tcp") > 0
    assert low.values[-1] < mid.values[-1] < nominal.values[-1]


def test_cli_prints_the_table_json_and_tornado_plots(capsys, tmp_path):
    """``railgen sensitivity``: per-axle stems expand, the JSON carries every output's derivatives and normalized
    sensitivities (the same numbers as the API), the plot option writes a tornado chart per output; bad input is a
    clear error."""
    import json
    from railgen.cli import main
    assert main(["sensitivity", "--speed-mph", "60", "--params", "delta_y,Tcp", "--json", "--plot",
                 str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert list(d["parameters"]) == ["delta_y_1", "delta_y_2", "delta_y_3", "Tcp"]
    sl, y0 = _solve("gaussian", 60.0)
    ref = sl_sensitivity(sl, y0[:len(sl.z_names)], parameters=["delta_y_1"])
    got = d["outputs"]["rms:excursion_1"]["derivatives"]["delta_y_1"]
    assert got == pytest.approx(ref.derivative("rms:excursion_1", "delta_y_1"), rel=1e-6)
    assert (tmp_path / "tornado_rms_excursion_1.png").is_file()
    assert main(["sensitivity", "--speed-mph", "60", "--params", "nope"]) == 2
    assert "no parameter 'nope'" in capsys.readouterr().err
    assert main(["sensitivity", "--params", "Tcp"]) == 2
    assert "--speed-mph" in capsys.readouterr().err
    assert main(["sensitivity", "--speed-mph", "40", "--route", "elements"]) == 2
    assert "tables route" in capsys.readouterr().err
