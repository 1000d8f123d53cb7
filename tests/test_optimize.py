"""Suspension design optimization with the exact gradients of the SL fixed point (issue 13): the three axle
clearances at a fixed total (the seed's Case 7 idea, Table 6.2) for the highest critical speed, from two starts,
against a brute-force grid of located crossings."""
import numpy as np
import pytest

from railgen.cli import main
from railgen.models import load_model
from railgen.solvers.design.optimize import OptimizationStatus, OutputConstraint, optimize
from railgen.solvers.stability.sweep import stability_sweep

MODEL = load_model("sdp40_half_thesis")
CLEARANCES = ["delta_y_1", "delta_y_2", "delta_y_3"]
BOUNDS = [(0.05, 0.40)] * 3
SPEEDS = np.arange(40.0, 111.0, 10.0)
TOTAL = 3 * 0.18756                   # the SDP40's three clearances (Appendix C)


def test_three_clearances_at_a_fixed_total_from_two_starts_and_a_grid():
    """From the nominal clearances and from (0.12, 0.25, rest), SLSQP converges at the fixed total, better than
    where it started.  The critical speed over the clearances has two local optima, mirrored between the leading
    and trailing axles (the truck is not symmetric fore and aft): from the nominal start (0.113, 0.40, 0.05) in at
    74.26 mph, from the other (0.05, 0.40, 0.113) in at 74.63 mph.  Each optimum's critical speed is the one the
    stability sweep locates there (the polish stays on the sweep's crossing), and a grid of spacing 0.07 in over
    the same bounds and total, each point's critical speed located by the sweep, has no point above the better
    optimum and its best point within one spacing of it.

    Both optima are checked: each is a corner of the feasible set (delta_y_2 at its upper bound, the leading or the
    trailing clearance at its lower bound, the other the rest of the total), the two are mirror images (the
    clearances of axles 1 and 3 swapped, and so the active bounds) to 1e-6 in (SLSQP's and the active constraints'
    tolerance; measured 1e-14 in), and each is a local optimum: a step of 0.01 in along either edge of the feasible
    set from the corner (the two directions that span every feasible direction there, keeping the total), its
    critical speed located by the sweep, does not raise the critical speed by more than 1e-3 mph (the sweep's
    agreement with the optimizer's objective, asserted above).  Measured: the steps lower it by 0.037 and 0.316 mph
    (nominal start's optimum), 0.120 and 0.558 mph (the other)."""
    runs = [optimize(MODEL, CLEARANCES, BOUNDS, speeds_mph=SPEEDS, fixed_sum=True, start=start)
            for start in (None, [0.12, 0.25, TOTAL - 0.37])]
    for r in runs:
        assert r.status == OptimizationStatus.CONVERGED, r.message
        assert sum(r.optimum.values()) == pytest.approx(TOTAL, rel=1e-9)
        assert "fixed_sum" in r.active_constraints
        assert r.objective > r.history[0]["objective"]           # better than where it started
        at = stability_sweep(MODEL, SPEEDS, parameters=r.optimum)
        assert at.critical_speed_mph == pytest.approx(r.objective, abs=1e-3)
    a = max(runs, key=lambda r: r.objective)
    assert a.optimum["delta_y_2"] == pytest.approx(0.40, abs=1e-6)
    # the second optimum: the two are mirror images, leading and trailing clearances swapped
    nominal, other = runs
    mirrored = {"delta_y_1": "delta_y_3", "delta_y_2": "delta_y_2", "delta_y_3": "delta_y_1"}
    for p, q in mirrored.items():
        assert nominal.optimum[p] == pytest.approx(other.optimum[q], abs=1e-6), (p, nominal.optimum, other.optimum)
    assert nominal.optimum["delta_y_3"] == pytest.approx(BOUNDS[2][0], abs=1e-6)
    assert nominal.optimum["delta_y_2"] == pytest.approx(BOUNDS[1][1], abs=1e-6)
    bounds_of = lambda r: sorted(c.replace("delta_y_", "") for c in r.active_constraints if "bound" in c)  # noqa: E731
    assert bounds_of(nominal) == ["2 upper bound", "3 lower bound"], nominal.active_constraints
    assert bounds_of(other) == ["1 lower bound", "2 upper bound"], other.active_constraints
    # each is a local optimum: the two edges of the feasible set from its corner, 0.01 in, at the same total
    for r, edges in ((nominal, ([-1.0, 0.0, 1.0], [1.0, -1.0, 0.0])), (other, ([1.0, 0.0, -1.0], [0.0, -1.0, 1.0]))):
        x = np.array([r.optimum[p] for p in CLEARANCES])
        for edge in edges:
            y = x + 0.01 * np.array(edge)
            assert all(lo <= v <= hi for v, (lo, hi) in zip(y, BOUNDS)) and y.sum() == pytest.approx(TOTAL)
            v = stability_sweep(MODEL, SPEEDS, parameters=dict(zip(CLEARANCES, y))).critical_speed_mph
            assert v is not None and v <= r.objective + 1e-3, (dict(zip(CLEARANCES, y)), v, r.objective)
    grid = np.round(np.arange(0.05, 0.4001, 0.07), 10)
    best = (-np.inf, None)
    for d1 in grid:
        for d2 in grid:
            d3 = TOTAL - d1 - d2
            if not 0.05 <= d3 <= 0.40:
                continue
            sw = stability_sweep(MODEL, SPEEDS, parameters={"delta_y_1": d1, "delta_y_2": d2, "delta_y_3": d3})
            v = sw.critical_speed_mph
            assert v is not None and v <= a.objective + 1e-3, (d1, d2, v)
            if v > best[0]:
                best = (v, (d1, d2, d3))
    assert max(abs(x - a.optimum[p]) for x, p in zip(best[1], CLEARANCES)) <= 0.07 + 1e-9


