"""The critical speed wherever the SL branch loses its stability (railgen.solvers.stability.sweep).

Wherever the branch goes from stable to unstable there is a critical speed: the first loss of stability, located by
root finding on the rightmost eigenvalue's real part (a crossing) or at a fold whose jump lands on an unstable
solution, whatever the tracked modes' labels do.  Checked on the case that once reported none (the linear yaw
spring on class 4 track of the hardening study, a fold whose landing Newton lost), on a synthetic branch whose two
modes swap order at the crossing (the exact crossing is known), and on the summary of every study with an SL branch.
"""
from __future__ import annotations

import numpy as np
import pytest

from railgen.models import load_model
from railgen.solvers.stability import sweep as SW
from railgen.solvers.sl.continuation import BranchPoint
from railgen.solvers.modes import track_modes

HALF = load_model("sdp40_half_thesis")
SPEEDS = list(np.arange(50.0, 130.1, 5.0))


def _linear_yaw_springs(model):
    P = dict(zip(model.parameter_names, model.parameters()))
    return {i["parameters"]["stiffness_outside"]: float(P[i["parameters"]["stiffness"]])
            for i in model.manifest["nonlinear_elements"].values() if i["kind"] == "hardening_spring"}


def _first_loss(speeds, status):
    """(last stable speed before the first unstable one, first unstable speed) of a first-passage status list."""
    seen_stable = None
    for v, s in zip(speeds, status):
        if s == "stable":
            seen_stable = v
        elif s == "unstable" and seen_stable is not None:
            return seen_stable, v
    return None


def assert_critical_wherever_lost(speeds, status, critical_speed, where=""):
    loss = _first_loss(speeds, status)
    if loss is None:
        return False
    assert critical_speed is not None, f"{where}: stable at {loss[0]} mph, unstable at {loss[1]} mph, no critical speed"
    assert critical_speed <= loss[1] + 1e-9, (where, critical_speed, loss)
    return True


def test_linear_yaw_spring_on_class_4_track_has_its_critical_speed():
    """stable at 80 mph, unstable at 85: the stable branch folds at 83.77 mph and the solution jumps to the
    unstable one (the landing solved on the branch itself where Newton from an interpolated guess fails)."""
    sw = SW.stability_sweep(HALF, SPEEDS, gains="new_aar", pdf="trapezoidal", track_class=4,
                            parameters=_linear_yaw_springs(HALF))
    k80, k85 = SPEEDS.index(80.0), SPEEDS.index(85.0)
    assert sw.status[k80] == "stable" and sw.status[k85] == "unstable"
    c = sw.critical
    assert c is not None and 80.0 < sw.critical_speed_mph < 85.0
    assert c["kind"] == "fold" and c["mode"] == "kinematic_truck_1"
    assert c["jump_to"]["status"] == "unstable" and c["jump_to"]["real"] > 0
    lo, hi = c["hysteresis_mph"]
    assert lo < hi == pytest.approx(sw.critical_speed_mph)
    # the fold is where the branch's speed turns: the neighbouring branch points are below it
    b = sw.branch
    k = int(np.argmin(np.abs(np.array(b["speed_mph"]) - sw.critical_speed_mph)))
    assert max(b["speed_mph"][k - 1], b["speed_mph"][k + 1]) <= sw.critical_speed_mph + 1e-6


class _SyntheticBranch:
    """Two oscillatory modes, eigenvalues linear in the speed between two branch points: mode A (shape [1, 0])
    crosses zero at 85 mph, mode B (shape [0, 1]) stays damped."""

    jumps: list = []

    def __init__(self):
        self.points = [self._point(80.0, 0.0, "speed"), self._point(90.0, 1.0, "speed")]

    @staticmethod
    def _eigs(v):
        A = 0.02 * (v - 85.0) + 20.0j
        B = -0.30 + 0.01 * (v - 80.0) + 25.0j
        return np.array([A, np.conj(A), B, np.conj(B)])

    def _point(self, v, s, kind="step"):
        shapes = np.array([[1, 1, 0, 0], [0, 0, 1, 1]], dtype=complex)
        return BranchPoint(speed_mph=v, sigma=np.ones(1), arclength=s, tangent_speed=1.0,
                           eigenvalues=self._eigs(v), shapes=shapes, kind=kind)

    def point_between(self, k, s):
        return self._point(80.0 + 10.0 * s, s)


@pytest.mark.parametrize("swapped", [False, True])
def test_crossing_is_found_when_the_tracked_modes_swap_order(swapped):
    br = _SyntheticBranch()
    eigs = [p.eigenvalues for p in br.points]
    order = track_modes(eigs, [p.shapes for p in br.points])
    if swapped:                                # the tracking exchanged the two modes at the second point
        order = order.copy()
        order[1] = order[1][[2, 3, 0, 1]]
    labels = ["kinematic_truck_1", "kinematic_truck_1_conj", "carbody_lateral", "carbody_lateral_conj"]
    lam = np.array([eigs[k][order[k]] for k in range(2)])
    c = SW._critical(br, br.points, lam, order, labels, 1e-6)
    assert c is not None and c["kind"] == "crossing"
    assert c["speed_mph"] == pytest.approx(85.0, abs=1e-5)
    assert c["mode"] == "kinematic_truck_1"
    assert c["frequency_hz"] == pytest.approx(20.0 / (2 * np.pi), rel=1e-9)


def test_every_sweep_study_reports_a_critical_speed_where_its_branch_loses_stability():
    """Each study's summary row has a critical speed wherever its rows go from stable to unstable; at least one
    case of each study does lose its stability in the range (so the check is not empty)."""
    from railgen import studies as S
    speeds = list(np.arange(50.0, 130.1, 10.0))
    runs = {
        "speed_sweep": S.speed_sweep(HALF, speeds, "heumann", "trapezoidal", 6, "thesis", workers=1),
        "profiles": S.profile_comparison(HALF, speeds, ("new_aar", "heumann"), "trapezoidal", 6, "thesis",
                                         workers=1),
        "breakout": S.breakout_study(HALF, speeds, (1.0e5, 1.0e4), "heumann", "trapezoidal", 6, "thesis",
                                     workers=1),
        "hardening": S.hardening_study(HALF, list(np.arange(50.0, 130.1, 5.0)), (6, 4), "new_aar", "trapezoidal",
                                       "thesis", workers=1),
    }
    for name, st in runs.items():
        lost = 0
        for row in st.summary:
            rows = sorted((r for r in st.table if r["case"] == row["case"]), key=lambda r: r["speed_mph"])
            lost += assert_critical_wherever_lost([r["speed_mph"] for r in rows], [r["status"] for r in rows],
                                                  row["critical_speed_mph"], f"{name}: {row['case']}")
        assert lost >= 1, f"{name}: no case loses its stability in the range; the check would be empty"


def test_the_clearance_cases_report_their_critical_speeds():
    """Table 6.2's cases are branches in speed too; each case that is unstable somewhere on its branch has a
    critical speed."""
    from railgen import studies as S
    speeds = list(np.arange(50.0, 130.1, 10.0)) + [80.0]
    st = S.clearance_study(HALF, 80.0, {1: (1.0, 1.0, 1.0), 7: (0.5, 1.5, 0.5)}, speeds_mph=sorted(set(speeds)),
                           workers=1)
    for row in st.summary:
        assert row["critical_speed_mph"] is not None and 50.0 < row["critical_speed_mph"] <= 130.0, row
