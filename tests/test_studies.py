"""The studies of issue 6 against the solvers they wrap (not against themselves), the parallel paths, the CLI."""
import json
import subprocess
import sys

import numpy as np
import pytest

from railgen.models import load_model
from railgen import studies as S
from railgen.solvers.parallel import SchedulerError, run_cases
from railgen.solvers.simulation.simulate import linear_geometry_table, simulate
from railgen.solvers.simulation.statistics import trace_statistics
from railgen.solvers.sl.statlin import statlin
from railgen.solvers.stability.sweep import stability_sweep
from railgen.solvers.simulation.track import track_class

HALF = load_model("sdp40_half_thesis")
FULL = load_model("sdp40_full_thesis")
SPEEDS = [50.0, 60.0, 70.0]


def _railgen(*args):
    code = "import sys; from railgen.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True)


def test_speed_sweep_is_the_stability_sweep():
    st = S.speed_sweep(HALF, SPEEDS, "heumann", "trapezoidal", 6, "thesis", workers=1)
    sw = stability_sweep(HALF, SPEEDS, profile="heumann", pdf="trapezoidal", track_class=6, grid="thesis")
    assert st.summary[0]["critical_speed_mph"] == sw.critical_speed_mph
    assert st.summary[0]["critical_kind"] == sw.critical["kind"] and st.summary[0]["critical_mode"] == sw.critical["mode"]
    for row, ref, status in zip(st.table, sw.least_damped, sw.status):
        assert row["damping_ratio"] == ref["damping_ratio"] and row["status"] == status
    # the root locus holds every eigenvalue of the fixed point that statlin reaches at the same speed
    res = statlin(HALF, profile="heumann", pdf="trapezoidal", speed_mph=50.0, grid="thesis")
    eig = np.array(st.curves["sweeps"][st.summary[0]["case"]]["eigenvalues"][0])
    ref = np.array(sorted(res.eigenvalues, key=lambda z: (z.real, z.imag)))
    got = np.array(sorted(eig[:, 0] + 1j * eig[:, 1], key=lambda z: (z.real, z.imag)))
    assert np.allclose(got, ref, rtol=1e-6, atol=1e-8)


def test_profile_comparison_critical_speeds():
    st = S.profile_comparison(HALF, [80.0, 90.0, 100.0], ("new_aar",), "trapezoidal", 6, "thesis", workers=1)
    ref = stability_sweep(HALF, [80.0, 90.0, 100.0], profile="new_aar", pdf="trapezoidal", grid="thesis")
    assert st.summary[0]["critical_speed_mph"] == pytest.approx(ref.critical_speed_mph)
    lam = st.curves["effective_conicity"]["new_aar"]
    from railgen.solvers.sl.wheel_rail_gains import geometry_gains
    t = geometry_gains("new_aar", "trapezoidal")
    assert np.array_equal(lam["lambda"], t.gains[:, 0])


def test_clearance_cases_report_the_crossing_mode_as_the_branch_does():
    speeds = [70.0, 80.0, 90.0, 100.0, 110.0]
    st = S.clearance_study(HALF, 80.0, {1: (1.0, 1.0, 1.0), 7: (0.5, 1.5, 0.5)}, "new_aar", "trapezoidal", 6,
                           "thesis", speeds_mph=speeds, workers=1)
    d = dict(zip(HALF.parameter_names, HALF.parameters()))["delta_y_1"]
    pars = {"delta_y_1": 0.5 * d, "delta_y_2": 1.5 * d, "delta_y_3": 0.5 * d}
    ref = stability_sweep(HALF, speeds, "new_aar", "trapezoidal", 6, "thesis", parameters=pars)
    row = st.table[1]
    assert row["case"] == 7 and row["clearance_axle_2_in"] == pytest.approx(1.5 * d)
    mode = ref.critical["mode"]
    assert row["critical_mode"] == mode and mode.startswith("kinematic")
    assert row["damping_ratio"] == pytest.approx(ref.modes[mode]["damping_ratio"][1], rel=1e-12)
    assert row["critical_speed_mph"] == pytest.approx(ref.critical_speed_mph, rel=1e-12)
    # the first passage at 80 mph is what statlin gives at 80 mph
    res = statlin(HALF, profile="new_aar", pdf="trapezoidal", speed_mph=80.0, grid="thesis", parameters=pars)
    assert row["rms_excursion_1"] == pytest.approx(res.rms["excursion_1"], rel=1e-6)
    # the text of 6.2.3: reducing the leading clearance (and raising the middle) stabilises, and raises the critical
    # speed (Figure 6.7)
    assert st.table[1]["damping_ratio"] > st.table[0]["damping_ratio"]
    assert st.table[1]["critical_speed_mph"] > st.table[0]["critical_speed_mph"]


