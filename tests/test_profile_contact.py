"""Wheel/rail contact geometry from profile curves (solvers/contact/profile_contact.py).

References: the EN 15302 (2008+A1:2010) Annex E rolling-radius differences ``dr_ce_E1..E9`` (Criogenox's public
data, tests/data/en15302), computed independently of this code, and closed forms (a cone on a circular rail).
"""
import runpy
from pathlib import Path

import numpy as np
import pytest

from railgen.solvers.contact.profile_contact import (MM_PER_IN, ProfileError, bundled_profiles, contact_geometry,
                                                     contact_range, geometry_table, profile_from_points, read_profile)

_EN = runpy.run_path(str(Path(__file__).with_name("en15302_reference.py")))
REF, GRIDS, CASES, needs_ref = _EN["REF"], _EN["GRIDS"], _EN["CASES"], _EN["needs_ref"]

#: the largest |Delta r - reference| [mm] achieved in the tread, |y| <= 6.3 mm (E3/E7 without the flange-root jump
#: at +-2.5 mm), and over the whole grid (the flange, where Delta r rises by ~20 mm per mm)
TREAD_MAX = {1: 0.148, 2: 0.046, 3: 0.020, 4: 0.081, 5: 0.009, 6: 0.046, 7: 0.0023, 8: 0.081, 9: 0.152}
FULL_MAX = {1: 1.57, 2: 2.48, 3: 5.84, 4: 1.67, 5: 0.24, 6: 2.48, 7: 5.84, 8: 1.67, 9: 2.48}


_reference = _EN["delta_r"]


def _case_delta_r(k, y_ref, **kw):
    wl, wr, r0l, r0r = CASES[k]
    g = contact_geometry(f"RUIC519{wl}", "SUIC519A", -y_ref, wheel_right=f"RUIC519{wr}",
                         rolling_radius_mm=(r0l, r0r), include_roll=False, **kw)
    return -g.delta_r, g


# --- reading profiles ---------------------------------------------------------------------------------------------

def test_bundled_profiles_and_their_coordinates():
    assert {"RUIC519A", "RUIC519B", "RUIC519H", "RUIC519I", "SUIC519A"} <= set(bundled_profiles())
    w = read_profile("RUIC519A")
    assert w.n == 1001 and w.y[0] == -70.0 and w.y[-1] == 65.0
    assert abs(np.interp(0.0, w.y, w.z)) < 1e-4                       # taping-line point at the origin
    assert -56 < w.y[np.argmin(w.z)] < -54 and w.z.min() == pytest.approx(-28.0, abs=1e-4)  # flange tip
    r = read_profile("SUIC519A")
    assert (r.y[0], r.z[0]) == (-32.5, -14.0)                         # the gauge point, 14 mm below z = 0
    # the file is a symmetric head turned by 1:20: turned back by 0.050 rad it is symmetric to ~0.002 mm
    c, s = np.cos(-0.05), np.sin(-0.05)
    yb, zb = c * r.y - s * r.z, s * r.y + c * r.z
    t = np.linspace(0, 28, 200)
    asym = [np.sqrt(np.mean((np.interp(yc + t, yb, zb) - np.interp(yc - t, yb, zb)) ** 2))
            for yc in np.arange(1.5, 3.5, 0.05)]
    assert min(asym) < 0.005


def test_read_profile_formats(tmp_path):
    y = np.linspace(-30, 30, 40)
    z = 0.05 * y
    p = tmp_path / "c.csv"
    p.write_text("lateral,vertical\n# a comment\n" + "\n".join(f"{a},{b}" for a, b in zip(y[::-1], z[::-1])))
    prof = read_profile(p)
    assert prof.name == "c" and np.all(np.diff(prof.y) > 0) and np.allclose(prof.z, z)
    assert read_profile(prof) is prof


