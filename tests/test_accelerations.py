"""Truck and carbody lateral acceleration rms: the statistical linearization against the simulation (issue 10).

The simulation is the independent reference: the nonlinear model on the recovered Heumann geometry, class 6, 100 s
after a 5 s transient per seed (seeds 0-5 half, 0-3 full carbody), the accelerations of the SL's points (y_t'' of
each truck frame's and y_c'' of the carbody's centre of mass) from the rhs at the simulated states, restricted to
the SL's band (the thesis grid's 0.4-10 Hz), with their 90 % batch-means interval.  The SL runs on the describing
functions of the same geometry.  Where the SL lies inside the interval the test says so; where it does not, it
asserts the measured relation (below or above) and the relation that explains it (docs/accelerations.md):

* ``harmonics``: the simulated response above the SL's own band edge f_sl (99 % of the SL's mean square lies
  below it) accounts for the SL's deficit, sqrt(SL^2 + sim_above^2) >= the interval's lower end;
* ``fundamental_low``: the SL is below the simulation's interval within its own band too (the Gaussian SL's known
  underestimate at 60 mph);
* ``sway_high``: the SL is above the simulation's interval in the carbody sway band, 0.4-1 Hz.

The helpers are those of ``docs/scripts/accelerations.py`` (the script that prints the tables of the docs).
"""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from railgen.models import load_model
from railgen.solvers.simulation.simulate import simulate
from railgen.studies.specs import geometry_from_spec
from railgen.solvers.simulation.statistics import remove_transient

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("accelerations")

_spec = importlib.util.spec_from_file_location(
    "railgen_docs_accelerations", Path(__file__).resolve().parents[1] / "docs" / "scripts" / "accelerations.py")
acc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(acc)

HALF, FULL = "sdp40_half_thesis", "sdp40_full_thesis"
SEEDS = {HALF: list(range(6)), FULL: list(range(4))}
SPEEDS = (40.0, 60.0)

# the measured verdict over 0.4-10 Hz and the relation that explains a difference, per (model, mph, point, pdf);
# the same with seeds 6-11 and 12-17 (half) and 4-7 (full), but for two explanations marked in the docs
EXPECTED = {
    (HALF, 40, "truck_1", "gaussian"): ("below", "harmonics"),
    (HALF, 40, "truck_1", "trapezoidal"): ("inside", None),
    (HALF, 40, "carbody", "gaussian"): ("above", "sway_high"),
    (HALF, 40, "carbody", "trapezoidal"): ("above", "sway_high"),
    (HALF, 60, "truck_1", "gaussian"): ("below", "fundamental_low"),
    (HALF, 60, "truck_1", "trapezoidal"): ("below", "fundamental_low"),
    (HALF, 60, "carbody", "gaussian"): ("below", "fundamental_low"),
    (HALF, 60, "carbody", "trapezoidal"): ("inside", None),
    **{(FULL, 40, k, p): ("below", "harmonics") for k in ("truck_1", "truck_2") for p in ("gaussian", "trapezoidal")},
    (FULL, 40, "carbody", "gaussian"): ("below", "harmonics_or_fundamental_low"),
    (FULL, 40, "carbody", "trapezoidal"): ("below", "harmonics"),
    **{(FULL, 60, k, "gaussian"): ("below", "fundamental_low") for k in ("truck_1", "truck_2", "carbody")},
    **{(FULL, 60, k, "trapezoidal"): ("below", "harmonics") for k in ("truck_1", "truck_2", "carbody")},
}


@pytest.fixture(scope="module")
def heumann():
    out = {}
    for name in (HALF, FULL):
        model = load_model(name)
        out[name] = (model, geometry_from_spec(model, "heumann")[0])
    return out


@pytest.fixture(scope="module")
def comparisons(heumann):
    rows = {}
    for name, (model, table) in heumann.items():
        for v in SPEEDS:
            # solved directly at the speed: the same fixed point as statlin's branch from 30 mph (the docs script
            # prints the difference with --branch)
            sl = acc.sl_results(model, table, v, grid="thesis", start_mph=None)
            for r in acc.compare(model, table, v, SEEDS[name], sl=sl):
                rows[(name, int(v), r["point"], r["pdf"])] = r
    return rows


