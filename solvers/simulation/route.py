"""The track's design geometry along a route: curvature and cant, with clothoid transitions (issue 25's input).

A route is a sequence of segments along the track centreline's arclength s.  On each segment the curvature
kappa = 1/R and the cant angle phi_se are linear in s: a straight (0 and 0), a transition curve (a clothoid:
kappa and phi_se ramp linearly, so the lateral acceleration and the roll rate build up at a constant rate) or a
circular curve (both constant).  Curvature and cant are continuous from one segment to the next, as on a real track
(a jump would be an infinite lateral jerk); a route that is not is refused, naming the segment.

Signs: kappa > 0 is a curve towards +y (the thesis's lateral axis) and phi_se > 0 raises its outer rail, so that
gravity balances the centrifugal acceleration at the balance speed.  The unbalanced lateral acceleration in the
track plane, towards the outside of the curve, is V^2 kappa - g phi_se to first order in the cant
(:func:`unbalanced_acceleration`).  Lengths are in inches and angles in radians (railgen's internal units).

This module gives the inputs only; the curving terms of the equations of motion belong to the derivation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Segment", "Route", "Curve", "curve_route", "cant_angle", "unbalanced_acceleration", "balance_speed"]

_KINDS = ("straight", "transition", "curve")


@dataclass(frozen=True)
class Segment:
    """One stretch of a route, curvature and cant linear in its arclength.

    Attributes
    ----------
    kind : {"straight", "transition", "curve"}
    length : float
        [in], positive.
    curvature_start, curvature_end : float
        kappa = 1/R at its ends [1/in]; equal on a straight (zero) and on a curve.
    cant_start, cant_end : float
        phi_se at its ends [rad]; likewise.
    """

    kind: str
    length: float
    curvature_start: float = 0.0
    curvature_end: float = 0.0
    cant_start: float = 0.0
    cant_end: float = 0.0


@dataclass(frozen=True)
class Route:
    """A route: segments end to end from s = 0.

    Raises
    ------
    ValueError
        On an unknown segment kind, a length that is not positive and finite, a straight with curvature or cant, a
        curve whose curvature or cant changes along it, or curvature or cant that jumps between two segments (the
        message names the segment and the field).
    """

    segments: tuple

    def __post_init__(self):
        segs = tuple(self.segments)
        object.__setattr__(self, "segments", segs)
        if not segs:
            raise ValueError("a route needs at least one segment")
        for k, sg in enumerate(segs):
            where = f"segment {k} ({sg.kind})"
            if sg.kind not in _KINDS:
                raise ValueError(f"segment {k}: unknown kind {sg.kind!r}; known kinds: {', '.join(_KINDS)}")
            values = (sg.length, sg.curvature_start, sg.curvature_end, sg.cant_start, sg.cant_end)
            if not all(math.isfinite(v) for v in values):
                raise ValueError(f"{where}: its length, curvature and cant must be finite numbers")
            if not sg.length > 0:
                raise ValueError(f"{where}: length must be positive, got {sg.length:g} in")
            if sg.kind == "straight" and any((sg.curvature_start, sg.curvature_end, sg.cant_start, sg.cant_end)):
                raise ValueError(f"{where}: a straight has no curvature and no cant; make it a transition or a curve")
            if sg.kind == "curve" and (sg.curvature_start != sg.curvature_end or sg.cant_start != sg.cant_end):
                raise ValueError(f"{where}: a circular curve has constant curvature and cant; a changing one is a "
                                 "transition")
        for k, (a, b) in enumerate(zip(segs, segs[1:]), start=1):
            for field, x, y in (("curvature", a.curvature_end, b.curvature_start),
                                ("cant", a.cant_end, b.cant_start)):
                if not math.isclose(x, y, rel_tol=1e-12, abs_tol=1e-15):
                    raise ValueError(f"segment {k} ({b.kind}): its {field} starts at {y:g} where segment {k - 1} "
                                     f"ends at {x:g}; a route's curvature and cant are continuous (put a "
                                     "transition between them)")

    @property
    def length(self) -> float:
        """The route's length [in]."""
        return float(sum(sg.length for sg in self.segments))

    def at(self, s):
        """Curvature, its rate along s, cant and its rate at arclengths ``s`` [in].

        Parameters
        ----------
        s : float or array_like
            Positions on the route, 0 <= s <= :attr:`length`.

        Returns
        -------
        dict
            ``curvature`` [1/in], ``curvature_rate`` d kappa / ds [1/in^2], ``cant`` [rad], ``cant_rate``
            d phi_se / ds [rad/in], each of the shape of ``s``.  At a joint the rates are those of the segment
            that starts there.

        Raises
        ------
        ValueError
            For a position off the route.
        """
        s = np.asarray(s, dtype=float)
        if np.any(~np.isfinite(s)) or np.any(s < 0) or np.any(s > self.length * (1 + 1e-12)):
            raise ValueError(f"positions must lie on the route, 0 to {self.length:g} in; got {s.min():g} to "
                             f"{s.max():g} in")
        ends = np.cumsum([sg.length for sg in self.segments])
        k = np.minimum(np.searchsorted(ends, s, side="right"), len(self.segments) - 1)
        start = np.concatenate([[0.0], ends[:-1]])[k]
        seg = self.segments
        length = np.array([sg.length for sg in seg])[k]
        k0, k1 = np.array([sg.curvature_start for sg in seg])[k], np.array([sg.curvature_end for sg in seg])[k]
        c0, c1 = np.array([sg.cant_start for sg in seg])[k], np.array([sg.cant_end for sg in seg])[k]
        u = (s - start) / length
        return {"curvature": k0 + (k1 - k0) * u, "curvature_rate": (k1 - k0) / length,
                "cant": c0 + (c1 - c0) * u, "cant_rate": (c1 - c0) / length}

    def to_dict(self) -> dict:
        """The segments as JSON-ready dicts (lengths [in], curvatures [1/in], cants [rad])."""
        return {"segments": [{"kind": sg.kind, "length_in": float(sg.length),
                              "curvature_per_in": [float(sg.curvature_start), float(sg.curvature_end)],
                              "cant_rad": [float(sg.cant_start), float(sg.cant_end)]} for sg in self.segments]}

    def in_time(self, speed: float, t):
        """The route run at a constant ``speed`` [in/s] from s = 0: curvature, cant and their time rates at times
        ``t`` [s] (d/dt = V d/ds); ``curvature_rate`` and ``cant_rate`` are then per second."""
        if not speed > 0:
            raise ValueError(f"speed must be positive, got {speed:g} in/s")
        got = self.at(speed * np.asarray(t, dtype=float))
        return {"curvature": got["curvature"], "curvature_rate": speed * got["curvature_rate"],
                "cant": got["cant"], "cant_rate": speed * got["cant_rate"]}