@pytest.mark.parametrize("text, cause", [
    ("1\n2\n3\n4\n5\n6\n7\n8\n9\n10\n11\n", "one column"),
    ("".join(f"{i} {0.1 * i}\n" for i in range(12)).replace("5 0.5", "5 nan"), "not a finite number"),
    ("".join(f"{i} {0.1 * i}\n" for i in range(5)), "only 5 points"),
    ("".join(f"{i} {0.1 * i}\n" for i in range(8)) + "3 0.3\n2 0.2\n1 0.1\n", "not monotone"),
    ("".join(f"{i} {0.1 * i}\n" for i in range(6)) + "5 0.5\n" + "".join(f"{i} {0.1 * i}\n" for i in range(6, 12)),
     "duplicate point"),
    ("".join(f"{i} {0.1 * i}\n" for i in range(6)) + "5 0.9\n" + "".join(f"{i} {0.1 * i}\n" for i in range(6, 12)),
     "same lateral coordinate"),
    ("".join(f"{i} {0.1 * i} 7\n" for i in range(12)), "3 columns"),
    ("0 0\n1 1\nfoo bar\n", "'foo' is not a number"),
    ("just some text\nno numbers here\n", "no numeric"),
])
def test_files_that_are_not_curves(tmp_path, text, cause):
    p = tmp_path / "bad.dat"
    p.write_text(text)
    with pytest.raises(ProfileError, match=cause) as err:
        read_profile(p)
    assert "bad.dat" in str(err.value)                                # the message names the file


def test_unknown_and_binary_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_profile(tmp_path / "nothere.dat")
    b = tmp_path / "b.dat"
    b.write_bytes(b"\x00\x01\x02binary")
    with pytest.raises(ProfileError, match="binary"):
        read_profile(b)
    with pytest.raises(ProfileError, match="at least 10"):
        profile_from_points([0, 1, 2], [0, 0, 0])


# --- EN 15302 Annex E reference functions -------------------------------------------------------------------------

@needs_ref
@pytest.mark.parametrize("k", range(1, 10))
def test_en15302_delta_r_functions(k):
    """dr_ce_E1..E9 with the conventions: rail file as given (inclined 1:20), gauge point its z = -14 mm point,
    taping lines 1500 mm apart, gauge 1435 mm, roll neglected in the contact search."""
    y, ref = _reference(k)
    ours, g = _case_delta_r(k, y)
    assert g.valid.all()
    err = np.abs(ours - ref)
    tread = np.abs(y) <= 6.3 + 1e-9
    if k in (3, 7):
        tread &= np.abs(np.abs(y) - 2.5) > 1e-6
    assert err[tread].max() <= TREAD_MAX[k]
    assert err.max() <= FULL_MAX[k]


@needs_ref
def test_flange_root_jumps():
    """The jump of the contact to the flange root: wheels B, I inside the reference's 0.1 mm interval; wheel H
    0.004 mm before it (the reference jumps between 2.5 and 2.6 mm, here at 2.496 mm).

    Any change of the placement (gauge, gauge point, taping lines, rail inclination) moves all jumps alike (a tilt of
    1e-4 rad by 0.016-0.018 mm, B the most), and the interpolation (linear, cubic, pchip, Akima), the sampling (rail
    points, wheel points, 0.001-0.02 mm) or a smoothing of the profiles by 0.1 um move them by at most 0.002 mm (B
    more than H): B at 2.9985 mm may move 0.0015 mm later, H needs 0.0045 mm (its flange jump at 6.698 mm 0.002 mm),
    so no convention puts both inside (2 um later, taping lines 1499.996 mm, already puts E2 out of the narrow band
    at 3.0 mm)."""
    def jump(w, lo, hi, base):
        y = np.linspace(lo, hi, 201)
        g = contact_geometry(f"RUIC519{w}", "SUIC519A", y, include_roll=False)
        return y[np.argmax(g.delta_r - base * y > 0.5)]
    assert 2.9 < jump("B", 2.9, 3.0, 0.05) <= 3.0
    assert 1.7 < jump("I", 1.7, 1.8, 0.0) <= 1.8
    assert 2.49 < jump("H", 2.45, 2.55, 0.05) < 2.5


