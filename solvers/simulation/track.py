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

from railgen.units import IN_S_PER_MPH

__all__ = ["TrackClass", "track_class", "TRACK_CLASSES", "alignment_psd", "alignment_variance", "OMEGA_C",
           "OMEGA_A", "MPH", "AlignmentRealization", "synthesize_alignment", "spatial_psd", "axle_inputs",
           "SpectrumTrack", "track_input", "TRACK_SPECS"]

#: cut-off spatial frequencies [rad/ft]: Omega_c for all classes (listing WC = 0.2513/12 V), Omega_A of the deck
OMEGA_C = 0.2513
OMEGA_A = 0.0317
#: in/s per mph
MPH = IN_S_PER_MPH


@dataclass(frozen=True)
class TrackClass:
    """One FRA track class (Table 2.1): alignment roughness A_a [in^2 ft] and the cut-off frequencies [rad/ft]."""

    number: int
    A_a: float
    A_c: float
    Omega_s: float
    Omega_A: float = OMEGA_A
    Omega_c: float = OMEGA_C
    #: a factor the roughness A_a (so the PSD) carries: 1 for the class as tabulated (``fra:6*0.01``: a hundredth)
    scale: float = 1.0

    @property
    def label(self) -> str:
        return f"fra:{self.number}" + (f"*{self.scale:g}" if self.scale != 1.0 else "")

    #: the amplitude that scales the spectrum (the sensitivities' ``track:A_a``)
    amplitude_name = "A_a"

    @property
    def amplitude(self) -> float:
        return self.A_a

    def temporal_psd(self, omega, speed_in_s: float) -> np.ndarray:
        """One-sided alignment PSD per rad/s [in^2 s/rad] at a speed [in/s] ((2.9) in time)."""
        return alignment_psd(omega, speed_in_s, self)

    def variance(self, omega_low: float, omega_high: float, speed_in_s: float) -> float:
        """The alignment variance between two frequencies [rad/s] at a speed [in/s] [in^2]."""
        return alignment_variance(omega_low, omega_high, speed_in_s, self)

    def realization(self, length_ft: float, dx_ft: float, seed: int) -> "AlignmentRealization":
        """A realization for the time simulation (:func:`synthesize_alignment`)."""
        return synthesize_alignment(length_ft, dx_ft, self, seed)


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


@dataclass(frozen=True)
class SpectrumTrack:
    """A track alignment given by a spectrum of :mod:`railgen.solvers.simulation.track_spectra` (SI: the ERRI B176 spectra,
    a user PSD table, a measured trace's estimate), seen by the SL in railgen's units (in, s).

    Attributes
    ----------
    label : str
        ``erri:low``, ``psd:FILE``, ...
    spectrum : railgen.solvers.simulation.track_spectra.TrackSpectrum
    scale : float
        A factor on the spectrum (1: as published; the sensitivities' ``track:scale``).
    """

    label: str
    spectrum: object
    scale: float = 1.0
    number = None
    amplitude_name = "scale"

    @property
    def amplitude(self) -> float:
        return self.scale

    def temporal_psd(self, omega, speed_in_s: float) -> np.ndarray:
        """One-sided alignment PSD per rad/s [in^2 s/rad]: S(omega / v) / v of the spatial one, in inches."""
        from .track_spectra import IN_PER_M, M_PER_IN
        return self.scale * self.spectrum.temporal_psd(omega, speed_in_s * M_PER_IN) * IN_PER_M ** 2

    def variance(self, omega_low: float, omega_high: float, speed_in_s: float) -> float:
        """The alignment variance between two frequencies [rad/s] at a speed [in/s] [in^2] (the spectrum's own
        integral over the wavelengths they are at that speed)."""
        from .track_spectra import IN_PER_M, M_PER_IN
        v = speed_in_s * M_PER_IN
        longest = np.inf if omega_low <= 0 else 2 * np.pi * v / omega_low
        return float(self.scale * self.spectrum.variance(2 * np.pi * v / omega_high, longest) * IN_PER_M ** 2)

    def realization(self, length_ft: float, dx_ft: float, seed: int) -> "AlignmentRealization":
        """A realization for the time simulation: :func:`railgen.solvers.simulation.track_spectra.synthesize` (a sum of
        cosines by inverse FFT, periodic over its length) in inches, its slope dy/dx by the same FFT (exact for
        the periodic realization)."""
        from .track_spectra import IN_PER_M, M_PER_IN, synthesize
        if not (length_ft > 0 and dx_ft > 0):
            raise ValueError("the track length and step must be positive")
        r = synthesize(self.spectrum, (length_ft + 2 * dx_ft) * 12 * M_PER_IN, dx_ft * 12 * M_PER_IN, seed)
        y = np.sqrt(self.scale) * r.alignment * IN_PER_M                       # [in]
        n = len(y)
        k = 2 * np.pi * np.fft.rfftfreq(n, d=dx_ft)                             # [rad/ft]
        slope = np.fft.irfft(1j * k * np.fft.rfft(y), n)                        # [in/ft]
        return AlignmentRealization(dx_ft, y, slope, seed, self)


