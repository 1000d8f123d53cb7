"""Issue 21's papercuts and silent wrong answers, each an error or a working option now (one test each).

* an option a command does not use is an error (not ignored): ``study hunting --levels``, ``stability --linear
  --pdf``; the hunting study takes ``--level`` and ``--creep-law`` for its own model;
* speeds in any unit and as lists (``--speeds 80,100km/h``), the branch's start as a quantity (``--start-speed``);
* ``railgen generate`` leaves an up-to-date model as it is;
* lengths in descriptions: ``lateral_spacing`` takes expressions, and numbers with units inside expressions;
* a model whose description file changed after it was generated is stale (by name, too);
* no other vehicle's geometry is taken silently: a level's own profile at the linear-profile levels, the vehicle's
  own ``[contact] geometry``, else an error; the Appendix D tables refused for other wheelsets;
* a run that leaves its geometry table stops with the range in the run's units; a geometry CSV says its units;
* the SL on a vanishing track: below the Appendix D tables it says so; on a geometry's describing functions it tends
  to the linear model.
"""
from __future__ import annotations

import copy
import json
import time
from pathlib import Path

import numpy as np
import pytest

from railgen.cli import main
from railgen.derivation.description import DescriptionError, parse_description
from railgen.models import StaleModelError, builtin_description_raw, load_model


