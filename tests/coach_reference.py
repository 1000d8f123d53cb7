"""Independent, hand-built linear model of the passenger coach (``railgen/data/coach.toml``) at the ``conical`` level.

This file is a *test reference*: it does not import ``railgen.derivation`` or ``railgen.solvers``.  It reads the
coach's parameters from the TOML (tomllib + pint, everything in SI), writes the equations of motion by hand and
returns the first-order state matrix A(V) for x = [q; q_dot; e], e the yaw dampers' internal strokes.

What it is independent of, and what not: the code (no import of railgen's derivation or solvers; the equations typed
from the print and the elements written by hand), but not railgen's modelling conventions, which it shares by
design, so a convention railgen got wrong would be reproduced here and pass:

* roll moments act on the bogie only: the primary vertical elements see the wheelset's geometric roll (a1/a) y_w
  but their force enters the bogie roll row alone (``acting=[ft]`` below), the moment on the wheelset being taken
  by the rail -- railgen's convention (derivation/vehicle.py, point 3: "a roll element on a wheelset acts on the
  truck only");
* no gravity term in roll: no pendulum (gravitational roll) stiffness of the preloaded vertical springs in the
  bogie's or the carbody's roll row (the wheelsets' gravitational stiffness L_A a1/a y of A.8.21 is there, from the
  print) -- the coach's description switches railgen's own term off to match (``gravity_roll = false`` in
  railgen/data/coach.toml; railgen's default is on);
* the half carbody carries half the carbody's mass and roll inertia (``half = 0.5`` below) and no yaw -- railgen's
  half-carbody variant (derivation/description.py).

The check whose conventions come from elsewhere is tests/test_peer_vehicle.py: the Cooperrider car
(railgen/data/cooperrider.toml) against the eigenvalues of DYTSI's own equations, a peer code's (its gravitational
roll terms included), and closed forms written from DYTSI's sources rather than railgen's derivation.

Wheelsets: A.8.21, A.8.22 of the seed (Arslan 1980, Appendix A; transcribed in ``tests/seed_equations.py``) with
the track input u_L = u_psi = 0 (the Jacobian at rest on straight, perfect track):

    M y'' + 2 f11/V (1 + a1 r0/a) y' - 2 f11 psi + 2 f12/V psi' + L_A a1/a y                        = F_susp_y
    I_wz psi'' + I_wy a1 V/(a r0) y' + 2 a f33 lambda/r0 y - 2 f12/V (1 + a1 r0/a) y' + 2 f12 psi
        + (2 a^2 f33 + 2 f22)/V psi' - L_A a delta0 psi                                              = M_susp_z

(``I_wx`` of the seed is the wheelset yaw inertia, ``Iwz`` of the TOML; the f-coefficients are per wheel.)

Bodies: wheelsets (lateral y, yaw psi), the bogie frame (lateral, yaw, roll), the carbody (lateral, roll, and yaw for
the full carbody); the half carbody has one bogie, half the carbody's mass and roll inertia and no carbody yaw.  The
truck and carbody equations are Newton's, rigid bodies with diagonal inertia, no gravity (pendulum) term in roll and
no other coupling than the suspension -- the same physics the description states.

Suspension, by hand (sign convention: the lateral displacement of a body point at (x, z) from the body's c.g. is
y + x psi - z phi; a stroke is body A's point minus body B's point; a linear element of rate k and stroke s = g.q
adds k g g^T to K, i.e. the generalised force -k s ds/dq):

* primary longitudinal pair at +-b1: stroke b1 (psi_w - psi_t) on each side, the two give 2 kpx b1^2 (psi_w - psi_t);
* primary lateral spring / damper, two axleboxes at the wheelset's centre line (z = 0 on the wheelset, z = -htp
  below the bogie c.g.), at the axle's x = +-l1 on the bogie: s = y_w - (y_t + x psi_t + htp phi_t), 2 kpy, 2 cpy;
* primary vertical spring / damper pair at +-b1 between the wheelset's geometric roll phi_w = (a1/a) y_w (A.8.20)
  and the bogie-frame roll: s = b1 (phi_w - phi_t), 2 kpz b1^2, 2 cpz b1^2.  The wheelset has no roll degree of
  freedom: the moment on it is taken by the rail (the normal-load problem neglects the suspension roll moment,
  A.4 / A.6.8, F_z* = L_A), so the element's force acts on the bogie roll only (a non-symmetric K and C term);
* secondary lateral spring pair (one per side): z = hts above the bogie c.g., z = -hcs below the carbody c.g., at
  the bogie centre X on the carbody: s = y_t - hts phi_t - (y_c + X psi_c + hcs phi_c), 2 ksy; the damper the same
  with htd, hcd and 2 csy;
* secondary vertical pair at +-b2 (spring) and +-b2d (damper): s = b (phi_t - phi_c), 2 ksz b2^2, 2 csz b2d^2;
* secondary longitudinal pair at +-b2: 2 ksx b2^2 (psi_t - psi_c);
* yaw damper pair at +-byd, a Maxwell element (spring kyd in series with damper cyd, massless node), internal state
  e per bogie: s = byd (psi_t - psi_c), F = kyd (s - e) = cyd e', the pair's moment on the bogie yaw -2 byd F and on
  the carbody yaw +2 byd F.
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources

import numpy as np
import pint

_UREG = pint.UnitRegistry()

#: the elements this hand model implements, as the description states them (name, kind, bodies, direction, lateral
#: spacing or heights, rate parameters, count); the test checks the TOML still has exactly these
ELEMENTS = (
    ("primary_longitudinal", "spring", ("wheelset", "truck"), "longitudinal", "b1", ("kpx",), 1),
    ("primary_lateral", "spring", ("wheelset", "truck"), "lateral", ("0", "-htp"), ("kpy",), 2),
    ("primary_lateral_damper", "damper", ("wheelset", "truck"), "lateral", ("0", "-htp"), ("cpy",), 2),
    ("primary_vertical", "spring", ("wheelset", "truck"), "vertical", "b1", ("kpz",), 1),
    ("primary_vertical_damper", "damper", ("wheelset", "truck"), "vertical", "b1", ("cpz",), 1),
    ("secondary_lateral", "spring", ("truck", "carbody"), "lateral", ("hts", "-hcs"), ("ksy",), 2),
    ("secondary_lateral_damper", "damper", ("truck", "carbody"), "lateral", ("htd", "-hcd"), ("csy",), 2),
    ("secondary_vertical", "spring", ("truck", "carbody"), "vertical", "b2", ("ksz",), 1),
    ("secondary_vertical_damper", "damper", ("truck", "carbody"), "vertical", "b2d", ("csz",), 1),
    ("secondary_longitudinal", "spring", ("truck", "carbody"), "longitudinal", "b2", ("ksx",), 1),
    ("yaw_damper", "maxwell", ("truck", "carbody"), "longitudinal", "byd", ("kyd", "cyd"), 1),
)


def toml_elements(raw: dict) -> tuple:
    """The description's elements in the form of :data:`ELEMENTS`."""
    return tuple((e["name"], e["kind"], tuple(e["between"]), e["direction"],
                  e.get("lateral_spacing", tuple(e.get("heights", ()))),
                  tuple(e[k] for k in ("stiffness", "damping") if k in e), e.get("count", 1))
                 for e in raw["elements"])


