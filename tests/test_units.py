"""Speeds at the face in any unit (issue 14): the same speed given in mph, km/h or m/s gives identical results."""
import functools
import json
import re

import numpy as np
import pytest

from railgen.cli import main
from railgen.cli.common import speed_range, speeds_in_mph


def _json(capsys, argv):
    assert main(argv) in (0, 1)
    return json.loads(capsys.readouterr().out)


def test_a_speed_in_any_unit_gives_identical_results(capsys):
    """100 mph as --speed-mph 100, --speed 100mph, 160.9344km/h and 44.704m/s (exact conversions): the same JSON."""
    ref = _json(capsys, ["statlin", "--speed-mph", "100", "--json"])
    for text in ("100mph", "160.9344km/h", "44.704m/s", "160.9344 kilometer/hour"):
        got = _json(capsys, ["statlin", "--speed", text, "--json"])
        assert got["inputs"]["speed_mph"] == 100.0, text
        assert got["rms"] == ref["rms"] and got["status"] == ref["status"], text


def test_a_speed_range_with_a_unit():
    """80:200:20km/h is the range of those speeds in km/h, converted to mph (1.609344 km per mile; the speeds are
    rounded to 1e-9 mph)."""
    got = speed_range(speeds_in_mph("80:200:20km/h"))
    assert got == pytest.approx(list(np.arange(80.0, 200.1, 20.0) / 1.609344), rel=1e-10)


@pytest.mark.parametrize("argv, needle", [
    (["statlin", "--speed", "100"], "give the unit"),
    (["statlin", "--speed", "3kg"], "is not a speed"),
    (["statlin", "--speed", "fast"], "not a quantity"),
    (["statlin", "--speed", "100mph", "--speed-mph", "100"], "not allowed with"),
    (["stability", "--speeds", "80:200"], "START:STOP:STEP followed by a unit"),
])
def test_bad_speeds_are_clear_errors(argv, needle, capsys):
    with pytest.raises(SystemExit) as stop:          # argparse's usage error
        main(argv)
    assert stop.value.code == 2
    assert needle in capsys.readouterr().err


# --- --units si|us: every printed and JSON number in one system, each carrying its unit ---------------------------
def _leaves(obj, path=""):
    """(path, value) of every number of a record; lists of numbers as one leaf; the items of a list of records as
    ``name[]``, or ``name[j]`` for the rows of a long-format table (a ``quantity`` each), as railgen.units names
    them."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k != "units":
                yield from _leaves(v, f"{path}.{k}" if path else k)
    elif isinstance(obj, list) and any(isinstance(v, dict) for v in obj):
        for j, v in enumerate(obj):
            if isinstance(v, dict):
                yield from _leaves(v, path + (f"[{j}]" if isinstance(v.get("quantity"), str) else "[]"))
    elif isinstance(obj, list):
        if any(isinstance(v, (int, float)) and not isinstance(v, bool) for v in obj):
            yield path, obj
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield path, obj


@functools.lru_cache(maxsize=1)
def _registry():
    """pint with the thesis's g (386.4 in/s^2, the Appendix C listing), defined here, independently of railgen."""
    import pint
    ureg = pint.UnitRegistry()
    ureg.define("g_thesis = 386.4 * inch / second ** 2")
    return ureg


# the numbers of a statlin record that are dimensionless: counts, ratios, residuals, the geometry gains of
# (4.42)-(4.46) (lambda, k_phi, k_g, k_Delta1, k_Delta2: the excursion over the half gauge times a number), the
# share of the input variance outside the band, and mode-shape ratios of coordinates of one unit
_DIMENSIONLESS = ("inputs.track_class", "iterations", "residual", "quadrature_error", "input_variance_outside_band",
                  "least_damped.damping_ratio", "branch.points", "gains.lambda_", "gains.k_phi_", "gains.k_g_",
                  "gains.k_Delta1_", "gains.k_Delta2_", "least_damped.mode_shape.")


def _si_key(key: str) -> str:
    """A key as the SI record spells it: the unit its name ends with in SI."""
    for us, si in (("_mph_per_s", "_km_h_per_s"), ("_mph", "_km_h"), ("_lbin", "_N_m"), ("_in", "_m")):
        if key.endswith(us):
            return key[: -len(us)] + si
    if key.startswith("acceleration") and (key.endswith("_g") or "_g_" in key):
        return key[:-2] + "_m_s2" if key.endswith("_g") else key.replace("_g_", "_m_s2_", 1)
    return key


