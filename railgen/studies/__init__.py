"""Parametric studies of Chapter 6 (and the comparisons of Chapters 3 and 5) as functions with tidy results.

Every study wraps the solvers it is made of (:func:`railgen.solvers.stability.sweep.stability_sweep`,
:class:`railgen.solvers.sl.statlin.StatisticalLinearization`, :func:`railgen.solvers.simulation.simulate.simulate`) and runs its
independent cases through :func:`railgen.solvers.parallel.run_cases`: in this process, on local processes (the
default, ``workers=None``) or on a Dask cluster (``scheduler=``), with the same results.  A study returns a
:class:`StudyResult`: a tidy ``table`` (one row per case and quantity, for CSV), a short ``summary``, and ``curves``
for the plots (:mod:`railgen.plots`).

Studies (Section of the seed):

* :func:`speed_sweep` -- least damped mode against speed, critical speed (6.2, Figures 6.3, 6.7);
* :func:`profile_comparison` -- Heumann against new AAR (6.2.1, Figures 6.2, 6.3);
* :func:`track_class_study` -- classes 4-6: truck/carbody acceleration rms and PSDs (6.2.2, Figure 6.4);
* :func:`clearance_study` -- the seven axle-clearance cases of Table 6.2 at 80 mph (6.2.3);
* :func:`breakout_study` -- centreplate breakout torque (6.2.4);
* :func:`hardening_study` -- hardening against linear primary yaw spring (6.2.2);
* :func:`half_vs_full` -- Table 6.1 and Figure 6.1 (6.1);
* :func:`levels_study` -- the same case at several derivation levels and creep laws;
* :func:`monte_carlo` -- simulations on several track realizations, with their spread;
* :func:`sl_vs_simulation` -- SL (Gaussian, trapezoidal) next to the simulation (Chapter 5, Figures 5.4-5.24).

Modules: :mod:`.result` (:class:`StudyResult`), :mod:`.cases` (the tasks run in parallel), :mod:`.sweeps` (studies
made of SL branches), :mod:`.simulations` (studies made of time simulations), :mod:`.levels` (derivation levels),
:mod:`.registry` (:data:`STUDIES`).
"""
from __future__ import annotations

from .levels import levels_study
from .registry import STUDIES
from .result import StudyResult
from .simulations import hunting_study, monte_carlo, sl_vs_simulation
from .specs import geometry_from_spec
from .sweeps import (TABLE_6_2_CASES, breakout_study, clearance_study, half_vs_full, hardening_study,
                     profile_comparison, speed_sweep, sweep_curves, track_class_study)

__all__ = ["StudyResult", "STUDIES", "speed_sweep", "profile_comparison", "track_class_study", "clearance_study",
           "TABLE_6_2_CASES", "breakout_study", "hardening_study", "half_vs_full", "levels_study", "monte_carlo",
           "hunting_study", "sweep_curves", "sl_vs_simulation", "geometry_from_spec"]