def test_track_class_study_accelerations_and_ratios():
    st = S.track_class_study(HALF, 60.0, (6, 4), "heumann", "trapezoidal", "thesis", workers=1)
    refs = {c: statlin(HALF, profile="heumann", pdf="trapezoidal", speed_mph=60.0, track_class=c, grid="thesis")
            for c in (6, 4)}
    for row in st.table:
        r = refs[row["track_class"]]
        assert row["acceleration_rms_g_truck_1"] == pytest.approx(r.acceleration_rms_g["truck_1"], rel=1e-12)
    s4 = st.summary[1]
    expect = (refs[4].acceleration_rms_g["truck_1"] / refs[6].acceleration_rms_g["truck_1"]) ** 2
    assert s4["mean_square_ratio_truck_1"] == pytest.approx(expect)
    assert s4["A_ratio_to_class_6"] == pytest.approx(track_class(4).A_a / track_class(6).A_a)
    # the acceleration PSD integrates to the acceleration variance (one-sided, per Hz; thesis grid trapezoid)
    psd = st.curves["acceleration_psd_g"]["class 6"]
    f = np.asarray(psd["frequency_hz"])
    var = np.trapezoid(psd["truck_1"], f)
    assert np.sqrt(var) == pytest.approx(refs[6].acceleration_rms_g["truck_1"], rel=1e-9)


def test_breakout_and_hardening_are_sweeps_with_the_parameters():
    bo = S.breakout_study(HALF, SPEEDS, (1.0e4,), "heumann", "trapezoidal", 6, "thesis", workers=1)
    ref = stability_sweep(HALF, SPEEDS, profile="heumann", pdf="trapezoidal", grid="thesis",
                          parameters={"Tcp": 1.0e4})
    assert bo.summary[0]["critical_speed_mph"] == ref.critical_speed_mph
    hs = S.hardening_study(HALF, SPEEDS, (6,), "heumann", "trapezoidal", "thesis", workers=1)
    P = dict(zip(HALF.parameter_names, HALF.parameters()))
    lin = {f"kpsi2_{i}": P[f"kpsi1_{i}"] for i in (1, 2, 3)}
    ref = stability_sweep(HALF, SPEEDS, profile="heumann", pdf="trapezoidal", grid="thesis", parameters=lin)
    linear_row = next(s for s in hs.summary if s["spring"] == "linear")
    assert linear_row["critical_speed_mph"] == ref.critical_speed_mph


def test_half_vs_full_table_6_1_layout():
    st = S.half_vs_full(HALF, FULL, 70.0, "new_aar", "trapezoidal", 6, "thesis", workers=1)
    rh = statlin(HALF, profile="new_aar", pdf="trapezoidal", speed_mph=70.0, grid="thesis")
    rf = statlin(FULL, profile="new_aar", pdf="trapezoidal", speed_mph=70.0, grid="thesis")
    row = next(r for r in st.table if r["quantity"].startswith("lateral_stroke_1"))
    assert row["half"] == pytest.approx(rh.rms["lateral_stroke_1"], rel=1e-12)
    assert row["full_rear"] == pytest.approx(rf.rms["lateral_stroke_4"], rel=1e-12)
    assert row["difference_front_pct"] == pytest.approx(100 * (rf.rms["lateral_stroke_1"] / rh.rms["lateral_stroke_1"]
                                                               - 1))
    acc = next(r for r in st.table if r["quantity"].startswith("carbody"))
    assert acc["half"] == pytest.approx(rh.acceleration_rms_g["carbody"], rel=1e-12)
    assert len(st.table) == 8