def _pint_unit(record: dict, unit: str) -> str:
    """A record's unit label for pint: the record writes the thesis's g as ``g`` (pint's gram) and says once, in
    ``unit_definitions``, that it is 386.4 in/s^2; that definition is checked here and ``g`` read as the test's own
    ``g_thesis``."""
    import re
    if re.search(r"\bg\b", unit):
        assert record["unit_definitions"]["g"].startswith("386.4 in/s**2"), record.get("unit_definitions")
        return re.sub(r"\bg\b", "g_thesis", unit)
    return unit


def _check_converted(us: dict, si: dict, dimensionless: tuple) -> int:
    """Every number of the ``si`` record is its ``us`` counterpart converted by pint from the unit the ``us``
    record gives it to the unit the ``si`` record gives it; a number without a unit is one of ``dimensionless``
    and the same in both.  Returns how many numbers were converted."""
    ureg = _registry()
    us_leaves, si_leaves = list(_leaves(us)), list(_leaves(si))
    assert len(us_leaves) == len(si_leaves)
    converted = 0
    for (path, value), (si_path, got) in zip(us_leaves, si_leaves):        # the same structure, in order
        assert si_path == ".".join(_si_key(k) for k in path.split(".")), (path, si_path)
        if path not in us["units"]:
            assert path.startswith(dimensionless), f"{path} has no unit and is not dimensionless"
            if not path.startswith("least_damped.mode_shape."):
                assert got == value, path
            continue
        f = ureg.Quantity(1.0, _pint_unit(us, us["units"][path])).to(_pint_unit(si, si["units"][si_path])).magnitude
        expect = np.asarray(value, dtype=float) * f
        assert np.asarray(got, dtype=float) == pytest.approx(expect, rel=1e-12, abs=0), path
        converted += 1
    return converted


def test_statlin_si_json_is_the_us_json_converted_by_pint(capsys):
    """``--units si`` JSON of statlin equals the ``us`` JSON with every number converted by pint from the unit the
    ``us`` record gives it to the unit the ``si`` record gives it; everything else is identical; every number is
    either given a unit or is one of the dimensionless kinds above; the units are the expected SI ones."""
    us = _json(capsys, ["statlin", "--speed-mph", "60", "--json", "--units", "us"])
    si = _json(capsys, ["statlin", "--speed-mph", "60", "--json", "--units", "si"])
    assert us["units_system"] == "us" and si["units_system"] == "si"
    converted = _check_converted(us, si, _DIMENSIONLESS)
    assert converted > 40
    for k in ("inputs.model", "status", "message", "inputs.track", "inputs.pdf"):
        a, b = us, si
        for part in k.split("."):
            a, b = a[part], b[part]
        assert a == b
    # the SI units themselves
    assert si["units"]["inputs.speed_km_h"] == "km/h" and si["inputs"]["speed_km_h"] == pytest.approx(96.56064)
    assert si["units"]["rms.excursion_1"] == "m" and si["units"]["rms.yaw_stroke_1"] == "rad"
    assert si["units"]["rms.bolster_yaw_rate_1"] == "rad/s"
    assert si["units"]["acceleration_rms_m_s2.truck_1"] == "m/s**2"
    assert si["rms"]["excursion_1"] == pytest.approx(us["rms"]["excursion_1"] * 0.0254, rel=1e-14)
    assert si["acceleration_rms_m_s2"]["carbody"] == pytest.approx(us["acceleration_rms_g"]["carbody"] * 386.4 *
                                                                  0.0254, rel=1e-14)
    assert si["gains"]["k_lateral_stroke_1"] == pytest.approx(us["gains"]["k_lateral_stroke_1"] * 4.4482216152605 /
                                                              0.0254, rel=1e-12)
    assert _registry().Unit(si["units"]["gains.k_yaw_stroke_1"]) == _registry().Unit("N*m/rad")


