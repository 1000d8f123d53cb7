"""The element kinds a coach needs, against their closed forms: longitudinal and vertical pairs at a lateral spacing
(yaw and roll stiffness 2 k b^2), element counts, and the series spring-damper (Maxwell element) with its internal
state; and the description errors of the new entries."""
from __future__ import annotations

import copy
import tomllib
from importlib import resources

import pytest
import sympy as sp

from railgen.derivation.description import DescriptionError, builtin_description, parse_description
from railgen.derivation.vehicle import assemble

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("vehicle_elements")


@pytest.fixture(scope="module")
def coach_half():
    return assemble(builtin_description("coach"), "half", "thesis")


def _sym(name):
    return sp.Symbol(name, real=True)


def _row(model, coordinate):
    return model.residuals[model.coordinate_names.index(coordinate)]


def test_primary_longitudinal_pair_gives_the_yaw_stiffness_2_k_b2(coach_half):
    # the wheelset-bogie yaw coupling is the suspension's only: creep and gravity act on the wheelset alone
    r = _row(coach_half, "psi_w1")
    coupling = sp.diff(r, _sym("psi_t1"))
    # the lateral springs act at the wheelset's centre, so only the longitudinal pair couples the two yaw angles
    assert sp.simplify(coupling + 2 * _sym("kpx") * _sym("b1") ** 2) == 0


def test_lateral_springs_count_twice(coach_half):
    r = _row(coach_half, "y_w1")
    assert sp.simplify(sp.diff(r, _sym("y_t1")) + 2 * _sym("kpy")) == 0
    assert sp.simplify(sp.diff(r, _sym("y_t1_dot")) + 2 * _sym("cpy")) == 0


def test_secondary_roll_coupling_from_the_vertical_pair_and_the_lateral_springs(coach_half):
    # energy: (1/2) 2 ksy s^2 with s = (y_t - hts phi_t) - (y_c + hcs phi_c), and (1/2) 2 ksz (b2 (phi_t - phi_c))^2
    r = _row(coach_half, "phi_t1")
    expected = 2 * _sym("ksy") * _sym("hts") * _sym("hcs") - 2 * _sym("ksz") * _sym("b2") ** 2
    assert sp.simplify(sp.diff(r, _sym("phi_c")) - expected) == 0


def test_yaw_damper_is_a_series_spring_damper_with_an_internal_state(coach_half):
    e = "e_yaw_damper_1"
    assert e in coach_half.coordinate_names
    assert [str(s) for s in coach_half.internal] == [e]
    k, c, b = _sym("kyd"), _sym("cyd"), _sym("byd")
    internal = _row(coach_half, e)
    # c de/dt = k (s - e), s = b (psi_t - psi_c); the half carbody has no yaw, so s = b psi_t
    assert sp.simplify(internal - (c * _sym(f"{e}_dot") - k * (b * _sym("psi_t1") - _sym(e)))) == 0
    bogie = _row(coach_half, "psi_t1")
    assert sp.simplify(sp.diff(bogie, _sym(e)) + 2 * b * k) == 0           # the pair's moment 2 b F on the bogie
    assert not any(_row(coach_half, e).has(a) for a in coach_half.accelerations)


def test_a_model_without_internal_elements_is_unchanged_in_layout():
    m = assemble(builtin_description("sdp40"), "half", "thesis")
    assert m.internal == []
    assert all(r.dof != "internal" for r in m.coordinate_roles)


def _raw():
    text = resources.files("railgen").joinpath("data/coach.toml").read_text()
    return tomllib.loads(text)


def _element(raw, name):
    return next(e for e in raw["elements"] if e["name"] == name)


@pytest.mark.parametrize("mutate, entry, words", [
    (lambda r: _element(r, "primary_longitudinal").pop("lateral_spacing"), "lateral_spacing", "needs 'lateral_spacing'"),
    (lambda r: _element(r, "primary_longitudinal").__setitem__("lateral_spacing", "nope"), "lateral_spacing",
     "needs 'lateral_spacing'"),
    (lambda r: _element(r, "primary_lateral").__setitem__("lateral_spacing", "b1"), "lateral_spacing",
     "only longitudinal and vertical"),
    (lambda r: _element(r, "primary_lateral").__setitem__("count", 0), "count", "positive whole number"),
    (lambda r: _element(r, "primary_lateral").__setitem__("count", 1.5), "count", "positive whole number"),
    (lambda r: _element(r, "yaw_damper").__setitem__("direction", "vertical"), "kind", "maxwell elements act"),
    (lambda r: _element(r, "yaw_damper").pop("damping"), "yaw_damper", "missing 'damping'"),
])
def test_description_errors_of_the_new_entries(mutate, entry, words):
    raw = copy.deepcopy(_raw())
    mutate(raw)
    with pytest.raises(DescriptionError) as err:
        parse_description(raw, "coach.toml")
    assert "coach.toml" in str(err.value) and entry in str(err.value) and words in str(err.value)
