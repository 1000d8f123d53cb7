"""`railgen equations`: every level in every format, the level diff, and clear errors."""
import json

import pytest

from railgen.cli import main
from railgen.derivation.levels import LEVELS

#: the symbolic derivation (cached in the process) is made once: the derivation's tests run on one xdist worker
pytestmark = pytest.mark.xdist_group("derivation")


@pytest.mark.parametrize("fmt", ["text", "latex", "markdown"])
@pytest.mark.parametrize("name", list(LEVELS))
def test_every_level_prints(name, fmt, capsys):
    assert main(["equations", "--level", name, "--format", fmt]) == 0
    out = capsys.readouterr().out
    assert LEVELS[name].equations in out
    assert ("lateral" in out) and ("yaw" in out)
    if fmt == "latex":
        assert "\\begin{equation}" in out and "\\ddot{y}" in out


def test_diff_linear_creep_thesis_names_the_even_functions(capsys):
    assert main(["equations", "--diff", "linear_creep", "thesis"]) == 0
    out = capsys.readouterr().out
    for name in ("Delta_3", "Delta_4", "Delta_psi"):
        assert name in out
    assert "even_functions_nominal" in out


def test_diff_json_lists_terms(capsys):
    assert main(["equations", "--diff", "linear_creep", "thesis", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert any("Delta_3" in t for t in d["only_first"]["lateral"])
    assert any("Delta_4" in t for t in d["only_first"]["yaw"])
    assert any("Delta_psi" in t for t in d["only_first"]["yaw"])
    assert any("delta_0" in t for t in d["only_second"]["yaw"])


def test_unknown_level_lists_the_known_ones(capsys):
    assert main(["equations", "--level", "cubic"]) == 2
    err = capsys.readouterr().err
    assert "unknown level 'cubic'" in err
    for name in LEVELS:
        assert name in err


def test_unknown_format(capsys):
    assert main(["equations", "--format", "pdf"]) == 2
    assert "text, latex, markdown" in capsys.readouterr().err


def test_levels_command(capsys):
    assert main(["levels"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in LEVELS)
