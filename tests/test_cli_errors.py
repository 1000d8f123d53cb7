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