def test_acceleration_rows_of_the_rhs_read_only_the_state(heumann):
    """rhs(x, 0, p) is the acceleration of the simulated state x: the rows of y_t'' and y_c'' read neither the
    track input nor the centreplate friction (whose stick/slip the simulation imposes outside the rhs)."""
    for model, _ in heumann.values():
        assert acc.acceleration_rows_are_state_only(model)


def test_rhs_acceleration_is_the_derivative_of_the_simulated_velocity(heumann, comparisons):
    """The in-band rms of the rhs acceleration equals that of the central difference of the simulated velocity
    (every 0.002 s step saved; in-band its attenuation sin(wh)/(wh) is at most 0.3 % at 10 Hz) to a tenth of the
    relative 90 % half-width of the comparison's interval: the evaluation adds nothing to the uncertainty."""
    model, table = heumann[HALF]
    sim = simulate(model, table, speed_mph=60.0, track=6, duration_s=25.0, seed=0, save_every=1)
    h = sim.t[1] - sim.t[0]
    a = acc.simulated_accelerations(model, sim, table)
    for k, i in acc.acceleration_points(model).items():
        x = remove_transient(sim.t, a[k], 5.0)[1][1:-1]
        v = remove_transient(sim.t, sim.states[:, i], 5.0)[1]
        d = (v[2:] - v[:-2]) / (2 * h) / acc.G
        rms_a, rms_d = (np.std(acc.band_limited(y, 1 / h, acc.THESIS_BAND)) for y in (x, d))
        lo, hi = comparisons[(HALF, 60, k, "trapezoidal")]["ci"]
        tolerance = (hi - lo) / (hi + lo) / 10
        assert abs(rms_d / rms_a - 1) < tolerance, (k, rms_d, rms_a, tolerance)


def test_every_case_is_compared(comparisons):
    assert set(comparisons) == set(EXPECTED)


@pytest.mark.parametrize("case", sorted(EXPECTED), ids=["-".join(map(str, c)).replace("sdp40_", "")
                                                          for c in sorted(EXPECTED)])
def test_sl_acceleration_against_the_simulation(comparisons, case):
    r = comparisons[case]
    verdict, relation = EXPECTED[case]
    lo, hi = r["ci"]
    detail = {k: r[k] for k in ("sl", "simulation", "ci", "f_sl_hz", "sl_below_f_sl", "ci_below_f_sl",
                                "simulation_above_f_sl", "sl_sway", "ci_sway")}
    if verdict == "inside":
        assert lo <= r["sl"] <= hi, detail
        return
    assert (r["sl"] < lo) if verdict == "below" else (r["sl"] > hi), detail
    assert r["verdict"] == verdict
    ok = any(r[name] for name in relation.split("_or_")) if "_or_" in relation else r[relation]
    assert ok, (relation, detail)


def test_the_simulated_response_above_the_sl_band_is_the_dead_band(heumann, comparisons):
    """With the primary lateral dead band closed (clearance 1e-4 in: a linear spring), the half carbody's simulated
    truck acceleration above the SL's band edge is a small part (intervals disjoint from the open dead band's) and
    both SL densities fall inside the simulation's interval for the truck and the carbody at 40 mph: the
    differences of the reference case come from the dead band, which one equivalent stiffness cannot represent."""
    model, table = heumann[HALF]
    closed = {f"delta_y_{i}": 1e-4 for i in (1, 2, 3)}
    runs = acc.simulation_runs(model, table, 40.0, SEEDS[HALF][:4], parameters=closed)
    sl = {}
    for pdf in ("gaussian", "trapezoidal"):
        r = acc.statlin(model, profile="heumann", pdf=pdf, speed_mph=40.0, track_class=6, grid="thesis",
                        geometry=table, parameters=closed, start_mph=None)
        assert r.converged and r.stable, r.message
        sl[pdf] = r
    rows = {(r["point"], r["pdf"]): r for r in acc.compare(model, table, 40.0, None, runs=runs, sl=sl)}
    for (point, pdf), r in rows.items():
        assert r["ci"][0] <= r["sl"] <= r["ci"][1], (point, pdf, r["sl"], r["simulation"], r["ci"])
    open_, shut = comparisons[(HALF, 40, "truck_1", "trapezoidal")], rows[("truck_1", "trapezoidal")]
    assert open_["ci_above_f_sl"][0] > shut["ci_above_f_sl"][1], (open_["ci_above_f_sl"], shut["ci_above_f_sl"])
