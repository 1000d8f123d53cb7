"""Ride comfort of a railgen vehicle (solvers/standards/ride_comfort.py): the SL's analytical indices against simulation where
the SL is exact, the PSD route's 5-s block model against long Gaussian traces, and bad input.

1. A linear vehicle: the SDP40 full carbody with every suspension element linear (tests/conftest.py's
   ``linear_suspension_raw``) at the ``linear_profile`` level on a linear profile (as tests/test_simulation.py).
   The SL of a linear system is its exact linear response, so the SL's Wd rms, N_MV (lateral) and Wz at the
   carbody centre and above both trucks must lie inside the simulation's confidence intervals (12 seeds of 100 s
   per speed, 40 and 60 mph; intervals of :func:`railgen.solvers.standards.ride_comfort.comfort_from_traces` at a level that
   holds for all 18 comparisons together with 90 % confidence, Bonferroni).  The track is class 6 with a quarter of
   its alignment amplitude parameter (half the rms): at class 6 the linear wheelsets' excursions (rms 0.21-0.24 in)
   leave the +-1 in geometry table on some seeds; the system being linear, the indices are those of class 6 scaled
   (Wd rms and N_MV by 1/2).
2. The 5-s block model on a synthetic narrow-band Gaussian trace of known PSD (tests/test_comfort.py covers a
   broad-band one, where both block models agree): the exact-variance model lies inside the 99 % interval of the
   trace's 95th percentile, comfort.py's long-block limit above it; the pooled intervals of several independent
   traces contain the PSD's exact values.
3. Bad input.
"""
import dataclasses
import json
import math
import time

import numpy as np
import pytest

from railgen.derivation.description import parse_description
from railgen.derivation.generate import generate
from railgen.models import load_model
from railgen.solvers.standards import ride_comfort as rc
from railgen.solvers.sl.sl_response import coordinate_response
from railgen.solvers.standards.comfort import (lateral_comfort_index, lateral_comfort_index_from_psd, sperling_from_psd,
                                               weight_trace, weighted_rms_from_psd)
from railgen.solvers.simulation.simulate import linear_geometry_table, simulate
from railgen.solvers.sl.statlin import statlin
from railgen.solvers.simulation.track import track_class

PROFILE = {"lambda": 0.1, "Delta": 2.5, "a1": 0.04}
SPEEDS = (40.0, 60.0)
SEEDS = tuple(range(12))
DURATION_S, DISCARD_S = 105.0, 5.0
QUARTER_CLASS_6 = dataclasses.replace(track_class(6), A_a=track_class(6).A_a / 4)
INDICES = ("wd_rms_m_s2", "n_mv", "wz")
POINTS = ("carbody", "carbody_over_truck_1", "carbody_over_truck_2")
N_COMPARISONS = len(SPEEDS) * len(POINTS) * len(INDICES)
ALPHA = 0.10 / N_COMPARISONS                                    # Bonferroni: 90 % for all comparisons together