@needs_ref
def test_roll_neglected_is_what_the_reference_did():
    """Wheel B is a 1:40 cone in the tread: the reference has exactly Delta r = 0.05 y, the rigid wheelset with roll
    2.8 % more (the treads shift by (r0 + R_rail) phi); adding 1:40 to the already inclined rail is far off."""
    y = np.round(np.arange(0.1, 2.9, 0.1), 1)
    no_roll = contact_geometry("RUIC519B", "SUIC519A", y, include_roll=False).delta_r
    roll = contact_geometry("RUIC519B", "SUIC519A", y, include_roll=True)
    assert np.allclose(no_roll, 0.05 * y, atol=2e-4)
    assert np.allclose(roll.delta_r / (0.05 * y), 1.028, atol=0.004)
    assert np.all(roll.phi > 0) and np.all(roll.z_mm > 0)
    if (REF / "dr_ce_E1.dat").is_file():
        yr, ref = _reference(1)
        more = contact_geometry("RUIC519A", "SUIC519A", yr, include_roll=False, rail_inclination="1:40",
                                out_of_range="mask").delta_r
        assert np.median(np.abs(more - ref)) > 0.1


# --- closed forms ---------------------------------------------------------------------------------------------------

LAM, RHO, R0 = 0.05, 30.0, 460.0


def _cone_on_circle():
    yw = np.linspace(-60, 60, 241)
    wheel = profile_from_points(yw, LAM * yw, "cone")
    u = np.linspace(-25, 25, 501)
    rail = profile_from_points(u, -RHO + np.sqrt(RHO ** 2 - u ** 2), "circle")
    return wheel, rail


def test_cone_on_circular_rail_without_roll_is_exact():
    """Two cones of conicity lambda on circular rails: Delta r = 2 lambda y exactly, contact angle atan(lambda)."""
    wheel, rail = _cone_on_circle()
    y = np.linspace(-8, 8, 33)
    g = contact_geometry(wheel, rail, y, include_roll=False, gauge_depth_mm=5.0)
    assert np.allclose(g.delta_r, 2 * LAM * y, atol=2e-6)
    assert np.allclose(g.delta_L, np.arctan(LAM), atol=1e-9) and np.allclose(g.delta_R, np.arctan(LAM), atol=1e-9)
    assert np.allclose(g.rail_contact_L, -RHO * np.sin(np.arctan(LAM)), atol=1e-4)


def test_cone_on_circular_rail_with_roll_is_the_rigid_solution():
    """With roll the contact on each rail is where the circle's slope is tan(atan(lambda) +- phi) and the wheel point
    at the same track position (rotation about the axle centre, shift r0 phi): both to 1e-4 mm."""
    wheel, rail = _cone_on_circle()
    y = np.linspace(-8, 8, 17)
    g = contact_geometry(wheel, rail, y, include_roll=True, gauge_depth_mm=5.0)
    gam_l, gam_r = np.arctan(LAM) + g.phi, np.arctan(LAM) - g.phi
    assert np.allclose(g.rail_contact_L, -RHO * np.sin(gam_l), atol=1e-4)
    assert np.allclose(g.rail_contact_R, -RHO * np.sin(gam_r), atol=1e-4)
    ug = -np.sqrt(RHO ** 2 - (RHO - 5.0) ** 2)               # the gauge point 5 mm below the top
    c, s = np.cos(g.phi), np.sin(g.phi)
    yl = g.wheel_contact_L
    track_l = c * (750 + yl) - s * (LAM * yl - R0) + y
    assert np.allclose(track_l, 717.5 + g.rail_contact_L - ug, atol=1e-4)
    assert np.allclose(g.r_L, R0 - LAM * yl, atol=1e-9)
    assert np.all(np.sign(g.phi) == np.sign(y)) and np.all(np.abs(g.delta_r - 2 * LAM * y) <= 0.12 * np.abs(y) * LAM)