def coach_raw() -> dict:
    return tomllib.loads(resources.files("railgen").joinpath("data/coach.toml").read_text())


def _si(value):
    """A TOML parameter in SI base units (a float, or a tuple for a list)."""
    if isinstance(value, (list, tuple)):
        return tuple(_si(v) for v in value)
    if isinstance(value, (int, float)):
        return float(value)
    q = _UREG.Quantity(value).to_base_units()
    return float(q.magnitude)


def coach_parameters_si(raw: dict | None = None) -> dict:
    """Every [parameters] entry of the coach in SI base units (kg, m, s, rad)."""
    raw = coach_raw() if raw is None else raw
    return {k: _si(v) for k, v in raw["parameters"].items()}


@dataclass(frozen=True)
class LinearModel:
    """M q'' + C(V) q' + K(V) q + (Maxwell coupling) = 0, and the first-order A(V)."""
    coordinates: tuple
    M: np.ndarray
    C: callable            # V -> C
    K: callable            # V -> K
    Ke: np.ndarray         # force on q from the internal strokes: M q'' + C q' + K q + Ke e = 0
    Ge: np.ndarray         # cyd e' = kyd (G q - e):  e' = (Ge q - De e)
    De: np.ndarray

    def A(self, V: float) -> np.ndarray:
        n, m = len(self.coordinates), self.Ge.shape[0]
        Minv = np.linalg.inv(self.M)
        A = np.zeros((2 * n + m, 2 * n + m))
        A[:n, n:2 * n] = np.eye(n)
        A[n:2 * n, :n] = -Minv @ self.K(V)
        A[n:2 * n, n:2 * n] = -Minv @ self.C(V)
        A[n:2 * n, 2 * n:] = -Minv @ self.Ke
        A[2 * n:, :n] = self.Ge
        A[2 * n:, 2 * n:] = -self.De
        return A

    @property
    def states(self) -> list:
        return [*self.coordinates, *(f"{q}_dot" for q in self.coordinates),
                *(f"e_yaw_damper_{t + 1}" for t in range(self.Ge.shape[0]))]