def test_linear_vehicle_sl_comfort_inside_the_simulation_intervals(linear_suspension_raw, tmp_path):
    """Where the SL is exact (a linear vehicle), its comfort indices at the carbody centre and above each truck are
    inside the simulation's intervals at 40 and 60 mph (each at 1 - 0.1/18; all 18 together at 90 %).  One test
    (the model, 2 SL solves and 24 runs are made once, also under pytest-xdist)."""
    t0 = time.process_time()
    raw = linear_suspension_raw(PROFILE)
    (folder,) = generate(parse_description(raw, "test:linear"), ("full",), "linear_profile", tmp_path)
    model = load_model(str(folder), check=False)
    table = linear_geometry_table(model, PROFILE["lambda"], PROFILE["Delta"], PROFILE["a1"])
    cases = {}
    for v in SPEEDS:
        res = statlin(model, geometry=table, speed_mph=v, track_class=QUARTER_CLASS_6, grid="dense", start_mph=None)
        assert res.status == "stable", res.message
        sims = [simulate(model, table, v, QUARTER_CLASS_6, DURATION_S, seed=s) for s in SEEDS]
        cases[v] = (res, rc.sl_ride_comfort(model, res, track=QUARTER_CLASS_6),
                    rc.simulation_ride_comfort(model, sims, discard_s=DISCARD_S, alpha=ALPHA))
    print(f"\nlinear case (model generation, 2 SL solves, {2 * len(SEEDS)} runs of {DURATION_S:g} s): "
          f"{time.process_time() - t0:.1f} s CPU")
    bad = []
    for v, (_, sl, sim) in cases.items():
        assert sl.grid == "dense" and sl.band_hz[0] < 0.1 and sl.band_hz[1] > 30
        assert set(sl.points) == set(sim.points) == set(POINTS)
        # the simulation's accelerations are the rhs rows (the carbody rows read only the state)
        assert set(sim.details["acceleration_routes"].values()) == {"rhs rows at the saved states"}
        for k in POINTS:
            for name in INDICES:
                lo, hi = sim[k].intervals[name]
                value = getattr(sl[k], name)
                if not lo <= value <= hi:
                    bad.append((v, k, name, value, getattr(sim[k], name), (lo, hi)))
        # the points differ by more than the intervals (x psi_c'' matters)
        for name in ("wd_rms_m_s2", "n_mv"):
            assert getattr(sl["carbody_over_truck_1"], name) > 2 * sim["carbody"].intervals[name][1], name
    assert not bad, bad
    _intervals_narrow_enough_to_fail(cases)
    _floor_points_need_the_cross_spectrum(model, *cases[40.0])


def _intervals_narrow_enough_to_fail(cases):
    """The comparison can fail: every interval's relative half-width admits at most a 15 % error of the
    acceleration level for the Wd rms (Wz goes as its 0.3th power: 0.3 x 15 %) and 20 % for N_MV (the tail of
    240 block values).  Measured: 6-11 % (Wd rms), 7-14 % (N_MV), 2.1-3.5 % (Wz) with seeds 0-11; up to 12 %,
    16 % and 3.6 % with seeds 12-23 and 24-35 (which pass the comparison too)."""
    widths = {}
    for v, (_, _, sim) in cases.items():
        for k in POINTS:
            for name in INDICES:
                lo, hi = sim[k].intervals[name]
                widths[(v, k, name)] = (hi - lo) / (hi + lo)
    print("relative half-widths:", {f"{v:g} {k} {n}": round(w, 4) for (v, k, n), w in widths.items()})
    for (v, k, name), w in widths.items():
        assert w < {"wd_rms_m_s2": 0.15, "n_mv": 0.20, "wz": 0.3 * 0.15}[name], (v, k, name, w)


def _floor_points_need_the_cross_spectrum(model, res, sl, sim):
    """The point above a truck is y_c'' + x psi_c'' with its cross spectrum: its PSD from the coordinates' transfer
    functions differs from abs(H_y)^2 + x^2 abs(H_psi)^2 (the sum of the two PSDs), and the centre's is the SL's own
    ``acceleration_psd_g["carbody"]``; the truck positions are the description's +-L = +-276 in."""
    xs = rc.ride_comfort_points(model)
    assert xs == pytest.approx({"carbody": 0.0, "carbody_over_truck_1": 276 * 0.0254,
                                "carbody_over_truck_2": -276 * 0.0254}, rel=1e-12)
    psd = rc.sl_point_psd(model, res, track=QUARTER_CLASS_6)
    np.testing.assert_allclose(psd["carbody"], np.asarray(res.acceleration_psd_g["carbody"]) * (386.4 * 0.0254) ** 2,
                               rtol=1e-12)
    Y, w, S, _ = coordinate_response(model, res, track=QUARTER_CLASS_6)
    iy, ip = model.coordinate_index("carbody", "lateral"), model.coordinate_index("carbody", "yaw")
    summed = 2 * np.pi * w**4 * (np.abs(Y[:, iy]) ** 2 + 276.0**2 * np.abs(Y[:, ip]) ** 2) * S * 0.0254**2
    f = res.frequencies_hz
    r1, r2, rs = (weighted_rms_from_psd(f, p, "Wd") for p in (psd["carbody_over_truck_1"],
                                                               psd["carbody_over_truck_2"], summed))
    assert abs(r1 / rs - 1) > 0.02 and abs(r2 / rs - 1) > 0.02 and r1 > r2        # front above rear at 40 mph
    assert r1 == pytest.approx(sl["carbody_over_truck_1"].wd_rms_m_s2, rel=1e-12)
    # the simulated comfort of the same runs puts the two points in the same order
    assert sim["carbody_over_truck_1"].wd_rms_m_s2 > sim["carbody_over_truck_2"].wd_rms_m_s2