# --- the physical dimension of every number, from a table of the test's own ---------------------------------------
# The conversion tests above convert with the unit labels railgen writes: a label of the wrong kind (a yaw stroke
# in inches) would be converted consistently and pass.  This table says what each family of keys *is*, from the
# quantities' meanings (the thesis's variables and the SL's outputs), not from railgen's labels.  Dimensions are
# compared as the exponents of pint's root units with the radian kept: pint counts the radian as dimensionless, so
# by its dimensionality alone an angle would pass for a ratio and rad/s for Hz.
_L, _A, _T, _F = "meter", "radian", "second", "newton"        # length, angle, time, force
_SPEED = r"_(mph|km_h)"                                       # a speed key as either system spells it
_N = r"_\d+"
UNIT_FAMILIES = (
    # vehicle speeds: the case's, the branch's start and points, the scan, the critical speed, the folds
    (rf"^(inputs\.|branch\.)?(speed|start){_SPEED}$|^(speeds|critical_speed){_SPEED}$"
     rf"|^critical\.(speed|folds_before){_SPEED}$|^folds\[\]\.speed{_SPEED}$", f"{_L}/{_T}"),
    # the nonlinearity inputs (rms, means, along the branch): the excursions and lateral strokes are lengths, the
    # yaw strokes angles, the bolster's yaw rate (the centreplate's Coulomb element acts on the slip rate, 2.8) an
    # angle per time
    (rf"^(rms|means|branch\.rms)\.(excursion|lateral_stroke){_N}$", _L),
    (rf"^(rms|means|branch\.rms)\.yaw_stroke{_N}$", _A),
    (rf"^(rms|means|branch\.rms)\.bolster_yaw_rate{_N}$", f"{_A}/{_T}"),
    # the states: lateral displacements y_*, yaw and roll angles psi_*, phi_*, and their rates
    (r"^(rms|mean)_states\.y_[a-z]+\d*$", _L),
    (r"^(rms|mean)_states\.y_[a-z]+\d*_dot$", f"{_L}/{_T}"),
    (r"^(rms|mean)_states\.(psi|phi)_[a-z]+\d*$", _A),
    (r"^(rms|mean)_states\.(psi|phi)_[a-z]+\d*_dot$", f"{_A}/{_T}"),
    # lateral accelerations of the trucks and the carbody
    (rf"^acceleration_rms_(g|m_s2)\.(truck{_N}|carbody)$", f"{_L}/{_T}**2"),
    # equivalent gains: a force per lateral stroke, a moment per yaw angle, a moment per yaw rate
    (rf"^gains\.k_lateral_stroke{_N}$", f"{_F}/{_L}"),
    (rf"^gains\.k_yaw_stroke{_N}$", f"{_F}*{_L}/{_A}"),
    (rf"^gains\.c_bolster_yaw_rate{_N}$", f"{_F}*{_L}/({_A}/{_T})"),
    # eigenvalues s = real + i imag: a growth rate per time, a circular frequency (angle per time), and the
    # frequency |imag|/2 pi in Hz (cycles per time), of the least damped mode and of every tracked mode
    (r"^(least_damped(\[\])?|modes\.\w+|branch\.modes\.\w+)\.real$", f"1/{_T}"),
    (r"^least_damped(\[\])?\.imag$", f"{_A}/{_T}"),
    (r"^(least_damped(\[\])?|modes\.\w+|branch\.modes\.\w+|critical)\.frequency_hz$", f"1/{_T}"),
    # the SL's inputs: its frequency band, and the bolster yaw-rate rms below which the Coulomb gain is held
    (r"^inputs\.band_hz$", f"1/{_T}"),
    (r"^inputs\.sigma_low$", f"{_A}/{_T}"),
    # the least damped mode's shape: phases are angles; a magnitude is its coordinate's unit per the unit of the
    # reference coordinate (the one of magnitude 1)
    (r"^least_damped\.mode_shape\.\w+\.phase_deg$", _A),
    (r"^least_damped\.mode_shape\.\w+\.magnitude$", "mode shape"),
)


def _coordinate_dimension(name: str) -> str:
    """A coordinate's dimension by its name: lateral displacements y_* are lengths, yaw and roll psi_*, phi_* angles."""
    if name.startswith("y_"):
        return _L
    assert name.startswith(("psi_", "phi_")), f"coordinate {name!r} of no known kind"
    return _A


def _family_unit(record: dict, path: str) -> str | None:
    """The unit (an SI expression of the dimension) the family of ``path`` has, or None for no family."""
    hits = [unit for pattern, unit in UNIT_FAMILIES if re.search(pattern, path)]
    assert len(hits) <= 1, f"{path} matches {len(hits)} families"
    if not hits:
        return None
    if hits[0] == "mode shape":
        shape = record["least_damped"]["mode_shape"]
        ref = next(k for k, v in shape.items() if v["magnitude"] == 1.0)
        return f"({_coordinate_dimension(path.split('.')[2])})/({_coordinate_dimension(ref)})"
    return hits[0]


def _dimension(unit: str) -> dict:
    """The exponents of a unit's root units (pint), the radian kept as a dimension of its own."""
    return dict(_registry().Quantity(1.0, unit).to_root_units().unit_items())


