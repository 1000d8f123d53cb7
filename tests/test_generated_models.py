"""Generated models: the nonlinear rhs agrees with the equivalent-linear system at rest, and stale artifacts are refused."""
import json
import shutil

import numpy as np
import pytest
import sympy as sp

from railgen.cli import main
from railgen.derivation import symbols as S
from railgen.derivation.levels import named_definitions
from railgen.models import StaleModelError, ModelError, load_model

#: the symbolic derivation (cached in the process) is made once: the derivation's tests run on one xdist worker
pytestmark = pytest.mark.xdist_group("derivation")


def _linear_geometry(model, lam=0.12, Delta=2.4, a1=0.04):
    """A table of a linear profile (A.8.17): r = r0 +- lambda dy, delta = delta0 +- (Delta/a) dy, phi = (a1/a) dy;
    and the thesis-level gains of that geometry at rest, from the derived definitions of Delta_L, Delta_1, Delta_2."""
    p = dict(zip(model.parameter_names, model.parameters()))
    a, r0, d0 = p["a"], p["r0"], p["delta0_1"]
    g = model.geometry_grid()
    table = np.column_stack([r0 + lam * g, r0 - lam * g, d0 + Delta / a * g, d0 - Delta / a * g, a1 / a * g])
    defs = named_definitions()
    prim = {S.r_L: r0 + lam * S.dy, S.r_R: r0 - lam * S.dy, S.delta_L: d0 + Delta / a * S.dy,
            S.delta_R: d0 - Delta / a * S.dy, S.phi: a1 / a * S.dy, S.a: a}
    slope = {k: float(sp.diff(defs[f].subs(prim), S.dy).subs(S.dy, 0)) for k, f in
             (("k_g", S.Delta_L), ("k_Delta1", S.Delta_1), ("k_Delta2", S.Delta_2))}
    gains = {"lambda": lam, "k_phi": a1, "k_g": a * slope["k_g"], "k_Delta1": a * slope["k_Delta1"],
             "k_Delta2": a * slope["k_Delta2"]}
    return table, gains


def _first_order(M, C, K, B0, B1):
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    B = np.block([[np.zeros((n, B0.shape[1])), np.zeros((n, B0.shape[1]))], [Mi @ B0, Mi @ B1]])
    return A, B


@pytest.mark.parametrize("variant", ["half", "full"])
def test_rhs_jacobian_at_rest_is_the_equivalent_linear_system(variant):
    """With linear geometry the nonlinear rhs, linearised at rest by CasADi AD, equals eqlin with the gains of the
    elements' slopes at rest: the deadband spring has none inside its clearance, the hardening spring kpsi1, the
    Coulomb centreplate none (its sign has zero slope away from the breakout)."""
    model = load_model(f"sdp40_{variant}_thesis")
    table, geo_gains = _linear_geometry(model)
    p = model.parameters()
    pd = dict(zip(model.parameter_names, p))
    gains = []
    for name in model.gain_names:
        base, _, idx = name.rpartition("_")
        if base in geo_gains:
            gains.append(geo_gains[base])
        elif base == "k_lateral_stroke":
            gains.append(0.0)
        elif base == "k_yaw_stroke":
            gains.append(pd[f"kpsi1_{idx}"])
        elif base == "c_bolster_yaw_rate":
            gains.append(0.0)
        else:
            raise AssertionError(name)
    V = 1000.0
    M, C, K, B0, B1 = (np.array(m) for m in model.eqlin(np.array(gains), p, V))
    A_lin, B_lin = _first_order(M, C, K, B0, B1)
    n, m = M.shape[0], B0.shape[1]
    A, B = model.rhs_jacobian()(np.zeros(2 * n), np.zeros(2 * m), p, V, table)
    A, B = np.array(A), np.array(B)
    assert np.allclose(A, A_lin, rtol=1e-9, atol=1e-9 * np.abs(A_lin).max())
    assert np.allclose(B, B_lin, rtol=1e-9, atol=1e-9 * np.abs(B_lin).max())


