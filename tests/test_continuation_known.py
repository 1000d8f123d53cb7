"""Continuation of fixed-point branches on problems with known answers (railgen.solvers.sl.continuation and the
critical speed of railgen.solvers.stability.sweep), independent of any vehicle.

A one-dimensional fixed-point problem sigma = S(sigma; V), with x = log sigma and F(x, V) = log S - x written so
that its fixed points lie on a chosen curve V = g(x) (F = (V - g(x)) / c):

* an S-shaped branch, g = 80 + 5 (t^3 - 3 t), t = x - x0: folds where g' = 0, at t = -1 (V = 90 mph, the speed
  turns back) and t = 1 (V = 70 mph, turns forward); past the upper fold the vehicle jumps to where the upper part
  reaches 90 mph again, t^3 - 3 t = 2, t = 2 exactly ((t - 2)(t + 1)^2 = 0).  The equivalent system's eigenvalues
  are 0.1 t +- 10 i: the lower part (t < -1) stable, the upper (t > 1) unstable, so the critical speed is the
  fold's, 90 mph, with the hysteresis interval [70, 90] mph and the jump landing at t = 2 with real part 0.2.
* a closed loop, ((V - 60) / 30)^2 + t^2 = 1: the branch from 40 mph runs up its lower half to the fold at 90 mph,
  back along the upper half to the fold at 30 mph and round to where it started; no fixed point exists above
  90 mph, so the follower must stop (not circle until its point budget) and say so.
"""
from __future__ import annotations

import numpy as np
import pytest

from railgen.solvers.stability import sweep as SW
from railgen.solvers.sl.continuation import BranchEnd, follow_branch

X0 = np.log(0.1)


class _Curve:
    """A fixed-point problem of one unknown whose fixed points are the curve h(t, V) = 0, in the interface the
    continuation uses (``computed_sigma``, ``log_jacobian``, ``with_speed``, the equivalent modes)."""

    scheme = "newton"
    coordinate_names = ["y"]
    coordinate_roles = None
    z_names = ["z"]

    def __init__(self, kind, speed_mph, t_start):
        self.kind, self.speed_mph, self.t_start = kind, float(speed_mph), t_start

    def with_speed(self, speed_mph):
        return _Curve(self.kind, speed_mph, self.t_start)

    def initial_sigma(self):
        return np.array([np.exp(X0 + self.t_start)])

    def _F(self, t):
        v = self.speed_mph
        if self.kind == "s":
            return (v - 80.0 - 5.0 * (t**3 - 3 * t)) / 100.0, -15.0 * (t**2 - 1) / 100.0
        # the loop, written as F = 0 on the circle with the lower half attracting the plain iteration
        return (((v - 60.0) / 30.0)**2 + t**2 - 1.0) / 4.0, 2 * t / 4.0

    def computed_sigma(self, sigma):
        t = np.log(np.asarray(sigma, float)) - X0
        return np.asarray(sigma, float) * np.exp(self._F(t[0])[0])

    def log_jacobian(self, x, side=0):
        F, dF = self._F(float(np.asarray(x)[0]) - X0)
        return np.array([F]), np.array([[dF]])

    def gains(self, sigma):
        return np.log(np.asarray(sigma, float)) - X0

    def equivalent_modes(self, gains):
        re = 0.1 * float(gains[0])
        return {"eigenvalues": np.array([re + 10j, re - 10j]), "shapes": np.ones((1, 2), dtype=complex),
                "mass": np.eye(1)}

    def result(self, fp, branch=None):
        return fp


def test_s_shaped_branch_folds_jump_and_hysteresis_are_exact():
    speeds = [30.0, 50.0, 70.0, 85.0, 95.0, 100.0]
    case = _Curve("s", 30.0, -2.6)
    br = follow_branch(case, speeds)
    assert br.end == BranchEnd.REACHED
    # first passage: the lower part up to the fold, then the upper part (the roots of g(t) = V)
    for v in speeds:
        t = np.log(br.solutions[v].sigma[0]) - X0
        assert 80 + 5 * (t**3 - 3 * t) == pytest.approx(v, abs=1e-7)
        assert (t < -1) if v < 90 else (t > 2)
    folds = sorted((f.speed_mph, f.turns, f.stable) for f in br.folds)
    assert [f[1] for f in folds] == ["forward", "back"]
    assert folds[0][0] == pytest.approx(70.0, abs=2e-3) and folds[1][0] == pytest.approx(90.0, abs=2e-3)
    assert folds[1][2] and not folds[0][2]                  # the upper fold on the stable part, the lower not
    assert br.refine_fold(next(k for k, p in enumerate(br.points) if p.kind == "fold" and p.speed_mph > 80)
                          ).speed_mph == pytest.approx(90.0, abs=1e-6)

    sw = SW._analyse_branch(case, br, speeds, {"model": "synthetic"}, 1e-6)
    c = sw.critical
    assert c["kind"] == "fold" and sw.critical_speed_mph == pytest.approx(90.0, abs=1e-6)
    assert c["jump_to"]["status"] == "unstable"
    assert c["jump_to"]["real"] == pytest.approx(0.2, abs=1e-6)         # lands at t = 2
    assert c["hysteresis_mph"][0] == pytest.approx(70.0, abs=2e-3)
    assert c["hysteresis_mph"][1] == pytest.approx(90.0, abs=1e-6)
    assert sw.status == ["stable", "stable", "stable", "stable", "unstable", "unstable"]


def test_closed_loop_is_followed_round_once_and_reported():
    speeds = [40.0, 50.0, 70.0, 80.0, 90.0, 100.0]
    case = _Curve("loop", 40.0, -0.7)
    br = follow_branch(case, speeds)
    for v in (40.0, 50.0, 70.0, 80.0):
        t = np.log(br.solutions[v].sigma[0]) - X0
        assert t == pytest.approx(-np.sqrt(1 - ((v - 60) / 30)**2), abs=1e-7)     # the lower half, first passage
    folds = sorted(f.speed_mph for f in br.folds)
    assert folds[0] == pytest.approx(30.0, abs=2e-3) and folds[-1] == pytest.approx(90.0, abs=2e-3)
    assert br.end != BranchEnd.REACHED and br.end != BranchEnd.MAX_POINTS
    assert len(br.points) < 500
    assert br.solutions.get(100.0) is None or not br.solutions[100.0].converged
    assert "clos" in br.message or any("closed curve" in n for n in br.notes)
