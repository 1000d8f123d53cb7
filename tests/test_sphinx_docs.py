"""The Sphinx documentation (API reference from the docstrings, the Markdown pages) builds with warnings as errors.

A docstring that docutils or numpydoc cannot parse (an undefined ``|substitution|``, a bad section, a broken
indentation) fails here, and so does a page left out of the toctree or a name of ``railgen.__all__`` left out of
the API reference.
"""
import re
import subprocess
import sys
from pathlib import Path

import railgen

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def test_every_public_name_is_in_the_api_reference():
    text = (DOCS / "api" / "railgen.rst").read_text()
    documented = set(re.findall(r"^\.\. (?:autofunction|autoclass|py:data|autodata):: (\w+)", text, flags=re.M))
    missing = sorted(set(railgen.__all__) - {"__version__"} - documented)
    assert not missing, f"not in docs/api/railgen.rst: {missing}"


def test_sphinx_build_has_no_warnings(tmp_path):
    out = tmp_path / "html"
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-j", "1", "-q", "-b", "html",
         "-d", str(tmp_path / "doctrees"), str(DOCS), str(out)],
        capture_output=True, text=True, cwd=ROOT, timeout=600,
    )
    assert proc.returncode == 0, f"sphinx-build failed:\n{proc.stderr}\n{proc.stdout[-2000:]}"

    api = (out / "api" / "railgen.html").read_text()
    for name in ("railgen.statlin", "railgen.stability_sweep", "railgen.simulate", "railgen.load_model"):
        assert f'id="{name}"' in api, name
    assert "Parameters" in api and "Returns" in api   # numpydoc sections rendered, not left as raw text
    assert 'id="railgen.solvers.sl.statlin.statlin"' in (out / "api" / "statlin.html").read_text()
    assert 'id="module-railgen.models"' in (out / "api" / "models.html").read_text()
    for page in ("readme", "tutorial_assumptions", "tutorial_new_vehicle", "tutorial_studies", "stability",
                 "nonlinear_critical_speed", "accelerations", "density_blend"):
        assert (out / f"{page}.html").is_file(), page
    assert "Set-up: two commands" in (out / "readme.html").read_text()   # README included
    assert not (out / "scripts").exists()