def test_linear_suspension_description_gives_the_same_jacobian(tmp_path, linear_suspension_raw):
    """A description with every nonlinear element replaced by its linear counterpart (a change of `kind` only):
    its nonlinear rhs linearised at rest equals its eqlin, which has no suspension gains left."""
    from railgen.derivation.description import default_description, parse_description
    from railgen.derivation.generate import generate

    desc = parse_description(linear_suspension_raw(), "test:linear-suspension")
    assert default_description().text_hash != desc.text_hash
    (folder,) = generate(desc, ("half",), "thesis", tmp_path)
    model = load_model(str(folder), check=False)
    assert not any(g.startswith(("k_lateral", "k_yaw", "c_bolster")) for g in model.gain_names)
    table, geo_gains = _linear_geometry(model)
    gains = np.array([geo_gains[g.rpartition("_")[0]] for g in model.gain_names])
    p, V = model.parameters(), 800.0
    A_lin, B_lin = _first_order(*(np.array(m) for m in model.eqlin(gains, p, V)))
    n = len(model.coordinates)
    A, B = (np.array(x) for x in model.rhs_jacobian()(np.zeros(2 * n), np.zeros(6), p, V, table))
    assert np.allclose(A, A_lin, rtol=1e-9, atol=1e-9 * np.abs(A_lin).max())
    assert np.allclose(B, B_lin, rtol=1e-9, atol=1e-9 * np.abs(B_lin).max())


def test_functions_describe_themselves():
    model = load_model("sdp40_half_thesis")
    assert [model.eqlin.name_in(k) for k in range(3)] == ["gains", "p", "V"]
    assert [model.eqlin.name_out(k) for k in range(5)] == ["M", "C", "K", "B0", "B1"]
    assert [model.rhs.name_in(k) for k in range(5)] == ["x", "u", "p", "V", "geometry"]
    m = model.manifest
    assert m["states"][:2] == ["y_w1", "psi_w1"] and len(m["states"]) == 24
    assert m["nonlinearity_inputs"] == ["excursion_1", "excursion_2", "excursion_3", "lateral_stroke_1",
                                        "lateral_stroke_2", "lateral_stroke_3", "yaw_stroke_1", "yaw_stroke_2",
                                        "yaw_stroke_3", "bolster_yaw_rate_1"]
    assert len(m["parameters"]) == len(m["parameter_values"]) == model.rhs.size1_in(2)
    assert m["versions"]["casadi"].startswith("3.8")
    z = np.array(model.z(np.r_[np.ones(12) * 0.1, np.ones(12) * 0.01], np.r_[0.05, 0.0, 0.0, 0.0, 0.0, 0.0],
                         model.parameters())).ravel()
    assert z[0] == pytest.approx(0.05)                     # excursion_1 = y_w1 - u_1
    assert z[-1] == pytest.approx(0.01)                    # bolster_yaw_rate_1 = psi_b1_dot


def _copy_model(tmp_path, name="sdp40_half_thesis"):
    src = load_model(name).folder
    dst = tmp_path / name
    shutil.copytree(src, dst)
    return dst


