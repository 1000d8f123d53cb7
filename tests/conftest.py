"""Shared test helpers."""
import os
import tempfile
import tomllib
from importlib import resources

import pytest

# the tests never read or write the user's own cache of generated models and compiled code: one cache per session
os.environ["RAILGEN_CACHE"] = tempfile.mkdtemp(prefix="railgen-test-cache-")

# one BLAS thread in each test process and in the commands it starts: the xdist workers already fill the cores, and
# a BLAS thread waiting for work on the models' small matrices takes a core from the other worker (measured: the
# optimizer's test used 103 s of CPU in 52 s alone, 50 s with one thread)
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"
from threadpoolctl import threadpool_limits  # noqa: E402  (after the variables, for a BLAS not loaded yet)

threadpool_limits(1)


def _linear_suspension_raw(extra_parameters=None):
    """The built-in SDP40 description with every nonlinear element replaced by its linear counterpart (a change of
    `kind` only): dead band and hardening springs become springs, the Coulomb centreplate a damper ``Ccp``."""
    raw = tomllib.loads(resources.files("railgen").joinpath("data/sdp40.toml").read_text())
    raw["parameters"]["Ccp"] = "2.0e6 lbf*in*s"
    raw["parameters"].update(extra_parameters or {})
    for e in raw["elements"]:
        if e["kind"] == "deadband_spring":
            e["kind"] = "spring"
            del e["clearance"]
        elif e["kind"] == "hardening_spring":
            e["kind"] = "spring"
            del e["stiffness_outside"], e["linear_range"]
        elif e["kind"] == "coulomb":
            e["kind"] = "damper"
            e["damping"] = "Ccp"
            del e["breakout"]
    raw["vehicle"]["name"] = "sdp40_linear"
    return raw


@pytest.fixture
def linear_suspension_raw():
    """Factory: ``linear_suspension_raw(extra_parameters=None)`` -> raw description dict."""
    return _linear_suspension_raw


#: the longest tests (tens of seconds to two minutes each, measured with ``--durations``), handed out first so that
#: the workers do not wait at the end on one of them started last; every test still runs, in the same command
LONGEST_FIRST = (
    "test_studies.py::test_reproduce_quick_writes_the_report",
    "test_docs.py::test_tutorial_runs[tutorial_european]",
    "test_optimize.py::test_three_clearances_at_a_fixed_total_from_two_starts_and_a_grid",
    "test_assess.py::test_an_unstable_sl_is_reported_not_assessed",
    "test_geometry_recovery.py::test_recovery_reproduces_the_shipped_file_byte_for_byte[new_aar]",
    "test_accelerations.py::test_rhs_acceleration_is_the_derivative_of_the_simulated_velocity",
    "test_ride_comfort.py::test_linear_vehicle_sl_comfort_inside_the_simulation_intervals",
    "test_studies.py::test_cli_study_errors_and_json",
    "test_docs.py::test_tutorial_runs[tutorial_design]",
    "test_studies.py::test_plot_option_of_the_analysis_commands",
    "test_critical_speed.py::test_every_sweep_study_reports_a_critical_speed_where_its_branch_loses_stability",
    "test_density_kurtosis.py::test_leading_excursion_is_closer_to_gaussian_at_40_than_at_60_mph",
)


def pytest_collection_modifyitems(config, items):
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}

    def key(item):
        name = f"{item.path.name}::{item.name}"
        return rank.get(name, len(rank))
    items.sort(key=key)                        # stable: the rest keep their order