@dataclass(frozen=True)
class Curve:
    """A constant (circular) curve: its curvature and cant, the input of steady-state curving and of the analyses in
    a curve.

    Attributes
    ----------
    curvature : float
        kappa = 1/R [1/in]; positive for a curve towards +y, 0 for tangent track.
    cant : float
        phi_se [rad], positive raising the outer rail of a curve towards +y.

    Raises
    ------
    ValueError
        A curvature or cant that is not finite, or a cant of 0.3 rad or more (the equations are first order in it).
    """

    curvature: float
    cant: float = 0.0

    def __post_init__(self):
        if not (math.isfinite(self.curvature) and math.isfinite(self.cant)):
            raise ValueError(f"a curve's curvature and cant must be finite, got {self.curvature!r} and {self.cant!r}")
        if abs(self.cant) >= 0.3:
            raise ValueError(f"cant {self.cant:g} rad: the curved-track equations are first order in the cant "
                             "(give it in radians, below 0.3)")

    @classmethod
    def from_radius(cls, radius: float, cant: float = 0.0) -> "Curve":
        """The curve of ``radius`` [in] (negative: towards -y) and ``cant`` [rad]."""
        if not math.isfinite(radius) or radius == 0:
            raise ValueError(f"radius must be a finite, nonzero length (negative: a curve towards -y), got {radius!r}")
        return cls(1.0 / radius, cant)

    @property
    def radius(self) -> float:
        """R [in] (infinite on tangent track)."""
        return math.inf if self.curvature == 0 else 1.0 / self.curvature

    def inputs(self) -> np.ndarray:
        """The generated models' curve input c = (kappa, kappadot, phi_se, phidot_se): the rates are zero."""
        return np.array([self.curvature, 0.0, self.cant, 0.0])

    def to_dict(self) -> dict:
        return {"curvature_per_in": float(self.curvature), "radius_in": float(self.radius), "cant_rad": float(self.cant)}


def curve_route(radius: float, cant: float, transition: float, curve: float, straight: float = 0.0) -> Route:
    """Straight - transition - curve - transition - straight: a curve of ``radius`` [in] (negative: towards -y) and
    ``cant`` [rad], entered and left by clothoids of length ``transition`` [in], ``curve`` [in] of circular curve,
    and ``straight`` [in] of straight track before and after (none when 0).

    Examples
    --------
    >>> r = curve_route(1600 / 0.0254, cant_angle(110.0, 1500.0), 100 / 0.0254, 300 / 0.0254, 50 / 0.0254)
    >>> round(float(1 / r.at(r.length / 2)["curvature"]) * 0.0254, 6)
    1600.0
    """
    if not math.isfinite(radius) or radius == 0:
        raise ValueError(f"radius must be a finite, nonzero length (negative: a curve towards -y), got {radius!r}")
    kappa = 1.0 / radius
    segs = [Segment("straight", straight)] if straight else []
    segs += [Segment("transition", transition, 0.0, kappa, 0.0, cant), Segment("curve", curve, kappa, kappa, cant, cant),
             Segment("transition", transition, kappa, 0.0, cant, 0.0)]
    segs += [Segment("straight", straight)] if straight else []
    return Route(tuple(segs))


def cant_angle(height: float, base: float) -> float:
    """The cant angle phi_se = asin(h / b) [rad] of the outer rail raised by ``height`` over a rail-head distance
    ``base`` (any one length unit for both); DYTSI's 110 mm over 1500 mm gives its 0.073399221302151."""
    if not base > 0 or not 0 <= abs(height) < base:
        raise ValueError(f"the cant height must be smaller than the base, got {height:g} over {base:g}")
    return math.asin(height / base)


def unbalanced_acceleration(speed, curvature, cant, g: float):
    """The lateral acceleration the vehicle's suspension and the rails carry, V^2 kappa - g phi_se, to first order
    in the cant [in/s^2 with ``speed`` in in/s and ``g`` in in/s^2]."""
    return np.asarray(speed, dtype=float) ** 2 * curvature - g * np.asarray(cant, dtype=float)


def balance_speed(curvature: float, cant: float, g: float) -> float:
    """The speed at which the cant balances the curve, V = sqrt(g phi_se / kappa) (no unbalanced acceleration)."""
    if curvature == 0 or cant / curvature <= 0:
        raise ValueError("a balance speed needs a curve and a cant towards its outside (of the curvature's sign)")
    return math.sqrt(g * cant / curvature)