#: the track inputs by specification (:func:`track_input`)
TRACK_SPECS = ("fra:N", "erri:low", "erri:high", "psd:FILE", "measured:FILE", "any of them *FACTOR (the PSD "
               "times FACTOR)")


def track_input(spec):
    """A track input from a specification: ``fra:1`` .. ``fra:6`` (or the number alone; FRA classes, Table 2.1),
    ``erri:low`` / ``erri:high`` (ERRI B176), ``psd:FILE`` (a user PSD table,
    :func:`railgen.solvers.simulation.track_spectra.psd_table_spectrum`), ``measured:FILE`` (a measured track geometry file:
    its alignment's Welch spectrum, :func:`railgen.solvers.simulation.track_spectra.measured_track`); any of them followed by
    ``*FACTOR`` has its PSD times FACTOR (its amplitudes times sqrt(FACTOR): ``fra:6*1e-6``, a vanishing track).
    A TrackClass or SpectrumTrack passes through.

    Parameters
    ----------
    spec : str, int, TrackClass or SpectrumTrack
        The specification (what ``--track`` takes).

    Returns
    -------
    TrackClass or SpectrumTrack
        Either gives the alignment's temporal PSD at a speed (SL) and realizations (simulation).

    Raises
    ------
    ValueError
        For any other specification, naming the known ones.
    """
    if hasattr(spec, "temporal_psd"):
        return spec
    text = str(spec).strip()
    base, star, factor = text.rpartition("*")
    if star:
        try:
            f = float(factor)
        except ValueError:
            raise ValueError(f"track {spec!r}: expected SPEC*FACTOR with FACTOR a number (the spectrum's factor, "
                             "e.g. fra:6*0.01)") from None
        if not f > 0:
            raise ValueError(f"track {spec!r}: the spectrum's factor must be positive")
        t = track_input(base)
        if isinstance(t, TrackClass):
            from dataclasses import replace
            return replace(t, A_a=t.A_a * f, scale=t.scale * f)
        from dataclasses import replace
        return replace(t, scale=t.scale * f, label=text)
    kind, _, arg = text.partition(":")
    if not arg and kind.isdigit():
        return track_class(int(kind))
    if kind == "fra":
        return track_class(int(arg) if arg.isdigit() else arg)
    from . import track_spectra as ts
    if kind == "erri":
        return SpectrumTrack(text, ts.erri_spectrum(arg))
    if kind == "psd":
        return SpectrumTrack(text, ts.psd_table_spectrum(arg))
    if kind == "measured":
        return SpectrumTrack(text, ts.measured_track(arg).spectrum())
    raise ValueError(f"unknown track {spec!r}; known: {', '.join(TRACK_SPECS)}")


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


# --- synthesis in space: white noise through the shaping filter (2.13)-(2.15) ------------------------------------
@dataclass(frozen=True)
class AlignmentRealization:
    """One realization of the alignment in space, sampled every ``dx`` feet from x = 0.

    Attributes
    ----------
    dx : float
        Spatial step [ft].
    y : numpy.ndarray
        Alignment [in].
    slope : numpy.ndarray
        dy/dx [in/ft] (the filter's second state), so that an axle at speed v [ft/s] sees the rate v * slope.
    seed : int
    track : TrackClass
    """

    dx: float
    y: np.ndarray
    slope: np.ndarray
    seed: int
    track: TrackClass

    def at(self, x_ft) -> tuple[np.ndarray, np.ndarray]:
        """Alignment and slope at positions ``x_ft`` (linear interpolation; outside the realization is an error)."""
        x = np.asarray(x_ft, dtype=float)
        end = self.dx * (len(self.y) - 1)
        if np.any(x < 0) or np.any(x > end):
            raise ValueError(f"track position outside the realization (0 to {end:.1f} ft): synthesize a longer one")
        grid = np.arange(len(self.y)) * self.dx
        return np.interp(x, grid, self.y), np.interp(x, grid, self.slope)


