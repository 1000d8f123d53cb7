"""Wheel/rail contact geometry from profile curves: rigid contact-point search with wheelset roll.

The geometry functions of the thesis (rolling radii r_L, r_R, contact angles delta_L, delta_R and roll phi against
the excursion, Section 2.1.2 and the no-lift constraints z(y), phi(y) of A.2) and the rolling-radius difference of
EN 15302 are computed here from two measured or designed curves: a wheel profile and a rail profile.

Conventions (they reproduce the EN 15302 reference Delta r functions, see below)
--------------------------------------------------------------------------------
* Profiles are two-column curves (lateral, vertical) in mm, z upwards, given for a wheel/rail of the *right-hand*
  side seen in the running direction or, equivalently, in "outward" coordinates: the lateral coordinate grows away
  from the track centre.  Both sides of the track use the same files; the left side is placed mirrored.
* Wheel: the origin is the taping-line point (nominal rolling circle), the flange lies at negative y, so that the
  rolling radius of a profile point is ``r = r0 - z``.  The taping lines of a wheelset are
  ``taping_line_distance_mm`` apart (1500 mm standard: back-to-back 1360 mm plus twice the 70 mm from the back face
  to the taping line).
* Rail: the lateral coordinate grows towards the field side; the rail is placed as given in the file (``z`` as in
  the file) unless ``rail_inclination`` asks for a further rotation (inward cant: field side up).  The gauge point
  is the gauge-face point ``gauge_depth_mm`` (14 mm) below the rail's vertical datum, which is its coordinate origin
  ``z = 0`` (``gauge_datum="origin"``, the usual convention of profile files) or its highest point
  (``gauge_datum="top"``); the two gauge points are ``gauge_mm`` apart.
* Track axes as in the thesis (A.1): lateral positive to the left, vertical up.  A positive excursion y moves the
  wheelset to the left, so r_L grows; ``phi`` is positive when the left wheel is higher (rotation about the
  longitudinal axis through the axle centre).
* ``delta_L``, ``delta_R`` are the contact angles measured from the wheelset's body axes (the profile's slope at the
  contact point, A.1.4-A.1.5); the contact planes are inclined by ``delta_L + phi`` and ``delta_R - phi`` in the
  track cross-section (:attr:`ContactGeometry.gamma_L`, :attr:`ContactGeometry.gamma_R`).  They are positive for a
  normal profile (surface rising away from the flange); a reversed slope gives a negative value.

Contact search
--------------
For every lateral displacement the wheel profiles are sampled finely (``resolution_mm``, 0.02 mm) and the vertical
gap to the rail, interpolated on a four times finer table of its cubic spline, is formed at every sample; the contact
is the *global* minimum of the gap on each side, so that jumps of the contact point (to the flange root, to the
flange) are found, and its position is refined by a parabola through the three samples at the minimum.  With
``include_roll=True`` (rigid wheelset) the roll angle is the root of ``min gap_L(phi) = min gap_R(phi)`` (vectorised
Illinois iteration), the axle height follows, and the contact positions include the lateral shift ``r0 * phi`` of the
wheel treads by the roll.  With ``include_roll=False`` each wheel is lowered vertically onto its rail and the roll
is neglected in the contact search (it is still reported, from the two wheel drops, to first order).

EN 15302 (2008+A1:2010, Annex E): with ``S-UIC 519 A`` as given (the file is already inclined: it is a symmetric
rail head turned by 0.050 rad = 1:20, symmetric to 0.002 mm rms after turning back; adding 1:40 on top breaks the
reproduction), the gauge point at z = -14 mm of the file (its first point), taping lines 1500 mm apart, gauge
1435 mm and ``include_roll=False``, the reference curves ``dr_ce_E1..E9`` are reproduced (tests/test_profile_contact.py
states the differences).  The reference files count y and Delta r towards the *right* wheel (E5-E8: right wheel
920 mm, left 918 mm; E9: right wheel A, left wheel B): railgen's Delta r at -y is minus the reference at y (the mirror
image; the equivalent conicity is the same).  The reference functions contain no roll effect: the 1:40 cone of
wheel B gives exactly Delta r = 0.05 y there, while a rigid wheelset with roll gives 0.0514 y (the treads shift by
(r0 + R_rail) phi), and the roll brings flange climb from +-7.5 mm to +-6.5 mm.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

__all__ = ["Profile", "ProfileError", "ContactGeometry", "GeometryTable", "read_profile", "bundled_profiles",
           "profile_from_points", "contact_geometry", "contact_range", "geometry_table", "MM_PER_IN"]

MM_PER_IN = 25.4
_MIN_POINTS = 10
_COMMENT = ("#", "%", "!", "//", ";")
_SPLIT = re.compile(r"[\s,;]+")


class ProfileError(ValueError):
    """A profile file or curve that cannot be used (not a curve, never touching, out of range)."""


# --- profiles -----------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Profile:
    """A profile curve z(y) [mm], lateral coordinate strictly increasing.

    Attributes
    ----------
    y, z : numpy.ndarray
        Lateral and vertical coordinates [mm].
    name : str
        A label (the file's stem for a file).
    source : str or None
        The file it was read from.
    """

    y: np.ndarray = field(repr=False)
    z: np.ndarray = field(repr=False)
    name: str = ""
    source: str | None = None

    def to_dict(self) -> dict:
        """Name, source and the points as lists."""
        return {"name": self.name, "source": self.source, "y": self.y.tolist(), "z": self.z.tolist()}

    @property
    def n(self) -> int:
        """Number of points."""
        return len(self.y)


def _check_curve(y, z, where: str, lines=None) -> tuple[np.ndarray, np.ndarray]:
    """Validate a curve; return it with y increasing.  ``lines`` are the file's line numbers of the points."""
    y = np.asarray(y, dtype=float).ravel()
    z = np.asarray(z, dtype=float).ravel()
    if y.shape != z.shape:
        raise ProfileError(f"{where}: y and z differ in length ({len(y)} and {len(z)})")
    at = (lambda i: f"line {lines[i]}") if lines is not None else (lambda i: f"point {i}")
    bad = ~(np.isfinite(y) & np.isfinite(z))
    if bad.any():
        i = int(np.argmax(bad))
        raise ProfileError(f"{where}: {at(i)} is not a finite number ({y[i]!r}, {z[i]!r}); a profile is a curve of "
                           "finite (lateral, vertical) points in mm")
    if len(y) < _MIN_POINTS:
        raise ProfileError(f"{where}: only {len(y)} points; a profile curve needs at least {_MIN_POINTS}")
    d = np.diff(y)
    if np.any(d == 0):
        i = int(np.argmax(d == 0))
        kind = ("duplicate point" if z[i] == z[i + 1]
                else "two points with the same lateral coordinate (a vertical step)")
        raise ProfileError(f"{where}: {kind} at y = {y[i]:g} mm ({at(i)} and {at(i + 1)}); the lateral coordinate "
                           "must be strictly monotone")
    if not (np.all(d > 0) or np.all(d < 0)):
        first = np.sign(d[0])
        i = int(np.argmax(np.sign(d) != first)) + 1
        raise ProfileError(f"{where}: the lateral coordinate is not monotone: it turns back at y = {y[i]:g} mm "
                           f"({at(i)}); a profile must be a function z(y) of the lateral coordinate")
    if d[0] < 0:
        y, z = y[::-1].copy(), z[::-1].copy()
    return y, z


def profile_from_points(y, z, name: str = "") -> Profile:
    """A validated :class:`Profile` from arrays.

    Parameters
    ----------
    y, z : array_like
        Lateral and vertical coordinates [mm]; y strictly monotone (a decreasing curve is reversed).
    name : str
        A label.

    Returns
    -------
    Profile

    Raises
    ------
    ProfileError
        For a curve with non-finite values, fewer than 10 points, or a lateral coordinate that is not strictly
        monotone.
    """
    y, z = _check_curve(y, z, f"profile {name!r}" if name else "profile")
    return Profile(y, z, name, None)


def bundled_profiles() -> list[str]:
    """Names of the profiles shipped with railgen (``railgen/data/profiles``).

    Parameters
    ----------
    None

    Returns
    -------
    list of str
        The stems (``RUIC519A`` ...), usable wherever a profile file is expected.
    """
    folder = resources.files("railgen").joinpath("data/profiles")
    try:
        return sorted(p.name[:-4] for p in folder.iterdir() if p.name.endswith(".dat"))
    except (FileNotFoundError, NotADirectoryError):  # pragma: no cover - a broken install
        return []


def read_profile(path) -> Profile:
    """Read a two-column profile curve (lateral, vertical) [mm].

    Columns are separated by whitespace, commas or semicolons; lines starting with ``#``, ``%``, ``!``, ``//`` or
    ``;`` and blank lines are skipped, and so are text lines before the first numeric line (a header).  A
    decreasing lateral coordinate is reversed.  A name that is not a file but a bundled profile
    (:func:`bundled_profiles`, e.g. ``RUIC519A``) reads the bundled file.

    Parameters
    ----------
    path : str or os.PathLike or Profile
        The file (a :class:`Profile` is returned as it is).

    Returns
    -------
    Profile

    Raises
    ------
    FileNotFoundError
        Neither a file nor a bundled profile of that name.
    ProfileError
        (a ``ValueError``) naming the file and the cause: not text, one column or more than two, a non-numeric
        value inside the data, NaN or inf, fewer than 10 points, a lateral coordinate that is not strictly monotone
        (turning back, or duplicate points).
    """
    if isinstance(path, Profile):
        return path
    p = Path(path)
    if not p.is_file():
        stem = p.name[:-4] if p.name.endswith(".dat") else p.name
        if p.parent == Path(".") and stem in bundled_profiles():
            ref = resources.files("railgen").joinpath(f"data/profiles/{stem}.dat")
            return _parse(ref.read_bytes(), f"bundled profile {stem}", stem, f"railgen:data/profiles/{stem}.dat")
        if p.is_dir():
            raise ProfileError(f"profile {str(path)!r} is a directory, not a file")
        raise FileNotFoundError(f"profile file {str(path)!r} does not exist (nor is it a bundled profile: "
                                f"{', '.join(bundled_profiles()) or 'none'})")
    return _parse(p.read_bytes(), f"profile file {str(path)!r}", p.stem, str(p))


def _parse(raw: bytes, where: str, name: str, source: str) -> Profile:
    if b"\x00" in raw[:4096]:
        raise ProfileError(f"{where}: a binary file, not a text curve of (lateral, vertical) points")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    ys, zs, lines = [], [], []
    for k, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith(_COMMENT):
            continue
        tokens = [t for t in _SPLIT.split(s) if t]
        try:
            values = [float(t) for t in tokens]
        except ValueError:
            if not ys:
                continue                      # a header line
            bad = next(t for t in tokens if not _is_number(t))
            raise ProfileError(f"{where}: line {k}: {bad!r} is not a number; a profile file holds two numeric "
                               "columns (lateral, vertical) [mm]") from None
        if len(values) == 1:
            raise ProfileError(f"{where}: line {k} has one column; a profile file has two columns "
                               "(lateral, vertical) [mm]")
        if len(values) > 2:
            raise ProfileError(f"{where}: line {k} has {len(values)} columns; a profile file has two columns "
                               "(lateral, vertical) [mm]")
        ys.append(values[0])
        zs.append(values[1])
        lines.append(k)
    if not ys:
        raise ProfileError(f"{where}: no numeric (lateral, vertical) lines: not a profile curve")
    y, z = _check_curve(ys, zs, where, lines)
    return Profile(y, z, name, source)


def _is_number(t: str) -> bool:
    try:
        float(t)
        return True
    except ValueError:
        return False


# --- the placed wheelset and track -------------------------------------------------------------------------------

def _inclination(value) -> float:
    """The tangent of a rail inclination given as a number (1/40, 0.025) or a string '1:40'."""
    if isinstance(value, str):
        m = re.fullmatch(r"\s*(\d+(?:\.\d*)?)\s*[:/]\s*(\d+(?:\.\d*)?)\s*", value)
        if not m:
            raise ProfileError(f"rail inclination {value!r}: expected a number (tangent, e.g. 0.025) or 'a:b' "
                               "(e.g. '1:40')")
        a, b = float(m.group(1)), float(m.group(2))
        if b == 0:
            raise ProfileError(f"rail inclination {value!r}: zero denominator")
        return a / b
    v = float(value)
    if not math.isfinite(v) or abs(v) > 0.5:
        raise ProfileError(f"rail inclination {value!r}: expected a small tangent such as 1/40 (0.025) or 0")
    return v


@dataclass
class _Rail:
    u: np.ndarray          # dense table, local lateral coordinate (placed inclination)
    z: np.ndarray
    u_gauge: float
    name: str


@dataclass
class _Wheel:
    spline: CubicSpline
    y0: float
    y1: float
    flange_y: float | None   # the steepest point of the flange (flange climb beyond it), None without a flange
    tip_y: float | None      # the flange tip (lowest point on the flange side): derailment beyond it
    r0: float
    name: str


def _prepare_rail(profile: Profile, inclination: float, depth: float, datum: str, res: float, side: str) -> _Rail:
    y, z = profile.y, profile.z
    if inclination:
        a = math.atan(inclination)
        c, s = math.cos(a), math.sin(a)
        y, z = c * y - s * z, s * y + c * z
        if np.any(np.diff(y) <= 0):
            raise ProfileError(f"rail profile {profile.name!r} turned by the inclination {inclination:g} is no longer "
                               "a function of the lateral coordinate")
    cs = CubicSpline(y, z)
    if datum == "origin":
        z_datum = 0.0
    elif datum == "top":
        z_datum = float(np.max(z))
    else:
        raise ProfileError(f"gauge_datum {datum!r}: use 'origin' (z = 0 of the rail file) or 'top' (its highest point)")
    target = z_datum - depth
    top = int(np.argmax(z))
    below = np.nonzero(z[:top + 1] <= target)[0]
    if len(below) == 0:
        raise ProfileError(f"{side} rail profile {profile.name!r}: its gauge side (lateral coordinates below the head "
                           f"at y = {y[top]:g} mm) does not reach z = {target:g} mm ({depth:g} mm below the "
                           f"{'origin' if datum == 'origin' else 'top'}; lowest gauge-side point z = "
                           f"{z[:top + 1].min():g} mm): no gauge point.  Profiles are expected with the gauge side at "
                           "negative y (mirror the file?) reaching the gauge depth")
    i = int(below[-1])
    if z[i] == target or i == top:
        u_g = float(y[i])
    else:
        u_g = float(brentq(lambda t: float(cs(t)) - target, y[i], y[i + 1]))
    n = int(math.ceil((y[-1] - y[0]) / (res / 4))) + 1
    u = np.linspace(y[0], y[-1], n)
    return _Rail(u, cs(u), u_g, profile.name)


def _prepare_wheel(profile: Profile, r0: float, side: str) -> _Wheel:
    y, z = profile.y, profile.z
    if not (y[0] < 0 < y[-1]):
        raise ProfileError(f"{side} wheel profile {profile.name!r} spans y = {y[0]:g}..{y[-1]:g} mm: a wheel profile's "
                           "origin is the taping-line point, inside the profile")
    if not r0 > 0:
        raise ProfileError(f"{side} wheel: nominal rolling radius {r0!r} mm must be positive")
    low = int(np.argmin(z))
    if y[low] > 0 and z[low] < np.min(z[y <= 0]) - 5.0:
        raise ProfileError(f"{side} wheel profile {profile.name!r}: its lowest point (the flange) is at y = "
                           f"{y[low]:g} mm > 0; wheel profiles are expected with the flange at negative y "
                           "(mirror the file)")
    cs = CubicSpline(y, z)
    flange_y = None
    yy = np.linspace(y[0], 0.0, int(max(200, (0.0 - y[0]) / 0.01)))
    slope = cs(yy, 1)
    k = int(np.argmax(slope))
    tip_y = None
    if slope[k] > 0.5 and 0 < k < len(yy) - 1:   # a flange: its steepest point, and its tip further out
        flange_y = float(yy[k])
        tip_y = float(yy[int(np.argmin(cs(yy[:k + 1])))])
    return _Wheel(cs, float(y[0]), float(y[-1]), flange_y, tip_y, float(r0), profile.name)


@dataclass
class _Setup:
    wheels: tuple          # (_Wheel left, _Wheel right)
    rails: tuple           # (_Rail left, _Rail right)
    gauge: float
    tl: float
    res: float
    include_roll: bool
    limit: str
    inputs: dict


def _setup(wheel, rail, *, wheel_right=None, rail_right=None, gauge_mm=1435.0, taping_line_distance_mm=None,
           back_to_back_mm=None, taping_line_offset_mm=70.0, rolling_radius_mm=460.0, rail_inclination=0.0,
           gauge_depth_mm=14.0, gauge_datum="origin", include_roll=True, limit="flange_climb",
           resolution_mm=0.02) -> _Setup:
    wl = read_profile(wheel)
    wr = read_profile(wheel_right) if wheel_right is not None else wl
    rl = read_profile(rail)
    rr = read_profile(rail_right) if rail_right is not None else rl
    if taping_line_distance_mm is not None and back_to_back_mm is not None:
        raise ProfileError("give taping_line_distance_mm or back_to_back_mm, not both")
    if back_to_back_mm is not None:
        tl = float(back_to_back_mm) + 2.0 * float(taping_line_offset_mm)
    else:
        tl = 1500.0 if taping_line_distance_mm is None else float(taping_line_distance_mm)
    gauge = float(gauge_mm)
    if not (math.isfinite(gauge) and gauge > 0 and math.isfinite(tl) and tl > 0):
        raise ProfileError(f"gauge {gauge_mm!r} mm and taping-line distance {tl!r} mm must be positive numbers")
    if np.ndim(rolling_radius_mm) == 0:
        r0l = r0r = float(rolling_radius_mm)
    else:
        r0l, r0r = (float(v) for v in rolling_radius_mm)
    if limit not in ("flange_climb", "flange_tip"):
        raise ProfileError(f"limit {limit!r}: use 'flange_climb' or 'flange_tip'")
    res = float(resolution_mm)
    if not 0.001 <= res <= 0.5:
        raise ProfileError(f"resolution_mm {resolution_mm!r}: use 0.001-0.5 mm")
    incl = _inclination(rail_inclination)
    depth = float(gauge_depth_mm)
    wheels = (_prepare_wheel(wl, r0l, "left"), _prepare_wheel(wr, r0r, "right"))
    rails = (_prepare_rail(rl, incl, depth, gauge_datum, res, "left"),
             _prepare_rail(rr, incl, depth, gauge_datum, res, "right"))
    inputs = {"wheel_left": wl.source or wl.name, "wheel_right": wr.source or wr.name,
              "rail_left": rl.source or rl.name, "rail_right": rr.source or rr.name, "gauge_mm": gauge,
              "taping_line_distance_mm": tl, "rolling_radius_left_mm": r0l, "rolling_radius_right_mm": r0r,
              "rail_inclination": incl, "gauge_depth_mm": depth, "gauge_datum": gauge_datum,
              "include_roll": bool(include_roll), "limit": limit, "resolution_mm": res}
    for side, wheel, rail in (("left", wheels[0], rails[0]), ("right", wheels[1], rails[1])):
        top = gauge / 2 + float(rail.u[np.argmax(rail.z)]) - rail.u_gauge
        if wheel.tip_y is not None and tl / 2 + wheel.tip_y >= gauge / 2:
            raise ProfileError(
                f"the {side} wheel's flange lies over its rail: its flange tip is {tl / 2 + wheel.tip_y:.1f} mm from "
                f"the track centre, the gauge point {gauge / 2:g} mm (gauge {gauge:g} mm, taping lines {tl:g} mm "
                "apart): the profiles never touch on the tread; check gauge_mm and taping_line_distance_mm")
        if not (tl / 2 + wheel.y0 < top < tl / 2 + wheel.y1):
            raise ProfileError(
                f"the {side} rail's top ({top:.1f} mm from the track centre) is not under the wheel profile "
                f"({tl / 2 + wheel.y0:.1f}..{tl / 2 + wheel.y1:.1f} mm; gauge {gauge:g} mm, taping lines {tl:g} mm "
                "apart): the profiles never touch on the tread; check gauge_mm and taping_line_distance_mm")
    return _Setup(wheels, rails, gauge, tl, res, bool(include_roll), limit, inputs)


# --- the contact search --------------------------------------------------------------------------------------------

_PHI_MAX = 0.06


def _solve(st: _Setup, ys: np.ndarray) -> dict:
    """Contact on both sides for the lateral displacements ``ys`` [mm] (left positive)."""
    ys = np.asarray(ys, dtype=float)
    ymax = float(np.max(np.abs(ys))) if len(ys) else 0.0
    sides = []
    for sgn, wheel, rail in ((1.0, st.wheels[0], st.rails[0]), (-1.0, st.wheels[1], st.rails[1])):
        off = rail.u_gauge + st.tl / 2 - st.gauge / 2        # rail coordinate of the wheel's y_p = 0 at y = 0
        pad = ymax + (wheel.r0 * _PHI_MAX if st.include_roll else 0.0) + 1.0
        lo = max(wheel.y0, rail.u[0] - off - pad)
        hi = min(wheel.y1, rail.u[-1] - off + pad)
        if hi - lo < 4 * st.res:
            side = "left" if sgn > 0 else "right"
            raise ProfileError(f"the {side} wheel never reaches its rail: {_spans(st)}; check gauge_mm and "
                               "taping_line_distance_mm")
        n = int(math.ceil((hi - lo) / st.res)) + 1
        yp = np.linspace(lo, hi, n)
        zp = wheel.spline(yp)
        Y = sgn * (st.tl / 2 + yp)
        Z = zp - wheel.r0
        sides.append((sgn, wheel, rail, yp, Y, Z))

    def gaps(phi):
        c = np.cos(phi)[:, None]
        s = np.sin(phi)[:, None]
        out = []
        for sgn, wheel, rail, yp, Y, Z in sides:
            Yt = c * Y - s * Z + ys[:, None]
            Zt = s * Y + c * Z
            u = sgn * Yt - st.gauge / 2 + rail.u_gauge
            g = Zt - np.interp(u, rail.u, rail.z, left=np.nan, right=np.nan)
            out.append(np.where(np.isnan(g), np.inf, g))
        return out

    def min_gaps(phi):
        gl, gr = gaps(phi)
        return gl.min(axis=1), gr.min(axis=1)

    m = len(ys)
    nocontact = np.zeros(m, dtype=bool)
    if st.include_roll:
        a = np.full(m, -_PHI_MAX)
        b = np.full(m, _PHI_MAX)
        fa = np.subtract(*min_gaps(a))
        fb = np.subtract(*min_gaps(b))
        nocontact = ~(np.isfinite(fa) & np.isfinite(fb) & (fa < 0) & (fb > 0))
        fa = np.where(nocontact, -1.0, fa)
        fb = np.where(nocontact, 1.0, fb)
        last = np.zeros(m, dtype=int)
        phi = 0.5 * (a + b)
        for _ in range(100):
            phi = (a * fb - b * fa) / (fb - fa)
            fm = np.subtract(*min_gaps(phi))
            fm = np.where(nocontact | ~np.isfinite(fm), 0.0, fm)
            neg = fm < 0
            fb = np.where(neg & (last == -1), fb * 0.5, fb)
            fa = np.where(~neg & (last == 1), fa * 0.5, fa)
            a = np.where(neg, phi, a)
            fa = np.where(neg, fm, fa)
            b = np.where(neg, b, phi)
            fb = np.where(neg, fb, fm)
            last = np.where(neg, -1, 1)
            if np.max(np.abs(fm)) < 1e-10 or np.max(b - a) < 1e-15:
                break
        phi = np.where(nocontact, 0.0, phi)
    else:
        phi = np.zeros(m)
    gl, gr = gaps(phi)
    res = {"y": ys}
    rows = np.arange(m)
    for name, g, (sgn, wheel, rail, yp, Y, Z) in (("L", gl, sides[0]), ("R", gr, sides[1])):
        k = np.argmin(g, axis=1)
        gmin = g[rows, k]
        nocontact |= ~np.isfinite(gmin)
        gmin = np.where(np.isfinite(gmin), gmin, np.nan)
        kk = np.clip(k, 1, len(yp) - 2)
        g0, g1, g2 = g[rows, kk - 1], g[rows, kk], g[rows, kk + 1]
        with np.errstate(all="ignore"):
            den = g0 - 2 * g1 + g2
            off = np.where(np.isfinite(den) & (den > 0), 0.5 * (g0 - g2) / den, 0.0)
        off = np.where(k == kk, np.clip(off, -1.0, 1.0), 0.0)
        h = yp[1] - yp[0]
        ypc = yp[kk] + off * h
        ypc = np.where(k == kk, ypc, yp[k])
        # the contact's rail coordinate (track position of the wheel point)
        c, s = np.cos(phi), np.sin(phi)
        Yw = sgn * (st.tl / 2 + ypc)
        Zw = wheel.spline(ypc) - wheel.r0
        u = sgn * (c * Yw - s * Zw + ys) - st.gauge / 2 + rail.u_gauge
        res["yp" + name] = ypc
        res["u" + name] = u
        res["r" + name] = wheel.r0 - wheel.spline(ypc)
        res["delta" + name] = np.arctan(wheel.spline(ypc, 1))
        res["g" + name] = gmin
        edge = (ypc - wheel.y0 < 2 * st.res) | (wheel.y1 - ypc < 2 * st.res) | \
               (u - rail.u[0] < 2 * st.res) | (rail.u[-1] - u < 2 * st.res)
        stop = wheel.flange_y if st.limit == "flange_climb" else wheel.tip_y
        climb = (ypc < stop) if stop is not None else np.zeros(m, dtype=bool)
        res["edge" + name] = edge
        res["climb" + name] = climb
        res["Yc" + name] = sgn * (st.gauge / 2 + u - rail.u_gauge)
    # axle height (the wheels were placed with the axle centre at height 0) and roll
    if st.include_roll:
        res["h"] = -res["gL"]
        res["phi"] = phi
    else:
        # each wheel lowered separately: the roll and the axle height of the rigid wheelset, to first order
        span = res["YcL"] - res["YcR"]
        res["phi"] = (res["gR"] - res["gL"]) / span
        res["h"] = -0.5 * (res["gL"] + res["gR"]) - res["phi"] * (0.5 * (res["YcL"] + res["YcR"]) - ys)
    res["nocontact"] = nocontact
    res["valid"] = ~(res["edgeL"] | res["edgeR"] | res["climbL"] | res["climbR"] | nocontact)
    return res


@dataclass(frozen=True)
class ContactGeometry:
    """Rigid wheel/rail contact against the wheelset's lateral displacement (mm, rad).

    Attributes
    ----------
    y_mm : numpy.ndarray
        Lateral displacement of the wheelset relative to the track, positive to the left.
    r_L, r_R : numpy.ndarray
        Rolling radii at the contact points [mm].
    delta_r : numpy.ndarray
        ``r_L - r_R`` [mm] (EN 15302's Delta r, with y and Delta r counted towards and for the left wheel).
    delta_L, delta_R : numpy.ndarray
        Contact angles from the wheelset's body axes [rad] (positive for a normal profile).
    phi : numpy.ndarray
        Wheelset roll [rad], positive with the left wheel up.
    z_mm : numpy.ndarray
        Vertical displacement of the axle centre from the centred position [mm], up positive.
    wheel_contact_L, wheel_contact_R : numpy.ndarray
        Lateral coordinate of the contact point on each wheel profile (its file's coordinates) [mm].
    rail_contact_L, rail_contact_R : numpy.ndarray
        Lateral coordinate of the contact point on each rail profile (the file's coordinates, turned by any extra
        inclination) [mm].
    valid : numpy.ndarray of bool
        False where a contact is at the end of a profile's data or beyond the steepest point of a flange
        (``limit="flange_climb"``) or its tip (``limit="flange_tip"``).
    inputs : dict
        The options of the search.
    """

    y_mm: np.ndarray
    r_L: np.ndarray
    r_R: np.ndarray
    delta_L: np.ndarray
    delta_R: np.ndarray
    phi: np.ndarray
    z_mm: np.ndarray
    wheel_contact_L: np.ndarray
    wheel_contact_R: np.ndarray
    rail_contact_L: np.ndarray
    rail_contact_R: np.ndarray
    valid: np.ndarray
    inputs: dict = field(default_factory=dict)

    @property
    def delta_r(self) -> np.ndarray:
        """Rolling-radius difference ``r_L - r_R`` [mm]."""
        return self.r_L - self.r_R

    @property
    def gamma_L(self) -> np.ndarray:
        """Inclination of the left contact plane in the track cross-section, ``delta_L + phi`` [rad]."""
        return self.delta_L + self.phi

    @property
    def gamma_R(self) -> np.ndarray:
        """Inclination of the right contact plane in the track cross-section, ``delta_R - phi`` [rad]."""
        return self.delta_R - self.phi

    _ARRAYS = ("y_mm", "r_L", "r_R", "delta_L", "delta_R", "phi", "z_mm", "wheel_contact_L", "wheel_contact_R",
               "rail_contact_L", "rail_contact_R", "valid")

    def to_dict(self) -> dict:
        """All arrays as lists (plus ``delta_r``) and the inputs."""
        d = {k: getattr(self, k).tolist() for k in self._ARRAYS}
        d["delta_r"] = self.delta_r.tolist()
        d["inputs"] = dict(self.inputs)
        return d

    def to_xarray(self):
        """An ``xarray.Dataset`` on the ``y_mm`` coordinate (needs xarray)."""
        import xarray as xr
        data = {k: ("y_mm", getattr(self, k)) for k in self._ARRAYS if k != "y_mm"}
        data["delta_r"] = ("y_mm", self.delta_r)
        return xr.Dataset(data, coords={"y_mm": self.y_mm}, attrs={k: str(v) for k, v in self.inputs.items()})


def _result(st: _Setup, ys: np.ndarray) -> ContactGeometry:
    both = np.concatenate([np.asarray(ys, float), [0.0]])
    r = _solve(st, both)
    if r["nocontact"][-1]:
        raise ProfileError(
            f"the profiles never touch with the wheelset centred (gauge {st.gauge:g} mm, taping lines {st.tl:g} mm "
            f"apart): {_spans(st)}; check gauge_mm and taping_line_distance_mm")
    if not r["valid"][-1]:
        side = "left" if (r["edgeL"][-1] or r["climbL"][-1]) else "right"
        raise ProfileError(
            f"the profiles do not touch properly with the wheelset centred: the {side} contact lies at the end of a "
            f"profile's data or on the flange (wheel y = {r['yp' + side[0].upper()][-1]:.2f} mm, rail y = "
            f"{r['u' + side[0].upper()][-1]:.2f} mm); check gauge_mm ({st.gauge:g}), taping_line_distance_mm "
            f"({st.tl:g}) and the profiles' orientation")
    z = r["h"][:-1] - r["h"][-1]
    return ContactGeometry(y_mm=np.asarray(ys, float), r_L=r["rL"][:-1], r_R=r["rR"][:-1],
                           delta_L=r["deltaL"][:-1], delta_R=r["deltaR"][:-1], phi=r["phi"][:-1], z_mm=z,
                           wheel_contact_L=r["ypL"][:-1], wheel_contact_R=r["ypR"][:-1],
                           rail_contact_L=r["uL"][:-1], rail_contact_R=r["uR"][:-1], valid=r["valid"][:-1],
                           inputs=dict(st.inputs))


def contact_geometry(wheel, rail, y_mm, *, out_of_range: str = "raise", **options) -> ContactGeometry:
    """Rigid contact of a wheelset on a track for lateral displacements ``y_mm``.

    For every displacement the global minimum of the vertical wheel/rail gap is found on each side (contact-point
    jumps included) and, with ``include_roll=True``, the roll angle and vertical displacement at which both wheels
    touch (the no-lift constraints z(y), phi(y) of thesis A.2).  Conventions: see the module docstring.

    Parameters
    ----------
    wheel : str, os.PathLike or Profile
        The (left) wheel profile; both wheels unless ``wheel_right`` is given.
    rail : str, os.PathLike or Profile
        The rail profile (both rails unless ``rail_right`` is given).
    y_mm : array_like
        Lateral displacements [mm], positive to the left.
    out_of_range : {"raise", "mask"}
        What to do with displacements beyond the profile pair's range (contact at the end of a profile's data or past
        a flange's steepest point, see ``limit``): raise a :class:`ProfileError` naming the range, or return them
        with ``valid`` False.
    **options
        ``wheel_right``, ``rail_right`` (profiles); ``gauge_mm`` (1435); ``taping_line_distance_mm`` (1500) or
        ``back_to_back_mm`` with ``taping_line_offset_mm`` (70, back face to taping line); ``rolling_radius_mm``
        (460, or a (left, right) pair); ``rail_inclination`` (0: the file as given; a tangent or 'a:b' turns the
        rail further, field side up); ``gauge_depth_mm`` (14) and ``gauge_datum`` ('origin' or 'top');
        ``include_roll`` (True: rigid wheelset; False: roll neglected in the contact search, as EN 15302's
        reference functions); ``limit`` ('flange_climb': the range ends where a contact passes the steepest point
        of a flange; 'flange_tip': where it passes the flange tip); ``resolution_mm`` (0.02, wheel sampling).

    Returns
    -------
    ContactGeometry

    Raises
    ------
    ProfileError
        Profiles that never touch (e.g. an absurd gauge), that do not touch properly when centred, or (``"raise"``)
        displacements out of range.
    """
    if out_of_range not in ("raise", "mask"):
        raise ProfileError(f"out_of_range {out_of_range!r}: use 'raise' or 'mask'")
    st = _setup(wheel, rail, **options)
    res = _result(st, np.atleast_1d(np.asarray(y_mm, dtype=float)))
    if out_of_range == "raise" and not res.valid.all():
        lo, hi = _range(st)
        bad = res.y_mm[~res.valid]
        raise ProfileError(f"lateral displacement {bad[np.argmax(np.abs(bad))]:g} mm is beyond the range of rigid "
                           f"contact of this profile pair, {lo:.3f}..{hi:.3f} mm ({_why(st)}); pass "
                           "out_of_range='mask' to get the points flagged instead")
    return res


def _spans(st: _Setup) -> str:
    w, r = st.wheels[0], st.rails[0]
    return (f"the wheel profile spans {st.tl / 2 + w.y0:.1f}..{st.tl / 2 + w.y1:.1f} mm from the track centre (taping "
            f"line at {st.tl / 2:g} mm), the rail {st.gauge / 2 + r.u[0] - r.u_gauge:.1f}.."
            f"{st.gauge / 2 + r.u[-1] - r.u_gauge:.1f} mm (gauge point at {st.gauge / 2:g} mm)")


def _why(st: _Setup) -> str:
    if st.limit == "flange_climb":
        return "flange climb (the contact passing the steepest point of a flange) or the end of the profile data"
    return "derailment (the contact passing a flange tip) or the end of the profile data"


def _range(st: _Setup, y_search: float = 30.0, tol: float = 1e-3) -> tuple[float, float]:
    """The interval of lateral displacements about 0 in which the contact is valid [mm]."""
    out = []
    for direction in (-1.0, 1.0):
        step = 0.5
        ys = direction * np.arange(step, y_search + step / 2, step)
        valid = _solve(st, ys)["valid"]
        if valid.all():
            out.append(direction * y_search)
            continue
        j = int(np.argmax(~valid))
        good = 0.0 if j == 0 else abs(ys[j - 1])
        bad = abs(ys[j])
        while bad - good > tol:
            mid = 0.5 * (good + bad)
            if _solve(st, np.array([direction * mid]))["valid"][0]:
                good = mid
            else:
                bad = mid
        out.append(direction * good)
    return out[0], out[1]


def contact_range(wheel, rail, **options) -> tuple[float, float]:
    """The range of lateral displacements [mm] in which a profile pair has valid rigid contact.

    Parameters
    ----------
    wheel, rail : str, os.PathLike or Profile
        As for :func:`contact_geometry`.
    **options
        As for :func:`contact_geometry` (``limit`` decides what ends the range: the steepest point of a flange or its
        tip; the end of the profile data always does).

    Returns
    -------
    tuple of float
        ``(y_min, y_max)`` [mm], to 0.001 mm; y_min < 0 is the right wheel's limit, y_max the left's.
    """
    return _range(_setup(wheel, rail, **options))


# --- the table of the railgen models ------------------------------------------------------------------------------

@dataclass(frozen=True)
class GeometryTable:
    """The wheel/rail geometry a railgen model reads, on the model's excursion grid (in, rad).

    Attributes
    ----------
    grid_in : numpy.ndarray
        Excursions dy [in], positive to the left.
    r_L, r_R : numpy.ndarray
        Rolling radii [in].
    delta_L, delta_R : numpy.ndarray
        Contact angles from the wheelset's body axes [rad].
    phi : numpy.ndarray
        Wheelset roll [rad].
    range_in : tuple of float
        The range of valid rigid contact (y_min, y_max) [in].
    extended : numpy.ndarray of bool
        Rows outside ``range_in``, extended linearly (``extend="linear"``).
    inputs : dict
    """

    grid_in: np.ndarray
    r_L: np.ndarray
    r_R: np.ndarray
    delta_L: np.ndarray
    delta_R: np.ndarray
    phi: np.ndarray
    range_in: tuple
    extended: np.ndarray
    inputs: dict = field(default_factory=dict)

    COLUMNS = ("r_L", "r_R", "delta_L", "delta_R", "phi")

    @property
    def table(self) -> np.ndarray:
        """The (n, 5) array of columns r_L, r_R, delta_L, delta_R, phi (the models' geometry input)."""
        return np.column_stack([getattr(self, c) for c in self.COLUMNS])

    def to_dict(self) -> dict:
        """The columns, grid, range and inputs as plain lists/values."""
        d = {"grid_in": self.grid_in.tolist(), **{c: getattr(self, c).tolist() for c in self.COLUMNS},
             "range_in": list(self.range_in), "extended": self.extended.tolist(), "inputs": dict(self.inputs)}
        return d


def geometry_table(wheel_left, wheel_right, rail, grid_in, *, extend: str | None = None, **options) -> GeometryTable:
    """The geometry table (r_L, r_R, delta_L, delta_R, phi against dy) of a profile pair for a railgen model.

    The columns are those of :func:`railgen.solvers.simulation.simulate.linear_geometry_table` and of the thesis's geometric
    nonlinearities (Section 2.1.2): a positive excursion moves the wheelset to the left, r_L grows, phi is positive
    with the left wheel up and the contact angles are measured from the wheelset's body axes.  The rigid contact
    (``include_roll=True`` by default here) gives the roll and vertical constraints of A.2.

    Parameters
    ----------
    wheel_left, wheel_right : str, os.PathLike or Profile
        The wheel profiles (the same file twice for a symmetric wheelset).
    rail : str, os.PathLike or Profile
        The rail profile (both rails; ``rail_right`` in ``options`` for another right rail).
    grid_in : array_like
        Excursions [in], e.g. ``model.geometry_grid()`` (201 points on -1..1 in).
    extend : {None, "linear", "flange"}
        Rigid contact ends at flange climb (the steepest point of the flange) or at the end of the profile data.  With
        None a grid reaching beyond is an error naming the range; with ``"linear"`` every column continues beyond
        each end of the range at its slope there (over the last 0.05 mm of the range); ``"flange"`` continues the
        radii and the roll so but holds the contact angles at their values at the ends (the flange angle: a linear
        angle would soon pass 90 degrees).  ``extended`` flags the rows beyond the range.
    **options
        As for :func:`contact_geometry` (``gauge_mm``, ``rolling_radius_mm``, ``include_roll``, ...).

    Returns
    -------
    GeometryTable

    Raises
    ------
    ProfileError
        A grid beyond the range without ``extend``, or profiles that never touch.
    """
    if extend not in (None, "linear", "flange"):
        raise ProfileError(f"extend {extend!r}: use None, 'linear' or 'flange'")
    options.setdefault("include_roll", True)
    st = _setup(wheel_left, rail, wheel_right=wheel_right, **options)
    grid = np.asarray(grid_in, dtype=float).ravel()
    y = grid * MM_PER_IN
    lo, hi = _range(st, y_search=max(30.0, float(np.max(np.abs(y))) + 1.0))
    inside = (y >= lo) & (y <= hi)
    if not inside.all() and extend is None:
        raise ProfileError(
            f"the excursion grid {grid.min():g}..{grid.max():g} in reaches beyond the range of rigid contact of this "
            f"profile pair, {lo / MM_PER_IN:.4f}..{hi / MM_PER_IN:.4f} in ({lo:.2f}..{hi:.2f} mm, ended by "
            f"{_why(st)}); pass extend='linear' to continue every column linearly at its slope at the ends of the "
            "range (extend='flange' holds the contact angles), or use a shorter grid")
    d = 0.05
    probe = np.array([lo, lo + d, hi - d, hi])
    ys = np.concatenate([y[inside], probe])
    r = _result(st, ys)
    cols = {"r_L": r.r_L, "r_R": r.r_R, "delta_L": r.delta_L, "delta_R": r.delta_R, "phi": r.phi}
    n_in = int(inside.sum())
    out = {}
    for name, v in cols.items():
        full = np.empty_like(y)
        full[inside] = v[:n_in]
        e = v[n_in:]
        left = y < lo
        right = y > hi
        hold = extend == "flange" and name.startswith("delta")
        full[left] = e[0] + (0.0 if hold else (e[1] - e[0]) / d) * (y[left] - lo)
        full[right] = e[3] + (0.0 if hold else (e[3] - e[2]) / d) * (y[right] - hi)
        out[name] = full
    inputs = {**st.inputs, "extend": extend}
    return GeometryTable(grid_in=grid, r_L=out["r_L"] / MM_PER_IN, r_R=out["r_R"] / MM_PER_IN,
                         delta_L=out["delta_L"], delta_R=out["delta_R"], phi=out["phi"],
                         range_in=(lo / MM_PER_IN, hi / MM_PER_IN), extended=~inside, inputs=inputs)
