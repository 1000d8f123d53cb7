"""Running stability by EN 14363 / UIC 518: band-passed sliding rms of the track shifting force or of the bogie-frame
lateral acceleration against the standard's limits (SI units).

Units: SI throughout -- forces in N, accelerations in m/s^2, masses in kg, speeds in m/s, distances in m, time in s,
frequencies in Hz.  railgen's internal units are lb, in, s: a force in lb times :data:`N_PER_LBF` is in N, a mass in
lb s^2/in times :data:`KG_PER_LBF_S2_PER_IN` is in kg, an acceleration in in/s^2 times :data:`M_PER_IN` is in m/s^2
(in g: times :data:`STANDARD_GRAVITY`).

The assessment (EN 14363:2005 / 2016, running stability on straight track; UIC 518:2009):

* normal measuring method: the track shifting force sum Y of a wheelset (the sum of the guiding forces of its two
  wheels, ``quantity="track_shifting_force"``); simplified method: the lateral acceleration of the bogie frame above
  a wheelset (``quantity="bogie_acceleration"``);
* the signal is band-pass filtered f0 +- 2 Hz around the instability (hunting) frequency f0, and its rms is taken
  over a sliding window of 100 m of track moved in steps of 10 m;
* limits (half of the Prud'homme value 10 + P0/3 kN and of 12 - m+/5 m/s^2)::

      (sum Y)_rms,lim = (10 + 2 Q0 / 3) / 2  kN = (10 + P0 / 3) / 2 kN,    Q0 = P0 / 2 the static wheel force [kN],
                                                                           P0 the static axle load [kN];
      (y''+)_rms,lim  = (12 - m+ / 5) / 2     m/s^2,                       m+ the bogie mass [t].

  A vehicle is unstable where the sliding rms exceeds the limit.

Sources: the standards themselves were not accessible.  The filter (band pass f0 +- 2 Hz) and the sliding rms are
those listed for the instability criterion in the GENSYS course page "Acceptance test according to UIC 518 and
CEN/TC 256 WG 10 publication EN 14363" (gensys.se/course/UIC518_tests.html); the Prud'homme form 10 + 2 Q0/3 [kN] of
the track shifting force limit is as in the public EN 14363 / UIC 518 checks found; the 100 m window, the 10 m step
and the two rms limits are those generally quoted for EN 14363 and UIC 518, not confirmed here from the standard's
text (nor its clause numbers).  The
standard's filter ORDER and TYPE could not be found: the default here is a Butterworth band pass (scipy
``butter(4, [f0 - 2, f0 + 2], "bandpass")``, four poles per band edge, -3 dB at f0 +- 2 Hz, 24 dB/octave skirts),
applied causally once (no zero-phase filtering, which would square the magnitude); ``filter_order`` changes it.
The search band for f0 when it is not given (2.5-20 Hz) is a railgen choice, not the standard's.
"""
from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass

import numpy as np
from scipy import signal as sps

from railgen.units import G_IN_S2, IN_S_PER_MPH, KG_PER_LBF_S2_PER_IN, M_PER_IN, M_S_PER_MPH, N_PER_LBF

from .._checks import positive as _positive

__all__ = ["N_PER_LBF", "KG_PER_LBF_S2_PER_IN", "M_PER_IN", "STANDARD_GRAVITY", "WINDOW_M", "STEP_M",
           "HALF_BANDWIDTH_HZ", "StabilityQuantity", "RunningStabilityStatus", "SlidingRMS", "RunningStabilityResult",
           "sliding_rms", "stability_bandpass_sos", "stability_bandpass", "estimate_instability_frequency",
           "track_shifting_force_rms_limit", "bogie_acceleration_rms_limit", "running_stability",
           "simulation_running_stability", "track_shifting_forces", "SpectralRunningStability",
           "bandpassed_rms_from_psd", "sl_running_stability", "sl_track_shifting_force_psd"]

#: m/s^2 per g
STANDARD_GRAVITY = 9.80665
#: sliding window [m] and its step [m] (EN 14363)
WINDOW_M = 100.0
STEP_M = 10.0
#: half width of the band pass around f0 [Hz] (EN 14363 / UIC 518: f0 +- 2 Hz)
HALF_BANDWIDTH_HZ = 2.0
_DEFAULT_ORDER = 4                  # not found in an accessible source: see the module docstring
_DEFAULT_SEARCH_HZ = (2.5, 20.0)    # railgen choice


class _ValueEnum(str, enum.Enum):
    def __str__(self) -> str:
        return self.value


class StabilityQuantity(_ValueEnum):
    """The assessed signal.

    ``track_shifting_force``
        Sum Y of the guiding forces of a wheelset [N] (normal measuring method).
    ``bogie_acceleration``
        Lateral acceleration of the bogie frame [m/s^2] (simplified measuring method).
    """

    TRACK_SHIFTING_FORCE = "track_shifting_force"
    BOGIE_ACCELERATION = "bogie_acceleration"