def _check_dimensions(record: dict) -> int:
    """Every unit of a record has the dimension of its key's family; a unit of no family is a failure, and so is a
    number of a family with a dimension that carries no unit.  Returns how many units were checked."""
    unmatched, wrong = [], []
    for path, unit in record["units"].items():
        expected = _family_unit(record, path)
        if expected is None:
            unmatched.append(f"{path} [{unit}]")
        elif _dimension(_pint_unit(record, unit)) != _dimension(expected):
            wrong.append(f"{path}: {unit}, not of the dimension of {expected}")
    assert not unmatched, "units of no family: " + ", ".join(unmatched)
    assert not wrong, "; ".join(wrong)
    missing = [p for p, _ in _leaves(record) if p not in record["units"]
               and _family_unit(record, p) is not None and _dimension(_family_unit(record, p))]
    assert not missing, "numbers of a family without a unit: " + ", ".join(missing)
    return len(record["units"])


@pytest.mark.parametrize("argv", [["statlin", "--speed-mph", "60"], ["stability", "--speeds-mph", "50:70:10"]])
def test_every_unit_has_the_dimension_of_its_quantity(argv, capsys):
    """The ``us`` and ``si`` records of statlin and of the stability sweep: every unit railgen writes has the
    physical dimension :data:`UNIT_FAMILIES` gives its key (an independent table), and every key with a unit is in
    a family."""
    for system in ("us", "si"):
        record = _json(capsys, argv + ["--json", "--units", system])
        assert record["units_system"] == system
        assert _check_dimensions(record) > 40, system


def test_the_thesis_g_is_printed_as_g_and_defined_once(capsys):
    """Issue 22: the printed accelerations carry ``g`` (not pint's internal name ``g_thesis``), the JSON's units map
    writes ``g`` and defines it once (``unit_definitions``: 386.4 in/s^2, the thesis's value), and ``--help`` says so."""
    assert main(["statlin", "--speed-mph", "60"]) == 0
    text = capsys.readouterr().out
    lines = [ln for ln in text.splitlines() if "lateral acceleration rms" in ln]
    assert len(lines) == 2 and all(ln.split()[-1] == "g" for ln in lines), lines
    assert "g_thesis" not in text
    record = _json(capsys, ["statlin", "--speed-mph", "60", "--json"])
    acc = {k: u for k, u in record["units"].items() if k.startswith("acceleration_rms")}
    assert acc and set(acc.values()) == {"g"}, acc
    assert not any("g_thesis" in u for u in record["units"].values())
    assert record["unit_definitions"] == {"g": record["unit_definitions"]["g"]}
    assert float(record["unit_definitions"]["g"].split()[0]) == 386.4
    with pytest.raises(SystemExit):
        main(["statlin", "--help"])
    assert "386.4 in/s^2" in capsys.readouterr().out


def test_units_default_to_the_descriptions_own_system(capsys):
    """The SDP40's description is in lbf and in: ``us``; the coach's in m, N, kg: ``si``.  Printed text follows."""
    sdp = _json(capsys, ["statlin", "--speed-mph", "40", "--json"])
    assert sdp["units_system"] == "us" and "speed_mph" in sdp["inputs"]
    assert main(["statlin", "--vehicle", "coach", "--carbody", "full", "--speed", "160km/h", "--geometry", "conical:0.15"]) == 0
    text = capsys.readouterr().out
    assert "160 km/h" in text and " m\n" in text and " in\n" not in text
    assert main(["statlin", "--vehicle", "coach", "--carbody", "full", "--speed", "160km/h", "--geometry", "conical:0.15",
                 "--units", "us"]) == 0
    text = capsys.readouterr().out
    # 160 km/h in mph by the definition of the mile (1.609344 km exactly): 99.41939... mph, which the header prints
    # with format g (six significant digits): 99.4194 mph
    assert f"{160 / 1.609344:g} mph" in text and " in\n" in text


def test_stability_sweep_in_si(capsys):
    """The sweep's speeds and critical speed in km/h: the us numbers times 1.609344 (exact)."""
    us = _json(capsys, ["stability", "--speeds-mph", "50:70:10", "--json", "--units", "us"])
    si = _json(capsys, ["stability", "--speeds-mph", "50:70:10", "--json", "--units", "si"])
    assert si["critical_speed_km_h"] == pytest.approx(us["critical_speed_mph"] * 1.609344, rel=1e-14)
    assert si["speeds_km_h"] == pytest.approx([v * 1.609344 for v in us["speeds_mph"]], rel=1e-14)
    assert si["units"]["critical.speed_km_h"] == "km/h"
    assert si["modes"]["kinematic_truck_1"]["real"] == us["modes"]["kinematic_truck_1"]["real"]
    assert si["units"]["modes.kinematic_truck_1.real"] == "1/s"
    assert si["branch"]["rms"]["lateral_stroke_1"] == pytest.approx(
        [v * 0.0254 for v in us["branch"]["rms"]["lateral_stroke_1"]], rel=1e-14)
    assert main(["stability", "--speeds-mph", "50:70:10", "--units", "si"]) == 0
    assert "critical speed: 106.02 km/h" in capsys.readouterr().out