# --- 2. the 5-s block model on a narrow-band Gaussian trace ------------------------------------------------------
FS = 50.0


def _sway_psd(f):
    """A carbody sway-like lateral acceleration PSD: a 0.6 Hz mode with 5 % damping [(m/s^2)^2/Hz]."""
    r = f / 0.6
    return 0.05 * r**4 / ((1 - r**2) ** 2 + (0.1 * r) ** 2)


def _gaussian_trace(f, S, n, seed):
    """A stationary Gaussian trace with the one-sided PSD S on the FFT grid f (complex normal coefficients)."""
    rng = np.random.default_rng(seed)
    X = (rng.standard_normal(len(f)) + 1j * rng.standard_normal(len(f))) * np.sqrt(S * f[1] / 4) * n
    X[0], X[-1] = 0.0, X[-1].real
    return np.fft.irfft(X, n)


def test_block_model_against_a_long_narrow_band_trace():
    """6000 s (1200 blocks of 5 s) of a Gaussian sway: the trace's a_YP95 (the blocks' 95th percentile, EN 12299
    on the trace) has a 99 % distribution-free interval (order statistics); the exact-variance model of the PSD
    route is inside it, comfort.py's long-block limit nu = 2 B_e T (3.7 here, against 6.5) above it."""
    n = int(6000 * FS)
    f = np.fft.rfftfreq(n, 1 / FS)
    S = _sway_psd(f)
    x = _gaussian_trace(f, S, n, seed=3)
    tr = lateral_comfort_index(x, FS)
    lo, hi = (6 * v for v in rc._quantile_interval(tr.block_rms_m_s2["y"], 0.95, 0.01))
    finite = lateral_comfort_index_from_psd(f, S)
    limit = lateral_comfort_index_from_psd(f, S, block_model="asymptotic")
    assert lateral_comfort_index_from_psd(f, S, block_model="asymptotic").index == limit.index
    assert lateral_comfort_index_from_psd(f, S, block_model="none").index == pytest.approx(
        6 * weighted_rms_from_psd(f, S, "Wd"), rel=1e-12)
    assert lo <= finite.index <= hi, (finite.index, (lo, hi), tr.index)
    assert limit.index > hi, (limit.index, (lo, hi))
    # the weighted mean square itself is right: the two models differ only in the spread of the 5-s values
    assert weighted_rms_from_psd(f, S, "Wd") == pytest.approx(float(np.sqrt(np.mean(
        weight_trace(x, FS, "Wd")[int(10 * FS):] ** 2))), rel=0.02)


def test_pooled_intervals_contain_the_exact_values():
    """Ten independent 300 s traces of the sway PSD pooled by :func:`comfort_from_traces`: the 99 % intervals hold
    the PSD's exact Wd rms and Wz and the exact-variance a_YP95; the pooled values are the runs' averages."""
    n = int(300 * FS)
    f = np.fft.rfftfreq(n, 1 / FS)
    S = _sway_psd(f)
    runs = [_gaussian_trace(f, S, n, seed=100 + k) for k in range(10)]
    p = rc.comfort_from_traces(runs, FS, alpha=0.01, point="sway")
    exact = {"wd_rms_m_s2": weighted_rms_from_psd(f, S, "Wd"), "wz": sperling_from_psd(f, S).wz,
             "n_mv": lateral_comfort_index_from_psd(f, S).index}
    for name, v in exact.items():
        lo, hi = p.intervals[name]
        assert lo <= v <= hi, (name, v, (lo, hi), getattr(p, name))
    assert p.comfort.n_blocks == 600 and p.details["runs"] == 10
    assert p.wd_rms_m_s2 == pytest.approx(math.sqrt(np.mean(np.square(p.details["run_wd_rms_m_s2"]))), rel=1e-12)
    single = rc.comfort_from_traces(runs[0], FS)
    assert single.intervals == {} and single.comfort.n_blocks == 60