# --- errors -----------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("gauge, cause", [(1300.0, "flange lies over its rail"), (1600.0, "not under the wheel")])
def test_profiles_that_never_touch(gauge, cause):
    with pytest.raises(ProfileError, match=cause):
        contact_geometry("RUIC519A", "SUIC519A", [0.0], gauge_mm=gauge)


def test_excursion_out_of_range_and_the_extension():
    lo, hi = contact_range("RUIC519A", "SUIC519A")
    assert -6.6 < lo < -6.4 and hi == pytest.approx(-lo, abs=1e-3)     # flange climb of the rigid wheelset
    with pytest.raises(ProfileError, match=r"beyond the range of rigid contact.*out_of_range='mask'"):
        contact_geometry("RUIC519A", "SUIC519A", [0.0, 9.0])
    m = contact_geometry("RUIC519A", "SUIC519A", [0.0, 9.0], out_of_range="mask")
    assert m.valid.tolist() == [True, False]
    grid = np.linspace(-1, 1, 201)
    with pytest.raises(ProfileError, match=r"-0\.25\d\d\.\.0\.25\d\d in.*extend='linear'"):
        geometry_table("RUIC519A", "RUIC519A", "SUIC519A", grid)
    t = geometry_table("RUIC519A", "RUIC519A", "SUIC519A", grid, extend="flange")
    inside = ~t.extended
    assert t.extended.sum() == 150 and t.range_in[1] == pytest.approx(hi / MM_PER_IN, abs=1e-4)
    # beyond the range: radii and roll linear, contact angles held
    right = np.nonzero(grid > t.range_in[1])[0]
    assert np.allclose(np.diff(t.r_L[right], 2), 0, atol=1e-9) and np.ptp(t.delta_L[right]) == 0
    assert np.all(np.isfinite(t.table)) and inside.sum() == 51


# --- the railgen table ------------------------------------------------------------------------------------------------

def test_geometry_table_conventions():
    """(Its time is a benchmark: benchmarks/bench_profile_contact.py, against the table point by point.)"""
    grid = np.linspace(-0.25, 0.25, 201)                               # inside the flange-climb range
    t = geometry_table("RUIC519A", "RUIC519A", "SUIC519A", grid)
    tab = t.table
    assert tab.shape == (201, 5) and not t.extended.any()
    c = 100
    assert tab[c, 0] == pytest.approx(tab[c, 1]) and tab[c, 4] == 0.0  # symmetric when centred
    assert tab[-1, 0] > tab[c, 0] > tab[0, 0] and tab[-1, 1] < tab[0, 1]  # dy > 0 (left): r_L grows
    assert tab[-1, 4] > 0 > tab[0, 4]                                    # roll positive with positive dy
    assert tab[-1, 2] > tab[c, 2] > 0 and tab[0, 3] > tab[c, 3]         # delta_L grows towards the left flange
    assert np.allclose(tab[::-1, 0], tab[:, 1]) and np.allclose(tab[::-1, 4], -tab[:, 4])  # mirror symmetry
    assert 459.4 < tab[c, 0] * MM_PER_IN < 459.7                       # contact ~12.6 mm outside the taping line
    d = t.to_dict()
    assert set(d) >= {"grid_in", "r_L", "r_R", "delta_L", "delta_R", "phi", "range_in", "inputs"}


def test_contact_search_201_points():
    """(Its time is a benchmark: benchmarks/bench_profile_contact.py, against the search point by point.)"""
    y = np.linspace(-6.4, 6.4, 201)
    g = contact_geometry("RUIC519A", "SUIC519A", y)
    assert g.valid.all() and np.all(np.diff(g.phi) > 0)
    assert set(g.to_dict()) >= {"y_mm", "r_L", "r_R", "delta_L", "delta_R", "phi", "z_mm", "delta_r",
                                "wheel_contact_L", "rail_contact_R", "inputs"}