def test_an_option_the_study_does_not_use_is_an_error(capsys):
    argv = ["study", "hunting", "--geometry", "heumann", "--speeds-mph", "30:50:20", "--levels", "general"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "does not use --levels" in err
    assert main(["study", "monte-carlo", "--pdf", "gaussian"]) == 2
    assert "does not use --pdf" in capsys.readouterr().err


def test_the_hunting_study_takes_its_models_level_and_creep_law(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("RAILGEN_CACHE", str(tmp_path))
    assert main(["study", "hunting", "--geometry", "heumann", "--speeds", "30,50mph", "--level", "general",
                 "--creep-law", "she", "--rate", "2", "--settle", "2", "--no-refine", "--workers", "1",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["inputs"]["model"] == "sdp40_half_general_saturated"     # the SHE alias: heuristic_saturation


def test_speeds_in_units_and_lists_and_the_start_as_a_quantity(capsys):
    from railgen.cli.common import speed_range, speeds_in_mph
    assert speed_range(speeds_in_mph("72,108km/h")) == pytest.approx([44.73872584, 67.10808876], rel=1e-9)
    assert speed_range("40,60,80") == [40.0, 60.0, 80.0]
    assert main(["stability", "--speeds-mph", "60,40"]) == 2
    assert "increasing" in capsys.readouterr().err
    a = main(["statlin", "--speed-mph", "60", "--start-speed", "50km/h", "--json"])
    da = json.loads(capsys.readouterr().out)
    b = main(["statlin", "--speed-mph", "60", "--start-mph", str(50 / 1.609344), "--json"])
    db = json.loads(capsys.readouterr().out)
    assert a == b == 0 and da["rms"] == pytest.approx(db["rms"], rel=1e-9)


def test_generate_leaves_an_up_to_date_model(tmp_path, capsys):
    out = tmp_path / "models"
    assert main(["generate", "--vehicle", "half", "--out", str(out)]) == 0
    f = out / "sdp40_half_thesis" / "rhs_local.casadi"
    stamp = f.stat().st_mtime_ns
    time.sleep(0.01)
    assert main(["generate", "--vehicle", "half", "--out", str(out)]) == 0
    assert "up to date" in capsys.readouterr().out and f.stat().st_mtime_ns == stamp
    assert main(["generate", "--vehicle", "half", "--out", str(out), "--force"]) == 0
    assert f.stat().st_mtime_ns != stamp


def test_lengths_are_expressions_with_units():
    raw = copy.deepcopy(builtin_description_raw("coach"))
    base = parse_description(copy.deepcopy(raw), "coach.toml")
    el = next(e for e in raw["elements"] if e["name"] == "primary_longitudinal")
    el["lateral_spacing"] = "b1 - 0.25 m + 250 mm"                    # the same length
    lat = next(e for e in raw["elements"] if e["name"] == "secondary_lateral")
    lat["heights"] = ["hts + 10 mm", "-(hcs)"]
    d = parse_description(raw, "coach.toml")
    import sympy as sp
    scope = {k: v for k, v in d.parameters.items() if not isinstance(v, tuple)}

    def value(expr):
        return float(sp.sympify(expr).subs(scope))
    e = next(x for x in d.elements if x.name == "primary_longitudinal")
    assert value(e.lateral_spacing) == pytest.approx(base.parameters["b1"], rel=1e-12)
    h = next(x for x in d.elements if x.name == "secondary_lateral").heights
    assert value(h[0]) == pytest.approx(base.parameters["hts"] + 10 / 25.4, rel=1e-12)
    el["lateral_spacing"] = "b1 + 3 kg"
    with pytest.raises(DescriptionError, match="lateral_spacing.*3 kg is neither a length"):
        parse_description(raw, "coach.toml")


def test_an_edited_description_file_makes_its_model_stale(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("RAILGEN_CACHE", str(tmp_path / "cache"))
    from importlib import resources
    text = resources.files("railgen").joinpath("data/coach.toml").read_text().replace('name = "coach"',
                                                                                      'name = "mine"')
    path = tmp_path / "mine.toml"
    path.write_text(text)
    assert main(["generate", "--vehicle", str(path), "--carbody", "half"]) == 0
    assert load_model("mine_half_thesis").name == "mine_half_thesis"
    path.write_text(text.replace('Mt = "3000 kg"', 'Mt = "3100 kg"'))     # an edit; no regeneration
    with pytest.raises(StaleModelError, match="description file .* has changed"):
        load_model("mine_half_thesis")
    capsys.readouterr()
    assert main(["models"]) == 0
    assert "mine_half_thesis" in (out := capsys.readouterr().out) and "STALE" in out.split("mine_half_thesis")[1]


def test_no_other_vehicles_geometry_is_taken_silently(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("RAILGEN_CACHE", str(tmp_path))
    from railgen.solvers.sl.statlin import linearization
    coach = load_model("coach_half_thesis")
    # the Appendix D tables (and the geometry recovered from them) are the SDP40's wheels
    with pytest.raises(ValueError, match="Appendix D gain tables"):
        linearization(coach, "heumann", "gaussian", 60.0, 6, "thesis", route="elements")
    # at the conical level the CLI takes the level's own cone, not the SDP40's Heumann geometry
    assert main(["stability", "--linear", "--vehicle", "coach", "--carbody", "half", "--level", "conical",
                 "--speeds", "40,60m/s", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert "conical level's own profile" in d["inputs"]["geometry_spec"]


def test_leaving_the_table_is_an_error_in_the_runs_units(capsys):
    # the Cooperrider car on a rough track: its wheelsets leave the +-17 mm table, and the message says so in mm
    assert main(["simulate", "--vehicle", "cooperrider", "--carbody", "half", "--speed", "60m/s", "--track",
                 "fra:4*400", "--duration", "3", "--units", "si"]) == 2
    err = capsys.readouterr().err
    assert "left the geometry table" in err and "(-17 to 17 mm)" in err


def test_a_geometry_csv_says_its_units(tmp_path, capsys):
    from railgen.geometry import GeometryTableError
    from railgen.solvers.contact.contact_tables import read_geometry_csv, write_geometry_csv
    from railgen.solvers.simulation.simulate import linear_geometry_table
    m = load_model("sdp40_half_thesis")
    rows = linear_geometry_table(m, 0.1, 0.0, 0.1)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(",".join(f"{v:.9g}" for v in [x, *r]) for x, r in zip(m.geometry_grid(), rows)))
    with pytest.raises(GeometryTableError, match="# units: in"):
        read_geometry_csv(bad)
    # written in mm and read back: the same table, on its own rows
    from railgen.geometry import WheelRailTable
    t = WheelRailTable.from_array(m.geometry_grid(), rows)
    write_geometry_csv(t, tmp_path / "good.csv", header="a cone", units="mm")
    back = read_geometry_csv(tmp_path / "good.csv")
    assert np.allclose(back.grid_in, t.grid_in, rtol=0, atol=1e-10)
    assert np.allclose(back.values(back.grid_in, ["r_L", "phi"]), rows[:, [0, 4]], rtol=1e-10)
    assert main(["simulate", "--speed-mph", "40", "--geometry", str(bad), "--duration", "2"]) == 2
    assert "# units: in" in capsys.readouterr().err


def test_below_a_gain_table_the_sl_says_so(capsys):
    """A geometry's trapezoidal describing functions start at 0.005 in: on a vanishing track the SL says the rms is
    below the table (not "beyond"); the Gaussian ones extend to zero rms and solve."""
    argv = ["statlin", "--speed-mph", "40", "--track", "fra:6*1e-10", "--geometry", "heumann", "--json"]
    assert main(argv + ["--pdf", "trapezoidal"]) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "out_of_table" and "below" in d["message"] and "starts at 0.005 in" in d["message"]
    # the Gaussian ones solve, down to the linearized locomotive (unstable at rest: its dead band has no stiffness
    # inside the clearance, as tests/test_linear_stability.py shows)
    assert main(argv) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "unstable" and d["rms"]["excursion_1"] < 1e-4


def test_a_neutral_mode_is_not_stable_whatever_the_sign_of_its_round_off():
    """A free mass (no stiffness: a dead band inside its clearance) has a zero eigenvalue; its computed real part is
    round-off of either sign, and the system is not asymptotically stable either way (the status above hinged on
    that sign: +8e-14 gave unstable, -1e-14 would have said stable)."""
    from railgen.solvers.modes import asymptotically_stable, modes
    M, C = np.diag([1.0, 2.0]), np.array([[0.3, -0.1], [-0.1, 0.4]])
    K_free = np.array([[0.0, 0.0], [0.0, 5.0]])               # the first coordinate free: lambda = 0 exactly
    for eps in (-1e-14, 0.0, 1e-14):
        lam = np.append(modes(M, C, K_free)["eigenvalues"], eps)
        assert not asymptotically_stable(lam), eps
    assert asymptotically_stable(modes(M, C, np.array([[2.0, 0.0], [0.0, 5.0]]))["eigenvalues"])
    # a slow but genuine decay, well above round-off of the spectrum, is stable
    assert asymptotically_stable(np.array([-1e-6 + 0j, -3.0 + 40j, -3.0 - 40j]))
    assert not asymptotically_stable(np.array([1e-6 + 0j, -3.0 + 40j]))


def test_the_sl_on_a_vanishing_track_tends_to_the_linear_model():
    """The coach on its own wheels: the SL on the describing functions of its geometry at a vanishing track has the
    eigenvalues of the model linearized at rest, to the table's resolution (the describing functions' slopes at zero
    are differences of the tabulated compositions, the rhs's are of the tabulated primitives: O(h^2) apart)."""
    from railgen.solvers.stability.linear_stability import linear_stability
    from railgen.solvers.sl.statlin import statlin
    from railgen.studies.specs import geometry_from_spec
    m = load_model("coach_half_thesis")
    g, _ = geometry_from_spec(m, "pair:RUIC519A,SUIC519A")
    for v in (100.0, 200.0):
        lin = linear_stability(m, g, [v]).eigenvalues[0]
        near = []
        for factor in (1e-4, 1e-8):
            r = statlin(m, speed_mph=v, track_class=f"fra:6*{factor}", geometry=g)
            assert r.status == "stable"
            ev = np.asarray(r.eigenvalues)
            near.append(max(np.min(np.abs(ev - e)) / max(abs(e), 1.0) for e in lin))
        assert near[1] < 2e-4 and near[1] <= near[0] * 1.01
