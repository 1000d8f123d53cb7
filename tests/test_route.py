"""The track's curvature and cant along a route (issue 25's input): clothoids, continuity, DYTSI's curve."""
import math
import re
from pathlib import Path

import numpy as np
import pytest

from railgen.solvers.simulation.route import (Route, Segment, balance_speed, cant_angle, curve_route,
                                              unbalanced_acceleration)
from railgen.units import G_IN_S2

IN_PER_M = 1 / 0.0254
DYTSI_CURVE = Path(__file__).parent / "data" / "dytsi" / "inputBifurcation-Cooperrider-1600m.xml"


def _xml_value(text, block):
    return float(re.search(rf"<{block}[^>]*>\s*<StartValue>([^<]+)</StartValue>", text).group(1))


def test_dytsi_curve_cant_is_110_mm_over_1500_mm():
    """DYTSI's R = 1600 m curve (its input file, copied from the peer code) has phi_se = 0.073399221302151 rad:
    asin(110 mm / 1500 mm) to the file's 15 digits."""
    text = DYTSI_CURVE.read_text()
    assert _xml_value(text, "RadiusRange") == 1600.0
    assert cant_angle(110.0, 1500.0) == pytest.approx(_xml_value(text, "Phi_seRange"), rel=1e-14)


def test_a_curve_route_is_clothoids_about_a_circular_curve():
    """Curvature and cant rise linearly along the entry transition (a clothoid), are 1/R and phi_se on the curve,
    fall linearly on the exit and vanish on the straights; their rates are the ramps' slopes; run in time at V, the
    rates are V times those along s."""
    R, phi = 1600 * IN_PER_M, cant_angle(110.0, 1500.0)
    Lt, Lc, Ls = 100 * IN_PER_M, 300 * IN_PER_M, 50 * IN_PER_M
    r = curve_route(R, phi, Lt, Lc, Ls)
    assert r.length == pytest.approx(2 * Ls + 2 * Lt + Lc, rel=1e-15)
    s = np.array([0.0, Ls / 2, Ls + Lt / 4, Ls + Lt / 2, Ls + Lt + Lc / 2, Ls + 1.5 * Lt + Lc, r.length])
    got = r.at(s)
    expected_kappa = np.array([0, 0, 0.25, 0.5, 1.0, 0.5, 0]) / R
    np.testing.assert_allclose(got["curvature"], expected_kappa, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(got["cant"], expected_kappa * R * phi, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got["curvature_rate"][2:4], 1 / (R * Lt), rtol=1e-12)
    assert got["curvature_rate"][4] == 0 and got["curvature_rate"][5] == pytest.approx(-1 / (R * Lt), rel=1e-12)
    V = 80 * IN_PER_M / 3.6 * 1.0                  # 80 km/h in in/s
    t = s[3] / V
    assert r.in_time(V, t)["curvature_rate"] == pytest.approx(V / (R * Lt), rel=1e-12)
    # a curve towards -y: the curvature changes sign, the cant is given for its outside as well
    assert curve_route(-R, -phi, Lt, Lc).at(Lt + Lc / 2)["curvature"] == pytest.approx(-1 / R, rel=1e-15)


def test_unbalanced_acceleration_vanishes_at_the_balance_speed():
    """V^2 kappa - g phi_se is zero at V = sqrt(g phi / kappa), and at 1.2 times that speed it is 0.44 g phi."""
    kappa, phi = 1 / (1600 * IN_PER_M), cant_angle(110.0, 1500.0)
    V = balance_speed(kappa, phi, G_IN_S2)
    assert unbalanced_acceleration(V, kappa, phi, G_IN_S2) == pytest.approx(0.0, abs=1e-9 * G_IN_S2)
    assert unbalanced_acceleration(1.2 * V, kappa, phi, G_IN_S2) == pytest.approx(0.44 * G_IN_S2 * phi, rel=1e-12)
    assert V * 0.0254 * 3.6 == pytest.approx(math.sqrt(9.80665 * phi * 1600) * 3.6, rel=1e-3)   # about 123 km/h


@pytest.mark.parametrize("segments, words", [
    ((), "at least one segment"),
    ((Segment("spiral", 10.0),), "unknown kind 'spiral'"),
    ((Segment("straight", -1.0),), "segment 0 (straight): length must be positive"),
    ((Segment("straight", 10.0, 0.001, 0.001),), "a straight has no curvature"),
    ((Segment("curve", 10.0, 0.001, 0.002),), "a circular curve has constant curvature"),
    ((Segment("straight", 10.0), Segment("curve", 10.0, 0.001, 0.001)),
     "segment 1 (curve): its curvature starts at 0.001 where segment 0 ends at 0"),
    ((Segment("transition", 10.0, 0.0, 0.001, 0.0, 0.05), Segment("curve", 10.0, 0.001, 0.001, 0.06, 0.06)),
     "its cant starts at 0.06"),
    ((Segment("straight", float("nan")),), "must be finite"),
])
def test_a_route_that_jumps_or_is_malformed_is_refused_naming_the_segment(segments, words):
    with pytest.raises(ValueError, match=re.escape(words)):
        Route(segments)


def test_positions_off_the_route_and_bad_curves_are_errors():
    r = curve_route(1e5, 0.05, 1e3, 1e3)
    with pytest.raises(ValueError, match="positions must lie on the route"):
        r.at([0.0, r.length * 1.01])
    with pytest.raises(ValueError, match="radius must be a finite, nonzero length"):
        curve_route(0.0, 0.05, 1e3, 1e3)
    with pytest.raises(ValueError, match="the cant height must be smaller than the base"):
        cant_angle(1600.0, 1500.0)
    with pytest.raises(ValueError, match="a balance speed needs a curve"):
        balance_speed(1e-5, -0.05, G_IN_S2)
    with pytest.raises(ValueError, match="speed must be positive"):
        r.in_time(0.0, [0.0])