# --- 3. bad input ------------------------------------------------------------------------------------------------
HALF = load_model("sdp40_half_thesis")
FULL = load_model("sdp40_full_thesis")


def test_points_of_the_models():
    assert rc.ride_comfort_points(HALF) == {"carbody": 0.0}
    assert rc.ride_comfort_points(FULL) == pytest.approx(
        {"carbody": 0.0, "carbody_over_truck_1": 7.0104, "carbody_over_truck_2": -7.0104}, rel=1e-12)
    assert rc.ride_comfort_points(FULL, {"L": 300.0})["carbody_over_truck_2"] == pytest.approx(-300 * 0.0254)


def test_bad_input_names_the_field():
    unconverged = statlin(HALF, speed_mph=40.0, max_iterations=1, start_mph=None)
    assert unconverged.status == "not_converged"
    with pytest.raises(ValueError, match="result.status is 'not_converged'"):
        rc.sl_ride_comfort(HALF, unconverged)
    res = statlin(HALF, speed_mph=40.0, start_mph=None, grid="dense")
    with pytest.raises(ValueError, match=r"model is 'sdp40_full_thesis' but result.inputs\['model'\]"):
        rc.sl_ride_comfort(FULL, res)
    with pytest.raises(ValueError, match="points: model sdp40_half_thesis has no point 'carbody_over_truck_1'; "
                                         "its points: 'carbody'"):
        rc.sl_ride_comfort(HALF, res, points=["carbody_over_truck_1"])
    with pytest.raises(ValueError, match="points: model sdp40_half_thesis has no carbody yaw"):
        rc.sl_ride_comfort(HALF, res, points={"front": 7.0})
    with pytest.raises(ValueError, match=r"points\['front'\] must be a position"):
        rc.sl_ride_comfort(HALF, res, points={"front": "ahead"})
    with pytest.raises(ValueError, match="unknown block_model 'gaussian'"):
        rc.sl_ride_comfort(HALF, res, block_model="gaussian")
    with pytest.raises(ValueError, match="result must be a StatlinResult"):
        rc.sl_ride_comfort(HALF, {"status": "stable"})
    # an SL solved with other parameters cannot be formed again without them
    stiff = {"ksy": 30000.0}
    other = statlin(FULL, speed_mph=40.0, start_mph=None, grid="thesis", parameters=stiff)
    with pytest.raises(ValueError, match="pass the parameters="):
        rc.sl_ride_comfort(FULL, other)
    assert rc.sl_ride_comfort(FULL, other, parameters=stiff)["carbody_over_truck_1"].wd_rms_m_s2 > 0
    # simulations: another model, other speeds, too short after discard_s, other parameters
    table = linear_geometry_table(HALF, 0.1, 2.5, 0.04)
    a, b = (simulate(HALF, table, v, 6, 6.0, seed=0) for v in (40.0, 50.0))
    with pytest.raises(ValueError, match=r"model is 'sdp40_full_thesis' but simulation.inputs\['model'\]"):
        rc.simulation_ride_comfort(FULL, a)
    with pytest.raises(ValueError, match="the runs must share one speed"):
        rc.simulation_ride_comfort(HALF, [a, b])
    with pytest.raises(ValueError, match="less than one 5 s block after discard_s = 5.0 s"):
        rc.simulation_ride_comfort(HALF, a, discard_s=5.0)
    with pytest.raises(ValueError, match="pass parameters="):
        rc.simulation_ride_comfort(HALF, a, discard_s=0.5, parameters={"ksy": 2e5})
    ok = rc.simulation_ride_comfort(HALF, a, discard_s=0.5)
    assert set(ok.points) == {"carbody"} and ok.points["carbody"].intervals == {}
    assert json.loads(json.dumps(ok.to_dict()))["points"]["carbody"]["n_mv"] == ok["carbody"].n_mv
    assert json.loads(json.dumps(rc.sl_ride_comfort(HALF, res).to_dict()))["grid"] == "dense"
    with pytest.raises(KeyError, match="no point 'front'"):
        ok["front"]
