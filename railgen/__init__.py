"""railgen: nonlinear rail vehicle lateral dynamics, derived symbolically and solved numerically.

The public API is re-exported here and imported lazily, so that ``import railgen`` stays cheap and the numerical
commands never pay for sympy:

* :func:`derive` -- the wheelset equations of a simplification level (Appendix A.8 of the seed);
* :data:`LEVELS`, :func:`level` -- the levels and their assumptions;
* :func:`diff_levels` -- the terms two levels differ by;
* :func:`format_equations` -- a level's equations as text, LaTeX or Markdown;
* :data:`CREEP_LAWS`, :func:`saturated_forces_numeric`, :func:`polach_forces_numeric` -- the creep laws of A.8
  and A.9, and Polach's;
* :func:`load_model` -- a generated CasADi model (refusing a stale one);
* :func:`statlin`, :func:`stability_sweep`, :func:`least_damped_mode` -- statistical linearization (Chapter 4)
  and eigen-stability; :class:`SLStatus`, :func:`solve_fixed_point`, :func:`follow_branch` (the SL condition as a
  system of equations and its branch in speed), :func:`track_modes`, :func:`name_mode`; at every level,
  :func:`linearization` and :class:`ElementStatisticalLinearization` (Gaussian gains of the generated wheel/rail
  elements by :func:`gaussian_expectation`); :func:`sl_sensitivity` and :func:`critical_speed_sensitivity`
  (design sensitivities through the fixed point, :class:`SLSensitivity`), :func:`optimize` (suspension design
  with their exact gradients, :class:`DesignOptimum`, :class:`OutputConstraint`, :class:`OptimizationStatus`);
* :func:`linear_stability` -- the eigenvalues of the nonlinear model linearized about its centred equilibrium
  (no SL), the linear critical speed and the tracked modes (:class:`LinearStability`, :func:`linearized_modes`,
  :func:`kinematic_index`);
* :func:`simulate`, :func:`trace_statistics` -- the time-domain simulation (Chapter 3) and its statistics;
* :func:`ramp_bifurcation`, :func:`hunting_speed`, :func:`judge_motion` -- the nonlinear critical speed from the
  simulation (ramping method, disturbed runs); :func:`shoot`, :func:`orbit_branch` -- periodic orbits by shooting;
* :func:`read_profile`, :func:`contact_geometry`, :func:`geometry_table`, :func:`conicity_report` -- wheel/rail
  contact geometry from profile curves and the EN 15302 equivalent conicity; :class:`WheelRailTable` (a contact
  table on its own grid, with its own columns and interpolation), :func:`read_rsgeo`, :func:`read_geometry_csv`,
  :func:`write_geometry_csv` (tables from other codes and files, with their units);
* :func:`in_units` -- a result's record in SI or US units, each number with its unit; :func:`track_input` -- FRA
  classes, the ERRI B176 spectra (:func:`erri_spectrum`), a PSD table (:func:`psd_table_spectrum`) or a measured
  track (:func:`measured_track`) as the track input;
* EN 14363 running stability (:func:`running_stability`, :func:`simulation_running_stability`,
  :func:`sl_running_stability`, :func:`track_shifting_forces`), EN 12299 and Sperling ride comfort
  (:func:`lateral_comfort_index`, :func:`lateral_comfort_index_from_psd`, :func:`sperling_from_psd`,
  :func:`sl_ride_comfort`, :func:`simulation_ride_comfort`), and both at once (:func:`assess_standards`);
* the studies of Chapter 6 (:func:`speed_sweep`, :func:`profile_comparison`, ...), :func:`run_cases` (local or Dask
  parallel cases) and :func:`reproduce` (the report of ``railgen reproduce``).
"""
from __future__ import annotations

import importlib

from .contract import __version__