def test_monte_carlo_rows_are_the_simulations_and_dask_matches_local():
    g = linear_geometry_table(HALF, 0.1, 2.5, 0.04)
    local = S.monte_carlo(HALF, g, (0, 1), 40.0, 6, duration_s=8.0, transient_s=2.0, workers=2)
    sim = simulate(HALF, g, 40.0, 6, 8.0, 1, save_every=1)
    start = int(round(2.0 / sim.inputs["dt"]))
    ref = trace_statistics(sim.z["excursion_1"][start:])
    row = next(r for r in local.table if r["seed"] == 1 and r["quantity"] == "excursion_1")
    assert row["rms"] == pytest.approx(ref.rms, rel=1e-12)
    spread = next(s for s in local.summary if s["quantity"] == "excursion_1")
    vals = [r["rms"] for r in local.table if r["quantity"] == "excursion_1"]
    assert spread["rms_std"] == pytest.approx(np.std(vals, ddof=1))
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        dask = S.monte_carlo(HALF, g, (0, 1), 40.0, 6, duration_s=8.0, transient_s=2.0, scheduler=c)
        prof_d = S.profile_comparison(HALF, SPEEDS, ("heumann", "new_aar"), "trapezoidal", 6, "thesis",
                                      scheduler=c)
    assert dask.table == local.table
    prof_l = S.profile_comparison(HALF, SPEEDS, ("heumann", "new_aar"), "trapezoidal", 6, "thesis", workers=2)
    assert prof_d.to_dict() == prof_l.to_dict()


def test_sl_vs_simulation_rows():
    g = linear_geometry_table(HALF, 0.1, 2.5, 0.04)
    st = S.sl_vs_simulation(HALF, g, 40.0, "heumann", ("gaussian",), 6, 8.0, (0,), transient_s=2.0, workers=1)
    ref = statlin(HALF, profile="heumann", pdf="gaussian", speed_mph=40.0, grid="thesis")
    row = st.table[0]
    assert row["gaussian_rms"] == pytest.approx(ref.rms[row["quantity"]], rel=1e-12)
    assert row["gaussian_difference_pct"] == pytest.approx(100 * (row["gaussian_rms"] / row["simulation_rms"] - 1))
    assert row["simulation_ci_low"] < row["simulation_rms"] < row["simulation_ci_high"]


def test_levels_study_against_direct_simulation_and_eigenvalues(tmp_path):
    st = S.levels_study("linear:0.05,0.6,0.012", ("thesis", "small_angle"), ("linear_kalker",), 40.0,
                        speeds_mph=[2.0, 6.0, 10.0, 14.0], duration_s=6.0, out=tmp_path, workers=1,
                        hunting_speeds_mph=[20.0, 60.0, 100.0], sl_speeds_mph=[30.0, 60.0, 90.0])
    small = load_model("sdp40_half_small_angle", folder=tmp_path)
    g = linear_geometry_table(small, 0.05, 0.6, 0.012)
    from scipy.optimize import brentq

    from railgen.solvers.stability.hunting import hunting_speed
    h = hunting_speed(small, g, [20.0, 60.0, 100.0])
    assert next(x for x in st.summary if x["level"] == "small_angle")["hunting_speed_mph"] == h.hunting_speed_mph
    sim = simulate(small, g, 40.0, 6, 6.0, 0, save_every=1)
    start = int(round(5.0 / sim.inputs["dt"]))
    row = next(r for r in st.table if r["level"] == "small_angle" and r["quantity"] == "excursion_1")
    assert row["rms"] == pytest.approx(trace_statistics(sim.z["excursion_1"][start:]).rms, rel=1e-9)
    s = next(x for x in st.summary if x["level"] == "small_angle")
    assert s["terms_not_in_thesis"] > 0
    # the SL of every level, by the element route on the same geometry, next to the simulation's rms
    direct = statlin(small, speed_mph=40.0, geometry=g, route="elements")
    assert s["sl_status"] == "stable" and row["sl_rms"] == pytest.approx(direct.rms["excursion_1"], rel=1e-9)
    assert s["sl_rms_excursion_1"] == row["sl_rms"]
    assert "sl_critical_speed_mph" in s
    crit = s["linear_critical_speed_mph"]
    assert crit is not None
    jac = small.rhs_jacobian()

    def rightmost(v):
        """Re of the rightmost eigenvalue of the Jacobian at rest at v mph, rigid-body zeros (|s| < 1e-6) left out."""
        A = np.array(jac(np.zeros(len(small.states)), np.zeros(6), small.parameters(), v * 17.6, g)[0])
        e = np.linalg.eigvals(A)
        return float(np.max(e[np.abs(e) > 1e-6].real))
    for v, sign in ((crit - 0.2, -1), (crit + 0.2, 1)):
        assert np.sign(rightmost(v)) == sign
    # the bracketing evidence, not the scan's ends (2 < crit < 14 holds for any answer the scan can give): the
    # study's real parts at the scanned speeds are the eigenvalues here; crit lies between the last scanned speed
    # with every mode damped and the first with one growing; and it is the root of the rightmost real part located
    # here by Brent's method to 1e-6 mph, within the study's tolerance (xtol 0.01 mph)
    scan = [2.0, 6.0, 10.0, 14.0]
    curve = st.curves["sweeps"]["small_angle"]
    assert list(curve["speeds_mph"]) == scan and curve["critical_speed_mph"] == crit
    reals = [rightmost(v) for v in scan]
    assert curve["max_real"] == pytest.approx(reals, rel=1e-9, abs=1e-12)
    k = next(i for i, r in enumerate(reals) if r >= 0)
    assert k > 0 and max(reals[:k]) < 0 and scan[k - 1] < crit < scan[k]
    assert crit == pytest.approx(brentq(rightmost, scan[k - 1], scan[k], xtol=1e-6), abs=0.02)


