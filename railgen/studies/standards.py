"""A vehicle judged by the European standards at one speed: EN 14363 running stability and EN 12299 / Sperling
ride comfort, from the statistical linearization's spectra and, when asked, from time simulations.

:func:`assess_standards` wraps the solvers that compute each criterion:

* the SL (:func:`railgen.solvers.sl.statlin.statlin`, on the dense grid, 0.05-40 Hz, which covers the standards'
  bands) gives both of EN 14363's methods, from every wheelset's sum Y spectrum and every truck frame's
  acceleration spectrum (:func:`railgen.solvers.standards.running_stability.sl_running_stability`), and the comfort indices at the carbody points
  from their spectra (:func:`railgen.solvers.standards.ride_comfort.sl_ride_comfort`);
* simulations on realizations of the same track (:func:`railgen.solvers.simulation.simulate.simulate`, one per seed) give
  both of EN 14363's methods, the normal one on every wheelset's sum Y and the simplified one on every truck frame
  (:func:`railgen.solvers.standards.running_stability.simulation_running_stability`), and the comfort indices from the
  traces, with confidence intervals over the seeds (:func:`railgen.solvers.standards.ride_comfort.simulation_ride_comfort`).

Every number is SI, as the standards state them; each record names its unit.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from railgen.units import M_S_PER_MPH

__all__ = ["StandardsAssessment", "assess_standards"]


@dataclass(frozen=True)
class StandardsAssessment:
    """EN 14363 and EN 12299 / Sperling verdicts on one case.

    Attributes
    ----------
    inputs : dict
        The case: model, speed (mph and m/s), track, geometry, density, seeds, duration.
    sl : object or None
        The SL's result (:class:`railgen.solvers.sl.statlin.StatlinResult`); None when the SL did not converge or
        its equivalent system is unstable (``sl_status`` says which).
    sl_status : str
        The SL's status (``stable``, ``unstable``, ``not_converged``, ...).
    sl_running_stability : dict
        Location (``wheelset 2``, ``truck 1``) -> :class:`railgen.solvers.standards.running_stability.SpectralRunningStability`,
        both methods.
    sl_comfort : object or None
        :class:`railgen.solvers.standards.ride_comfort.RideComfortResult` from the SL's spectra.
    simulation_running_stability : list of dict
        Per seed: location (``wheelset 2``, ``truck 1``) -> :class:`RunningStabilityResult`, both methods.
    simulation_comfort : object or None
        :class:`railgen.solvers.standards.ride_comfort.RideComfortResult` from the simulations (None without them).
    """

    inputs: dict
    sl: object | None
    sl_status: str
    sl_running_stability: dict = field(default_factory=dict)
    sl_comfort: object | None = None
    simulation_running_stability: list = field(default_factory=list)
    simulation_comfort: object | None = None

    @property
    def en14363_stable(self) -> dict:
        """Per route (``sl``, ``simulation``) whether every criterion of EN 14363 passes (None without the route).
        The simulation route passes when every seed passes both methods at every wheelset and truck."""
        sl = (all(r.stable for r in self.sl_running_stability.values()) if self.sl_running_stability else None)
        sim = (all(r.stable for run in self.simulation_running_stability for r in run.values())
               if self.simulation_running_stability else None)
        return {"sl": sl, "simulation": sim}

    def to_dict(self) -> dict:
        """JSON-ready dict (SI; every record names its units).

        Returns
        -------
        dict
        """
        def sim_run(run):
            out = {}
            for k, r in run.items():
                d = r.to_dict()
                d.pop("sliding_rms", None)
                out[k] = d
            return out
        return {"inputs": self.inputs, "sl_status": self.sl_status, "en14363_stable": self.en14363_stable,
                "sl": {"running_stability": {k: r.to_dict() for k, r in self.sl_running_stability.items()},
                       "comfort": self.sl_comfort.to_dict() if self.sl_comfort is not None else None},
                "simulation": {"running_stability": [sim_run(run) for run in self.simulation_running_stability],
                               "comfort": (self.simulation_comfort.to_dict() if self.simulation_comfort is not None
                                           else None)}}


def assess_standards(model, speed_mph: float, *, geometry=None, geometry_label: str | None = None,
                     track=6, pdf: str = "gaussian", gains: str = "heumann", seeds=(), duration_s: float = 100.0,
                     discard_s: float = 5.0, dt: float = 0.002, start_mph: float = 30.0) -> StandardsAssessment:
    """EN 14363 running stability and EN 12299 / Sperling ride comfort of a vehicle at one speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speed_mph : float
        The speed [mph] (give any unit at the face: ``--speed 160km/h``).
    geometry : numpy.ndarray, optional
        A wheel/rail table on the model's grid (:func:`railgen.studies.specs.geometry_from_spec`); the SL's
        describing functions come from it, and the simulations run on it.  Without it the SL uses the Appendix D
        tables ``gains`` and the simulations the geometry recovered from them.
    geometry_label : str, optional
        How the geometry was given (for the record).
    track : int or track input
        An FRA class or any :func:`railgen.solvers.simulation.track.track_input` (``erri:low``, ``psd:FILE``, ...).
    pdf : str
        The SL's density.
    gains : str
        The Appendix D tables when no ``geometry`` is given.
    seeds : sequence of int
        Track realizations to simulate (none: the SL route only).
    duration_s, discard_s, dt : float
        Simulated time per seed, the start left out of every criterion, the RK4 step [s].
    start_mph : float
        Where the SL's branch in speed starts.

    Returns
    -------
    StandardsAssessment
    """
    from railgen.solvers.standards.ride_comfort import simulation_ride_comfort, sl_ride_comfort
    from railgen.solvers.standards.running_stability import sl_running_stability, simulation_running_stability
    from railgen.solvers.simulation.simulate import simulate
    from railgen.solvers.sl.statlin import SLStatus, statlin
    from railgen.solvers.simulation.track import track_input
    from .specs import geometry_from_spec

    speed_mph = float(speed_mph)
    tr = track_input(track) if isinstance(track, str) else track
    options = {"geometry": geometry} if geometry is not None else {"gains": gains}
    res = statlin(model, speed_mph=speed_mph, track_class=tr, pdf=pdf, grid="dense", start_mph=start_mph, **options)
    trucks = sorted({r.index for r in model.state_roles if r.body == "truck" and r.dof == "lateral"})
    sl_rs, sl_comfort = {}, None
    if res.status == SLStatus.STABLE:
        normal = [sl_running_stability(model, res, method="normal", wheelset=i) for i in range(1, model.n_axles + 1)]
        sl_rs = {r.location: r for r in normal}
        sl_rs.update({f"truck {t}": sl_running_stability(model, res, t) for t in trucks})
        sl_comfort = sl_ride_comfort(model, res)
    sim_rs, sim_comfort = [], None
    seeds = [int(s) for s in seeds]
    if seeds:
        table = geometry if geometry is not None else geometry_from_spec(model, gains)[0]
        sims = [simulate(model, table, speed_mph, tr, duration_s, s, dt=dt, save_every=max(1, round(0.005 / dt)))
                for s in seeds]
        for sim in sims:
            run = {}
            normal = [simulation_running_stability(model, sim, method="normal", geometry=table, wheelset=i,
                                                   start_s=discard_s) for i in range(1, model.n_axles + 1)]
            run.update({r.location: r for r in normal})
            run.update({f"truck {t}": simulation_running_stability(model, sim, t, start_s=discard_s)
                        for t in trucks})
            sim_rs.append(run)
        sim_comfort = simulation_ride_comfort(model, sims if len(sims) > 1 else sims[0], discard_s=discard_s)
    inputs = {"model": model.name, "speed_mph": speed_mph, "speed_m_s": speed_mph * M_S_PER_MPH,
              "track": getattr(tr, "label", f"fra:{tr}"), "geometry": geometry_label or gains, "pdf": pdf,
              "seeds": seeds, "duration_s": duration_s if seeds else None, "discard_s": discard_s}
    return StandardsAssessment(inputs, res if res.status == SLStatus.STABLE else None, str(res.status), sl_rs,
                               sl_comfort, sim_rs, sim_comfort)
