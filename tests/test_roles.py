"""Issue 11: solvers, studies and plots find what they need by roles, never by a vehicle's names; and they run on a
second vehicle (the coach: two two-axle bogies, no bolster, a yaw damper with an internal first-order state)."""
import io
import json
import tokenize
from pathlib import Path

import numpy as np
import pytest

import railgen
from railgen.models import load_model
from railgen.studies.specs import geometry_from_spec

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("roles")

ROOT = Path(__file__).resolve().parents[1]
CHECKED = sorted((ROOT / "solvers").rglob("*.py")) + sorted((ROOT / "railgen" / "studies").glob("*.py")) \
    + sorted((ROOT / "railgen" / "plots").glob("*.py"))
#: prefixes of the SDP40's state and parameter names with an index appended (y_w1, kpy_3, psi_b2, ...)
PREFIXES = ("y_w", "psi_w", "y_t", "psi_t", "phi_t", "psi_b", "y_c", "psi_c", "phi_c", "kpy", "kpsi", "delta_y",
            "delta_psi", "delta0", "Tcp")


#: string literals that equal a vehicle name by coincidence (file, literal): not lookups into a model
ALLOWED = {
    ("solvers/contact/profile_contact.py", '"L"'): "the left wheel/rail side of a contact table",
    ("solvers/sl/geometry_recovery.py", '"r0"'): "a field of RecoveredGeometry.to_dict() (its attribute r0)",
    ("solvers/sl/geometry_recovery.py", '"delta0"'): "a field of RecoveredGeometry.to_dict() (its attribute delta0)",
}


def _forbidden_names() -> set:
    m = json.loads((ROOT / "generated" / "sdp40_full_thesis" / "manifest.json").read_text())
    return set(m["states"]) | set(m["parameters"]) | set(m["coordinates"])


def _string_tokens(path):
    """Every string literal of a file (f-strings: their literal parts), with its line."""
    src = path.read_text()
    for tok in tokenize.generate_tokens(io.StringIO(src).readline):
        if tok.type == tokenize.STRING:
            yield tok.start[0], tok.string
        elif getattr(tokenize, "FSTRING_MIDDLE", None) == tok.type:
            yield tok.start[0], tok.string


def _literal(s: str) -> str:
    """The content of a string token (prefix and quotes stripped)."""
    s = s.lstrip("rRbBuUfF")
    for q in ('"""', "'''", '"', "'"):
        if s.startswith(q) and s.endswith(q) and len(s) >= 2 * len(q):
            return s[len(q):-len(q)]
    return s


def test_no_vehicle_names_in_solvers_studies_plots():
    names = _forbidden_names()
    bad = []
    for path in CHECKED:
        for line, tok in _string_tokens(path):
            text = _literal(tok)
            if text in names or any(text.startswith(p) and (text == p or text[len(p):][:1].isdigit()
                                                            or text[len(p):][:1] in ("{", "_", ""))
                                    for p in PREFIXES):
                if (str(path.relative_to(ROOT)), tok) not in ALLOWED:
                    bad.append(f"{path.relative_to(ROOT)}:{line}: {tok}")
    assert not bad, "vehicle names in role-based code:\n" + "\n".join(bad)


def test_the_forbidden_list_catches_the_old_lookups():
    """The check itself: the lookups issue 11 removed would have been found."""
    names = _forbidden_names()
    for old in ('"a"', "'r0'", '"delta0_1"', '"kpy_1"', '"Tcp"', '"y_c"', '"psi_c_dot"'):
        assert _literal(old) in names
    src = 'x = states.index(f"y_w{i}")\n'
    toks = [t.string for t in tokenize.generate_tokens(io.StringIO(src).readline)
            if t.type == tokenize.STRING or t.type == getattr(tokenize, "FSTRING_MIDDLE", -1)]
    assert any(_literal(t).startswith("y_w") for t in toks)


@pytest.fixture(scope="module")
def coach():
    model = load_model("coach_half_thesis")
    geometry, _ = geometry_from_spec(model, "conical:0.15")
    return model, geometry


def test_coach_roles(coach):
    model, _ = coach
    assert model.n_axles == 2 and model.n_trucks == 1
    assert len(model.states) != 2 * len(model.coordinates)          # the yaw damper's internal state
    from railgen.solvers.roles import coordinate_maps, yaw_rate_pairs
    Pq, Pv = coordinate_maps(model)
    assert Pq.shape == Pv.shape == (len(model.states), len(model.coordinates))
    assert np.all(Pq.sum(axis=1) + Pv.sum(axis=1) == 1)
    assert yaw_rate_pairs(model) == []                                 # no bolster, no centreplate