_EXPORTS = {
    "derive": "railgen.derivation.levels",
    "LEVELS": "railgen.derivation.levels",
    "level": "railgen.derivation.levels",
    "WheelsetEquations": "railgen.derivation.levels",
    "diff_levels": "railgen.derivation.compare",
    "LevelDiff": "railgen.derivation.compare",
    "format_equations": "railgen.derivation.compare",
    "CREEP_LAWS": "railgen.derivation.creep",
    "saturated_forces_numeric": "railgen.derivation.creep",
    "polach_forces_numeric": "railgen.derivation.creep",
    # vehicle descriptions and generated models
    "load_description": "railgen.derivation.description",
    "builtin_description": "railgen.derivation.description",
    "generate": "railgen.derivation.generate",
    "load_model": "railgen.models",
    "GeneratedModel": "railgen.models",
    # statistical linearization and stability
    "statlin": "railgen.solvers.sl.statlin",
    "StatisticalLinearization": "railgen.solvers.sl.statlin",
    "StatlinResult": "railgen.solvers.sl.statlin",
    "linearization": "railgen.solvers.sl.statlin",
    "ElementStatisticalLinearization": "railgen.solvers.sl.element_sl",
    "gaussian_expectation": "railgen.solvers.sl.gaussian_gains",
    "describing_gain": "railgen.solvers.sl.describing",
    "register_density": "railgen.solvers.sl.describing",
    "sl_sensitivity": "railgen.solvers.design.sensitivity",
    "critical_speed_sensitivity": "railgen.solvers.design.sensitivity",
    "SLSensitivity": "railgen.solvers.design.sensitivity",
    "optimize": "railgen.solvers.design.optimize",
    "DesignOptimum": "railgen.solvers.design.optimize",
    "OutputConstraint": "railgen.solvers.design.optimize",
    "OptimizationStatus": "railgen.solvers.design.optimize",
    "stability_sweep": "railgen.solvers.stability.sweep",
    "StabilitySweep": "railgen.solvers.stability.sweep",
    "SLStatus": "railgen.solvers.sl.fixed_point",
    "solve_fixed_point": "railgen.solvers.sl.fixed_point",
    "follow_branch": "railgen.solvers.sl.continuation",
    "Branch": "railgen.solvers.sl.continuation",
    "least_damped_mode": "railgen.solvers.modes",
    "track_modes": "railgen.solvers.modes",
    "name_mode": "railgen.solvers.modes",
    "kinematic_index": "railgen.solvers.modes",
    "linear_stability": "railgen.solvers.stability.linear_stability",
    "LinearStability": "railgen.solvers.stability.linear_stability",
    "equilibrium_state": "railgen.solvers.stability.linear_stability",
    "linearized_modes": "railgen.solvers.stability.linear_stability",
    # time simulation
    "simulate": "railgen.solvers.simulation.simulate",
    "Simulation": "railgen.solvers.simulation.simulate",
    "geometry_from_spec": "railgen.studies.specs",
    "trace_statistics": "railgen.solvers.simulation.statistics",
    # wheel/rail contact geometry from profiles, EN 15302 equivalent conicity
    "read_profile": "railgen.solvers.contact.profile_contact",
    "contact_geometry": "railgen.solvers.contact.profile_contact",
    "geometry_table": "railgen.solvers.contact.profile_contact",
    "equivalent_conicity": "railgen.solvers.contact.conicity",
    "conicity_report": "railgen.solvers.contact.conicity",
    "recover_geometry": "railgen.solvers.sl.geometry_recovery",
    "load_geometry": "railgen.solvers.sl.geometry_recovery",
    "WheelRailTable": "railgen.geometry",
    "read_rsgeo": "railgen.solvers.contact.contact_tables",
    "read_geometry_csv": "railgen.solvers.contact.contact_tables",
    "write_geometry_csv": "railgen.solvers.contact.contact_tables",
    # studies, sweeps, the report
    "StudyResult": "railgen.studies",
    "speed_sweep": "railgen.studies",
    "profile_comparison": "railgen.studies",
    "track_class_study": "railgen.studies",
    "clearance_study": "railgen.studies",
    "breakout_study": "railgen.studies",
    "hardening_study": "railgen.studies",
    "half_vs_full": "railgen.studies",
    "levels_study": "railgen.studies",
    "monte_carlo": "railgen.studies",
    "sl_vs_simulation": "railgen.studies",
    "hunting_study": "railgen.studies",
    "hunting_speed": "railgen.solvers.stability.hunting",
    "ramp_bifurcation": "railgen.solvers.stability.hunting",
    "BifurcationDiagram": "railgen.solvers.stability.hunting",
    "judge_motion": "railgen.solvers.stability.hunting",
    "MotionVerdict": "railgen.solvers.stability.hunting",
    "simulate_varying_speed": "railgen.solvers.simulation.simulate",
    "shoot": "railgen.solvers.stability.periodic",
    "orbit_branch": "railgen.solvers.stability.periodic",
    "run_cases": "railgen.solvers.parallel",
    "reproduce": "railgen.report",
    # units at the face; European track spectra and standards (EN 14363, EN 12299, Sperling)
    "in_units": "railgen.units",
    "track_input": "railgen.solvers.simulation.track",
    "erri_spectrum": "railgen.solvers.simulation.track_spectra",
    "psd_table_spectrum": "railgen.solvers.simulation.track_spectra",
    "measured_track": "railgen.solvers.simulation.track_spectra",
    "running_stability": "railgen.solvers.standards.running_stability",
    "simulation_running_stability": "railgen.solvers.standards.running_stability",
    "sl_running_stability": "railgen.solvers.standards.running_stability",
    "track_shifting_forces": "railgen.solvers.standards.running_stability",
    "RunningStabilityStatus": "railgen.solvers.standards.running_stability",
    "lateral_comfort_index": "railgen.solvers.standards.comfort",
    "lateral_comfort_index_from_psd": "railgen.solvers.standards.comfort",
    "sperling_from_psd": "railgen.solvers.standards.comfort",
    "sl_ride_comfort": "railgen.solvers.standards.ride_comfort",
    "simulation_ride_comfort": "railgen.solvers.standards.ride_comfort",
    "assess_standards": "railgen.studies.standards",
    "StandardsAssessment": "railgen.studies.standards",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'railgen' has no attribute {name!r}")


def __dir__():
    return __all__