class RunningStabilityStatus(_ValueEnum):
    """The verdict: ``stable`` (the sliding rms never exceeds the limit) or ``unstable``."""

    STABLE = "stable"
    UNSTABLE = "unstable"


def _trace(x):
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or len(x) < 2:
        raise ValueError("signal must be a one-dimensional trace with at least 2 samples")
    if not np.all(np.isfinite(x)):
        raise ValueError("signal has non-finite values")
    return x


@dataclass(frozen=True, eq=False)
class SlidingRMS:
    """rms values over a window sliding along the track (SI units).

    Attributes
    ----------
    position_m : numpy.ndarray
        Distance of each window's centre from the start of the signal [m].
    rms : numpy.ndarray
        rms of the signal in each window (about zero) [signal's unit].
    window_m, step_m : float
        The window and step actually used (whole samples) [m].
    window_samples, step_samples : int
    """

    position_m: np.ndarray
    rms: np.ndarray
    window_m: float
    step_m: float
    window_samples: int
    step_samples: int

    def to_dict(self) -> dict:
        """Arrays as lists.

        Returns
        -------
        dict
        """
        return {"position_m": self.position_m.tolist(), "rms": self.rms.tolist(), "window_m": self.window_m,
                "step_m": self.step_m, "window_samples": self.window_samples, "step_samples": self.step_samples}


def sliding_rms(signal, fs: float, speed_m_s: float, window_m: float = WINDOW_M,
                step_m: float = STEP_M) -> SlidingRMS:
    """rms over a distance window sliding in steps along the track, for a signal sampled in time at a constant speed.

    The window and step are converted to whole samples (window_m fs / v and step_m fs / v, rounded; the step at
    least one sample); windows start at 0, step, 2 step, ... while they fit in the signal.

    Parameters
    ----------
    signal : array_like
        The signal, sampled at ``fs``.
    fs : float
        Sampling rate [Hz], > 0.
    speed_m_s : float
        Vehicle speed [m/s], > 0.
    window_m : float
        Window length [m] (EN 14363: 100 m).
    step_m : float
        Step [m] (EN 14363: 10 m).

    Returns
    -------
    SlidingRMS

    Raises
    ------
    ValueError
        A non-positive ``fs``, ``speed_m_s``, ``window_m`` or ``step_m``, or a window longer than the signal.
    """
    x = _trace(signal)
    fs = _positive(fs, "fs")
    v = _positive(speed_m_s, "speed_m_s")
    window_m = _positive(window_m, "window_m")
    step_m = _positive(step_m, "step_m")
    N = int(round(window_m * fs / v))
    S = max(1, int(round(step_m * fs / v)))
    if N < 2:
        raise ValueError(f"window_m = {window_m} m is {window_m * fs / v:.3g} samples at {v} m/s and {fs} Hz; "
                         f"need at least 2 (sample faster or lengthen the window)")
    if N > len(x):
        raise ValueError(f"window_m = {window_m} m is longer than the signal ({len(x) * v / fs:.4g} m at {v} m/s); "
                         f"give a longer signal or a shorter window")
    starts = np.arange(0, len(x) - N + 1, S)
    c = np.concatenate(([0.0], np.cumsum(x * x)))
    ms = np.maximum((c[starts + N] - c[starts]) / N, 0.0)
    return SlidingRMS((starts + N / 2) / fs * v, np.sqrt(ms), N * v / fs, S * v / fs, N, S)


def stability_bandpass_sos(f0_hz: float, fs: float, *, half_width_hz: float = HALF_BANDWIDTH_HZ,
                           order: int = _DEFAULT_ORDER) -> np.ndarray:
    """The band pass f0 +- 2 Hz of the stability assessment as second-order sections (Butterworth by default).

    scipy's digital Butterworth design prewarps the band edges, so the gain at f0 - 2 and f0 + 2 Hz is exactly
    1/sqrt(2) (-3 dB).

    Parameters
    ----------
    f0_hz : float
        Instability frequency [Hz]; f0 - half_width must be > 0 and f0 + half_width below fs / 2.
    fs : float
        Sampling rate [Hz].
    half_width_hz : float
        Half the pass band [Hz] (the standard's 2 Hz).
    order : int
        Butterworth order N of scipy's ``butter`` (poles per band edge; the band pass has 2 N poles).  The
        standard's order was not found (module docstring).

    Returns
    -------
    numpy.ndarray
        ``sos`` for :func:`scipy.signal.sosfilt`.
    """
    fs = _positive(fs, "fs")
    f0 = _positive(f0_hz, "f0_hz")
    hw = _positive(half_width_hz, "half_width_hz")
    if f0 - hw <= 0:
        raise ValueError(f"f0_hz = {f0} Hz: the band f0 +- {hw} Hz reaches 0 Hz; the band pass needs f0 > {hw} Hz")
    if f0 + hw >= fs / 2:
        raise ValueError(f"f0_hz = {f0} Hz: the band's upper edge {f0 + hw} Hz is not below fs/2 = {fs / 2} Hz; "
                         f"sample faster")
    if int(order) != order or order < 1:
        raise ValueError(f"order must be a positive integer, got {order!r}")
    return sps.butter(int(order), [f0 - hw, f0 + hw], btype="bandpass", fs=fs, output="sos")