@pytest.mark.parametrize("speed", [40.0, 80.0])
def test_coach_statlin_converges_with_a_geometry(coach, speed):
    model, geometry = coach
    res = railgen.statlin(model, pdf="gaussian", speed_mph=speed, geometry=geometry)
    assert res.converged and str(res.status) == "stable"
    for z in ("excursion_1", "excursion_2"):
        assert np.isfinite(res.rms[z]) and 0 < res.rms[z] < 1.0
    assert set(res.acceleration_rms_g) == {"truck_1", "carbody"}
    assert all(np.isfinite(v) and v > 0 for v in res.acceleration_rms_g.values())
    assert res.inputs["gains"] == res.inputs["profile"] == "custom geometry"
    # the generalized eigenproblem's infinite eigenvalues are dropped (one per internal state)
    n = len(model.coordinates)
    assert len(res.eigenvalues) == 2 * n - 1 and np.all(np.isfinite(res.eigenvalues))


def test_coach_simulation_100_s(coach):
    model, geometry = coach
    sim = railgen.simulate(model, geometry, 40.0, 6, 100.0, 0)
    assert sim.states.shape[1] == len(model.states)
    assert sim.stuck_fraction is None                                   # nothing can stick
    for z in ("excursion_1", "excursion_2"):
        rms = railgen.trace_statistics(sim.z[z][len(sim.t) // 20:]).rms
        assert np.isfinite(rms) and 0 < rms < 1.0


@pytest.mark.parametrize("carbody", ["half", "full"])
def test_coach_stability_sweep_finds_a_critical_speed(carbody):
    """The coach on its own wheels (the bundled RUIC519A/SUIC519A pair, low equivalent conicity), FRA class 6,
    Gaussian: a stiff primary yaw and a low conicity put the crossing of the bogie's kinematic mode far above the
    SDP40's, and the branch reaches it inside the describing tables."""
    model = load_model(f"coach_{carbody}_thesis")
    geometry, _ = geometry_from_spec(model, "pair:RUIC519A,SUIC519A")
    speeds = [float(v) for v in range(200, 501, 50)]
    sw = railgen.stability_sweep(model, speeds, pdf="gaussian", track_class=6, geometry=geometry)
    assert set(sw.status) <= {"stable", "unstable", "fold", "not_converged", "out_of_table"}
    assert sw.status[0] == "stable" and sw.status[-1] == "unstable"
    assert sw.critical_speed_mph is not None, sw.status
    crit = sw.critical_speed_mph
    assert sw.critical["kind"] == "crossing" and sw.critical["mode"].startswith("kinematic_truck")
    # the bracketing evidence, not bounds inside the 200..500 mph scan: the critical speed lies between the last
    # scanned speed with a stable solution and the first without one, where the tracked mode's real part changes
    # sign; and its frequency between that mode's frequencies there
    k = sw.status.index("unstable")
    assert k > 0 and set(sw.status[:k]) == {"stable"} and speeds[k - 1] < crit < speeds[k]
    mode = sw.modes[sw.critical["mode"]]
    assert mode["real"][k - 1] < 0 < mode["real"][k]
    f_lo, f_hi = sorted(mode["frequency_hz"][k - 1:k + 1])
    assert f_lo < sw.critical["frequency_hz"] < f_hi
    # ... and an independent route: single SL solves (not the branch) 0.05 mph either side are stable and unstable,
    # their rightmost eigenvalue's real part changes sign there and its frequency is the crossing's
    near = [railgen.statlin(model, pdf="gaussian", speed_mph=crit + d, track_class=6, geometry=geometry)
            for d in (-0.05, 0.05)]
    assert [str(r.status) for r in near] == ["stable", "unstable"]
    tops = [complex(max(r.eigenvalues, key=lambda e: e.real)) for r in near]
    assert tops[0].real < 0 < tops[1].real
    for e in tops:
        assert abs(e.imag) / (2 * np.pi) == pytest.approx(sw.critical["frequency_hz"], rel=1e-4)


def test_sdp40_mode_names_unchanged():
    from railgen.solvers.modes import dof_groups
    m = load_model("sdp40_full_thesis")
    groups = dof_groups(m.coordinate_roles)
    by = dict(zip(m.coordinates, groups))
    assert by["y_w4"] == ("wheelset", "lateral", 2) and by["psi_b2"] == ("bolster", "yaw", 2)
    assert by["psi_c"] == ("carbody", "yaw", 0) and by["phi_t1"] == ("truck", "roll", 1)


def test_profile_keyword_is_deprecated():
    m = load_model("sdp40_half_thesis")
    with pytest.warns(DeprecationWarning, match="profile= is deprecated, use gains="):
        res = railgen.statlin(m, profile="heumann", speed_mph=30.0)
    assert res.inputs["gains"] == "heumann"
