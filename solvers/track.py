"""Random track alignment: the FRA spectra of Table 2.1 and (2.9), seen in time at a forward speed.

S_A(Omega) = 2 pi A_a Omega_c^2 / ((Omega^2 + Omega_A^2)(Omega^2 + Omega_c^2))  [in^2 per cycle/ft], Omega [rad/ft].
At speed v [ft/s] the alignment is a time signal with the one-sided spectrum per rad/s (as the Appendix C listing's
AIPSD):  S(omega) = S_A(omega/v) / (2 pi v) = A_a omega_c^2 v / ((omega^2 + omega_A^2)(omega^2 + omega_c^2)),
omega_c = Omega_c v, omega_A = Omega_A v.  Its variance is the integral over omega from 0 to infinity.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

__all__ = ["TrackClass", "track_class", "TRACK_CLASSES", "alignment_psd", "alignment_variance", "OMEGA_C",
           "OMEGA_A", "MPH"]

#: cut-off spatial frequencies [rad/ft]: Omega_c for all classes (listing WC = 0.2513/12 V), Omega_A of the deck
OMEGA_C = 0.2513
OMEGA_A = 0.0317
#: in/s per mph
MPH = 17.6


@dataclass(frozen=True)
class TrackClass:
    """One FRA track class (Table 2.1): alignment roughness A_a [in^2 ft] and the cut-off frequencies [rad/ft]."""

    number: int
    A_a: float
    A_c: float
    Omega_s: float
    Omega_A: float = OMEGA_A
    Omega_c: float = OMEGA_C


@lru_cache(maxsize=None)
def _classes() -> dict:
    text = resources.files("railgen").joinpath("data/track_classes.csv").read_text()
    rows = [r for r in csv.reader(line for line in text.splitlines() if not line.startswith("#"))]
    head, body = rows[0], rows[1:]
    out = {}
    for r in body:
        d = dict(zip(head, r))
        n = int(d["class"])
        out[n] = TrackClass(n, float(d["A_a"]), float(d["A_c"]), float(d["Omega_s"]))
    return out


TRACK_CLASSES = tuple(range(1, 7))


def track_class(number) -> TrackClass:
    """FRA class 1-6; anything else is an error listing the known classes."""
    try:
        return _classes()[int(number)]
    except (KeyError, ValueError, TypeError):
        raise ValueError(f"unknown track class {number!r}; known classes: 1, 2, 3, 4, 5, 6 (FRA, Table 2.1)") from None


def alignment_psd(omega, speed_in_s: float, cls: TrackClass) -> np.ndarray:
    """One-sided alignment PSD per rad/s [in^2 s/rad] at ``omega`` [rad/s] for a speed in in/s ((2.9) in time)."""
    if not speed_in_s > 0:
        raise ValueError(f"the speed must be positive, got {speed_in_s} in/s")
    v = speed_in_s / 12.0
    wc, wa = cls.Omega_c * v, cls.Omega_A * v
    w2 = np.asarray(omega, dtype=float) ** 2
    return cls.A_a * wc**2 * v / ((w2 + wa**2) * (w2 + wc**2))


def alignment_variance(omega_low: float, omega_high: float, speed_in_s: float, cls: TrackClass) -> float:
    """Closed-form integral of :func:`alignment_psd` between two frequencies [in^2] (partial fractions)."""
    v = speed_in_s / 12.0
    wc, wa = cls.Omega_c * v, cls.Omega_A * v
    F = lambda w: (np.arctan(w / wa) / wa - np.arctan(w / wc) / wc) / (wc**2 - wa**2)   # noqa: E731
    return float(cls.A_a * wc**2 * v * (F(omega_high) - F(omega_low)))
