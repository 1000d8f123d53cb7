"""Linear stability (``railgen stability --linear``, :func:`railgen.solvers.stability.linear_stability.linear_stability`) against
independent references, and the SL at a vanishing track amplitude tending to it.

* The SDP40 at the ``conical`` level (its description with the constants of a cone): the eigenvalues of Appendix B.2,
  transcribed independently (``tests/seed_vehicle_equations.py``), with the gains of a cone at rest -- the geometry
  gains lambda, k_phi = k_g = a1 (A.8.20), k_Delta1 = k_Delta2 = 0 (the conical level's small contact angles), the
  dead band's gain 0 (inside its clearance), the hardening spring's inner stiffness, no centreplate friction torque
  (the Coulomb law's slope at rest) -- whose wheelset rows are then the printed A.8.21-A.8.22.
* The coach at the ``conical`` level: the hand-built model of ``tests/coach_reference.py`` (its critical speed).
"""
from __future__ import annotations

import copy
import json
import runpy
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from railgen.cli import main
from railgen.derivation.description import parse_description
from railgen.derivation.generate import generate
from railgen.models import builtin_description_raw, load_model
from railgen.solvers.stability.linear_stability import linear_stability
from railgen.solvers.simulation.simulate import linear_geometry_table

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("linear_stability")

HERE = Path(__file__).parent
SEED = runpy.run_path(str(HERE / "seed_vehicle_equations.py"))
APPX = runpy.run_path(str(HERE / "test_generated_vs_appendix_b.py"))
COACH = runpy.run_path(str(HERE / "coach_reference.py"))
IN_PER_M = 1 / 0.0254
CONE = {"lambda": 0.05, "Delta": 0.0, "a1": 0.05}


@pytest.fixture(scope="module")
def sdp40_conical(tmp_path_factory):
    raw = copy.deepcopy(builtin_description_raw("sdp40"))
    raw["parameters"].update(CONE)
    out = tmp_path_factory.mktemp("sdp40_conical")
    (path,) = generate(parse_description(raw, "sdp40 with a cone"), ("half",), "conical", out)
    return load_model(path)


def _appendix_b_matrices(model, V):
    """M, C, K of B.2 (corrected) with the gains of a cone at rest, in the model's coordinates' order."""
    states = APPX["HALF_STATES"]
    params = dict(zip(model.parameter_names, model.parameters()))
    gains = {}
    for i in (1, 2, 3):
        gains.update({f"lambda_{i}": CONE["lambda"], f"k_phi_{i}": CONE["a1"], f"k_g_{i}": CONE["a1"],
                      f"k_Delta1_{i}": 0.0, f"k_Delta2_{i}": 0.0, f"k_lateral_stroke_{i}": 0.0,
                      f"k_yaw_stroke_{i}": params[f"kpsi1_{i}"]})
    gains["c_bolster_yaw_rate_1"] = 0.0
    residuals = SEED["half_carbody_residuals"](corrected=True)
    syms = set().union(*(r.free_symbols for r in residuals))
    skip = set(SEED["y"]) | set(SEED["yd"]) | set(SEED["ydd"]) | set(SEED["u"]) | set(SEED["ud"])
    values = {s: APPX["_seed_value"](s.name, params, gains, "half") for s in syms - skip if s.name != "V"}
    values.update({s: V for s in syms if s.name == "V"})
    M, C, K, _, _ = APPX["_seed_matrices"](residuals, len(states), 3, values)
    return M, C, K


def _eigenvalues(M, C, K):
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    return np.linalg.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]]))


def _matched(a, b):
    cost = np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :])
    r, c = linear_sum_assignment(cost)
    return float(np.max(cost[r, c] / np.maximum(np.abs(np.asarray(b)[c]), 1.0)))


@pytest.mark.parametrize("speed_mph", [40.0, 80.0])
def test_sdp40_conical_level_is_appendix_b_with_a_cone(sdp40_conical, speed_mph):
    m = sdp40_conical
    table = linear_geometry_table(m, CONE["lambda"], CONE["Delta"], CONE["a1"])
    res = linear_stability(m, table, [speed_mph])
    ref = _eigenvalues(*_appendix_b_matrices(m, speed_mph * 17.6))
    assert len(res.eigenvalues[0]) == len(ref)
    assert _matched(res.eigenvalues[0], ref) < 1e-9


