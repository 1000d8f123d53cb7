"""Bad input through the CLI: every case ends in one line on stderr that names what is wrong, and exit status 2,
never a traceback."""
import pytest

from railgen.cli import main

SYNTAX = "[vehicle\nname = 'x'\n"
GEOMETRY = "dy,r_L\n0,1\n0.1,0.5\n"


@pytest.fixture
def files(tmp_path):
    (tmp_path / "syntax.toml").write_text(SYNTAX)
    sdp40 = (__import__("pathlib").Path(__file__).resolve().parents[1] / "railgen" / "data" / "sdp40.toml").read_text()
    (tmp_path / "nomass.toml").write_text("\n".join(line for line in sdp40.splitlines()
                                                    if not line.startswith("mass =")))
    (tmp_path / "geo.csv").write_text(GEOMETRY)
    return tmp_path


CASES = [
    # bad numbers
    (["statlin", "--speed-mph", "abc"], "--speed-mph"),
    (["statlin", "--speed-mph", "0"], "positive speed"),
    (["statlin", "--speed-mph", "40", "--start-mph", "-5"], "start_mph"),
    (["stability", "--speeds-mph", "30:abc:5"], "--speeds-mph"),
    (["stability", "--speeds-mph", "50:40:5"], "speed range"),
    (["statlin", "--speed-mph", "40", "--geometry", "conical:abc"], "conical:LAMBDA"),
    (["study", "monte-carlo", "--geometry", "heumann", "--seeds", "a"], "--seeds"),
    (["study", "hunting", "--geometry", "heumann", "--speeds-mph", "30:50:20", "--rate", "-1"], "rate_mph_per_s"),
    # unknown names
    (["statlin", "--speed-mph", "40", "--profile", "worn"], "unknown profile 'worn'"),
    (["statlin", "--speed-mph", "40", "--pdf", "cauchy"], "unknown density 'cauchy'"),
    (["statlin", "--speed-mph", "40", "--track-class", "9"], "unknown track class 9"),
    (["equations", "--level", "nope"], "unknown level 'nope'"),
    (["study", "nope"], "unknown study 'nope'"),
    (["statlin", "--speed-mph", "40", "--vehicle", "nope"], "--vehicle 'nope'"),
    # malformed descriptions and profiles
    (["generate", "--vehicle", "{d}/syntax.toml", "--out", "{d}/out"], "not valid TOML"),
    (["generate", "--vehicle", "{d}/nomass.toml", "--out", "{d}/out"], "missing 'mass'"),
    (["simulate", "--speed-mph", "40", "--profile", "{d}/geo.csv"], "geo.csv"),
    (["simulate", "--speed-mph", "40", "--profile", "pair:NOPE,SUIC519A"], "profile file 'NOPE' does not exist"),
    (["conicity", "--wheel", "{d}/geo.csv", "--rail", "SUIC519A"], "only 2 points"),
    # missing folders and files
    (["models", "--dir", "{d}/missing"], "no such folder of generated models"),
    (["generate", "--vehicle", "{d}/missing.toml", "--out", "{d}/out"], "not found"),
    # impossible durations and steps
    (["simulate", "--speed-mph", "40", "--duration", "1e9"], "GiB"),
    (["simulate", "--speed-mph", "40", "--duration", "-5"], "must be positive"),
    (["simulate", "--speed-mph", "40", "--dt", "0"], "must be positive"),
    (["simulate", "--speed-mph", "40", "--duration", "1", "--transient", "5"], "--transient"),
]


@pytest.mark.parametrize("argv,needle", CASES, ids=[" ".join(a)[:60] for a, _ in CASES])
def test_bad_input_is_one_line_and_exit_2(argv, needle, files, capsys):
    argv = [a.replace("{d}", str(files)) for a in argv]
    try:
        rc = main(argv)
    except SystemExit as exc:          # argparse's own errors (a number that is not one) exit with 2 as well
        rc = exc.code
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert "Traceback" not in err
    assert needle in err, err
    assert len(err.splitlines()) == 1 or err.splitlines()[0].startswith("usage:"), err


def test_version():
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0


def test_every_figure_has_units_on_both_axes(tmp_path, monkeypatch):
    """Every axes railgen saves labels both axes with a unit in brackets ([-] for a pure number)."""
    import railgen.plots as P
    import railgen.plots._figures as figures
    from railgen.models import load_model
    from railgen import studies as S
    from railgen.solvers.simulation.simulate import linear_geometry_table
    from railgen.solvers.sl.statlin import statlin
    from railgen.solvers.stability.sweep import stability_sweep

    seen = []
    original = figures._save

    def checking_save(fig, folder, stem):
        for ax in fig.axes:
            if not ax.axison or not ax.has_data() or ax.get_label() == "<colorbar>":
                continue
            # panels that share their x axis are labelled once, on the lowest
            xlabel = ax.get_xlabel() or next((a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax)
                                              if a.get_xlabel()), "")
            for label in (xlabel, ax.get_ylabel()):
                assert "[" in label and "]" in label, f"{stem}: axis label {label!r} has no unit"
        seen.append(stem)
        return original(fig, folder, stem)

    monkeypatch.setattr(figures, "_save", checking_save)   # every figure is saved through it
    half = load_model("sdp40_half_thesis")
    sw = S.speed_sweep(half, [50.0, 60.0, 70.0], "heumann", "trapezoidal", 6, "thesis", workers=1)
    sw.plot(tmp_path)
    g = linear_geometry_table(half, 0.1, 2.5, 0.04)
    S.sl_vs_simulation(half, g, 40.0, "heumann", ("gaussian",), 6, 6.0, (0,), transient_s=1.0, workers=1) \
        .plot(tmp_path)
    S.track_class_study(half, 60.0, (6, 4), "heumann", "trapezoidal", "thesis", workers=1).plot(tmp_path)
    S.monte_carlo(half, g, (0, 1), 40.0, 6, duration_s=4.0, transient_s=1.0, workers=1).plot(tmp_path)
    P.plot_describing_functions(tmp_path, model=half)
    branch = stability_sweep(half, [50.0, 70.0])
    P.save_figure(P.plot_tracked_modes(branch), tmp_path, "tracked")
    P.save_figure(P.plot_sl_branch(branch), tmp_path, "branch")
    P.save_figure(P.plot_statlin_psd(statlin(half, speed_mph=40.0)), tmp_path, "psd")
    assert len(seen) >= 10