def coach_conical(variant: str = "half", p: dict | None = None) -> LinearModel:
    """The coach's linear model at the conical level, ``half`` (one bogie, 9 coordinates + 1 internal state) or
    ``full`` (two bogies, carbody yaw: 17 coordinates + 2 internal states).  Coordinates in railgen's order:
    wheelsets and bogie per truck, then the carbody."""
    p = coach_parameters_si() if p is None else p
    full = variant == "full"
    centres = [p["L"], -p["L"]] if full else [p["L"]]
    axles = [p["l1"], -p["l1"]]
    coords = []
    for t in range(len(centres)):
        for j in range(2):
            i = 2 * t + j + 1
            coords += [f"y_w{i}", f"psi_w{i}"]
        coords += [f"y_t{t + 1}", f"psi_t{t + 1}", f"phi_t{t + 1}"]
    coords += ["y_c", "phi_c"] + (["psi_c"] if full else [])
    n = len(coords)
    ix = {c: k for k, c in enumerate(coords)}

    # --- mass matrix --------------------------------------------------------------------------------------------
    half = 1.0 if full else 0.5
    inertia = {"y_w": p["Mw"], "psi_w": p["Iwz"], "y_t": p["Mt"], "psi_t": p["Itz"], "phi_t": p["Itx"],
               "y_c": half * p["Mc"], "phi_c": half * p["Icx"], "psi_c": p["Icz"]}
    M = np.diag([inertia[c.rstrip("0123456789")] for c in coords])

    # --- suspension: K_s, C_s from strokes ----------------------------------------------------------------------
    Ks, Cs = np.zeros((n, n)), np.zeros((n, n))

    def g(**coef):
        v = np.zeros(n)
        for c, val in coef.items():
            if c in ix:                       # psi_c is absent from the half carbody
                v[ix[c]] += val
        return v

    def add(Mat, rate, stroke, acting=None):
        """rate * (acting-masked stroke gradient) outer stroke: generalised force -rate s ds/dq on ``acting``."""
        w = stroke.copy()
        if acting is not None:
            mask = np.zeros(n)
            for c in acting:
                mask[ix[c]] = 1.0
            w = w * mask
        Mat += rate * np.outer(w, stroke)

    a1a = p["a1"] / p["a"]
    Ge_rows = []
    for t, X in enumerate(centres, start=1):
        yt, pt, ft = f"y_t{t}", f"psi_t{t}", f"phi_t{t}"
        for j, x in enumerate(axles):
            i = 2 * (t - 1) + j + 1
            yw, pw = f"y_w{i}", f"psi_w{i}"
            # primary longitudinal pair -> yaw
            add(Ks, 2 * p["kpx"] * p["b1"] ** 2, g(**{pw: 1.0, pt: -1.0}))
            # primary lateral (two axleboxes), attachment on the bogie at (x, -htp)
            s = g(**{yw: 1.0, yt: -1.0, pt: -x, ft: -p["htp"]})
            add(Ks, 2 * p["kpy"], s)
            add(Cs, 2 * p["cpy"], s)
            # primary vertical pair at +-b1: wheelset geometric roll (a1/a) y_w against the bogie roll
            s = g(**{yw: a1a, ft: -1.0})
            add(Ks, 2 * p["kpz"] * p["b1"] ** 2, s, acting=[ft])
            add(Cs, 2 * p["cpz"] * p["b1"] ** 2, s, acting=[ft])
        # secondary lateral spring / damper pairs
        add(Ks, 2 * p["ksy"], g(**{yt: 1.0, ft: -p["hts"], "y_c": -1.0, "psi_c": -X, "phi_c": -p["hcs"]}))
        add(Cs, 2 * p["csy"], g(**{yt: 1.0, ft: -p["htd"], "y_c": -1.0, "psi_c": -X, "phi_c": -p["hcd"]}))
        # secondary vertical pairs (roll)
        add(Ks, 2 * p["ksz"] * p["b2"] ** 2, g(**{ft: 1.0, "phi_c": -1.0}))
        add(Cs, 2 * p["csz"] * p["b2d"] ** 2, g(**{ft: 1.0, "phi_c": -1.0}))
        # secondary longitudinal pair (yaw)
        add(Ks, 2 * p["ksx"] * p["b2"] ** 2, g(**{pt: 1.0, "psi_c": -1.0}))
        # yaw damper pair: F = kyd (s - e), s = byd (psi_t - psi_c); generalised force -2 F ds/dq
        s = p["byd"] * g(**{pt: 1.0, "psi_c": -1.0})
        add(Ks, 2 * p["kyd"], s)
        Ge_rows.append(s)
    Ge_unit = np.array(Ge_rows)                          # s_t = Ge_unit[t] . q
    m = len(centres)
    Ke = -2 * p["kyd"] * Ge_unit.T                       # + 2 kyd ds/dq * e (moves to the left side as -...)
    Ge = p["kyd"] / p["cyd"] * Ge_unit                   # e' = kyd/cyd (s - e)
    De = p["kyd"] / p["cyd"] * np.eye(m)

    # --- wheelsets: A.8.21, A.8.22 (u = 0) ------------------------------------------------------------------------
    f11, f12, f22, f33 = p["f11"], p["f12"], p["f22"], p["f33"]
    a, r0, LA, lam, a1, Iwy = p["a"], p["r0"], p["LA"], p["lambda"], p["a1"], p["Iwy"]
    wheel = [(ix[f"y_w{i}"], ix[f"psi_w{i}"], p["delta0"][(i - 1) % 2]) for i in range(1, 2 * len(centres) + 1)]

    def K(V):
        Kw = Ks.copy()
        for y, s_, d0 in wheel:
            Kw[y, y] += LA * a1 / a
            Kw[y, s_] += -2 * f11
            Kw[s_, y] += 2 * a * f33 * lam / r0
            Kw[s_, s_] += 2 * f12 - LA * a * d0
        return Kw

    def C(V):
        Cw = Cs.copy()
        for y, s_, _ in wheel:
            Cw[y, y] += 2 * f11 / V * (1 + a1 * r0 / a)
            Cw[y, s_] += 2 * f12 / V
            Cw[s_, y] += Iwy * a1 * V / (a * r0) - 2 * f12 / V * (1 + a1 * r0 / a)
            Cw[s_, s_] += (2 * a ** 2 * f33 + 2 * f22) / V
        return Cw

    return LinearModel(tuple(coords), M, C, K, Ke, Ge, De)


def rightmost(A: np.ndarray) -> float:
    return float(np.max(np.linalg.eigvals(A).real))


def critical_speed(A_of_V, v_min: float = 1.0, v_max: float = 150.0, step: float = 0.5, rtol: float = 1e-4):
    """The lowest speed in [v_min, v_max] where the rightmost eigenvalue of A(V) crosses zero from the left
    (a scan at ``step``, then bisection to ``rtol``); None when there is none."""
    from scipy.optimize import brentq
    speeds = np.arange(v_min, v_max + 0.5 * step, step)
    f = lambda v: rightmost(A_of_V(v))  # noqa: E731
    prev = f(speeds[0])
    if prev >= 0:
        return float(speeds[0])
    for v0, v1 in zip(speeds[:-1], speeds[1:]):
        cur = f(v1)
        if cur >= 0:
            return float(brentq(f, v0, v1, xtol=rtol * v0, rtol=1e-12))
        prev = cur
    return None