def test_run_cases_orders_results_and_rejects_bad_workers():
    assert run_cases(abs, [-3, 2, -1], workers=2) == [3, 2, 1]
    assert run_cases(abs, [], workers=2) == []
    with pytest.raises(ValueError, match="workers"):
        run_cases(abs, [1], workers=0)


def test_unreachable_scheduler_fails_fast():
    with pytest.raises(SchedulerError, match="cannot be reached"):
        run_cases(abs, [1], scheduler="tcp://127.0.0.1:9", timeout=2.0)


def test_cli_study_errors_and_json(tmp_path):
    r = _railgen("study", "no-such-study")
    assert r.returncode == 2 and "unknown study" in r.stderr and "speed-sweep" in r.stderr
    r = _railgen("study", "speed-sweep", "--speeds-mph", "60:50:5")
    assert r.returncode == 2 and "empty or invalid speed range" in r.stderr
    r = _railgen("study", "speed-sweep", "--speeds-mph", "50:70:10", "--scheduler", "tcp://127.0.0.1:9")
    assert r.returncode == 2 and "cannot be reached" in r.stderr
    r = _railgen("study", "clearances", "--speed-mph", "80", "--profile", "new_aar", "--thesis-grid", "--workers",
                 "1", "--json", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert len(d["table"]) == 7 and (tmp_path / "clearance_study.csv").exists()
    ref = statlin(HALF, profile="new_aar", pdf="trapezoidal", speed_mph=80.0, grid="thesis")
    assert d["table"][0]["least_damped_damping_ratio"] == pytest.approx(ref.least_damped["damping_ratio"],
                                                                        rel=1e-6)
    assert d["table"][0]["status"] == "stable" and d["table"][0]["critical_mode"].startswith("kinematic")
    assert "NaN" not in r.stdout


def test_figures_are_reproducible(tmp_path):
    st = S.speed_sweep(HALF, SPEEDS, "heumann", "trapezoidal", 6, "thesis", workers=1)
    a = st.plot(tmp_path / "a")
    b = st.plot(tmp_path / "b")
    assert {p.suffix for p in a} == {".png", ".svg"} and len(a) == 6
    for pa, pb in zip(a, b):
        assert pa.read_bytes() == pb.read_bytes(), pa.name


def test_reproduce_quick_writes_the_report(tmp_path):
    r = _railgen("reproduce", "--quick", "--out", str(tmp_path), "--workers", "1", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert len(d["figures"]) >= 8
    text = (tmp_path / "report.md").read_text()
    # the report's Table 5.1 row comes from the run: the same case solved here gives the same number
    ref = statlin(HALF, profile="heumann", pdf="gaussian", speed_mph=40.0, track_class=6, grid="thesis")
    row = next(c for c in d["comparisons"] if c["key"] == "table_5_1_gaussian_excursion_1")
    assert row["railgen"] == pytest.approx(ref.rms["excursion_1"], rel=1e-12)
    assert f"{ref.rms['excursion_1']:.5g}" in text
    for f in d["figures"]:
        assert (tmp_path / f).exists() or __import__("pathlib").Path(f).exists()


CLI_CASES = {
    "speed-sweep": ["--speeds-mph", "50:70:10"],
    "profiles": ["--speeds-mph", "80:100:10", "--profiles", "new_aar"],
    "track-classes": ["--speed-mph", "60", "--track-classes", "6,4"],
    "breakout": ["--speeds-mph", "50:70:10", "--torques", "1e4"],
    "hardening": ["--speeds-mph", "50:70:10", "--track-classes", "6"],
    "half-vs-full": ["--speed-mph", "70", "--profile", "new_aar"],
    "monte-carlo": ["--geometry", "linear:0.1,2.5,0.04", "--seeds", "0,1", "--duration", "6"],
    "sl-vs-simulation": ["--geometry", "linear:0.1,2.5,0.04", "--duration", "6", "--pdfs", "gaussian"],
    "hunting": ["--geometry", "heumann", "--speeds-mph", "30:50:20", "--rate", "1", "--settle", "5", "--no-refine"],
}


#: the studies without an SL take no frequency grid (an option a study does not use is an error)
NO_GRID = ("monte-carlo", "hunting")


@pytest.mark.parametrize("study", sorted(CLI_CASES))
def test_every_study_runs_from_the_cli(study, tmp_path):
    grid = [] if study in NO_GRID else ["--thesis-grid"]
    r = _railgen("study", study, *CLI_CASES[study], *grid, "--workers", "1", "--json",
                 "--out", str(tmp_path), "--plot", str(tmp_path / "fig"))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["table"] and "NaN" not in r.stdout
    assert (tmp_path / f"{d['name']}.csv").read_text().count("\n") == len(d["table"]) + 1
    assert any(str(w).endswith(".png") for w in d["written"])


def test_levels_study_from_the_cli(tmp_path):
    r = _railgen("study", "levels", "--levels", "thesis,small_angle", "--creep-laws", "linear_kalker",
                 "--duration", "6", "--speeds-mph", "2:14:4", "--models-dir", str(tmp_path), "--workers", "1",
                 "--no-sl", "--no-hunting", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert [s["level"] for s in d["summary"]] == ["thesis", "small_angle"]
    # the costly parts left out are left out, and said so: no SL, no disturbed runs
    assert d["inputs"]["sl"] is False and d["inputs"]["hunting"] is False
    assert all(s["hunting_speed_mph"] is None and "sl_status" not in s for s in d["summary"])
    assert any("not run" in n for n in d["notes"])
    assert all(s["linear_critical_speed_mph"] is not None for s in d["summary"])
    # the scans are options of this study; another study refuses them
    bad = _railgen("study", "speed-sweep", "--speeds-mph", "50:60:10", "--no-hunting")
    assert bad.returncode == 2 and "does not use --no-hunting" in bad.stderr


def test_sweep_study_as_an_xarray_grid_and_netcdf(tmp_path):
    import xarray as xr
    st = S.breakout_study(HALF, SPEEDS, (1.0e5, 1.0e4), "heumann", "trapezoidal", 6, "thesis", workers=1)
    ds = st.to_xarray()
    assert ds["damping_ratio"].shape == (2, 3)
    row = next(r for r in st.table if r["case"] == "T = 10000 lb-in" and r["speed_mph"] == 50.0)
    assert float(ds["damping_ratio"].sel(case="T = 10000 lb-in", speed_mph=50.0)) == row["damping_ratio"]
    back = xr.open_dataset(st.to_netcdf(tmp_path / "b.nc"))
    assert np.allclose(back["damping_ratio"].values, ds["damping_ratio"].values, equal_nan=True)
    back.close()


def test_plot_option_of_the_analysis_commands(tmp_path):
    for args, stem in ((["stability", "--speeds-mph", "50:70:10", "--thesis-grid"], "root_locus"),
                       (["statlin", "--speed-mph", "40", "--thesis-grid"], "statlin_psd"),
                       (["simulate", "--speed-mph", "40", "--profile", "heumann", "--duration", "6",
                         "--transient", "1"], "simulation_pdf")):
        r = _railgen(*args, "--plot", str(tmp_path))
        assert r.returncode == 0, r.stderr
        assert (tmp_path / f"{stem}.png").stat().st_size > 1000 and (tmp_path / f"{stem}.svg").exists()
    # the stability figures: the tracked modes through zero and the rms of every input along the branch
    for stem in ("tracked_modes", "sl_branch_excursion", "sl_branch_lateral_stroke", "sl_branch_yaw_stroke",
                 "sl_branch_bolster_yaw_rate"):
        assert (tmp_path / f"{stem}.png").stat().st_size > 1000