def test_sensitivity_si_json_is_the_us_json_converted_by_pint(capsys):
    """Design sensitivities in SI: each output's value and each parameter's in its SI unit, each derivative in the
    output's unit per the parameter's (from the description's quantities), the normalized ones unchanged."""
    argv = ["sensitivity", "--speed-mph", "60", "--params", "delta_y,kpy,kpsi1,Tcp,csy", "--json"]
    us = _json(capsys, argv + ["--units", "us"])
    si = _json(capsys, argv + ["--units", "si"])
    dimensionless = ("outputs.rms:yaw_stroke", "parameters.mu", "inputs.track_class", ) + tuple(
        f"outputs.{o}.normalized." for o in us["outputs"])
    assert _check_converted(us, si, dimensionless) > 30
    ureg = _registry()
    assert ureg.Unit(si["units"]["outputs.rms:excursion_1.derivatives.kpy_1"]) == ureg.Unit("m/(N/m)")
    assert ureg.Unit(si["units"]["outputs.rms:excursion_1.derivatives.Tcp"]) == ureg.Unit("m/(N*m)")
    d = us["outputs"]["rms:excursion_1"]["derivatives"]["delta_y_1"]
    assert si["outputs"]["rms:excursion_1"]["derivatives"]["delta_y_1"] == pytest.approx(d, rel=1e-14)   # in/in
    assert si["outputs"]["rms:excursion_1"]["normalized"] == us["outputs"]["rms:excursion_1"]["normalized"]


def test_simulate_si_json_is_the_us_json_converted_by_pint(capsys):
    """The simulation's summary in SI: rms, intervals, means and peaks of every nonlinearity input, the speed and
    the flange clearance converted; durations in s; the seed, counts and fractions unchanged."""
    argv = ["simulate", "--speed-mph", "40", "--duration", "8", "--transient", "2", "--json"]
    us = _json(capsys, argv + ["--units", "us"])
    si = _json(capsys, argv + ["--units", "si"])
    dimensionless = ("inputs.track_class", "inputs.seed", "centreplate_stuck_fraction")
    assert _check_converted(us, si, dimensionless) >= 50
    assert si["units"]["inputs.flange_clearance"] == "m" and si["units"]["inputs.dt"] == "s"
    assert si["inputs"]["flange_clearance"] == pytest.approx(0.35 * 0.0254, rel=1e-14)
    assert si["peak"]["lateral_stroke_2"] == pytest.approx(us["peak"]["lateral_stroke_2"] * 0.0254, rel=1e-14)


@pytest.mark.parametrize("argv, dimensionless", [
    (["study", "speed-sweep", "--speeds-mph", "40:60:10"],
     ("inputs.track_class", "table[].damping_ratio")),
    (["study", "half-vs-full", "--speed-mph", "60"],
     ("inputs.track_class", "table[", "summary[].damping_ratio")),
])
def test_study_si_json_is_the_us_json_converted_by_pint(argv, dimensionless, capsys):
    """A study's record in SI: wide tables by their columns' names (``speed_mph``, ``rms_excursion_1``,
    ``real_<mode>``), long-format rows by their quantity (``excursion_1 (4) [in]`` -> ``[m]``); percentages and
    damping ratios unchanged."""
    us = _json(capsys, argv + ["--workers", "1", "--json", "--units", "us"])
    si = _json(capsys, argv + ["--workers", "1", "--json", "--units", "si"])
    for rows in (us["table"], si["table"]):
        for r in rows:
            if isinstance(r.get("quantity"), str):      # the row labels name their units; compare the numbers
                r["quantity"] = r["quantity"].rsplit(" [", 1)[0]
    assert _check_converted(us, si, dimensionless) >= 10
    if "half-vs-full" in argv:
        assert si["table"][0]["half"] == pytest.approx(us["table"][0]["half"] * 0.0254, rel=1e-14)
        assert si["units"]["table[0].half"] == "m" and si["units"]["table[6].half"] == "m/s**2"
    else:
        assert si["inputs"]["speeds_km_h"] == pytest.approx([64.37376, 80.4672, 96.56064], rel=1e-14)
        assert si["units"]["table[].rms_excursion_1"] == "m"