def test_stale_description_is_refused(tmp_path):
    folder = _copy_model(tmp_path)
    manifest = json.loads((folder / "manifest.json").read_text())
    manifest["key"] = "0" * 64
    manifest["description_hash"] = "0" * 64
    (folder / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(StaleModelError, match="description .* has changed.*railgen generate --vehicle half"):
        load_model(str(folder))
    assert main(["generate", "--check", "--out", str(tmp_path)]) == 1


def test_foreign_casadi_version_is_refused(tmp_path):
    folder = _copy_model(tmp_path)
    manifest = json.loads((folder / "manifest.json").read_text())
    manifest["versions"]["casadi"] = "3.6.0"
    (folder / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(StaleModelError, match="casadi 3.6.0"):
        load_model(str(folder))


def test_edited_artifact_is_refused(tmp_path):
    folder = _copy_model(tmp_path)
    with open(folder / "eqlin.casadi", "ab") as fh:
        fh.write(b" ")
    with pytest.raises(StaleModelError, match="eqlin.casadi does not match"):
        load_model(str(folder))


def test_missing_model_says_how_to_generate(tmp_path):
    with pytest.raises(ModelError, match="railgen generate"):
        load_model("sdp40_half_conical", folder=tmp_path)


def test_generate_check_passes_on_main(capsys):
    assert main(["generate", "--check"]) == 0
    out = capsys.readouterr().out
    assert "sdp40_half_thesis: up to date" in out and "sdp40_full_thesis: up to date" in out


def test_generation_is_reproducible_byte_for_byte(tmp_path):
    assert main(["generate", "--vehicle", "half", "--out", str(tmp_path)]) == 0
    committed = load_model("sdp40_half_thesis").folder
    for f in sorted(committed.iterdir()):
        if f.suffix in (".casadi", ".json"):
            assert (tmp_path / "sdp40_half_thesis" / f.name).read_bytes() == f.read_bytes(), f.name


def test_models_command_lists_assumptions(capsys):
    assert main(["models", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    names = {r["model"] for r in rows}
    assert {"sdp40_half_thesis", "sdp40_full_thesis"} <= names
    assert all(r["up_to_date"] for r in rows)
    assert "even_functions_nominal" in rows[0]["assumptions"]


def _rhs_at_excursion(model, h, table):
    x = np.zeros(len(model.states))
    x[0] = h                                               # excursion h of the leading wheelset, all else at rest
    return np.array(model.rhs(x, np.zeros(2 * len(model.manifest["inputs"]) // 2), model.parameters(), 1000.0,
                              table)).ravel()


def test_other_levels_and_creep_laws_regenerate(tmp_path):
    """Regenerating after changing an assumption works from the CLI.  The saturated creep law equals the linear one
    when the adhesion limit is out of reach (mu = 1e6; the A.9 factor is 1 - F'/3 + ..., F' -> 0) and not at
    mu = 0.2 (the nominal spin creepage alone loads each wheel with f12 sin(delta0)/r0 ~ 0.15 mu N).  At a small
    excursion the general level with linear creep agrees with linear_creep to 1e-3 (they differ in r_L phidot vs
    r0 phidot, zero at rest, and through the common normal-load factor: the spin creep forces f12 sin(delta)/r0,
    finite at rest, times (r_L - r_R) Delta_psi / a give a first-order term ~2.5e-4 of the gravitational
    stiffness); small_angle differs from thesis by the normal-load factor
    1/(1 - r0 tan(delta0)/a) ~ 1.03 of the gravitational and spin terms (first order in delta0), so by a few %."""
    for level, law in (("general", "heuristic_saturation"), ("general", "linear_kalker"),
                       ("linear_creep", "linear_kalker"), ("small_angle", "linear_kalker")):
        assert main(["generate", "--vehicle", "half", "--level", level, "--creep-law", law,
                     "--out", str(tmp_path)]) == 0
    load = lambda n: load_model(n, folder=tmp_path)   # noqa: E731
    saturated, general, linear_creep = load("sdp40_half_general_saturated"), load("sdp40_half_general"), \
        load("sdp40_half_linear_creep")
    assert saturated.manifest["creep_law"] == "heuristic_saturation"
    thesis = load_model("sdp40_half_thesis")
    table, _ = _linear_geometry(thesis)
    x = np.zeros(24)
    x[[0, 1, 12, 13]] = (0.05, 0.002, 1.0, 0.05)          # a moving, yawed leading wheelset
    unlimited = saturated.parameters(mu=1e6)
    lin = np.array(general.rhs(x, np.zeros(6), unlimited, 1000.0, table)).ravel()
    sat = np.array(saturated.rhs(x, np.zeros(6), unlimited, 1000.0, table)).ravel()
    assert np.allclose(sat, lin, rtol=1e-5, atol=1e-12)
    sat02 = np.array(saturated.rhs(x, np.zeros(6), saturated.parameters(), 1000.0, table)).ravel()
    assert not np.allclose(sat02, lin, rtol=1e-2)
    for h in (1e-3, 1e-5):
        g = _rhs_at_excursion(general, h, table)
        assert np.allclose(_rhs_at_excursion(linear_creep, h, table), g, rtol=1e-3, atol=1e-12)
    sa = _rhs_at_excursion(load("sdp40_half_small_angle"), 1e-5, table)
    th = _rhs_at_excursion(thesis, 1e-5, table)
    assert np.allclose(sa, th, rtol=0.06, atol=1e-12) and not np.allclose(sa, th, rtol=1e-3, atol=1e-12)


def test_unknown_creep_law_and_level_in_generate(capsys):
    assert main(["generate", "--vehicle", "half", "--level", "thesis", "--creep-law", "heuristic_saturation"]) == 2
    assert "needs level 'general'" in capsys.readouterr().err
    assert main(["generate", "--level", "quartic"]) == 2
    assert "known levels" in capsys.readouterr().err