def test_sdp40_at_rest_is_unstable_at_every_speed_as_appendix_b_says(sdp40_conical):
    """At the centred state the SDP40's primary lateral dead band has no stiffness (its wheelsets move freely inside
    the 0.19 in clearance) and its centreplate no friction torque: the linearized locomotive is unstable at every
    speed, a kinematic mode of its wheelsets growing -- Appendix B.2 with those gains says the same.  (The thesis's
    SL needs the random track to engage the dead band.)"""
    m = sdp40_conical
    table = linear_geometry_table(m, CONE["lambda"], CONE["Delta"], CONE["a1"])
    speeds = [20.0, 60.0, 100.0]
    res = linear_stability(m, table, speeds)
    assert res.status == ["unstable"] * 3 and res.critical["kind"] == "unstable_at_first_speed"
    assert res.critical_speed_mph is None and res.critical["mode"].startswith("kinematic_truck")
    for v, r in zip(speeds, res.rightmost):
        ref = _eigenvalues(*_appendix_b_matrices(m, v * 17.6))
        assert r["real"] == pytest.approx(max(ref.real), rel=1e-9) and r["real"] > 0


def test_coach_linear_critical_speed_is_the_hand_built_references(tmp_path, monkeypatch, capsys):
    """Through the CLI: ``railgen stability --linear`` on the coach at the conical level (generated into the
    cache) gives the hand-built model's critical speed."""
    monkeypatch.setenv("RAILGEN_CACHE", str(tmp_path))
    ref = COACH["coach_conical"]("half")
    v_ref = COACH["critical_speed"](ref.A)                               # [m/s]
    assert main(["stability", "--linear", "--vehicle", "coach", "--carbody", "half", "--level", "conical",
                 "--speeds", "20:140:10m/s", "--json", "--units", "si"]) == 0     # the level's own cone (lambda, a1)
    d = json.loads(capsys.readouterr().out)
    assert d["units_system"] == "si" and d["critical"]["kind"] == "crossing"
    v = d["critical_speed_km_h"] / 3.6
    assert v == pytest.approx(v_ref, rel=2e-4)
    assert d["critical"]["mode"].startswith("kinematic_truck")
    assert set(d["status"]) == {"stable", "unstable"}
    assert {"inputs", "converged", "iterations", "rms", "least_damped", "speeds_km_h"} <= set(d)


def test_linear_options_are_refused_without_linear_and_sl_options_with_it(capsys):
    assert main(["stability", "--frequency-band", "2:20"]) == 2
    assert "--frequency-band" in capsys.readouterr().err
    assert main(["stability", "--linear", "--vehicle", "cooperrider", "--carbody", "full", "--track-class", "4"]) == 2
    err = capsys.readouterr().err
    assert "--track-class" in err and "linear" in err


def test_a_model_that_reads_a_geometry_needs_one(tmp_path, monkeypatch, capsys):
    """A vehicle whose description names no geometry is told to give --geometry (no other vehicle's geometry is
    taken silently); with one, it runs."""
    monkeypatch.setenv("RAILGEN_CACHE", str(tmp_path / "cache"))
    from importlib import resources
    text = resources.files("railgen").joinpath("data/coach.toml").read_text()
    a, b = text.index("[contact]"), text.index("[carbody]")
    path = tmp_path / "nogeo.toml"
    path.write_text(text[:a].replace('name = "coach"', 'name = "nogeo"') + text[b:])
    argv = ["stability", "--linear", "--vehicle", str(path), "--carbody", "half", "--speeds", "20,40m/s"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--geometry" in err and "names none" in err
    assert main(argv + ["--geometry", "pair:RUIC519A,SUIC519A"]) == 0


def test_kinematic_index_of_klingels_motion_and_of_a_sliding_one():
    """Klingel's free wheelset rolls without lateral creep: y' = V psi, so a mode s with psi = s y / V has index 0;
    a lateral motion without yaw slides (index 1); the index does not care how the energy is shared."""
    from railgen.contract import StateRole
    from railgen.solvers.modes import kinematic_index
    roles = [StateRole("wheelset", "lateral", 1), StateRole("wheelset", "yaw", 1), StateRole("truck", "lateral", 1)]
    V, s = 1200.0, complex(-0.3, 25.0)
    assert kinematic_index([1.0, s / V, 50.0], s, roles, V) == pytest.approx(0.0, abs=1e-15)
    assert kinematic_index([1.0, 0.0, 0.0], s, roles, V) == pytest.approx(1.0)
    assert kinematic_index([0.0, 0.0, 1.0], s, [StateRole("truck", "lateral", 1)] * 3, V) is None