def stability_bandpass(signal, fs: float, f0_hz: float, *, half_width_hz: float = HALF_BANDWIDTH_HZ,
                       order: int = _DEFAULT_ORDER) -> np.ndarray:
    """The signal through :func:`stability_bandpass_sos`, causally, once.

    Parameters
    ----------
    signal : array_like
        The signal sampled at ``fs``.
    fs : float
        Sampling rate [Hz].
    f0_hz : float
        Instability frequency [Hz].
    half_width_hz : float
        Half the pass band [Hz].
    order : int
        Butterworth order.

    Returns
    -------
    numpy.ndarray
        The filtered signal.  The filter starts in its steady state for the constant input x[0] (no transient from
        an offset); oscillating content still has a start transient of a few tenths of a second.
    """
    x = _trace(signal)
    sos = stability_bandpass_sos(f0_hz, fs, half_width_hz=half_width_hz, order=order)
    # start from the filter's steady state for a constant input x[0]: a quasi-static offset (sum Y in a curve, a
    # sensor offset) then gives no start transient
    return sps.sosfilt(sos, x, zi=sps.sosfilt_zi(sos) * x[0])[0]


def estimate_instability_frequency(signal, fs: float, *, f_min_hz: float = _DEFAULT_SEARCH_HZ[0],
                                   f_max_hz: float = _DEFAULT_SEARCH_HZ[1], segment_s: float = 10.0) -> float:
    """The instability frequency f0 as the peak of the signal's Welch PSD in a search band.

    Hann window, 50 % overlap, mean removed; the peak bin is refined by a parabola through the logarithms of the
    three bins around it.  The default band 2.5-20 Hz (so that f0 - 2 Hz > 0) is a railgen choice.

    Parameters
    ----------
    signal : array_like
        The signal sampled at ``fs``.
    fs : float
        Sampling rate [Hz].
    f_min_hz, f_max_hz : float
        Search band [Hz] (f_max limited to below fs / 2).
    segment_s : float
        Welch segment length [s] (frequency resolution 1 / segment_s; shortened to the signal).

    Returns
    -------
    float
        f0 [Hz].
    """
    x = _trace(signal)
    fs = _positive(fs, "fs")
    nper = min(len(x), int(round(_positive(segment_s, "segment_s") * fs)))
    f, S = sps.welch(x, fs=fs, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")
    sel = np.flatnonzero((f >= f_min_hz) & (f <= min(f_max_hz, fs / 2)))
    if len(sel) == 0:
        raise ValueError(f"no PSD bin between f_min_hz = {f_min_hz} and f_max_hz = {f_max_hz} Hz; lengthen the "
                         f"signal or widen the band")
    k = sel[np.argmax(S[sel])]
    if 0 < k < len(S) - 1 and np.all(S[k - 1:k + 2] > 0):
        a, b, c = np.log(S[k - 1:k + 2])
        den = a - 2 * b + c
        shift = 0.5 * (a - c) / den if den < 0 else 0.0
        return float(f[k] + np.clip(shift, -0.5, 0.5) * (f[1] - f[0]))
    return float(f[k])


def track_shifting_force_rms_limit(axle_load_n: float) -> float:
    """(sum Y)_rms,lim = (10 + 2 Q0/3) / 2 kN = (10 + P0/3) / 2 kN, in N (module docstring).

    Parameters
    ----------
    axle_load_n : float
        Static vertical axle load P0 = 2 Q0 [N].

    Returns
    -------
    float
        Limit of the sliding rms of sum Y [N].
    """
    P0_kN = _positive(axle_load_n, "axle_load_n") / 1000.0
    return (10.0 + P0_kN / 3.0) / 2.0 * 1000.0


def bogie_acceleration_rms_limit(bogie_mass_kg: float) -> float:
    """(y''+)_rms,lim = (12 - m+/5) / 2 m/s^2, m+ the bogie mass in t (module docstring).

    Parameters
    ----------
    bogie_mass_kg : float
        Bogie mass m+ [kg]; the limit is positive only below 60 t.

    Returns
    -------
    float
        Limit of the sliding rms of the bogie-frame lateral acceleration [m/s^2].
    """
    m_t = _positive(bogie_mass_kg, "bogie_mass_kg") / 1000.0
    lim = (12.0 - m_t / 5.0) / 2.0
    if lim <= 0:
        raise ValueError(f"bogie_mass_kg = {bogie_mass_kg}: the limit (12 - m/5)/2 is not positive for a bogie of "
                         f"{m_t:g} t")
    return lim


@dataclass(frozen=True, eq=False)
class RunningStabilityResult:
    """The running-stability assessment of one signal (SI units).

    Attributes
    ----------
    quantity : StabilityQuantity
    criterion : str
        Which criterion was applied (name and formula).
    status : RunningStabilityStatus
    stable : bool
    limit : float
        The rms limit [N or m/s^2].
    max_rms : float
        Largest sliding rms [N or m/s^2].
    max_position_m : float
        Where it occurs (window centre) [m].
    sliding : SlidingRMS
        The sliding rms series of the band-passed signal.
    f0_hz : float
        Instability frequency used [Hz].
    f0_estimated : bool
        True when f0 came from the spectrum peak.
    band_hz : tuple of float
        The filter's pass band (f0 - 2, f0 + 2) [Hz].
    filter_description : str
        The filter applied.
    speed_m_s : float
    unit : str
        Unit of the signal, the limit and the rms values.
    location : str
        Where on the vehicle the signal was taken (``wheelset 2``, ``truck 1``), when known.
    """

    quantity: StabilityQuantity
    criterion: str
    status: RunningStabilityStatus
    stable: bool
    limit: float
    max_rms: float
    max_position_m: float
    sliding: SlidingRMS
    f0_hz: float
    f0_estimated: bool
    band_hz: tuple
    filter_description: str
    speed_m_s: float
    unit: str
    location: str = ""

    @property
    def ratio(self) -> float:
        """max_rms / limit."""
        return self.max_rms / self.limit

    def to_dict(self) -> dict:
        """JSON-ready dict (enums as their values, arrays as lists).

        Returns
        -------
        dict
        """
        return {"quantity": self.quantity.value, "criterion": self.criterion, "status": self.status.value,
                "stable": self.stable, "limit": self.limit, "max_rms": self.max_rms, "ratio": self.ratio,
                "max_position_m": self.max_position_m, "sliding_rms": self.sliding.to_dict(), "f0_hz": self.f0_hz,
                "f0_estimated": self.f0_estimated, "band_hz": list(self.band_hz), "filter": self.filter_description,
                "speed_m_s": self.speed_m_s, "unit": self.unit, "location": self.location}


def running_stability(signal, fs: float, speed_m_s: float, *, quantity: str = "track_shifting_force",
                      axle_load_n: float | None = None, bogie_mass_kg: float | None = None,
                      f0_hz: float | None = None, window_m: float = WINDOW_M, step_m: float = STEP_M,
                      half_width_hz: float = HALF_BANDWIDTH_HZ, filter_order: int = _DEFAULT_ORDER,
                      f_search_hz: tuple = _DEFAULT_SEARCH_HZ) -> RunningStabilityResult:
    """EN 14363 running stability of one signal: band pass f0 +- 2 Hz, sliding rms (100 m, 10 m), limit.

    Parameters
    ----------
    signal : array_like
        Sum Y of a wheelset [N] (``quantity="track_shifting_force"``) or the bogie-frame lateral acceleration
        [m/s^2] (``quantity="bogie_acceleration"``), sampled at ``fs`` while running at ``speed_m_s``.
    fs : float
        Sampling rate [Hz].
    speed_m_s : float
        Speed [m/s], > 0.
    quantity : {"track_shifting_force", "bogie_acceleration"}
        Normal or simplified measuring method.
    axle_load_n : float, optional
        Static axle load P0 [N]; required for the track shifting force.
    bogie_mass_kg : float, optional
        Bogie mass m+ [kg]; required for the bogie acceleration.
    f0_hz : float, optional
        Instability frequency [Hz]; default the peak of the signal's spectrum (:func:`estimate_instability_frequency`
        in ``f_search_hz``).
    window_m, step_m : float
        Sliding window and step [m].
    half_width_hz : float
        Half the pass band [Hz].
    filter_order : int
        Butterworth order (:func:`stability_bandpass_sos`).
    f_search_hz : tuple of float
        Search band for f0 [Hz].

    Returns
    -------
    RunningStabilityResult

    Raises
    ------
    ValueError
        An unknown ``quantity``, a missing or non-positive ``axle_load_n`` / ``bogie_mass_kg``, a non-positive
        ``speed_m_s`` or ``fs``, or a window longer than the signal, each naming the parameter.
    """
    try:
        q = StabilityQuantity(quantity)
    except ValueError:
        known = ", ".join(repr(m.value) for m in StabilityQuantity)
        raise ValueError(f"unknown quantity {quantity!r}; known: {known}") from None
    x = _trace(signal)
    fs = _positive(fs, "fs")
    v = _positive(speed_m_s, "speed_m_s")
    if q is StabilityQuantity.TRACK_SHIFTING_FORCE:
        if axle_load_n is None:
            raise ValueError("axle_load_n (the static axle load P0 in N) is required for the track shifting force")
        limit = track_shifting_force_rms_limit(axle_load_n)
        criterion = ("EN 14363 normal method: sliding rms of sum Y, band pass f0 +- 2 Hz, "
                     f"limit (10 + P0/3)/2 kN with P0 = {axle_load_n / 1000:g} kN")
        unit = "N"
    else:
        if bogie_mass_kg is None:
            raise ValueError("bogie_mass_kg (the bogie mass m+ in kg) is required for the bogie acceleration")
        limit = bogie_acceleration_rms_limit(bogie_mass_kg)
        criterion = ("EN 14363 simplified method: sliding rms of the bogie-frame lateral acceleration, band pass "
                     f"f0 +- 2 Hz, limit (12 - m+/5)/2 m/s^2 with m+ = {bogie_mass_kg / 1000:g} t")
        unit = "m/s^2"
    estimated = f0_hz is None
    f0 = (estimate_instability_frequency(x, fs, f_min_hz=f_search_hz[0], f_max_hz=f_search_hz[1])
          if estimated else _positive(f0_hz, "f0_hz"))
    y = stability_bandpass(x, fs, f0, half_width_hz=half_width_hz, order=filter_order)
    sl = sliding_rms(y, fs, v, window_m, step_m)
    k = int(np.argmax(sl.rms))
    max_rms = float(sl.rms[k])
    stable = bool(max_rms <= limit)
    return RunningStabilityResult(q, criterion, RunningStabilityStatus.STABLE if stable else
                                  RunningStabilityStatus.UNSTABLE, stable, float(limit), max_rms,
                                  float(sl.position_m[k]), sl, float(f0), estimated,
                                  (f0 - half_width_hz, f0 + half_width_hz),
                                  f"Butterworth band pass, scipy order {int(filter_order)}, causal, single pass", v,
                                  unit)


def track_shifting_forces(model, simulation, geometry) -> np.ndarray:
    """EN 14363's track shifting force sum Y of every wheelset along a railgen simulation [N].

    The model's generated ``wheel_rail_forces`` (the rails' lateral force on each wheelset in the track plane: both
    wheels' creep forces and the lateral components of their normal forces, A.6.1 without its inertia and
    suspension terms) at every saved state, with the track input the integration read and the simulation's
    parameters; sum Y is the force on the track, its negative, converted from lbf.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    simulation : railgen.solvers.simulation.simulate.Simulation
        A run at one speed, with its track input (``simulation.track``).
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail table the simulation ran on (an array: the base columns on the model's default grid).

    Returns
    -------
    numpy.ndarray
        Shape (len(simulation.t), n_axles), front wheelset first [N].
    """
    speed = _single_speed(simulation)
    if simulation.track is None:
        raise ValueError("the simulation carries no track input (simulation.track); rerun it with this railgen")
    if not {"wheel_rail_forces", "wheel_rail_forces_local"} & set(model.manifest["functions"]):
        raise ValueError(f"model {model.name} has no wheel_rail_forces function; regenerate it (railgen generate)")
    p = model.parameters(**simulation.inputs.get("parameters", {}))
    X = np.asarray(simulation.states, dtype=float)
    # on the table the run read, as the simulation's right-hand side reads it (railgen.models.ModelOnGeometry)
    Y = model.on_geometry(geometry).evaluate_along("wheel_rail_forces",
                                                   [X.T, np.asarray(simulation.track, dtype=float).T],
                                                   [p, float(speed) * IN_S_PER_MPH])
    return -Y.T * N_PER_LBF


def _single_speed(simulation) -> float:
    """The speed [mph] of a run at one speed; a varying-speed run has none."""
    speed = simulation.inputs.get("speed_mph")
    if not isinstance(speed, (int, float)):
        raise ValueError("the simulation has no single speed (inputs['speed_mph']): a varying-speed run has none")
    return float(speed)


def _uniform_rate(t) -> float:
    t = np.asarray(t, dtype=float)
    if len(t) < 3 or not np.allclose(np.diff(t), t[1] - t[0], rtol=1e-9):
        raise ValueError("the simulation must be sampled uniformly with at least three samples")
    return 1.0 / (t[1] - t[0])


def simulation_running_stability(model, simulation, truck: int = 1, *, method: str = "simplified",
                                 geometry=None, wheelset: int | None = None, f0_hz=None,
                                 start_s: float = 0.0) -> "RunningStabilityResult":
    """EN 14363 running stability of a railgen time simulation, by either of the standard's methods.

    ``simplified``: the lateral acceleration of truck ``truck``'s frame (its lateral rate state differentiated in
    time), in m/s^2, band-passed around the instability frequency and slid over 100 m at the simulation's speed,
    against the limit of the bogie's mass (the truck frame's and its wheelsets' lateral masses from the model's mass
    matrix, found by their roles).  ``normal``: the track shifting force sum Y of each wheelset
    (:func:`track_shifting_forces`), the same filter and window, against the limit of the axle load (the model's
    ``axle_load`` parameter); the wheelset with the largest rms relative to its limit is reported (or
    ``wheelset``).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    simulation : railgen.solvers.simulation.simulate.Simulation
        At one speed (``inputs["speed_mph"]``), sampled uniformly.
    truck : int
        The truck of the simplified method (1 for the half carbody; 1 or 2 for the full).
    method : {"simplified", "normal"}
    geometry : numpy.ndarray, optional
        The wheel/rail table of the run (required by the normal method).
    wheelset : int, optional
        The normal method's wheelset (default: the worst).
    f0_hz : float, optional
        The instability frequency (default: the spectrum's peak, :func:`estimate_instability_frequency`).
    start_s : float
        Assess from this time on (a disturbed run's transient before it is not part of the run).

    Returns
    -------
    RunningStabilityResult
        Its ``location`` names the truck or wheelset.
    """
    speed = _single_speed(simulation)
    fs = _uniform_rate(simulation.t)
    keep = np.asarray(simulation.t) >= float(start_s)
    v = float(speed) * M_S_PER_MPH
    if method == "simplified":
        roles = model.state_roles
        rate = [k for k, r in enumerate(roles) if r.body == "truck" and r.dof == "lateral" and r.rate and
                r.index == truck]
        if not rate:
            raise ValueError(f"model {model.name} has no lateral rate state of truck {truck}")
        acc = np.gradient(np.asarray(simulation.states)[:, rate[0]], simulation.t) * M_PER_IN      # [m/s^2]
        res = running_stability(acc[keep], fs, v, quantity="bogie_acceleration",
                                bogie_mass_kg=_bogie_mass_kg(model, truck), f0_hz=f0_hz)
        return dataclasses.replace(res, location=f"truck {truck}")
    if method != "normal":
        raise ValueError(f"unknown method {method!r}; EN 14363's are 'normal' (sum Y) and 'simplified' (bogie "
                         "frame acceleration)")
    if geometry is None:
        raise ValueError("the normal method (sum Y) needs the wheel/rail geometry the simulation ran on (geometry=)")
    Y = track_shifting_forces(model, simulation, geometry)[keep]
    p = model.parameters(**simulation.inputs.get("parameters", {}))
    axle_load = model.parameter_of("axle_load", p=p) * N_PER_LBF
    axles = range(1, Y.shape[1] + 1) if wheelset is None else [int(wheelset)]
    results = []
    for i in axles:
        if not 1 <= i <= Y.shape[1]:
            raise ValueError(f"model {model.name} has wheelsets 1-{Y.shape[1]}, not {i}")
        r = running_stability(Y[:, i - 1], fs, v, quantity="track_shifting_force", axle_load_n=axle_load,
                              f0_hz=f0_hz)
        results.append(dataclasses.replace(r, location=f"wheelset {i}"))
    return max(results, key=lambda r: r.ratio)


def _bogie_mass_kg(model, truck: int) -> float:
    """The bogie's mass m+ [kg]: its frame's and its wheelsets' lateral masses, diagonal entries of the model's
    mass matrix found by the coordinates' roles (the wheelsets split evenly among the trucks, front first)."""
    coords = model.coordinate_roles
    n = len(coords)
    # the mass matrix does not depend on the gains: the tables' eqlin, or the element form's at levels without it
    name = "eqlin" if "eqlin" in model.manifest["functions"] else "eqlin_elements"
    gains = model.gain_names if name == "eqlin" else model.manifest["element_gains"]
    M = np.asarray(model.eqlin_stacked(name)(np.zeros(len(gains)), model.parameters(), 1000.0))[:, :n]
    trucks = sorted({r.index for r in coords if r.body == "truck" and r.dof == "lateral"})
    if truck not in trucks:
        raise ValueError(f"model {model.name} has no truck {truck}; its trucks: {trucks}")
    wheelsets = sorted({r.index for r in coords if r.body == "wheelset" and r.dof == "lateral"})
    per_truck = len(wheelsets) // len(trucks)
    own = set(wheelsets[trucks.index(truck) * per_truck:(trucks.index(truck) + 1) * per_truck])
    lateral = [k for k, r in enumerate(coords) if r.dof == "lateral" and
               ((r.body == "truck" and r.index == truck) or (r.body == "wheelset" and r.index in own))]
    return float(sum(M[k, k] for k in lateral)) * KG_PER_LBF_S2_PER_IN


@dataclass(frozen=True)
class SpectralRunningStability:
    """EN 14363 from a spectrum: the stationary rms of the band-passed signal (the value every sliding window tends
    to on a stationary response) against the limit.

    Attributes
    ----------
    status : RunningStabilityStatus
    stable : bool
    rms : float
        Of the band-passed signal [``unit``].
    limit : float
        (12 - m+/5)/2 m/s^2 (simplified method) or (10 + P0/3)/2 kN (normal method), in ``unit``.
    f0_hz : float
        The band's centre: the spectrum's peak in the search band, or the frequency given.
    band_hz : tuple of float
    bogie_mass_kg : float or None
        m+ of the simplified method's limit.
    quantity : StabilityQuantity
        ``bogie_acceleration`` (simplified method) or ``track_shifting_force`` (normal method).
    unit : str
        ``m/s^2`` or ``N``.
    location : str
        ``truck 1``, ``wheelset 2``, ...
    axle_load_n : float or None
        P0 of the normal method's limit [N].
    """

    status: RunningStabilityStatus
    stable: bool
    rms: float
    limit: float
    f0_hz: float
    band_hz: tuple
    bogie_mass_kg: float | None
    quantity: StabilityQuantity = StabilityQuantity.BOGIE_ACCELERATION
    unit: str = "m/s^2"
    location: str = ""
    axle_load_n: float | None = None

    @property
    def ratio(self) -> float:
        """rms / limit."""
        return self.rms / self.limit

    def to_dict(self) -> dict:
        """JSON-ready dict (``unit`` names the unit of ``rms`` and ``limit``).

        Returns
        -------
        dict
        """
        return {"status": str(self.status), "stable": self.stable, "quantity": self.quantity.value,
                "location": self.location, "rms": self.rms, "limit": self.limit, "unit": self.unit,
                "ratio": self.ratio, "f0_hz": self.f0_hz, "band_hz": list(self.band_hz),
                "bogie_mass_kg": self.bogie_mass_kg, "axle_load_n": self.axle_load_n}


def bandpassed_rms_from_psd(f_hz, psd, f0_hz: float, *, half_width_hz: float = HALF_BANDWIDTH_HZ,
                            filter_order: int = _DEFAULT_ORDER, fs: float = 1000.0) -> float:
    """The rms of a stationary signal of one-sided PSD ``psd`` [unit^2/Hz] at ``f_hz`` after the band pass of
    :func:`stability_bandpass_sos` (designed at ``fs``, well above the band): ``sqrt(int abs(H(f))^2 S(f) df)``
    (trapezoidal rule on the given frequencies)."""
    f = np.asarray(f_hz, dtype=float)
    S = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.shape != S.shape or len(f) < 2 or np.any(np.diff(f) <= 0):
        raise ValueError("f_hz and psd must be 1-D arrays of the same length, f_hz increasing")
    sos = stability_bandpass_sos(f0_hz, fs, half_width_hz=half_width_hz, order=filter_order)
    _, h = sps.sosfreqz(sos, worN=f, fs=fs)
    return float(np.sqrt(np.trapezoid(np.abs(h) ** 2 * S, f)))


def _wheelset_suspension(model) -> tuple[dict, set]:
    """The parameters and the equivalent gains of the suspension elements that act on the wheelsets (from the
    model's description and its nonlinear elements)."""
    raw = model.description_raw()
    on_wheelsets = [e for e in raw.get("elements", []) if "wheelset" in e.get("between", [])]
    values = {v for e in on_wheelsets for k, v in e.items()
              if isinstance(v, str) and k not in ("name", "kind", "direction")}
    params = {n: 0.0 for n in model.parameter_names if n in values or n.rsplit("_", 1)[0] in values}
    names = {e["name"] for e in on_wheelsets}
    gains = {info["gain"] for info in model.manifest.get("nonlinear_elements", {}).values()
             if info.get("element") in names and "gain" in info}
    return params, gains


def sl_track_shifting_force_psd(model, result, *, parameters=None, track=None) -> tuple:
    """The one-sided PSD of every wheelset's track shifting force sum Y from a statistical linearization.

    The equivalent linear system's wheelset lateral rows hold the wheelset's inertia, its wheel/rail forces and
    its suspension forces.  With the suspension elements that act on the wheelsets removed (their parameters and
    equivalent gains set to zero), a row's stiffness, damping and input terms are the wheel/rail forces' alone:
    Y_i = -(K'_i q + C'_i q' - B0'_i u - B1'_i u'), formed on the SL's frequencies from the coordinates' transfer
    functions (:func:`railgen.solvers.sl.sl_response.coordinate_response`).  sum Y, the force on the track, is -Y_i.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    result : railgen.solvers.sl.statlin.StatlinResult
        A stationary SL result.
    parameters, track : optional
        As the SL was solved.

    Returns
    -------
    tuple
        ``(f_hz, psd)``: frequencies [Hz] and the PSDs, shape (n_freq, n_axles) [N^2/Hz], front wheelset first.
    """
    from ..sl.sl_response import coordinate_response
    H, w, S, mats = coordinate_response(model, result, parameters=parameters, track=track)
    zero_p, zero_g = _wheelset_suspension(model)
    p0 = model.parameters(**{**(parameters or {}), **zero_p})
    g0 = np.array([0.0 if n in zero_g else v for n, v in zip(mats["gain_names"], mats["gains"])])
    n, m = H.shape[1], mats["B0"].shape[1]
    big = np.asarray(model.eqlin_stacked(mats["function"])(g0, p0, mats["V"]))
    C, K, B0, B1 = big[:, n:2 * n], big[:, 2 * n:3 * n], big[:, 3 * n:3 * n + m], big[:, 3 * n + m:]
    roles = model.coordinate_roles
    rows = [next(k for k, r in enumerate(roles) if (r.body, r.dof, r.index) == ("wheelset", "lateral", i))
            for i in range(1, model.n_axles + 1)]
    jw = (1j * w)[:, None]
    e = mats["e"]
    Y = -(H @ K[rows].T + jw * (H @ C[rows].T) - e @ B0[rows].T - jw * (e @ B1[rows].T))      # lbf per unit u_1
    psd = 2 * np.pi * np.abs(Y) ** 2 * S[:, None] * N_PER_LBF ** 2
    return w / (2 * np.pi), psd


def _band_centre(f, psd, f0_hz) -> float:
    if f0_hz is not None:
        return float(f0_hz)
    lo, hi = _DEFAULT_SEARCH_HZ                      # the spectrum's peak in the search band, as the trace route's
    inside = (f >= lo) & (f <= hi)
    if not np.any(inside):
        raise ValueError(f"the SL's frequencies ({f[0]:g}-{f[-1]:g} Hz) miss the search band {lo}-{hi} Hz "
                         "of the instability frequency: give f0_hz")
    return float(f[inside][np.argmax(psd[inside])])


def sl_running_stability(model, result, truck: int = 1, *, method: str = "simplified", wheelset: int | None = None,
                         f0_hz=None, parameters=None) -> SpectralRunningStability:
    """EN 14363 from a statistical linearization, by either method, with the limits of the trace route.

    ``simplified``: the truck frame's lateral acceleration PSD of the SL (``acceleration_psd_g``, converted to
    (m/s^2)^2/Hz), band-passed around ``f0_hz``, against the limit of the bogie mass (as
    :func:`simulation_running_stability`).  ``normal``: every wheelset's sum Y PSD
    (:func:`sl_track_shifting_force_psd`), band-passed the same way, against the limit of the axle load; the
    wheelset nearest to (or furthest over) its limit is reported, or ``wheelset``.  ``f0_hz`` defaults to the
    spectrum's peak in 2.5-20 Hz, as the trace route estimates it.  The SL's band must hold the pass band (use the
    dense grid, 0.05-40 Hz).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    result : railgen.solvers.sl.statlin.StatlinResult
        A converged SL result.
    truck : int
        The simplified method's truck.
    method : {"simplified", "normal"}
    wheelset : int, optional
        The normal method's wheelset (default: the worst).
    f0_hz : float, optional
    parameters : dict, optional
        The parameter overrides the SL was solved with (normal method).

    Returns
    -------
    SpectralRunningStability
    """
    if not result.converged:
        raise ValueError(f"the SL result is {result.status}: no spectrum to assess")
    f = np.asarray(result.frequencies_hz)
    if method == "normal":
        f, psd = sl_track_shifting_force_psd(model, result, parameters=parameters)
        p = model.parameters(**(parameters or {}))
        axle_load = model.parameter_of("axle_load", p=p) * N_PER_LBF
        limit = track_shifting_force_rms_limit(axle_load)
        axles = range(1, psd.shape[1] + 1) if wheelset is None else [int(wheelset)]
        out = []
        for i in axles:
            if not 1 <= i <= psd.shape[1]:
                raise ValueError(f"model {model.name} has wheelsets 1-{psd.shape[1]}, not {i}")
            f0 = _band_centre(f, psd[:, i - 1], f0_hz)
            rms = bandpassed_rms_from_psd(f, psd[:, i - 1], f0)
            stable = bool(rms <= limit)
            out.append(SpectralRunningStability(
                RunningStabilityStatus.STABLE if stable else RunningStabilityStatus.UNSTABLE, stable, rms, limit, f0,
                (f0 - HALF_BANDWIDTH_HZ, f0 + HALF_BANDWIDTH_HZ), None, StabilityQuantity.TRACK_SHIFTING_FORCE, "N",
                f"wheelset {i}", axle_load))
        return max(out, key=lambda r: r.ratio)
    if method != "simplified":
        raise ValueError(f"unknown method {method!r}; EN 14363's are 'normal' (sum Y) and 'simplified' (bogie "
                         "frame acceleration)")
    key = f"truck_{truck}"
    if key not in result.acceleration_psd_g:
        raise ValueError(f"the SL result has no lateral acceleration of {key}; it has "
                         f"{', '.join(result.acceleration_psd_g)}")
    g = G_IN_S2 * M_PER_IN                                     # railgen's g [m/s^2]
    psd = np.asarray(result.acceleration_psd_g[key]) * g ** 2
    f0 = _band_centre(f, psd, f0_hz)
    rms = bandpassed_rms_from_psd(result.frequencies_hz, psd, f0)
    mass = _bogie_mass_kg(model, truck)
    limit = bogie_acceleration_rms_limit(mass)
    stable = bool(rms <= limit)
    return SpectralRunningStability(RunningStabilityStatus.STABLE if stable else RunningStabilityStatus.UNSTABLE,
                                    stable, rms, limit, f0, (f0 - HALF_BANDWIDTH_HZ, f0 + HALF_BANDWIDTH_HZ), mass,
                                    location=f"truck {truck}")