def test_an_output_constraint_holds_at_the_optimum(capsys):
    """Maximize the critical speed over the leading axle's clearance with its lateral stroke rms at 60 mph at most
    its clearance: the optimum meets the constraint (active or not), and the CLI prints it."""
    r = optimize(MODEL, ["delta_y_1"], [(0.05, 0.4)], speeds_mph=SPEEDS, speed_mph=60.0,
                 constraints=[OutputConstraint("rms:lateral_stroke_1", "<=", 1.0, "delta_y_1")])
    assert r.converged
    stroke = r.history[-1]["rms:lateral_stroke_1 <= 1 delta_y_1"]
    assert stroke <= r.optimum["delta_y_1"] * (1 + 1e-6)
    assert main(["optimize", "--params", "delta_y_1", "--bounds", "0.05:0.4", "--speeds-mph", "40:110:10"]) == 0
    out = capsys.readouterr().out
    assert "converged" in out and "delta_y_1" in out


def test_bad_optimization_input_is_a_clear_error():
    with pytest.raises(ValueError, match="no parameter 'nope'"):
        optimize(MODEL, ["nope"], [(0, 1)], speeds_mph=SPEEDS)
    with pytest.raises(ValueError, match="outside the bounds"):
        optimize(MODEL, ["delta_y_1"], [(0.3, 0.4)], speeds_mph=SPEEDS)
    with pytest.raises(ValueError, match="speeds_mph"):
        optimize(MODEL, ["delta_y_1"], [(0.05, 0.4)])


def test_weighted_rms_over_two_speeds_against_a_scan():
    """Minimize the carbody's lateral acceleration plus the leading lateral stroke at 40 and 60 mph over the
    secondary lateral damping: SLSQP's optimum (exact gradients of both outputs at both speeds) against a scan of
    the same objective over the bounds, within the scan's spacing."""
    c0 = dict(zip(MODEL.parameter_names, MODEL.parameters()))["csy"]
    bounds = [(0.25 * c0, 4.0 * c0)]
    weights = {"acceleration_rms_g:carbody": 1.0, "lateral_stroke_1": 1.0}
    r = optimize(MODEL, ["csy"], bounds, objective="rms", speed_mph=[40.0, 60.0], rms_weights=weights)
    assert r.converged, r.message
    from railgen.solvers.sl.statlin import statlin

    def objective(c):
        total = 0.0
        for V in (40.0, 60.0):
            ref = statlin(MODEL, speed_mph=V)
            res = statlin(MODEL, speed_mph=V, parameters={"csy": c})
            total += res.acceleration_rms_g["carbody"] / ref.acceleration_rms_g["carbody"]
            total += res.rms["lateral_stroke_1"] / ref.rms["lateral_stroke_1"]
        return total
    scan = np.linspace(*bounds[0], 16)
    values = [objective(c) for c in scan]
    best = scan[int(np.argmin(values))]
    assert abs(r.optimum["csy"] - best) <= scan[1] - scan[0]
    assert r.objective <= min(values) + 1e-9