def _filter_matrices(cls: TrackClass):
    a, c = cls.Omega_A, cls.Omega_c
    A = np.array([[0.0, 1.0], [-a * c, -(a + c)]])
    # intensity of the spatial white noise that makes the one-sided PSD per cycle/ft equal to (2.9):
    # S_A = 2 q |H|^2 with |H|^2 = 1/((W^2 + a^2)(W^2 + c^2)), so q = pi A_a Omega_c^2.  (The seed's (2.14),
    # q = 2 pi^2 A_a Omega_c^2, goes with its white-noise density S_i = q/pi per rad/ft and a spectrum per rad/ft.)
    q = np.pi * cls.A_a * cls.Omega_c**2
    return A, q


def synthesize_alignment(length_ft: float, dx_ft: float, cls: TrackClass, seed: int) -> AlignmentRealization:
    """A stationary alignment realization of (2.9) over ``length_ft`` at steps ``dx_ft``, reproducible by ``seed``.

    The shaping filter y'' + (Omega_A + Omega_c) y' + Omega_A Omega_c y = eta(x) (2.15) is discretised exactly
    (Van Loan: transition matrix and the covariance of the integrated noise over one step), and started from its
    stationary covariance, so there is no transient to discard.
    """
    from scipy import linalg, signal
    if not (length_ft > 0 and dx_ft > 0):
        raise ValueError("the track length and step must be positive")
    A, q = _filter_matrices(cls)
    n = int(np.ceil(length_ft / dx_ft)) + 1
    Bq = np.array([[0.0, 0.0], [0.0, q]])
    big = linalg.expm(np.block([[-A, Bq], [np.zeros((2, 2)), A.T]]) * dx_ft)
    Phi = big[2:, 2:].T
    Qd = Phi @ big[:2, 2:]
    Qd = 0.5 * (Qd + Qd.T)
    P = linalg.solve_continuous_lyapunov(A, -Bq)
    rng = np.random.default_rng(seed)
    Lq, Lp = np.linalg.cholesky(Qd), np.linalg.cholesky(0.5 * (P + P.T))
    start = Lp @ rng.standard_normal(2)                # first the start, then the steps: a longer run extends it
    w = rng.standard_normal((n, 2)) @ Lq.T
    w[0] = start                                       # s_0 = start, s_k = Phi s_{k-1} + w_k
    # the recursion as two-input linear filters: s = adj(I - Phi q^-1) w / det(I - Phi q^-1)
    den = [1.0, -np.trace(Phi), np.linalg.det(Phi)]
    y = signal.lfilter([1.0, -Phi[1, 1]], den, w[:, 0]) + signal.lfilter([0.0, Phi[0, 1]], den, w[:, 1])
    slope = signal.lfilter([0.0, Phi[1, 0]], den, w[:, 0]) + signal.lfilter([1.0, -Phi[0, 0]], den, w[:, 1])
    return AlignmentRealization(dx_ft, y, slope, seed, cls)


def spatial_psd(Omega, cls: TrackClass):
    """(2.9): one-sided alignment PSD [in^2 per cycle/ft] at spatial frequency ``Omega`` [rad/ft]."""
    W2 = np.asarray(Omega, dtype=float) ** 2
    return 2 * np.pi * cls.A_a * cls.Omega_c**2 / ((W2 + cls.Omega_A**2) * (W2 + cls.Omega_c**2))


def axle_inputs(realization: AlignmentRealization, speed_in_s: float, delays, times, lead_ft: float = 0.0):
    """The alignment and its rate seen by each axle at ``times`` [s]: u_i(t) = y(v t - v tau_i + lead).

    All axles read the one realization; axle i is v tau_i feet behind the first.  Returns (u, udot), each of shape
    (len(times), n_axles), in in and in/s.
    """
    v = speed_in_s / 12.0
    t = np.asarray(times, dtype=float)[:, None]
    x = lead_ft + v * (t - np.asarray(delays, dtype=float)[None, :])
    y, slope = realization.at(x)
    return y, v * slope
