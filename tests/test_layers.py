"""The layers of docs/design.md, kept by an import-linter ``layers`` contract (pyproject.toml, [tool.importlinter]).

The installed package maps folders onto subpackages (``solvers/`` is ``railgen.solvers``, ...), which import-linter's
graph builder does not follow; so the test lays the sources out as they are installed (the layout of a wheel) in a
temporary folder and lints that.  Every import statement counts, at module level or inside a function.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _installed_layout(tmp: Path) -> Path:
    pkg = tmp / "railgen"
    shutil.copytree(ROOT / "railgen", pkg, ignore=shutil.ignore_patterns("__pycache__", "data"))
    for folder, sub in (("solvers", "solvers"), ("derivation", "derivation")):
        shutil.copytree(ROOT / folder, pkg / sub, ignore=shutil.ignore_patterns("__pycache__"))
    (pkg / "generated").mkdir()
    shutil.copy(ROOT / "generated" / "__init__.py", pkg / "generated" / "__init__.py")
    shutil.copy(ROOT / "pyproject.toml", tmp / "pyproject.toml")
    return tmp


def _lint(tmp: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(tmp)}
    code = "import sys; from importlinter.cli import lint_imports; sys.exit(lint_imports(config_filename='pyproject.toml'))"
    return subprocess.run([sys.executable, "-c", code], cwd=tmp, env=env, capture_output=True, text=True,
                          timeout=300)


def test_layers_contract_is_kept(tmp_path):
    r = _lint(_installed_layout(tmp_path))
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "2 kept, 0 broken" in r.stdout


def test_solvers_topics_contract_fails_on_an_upward_import(tmp_path):
    """Inside solvers/: a contact -> sl import at module level, and a modes -> stability import inside a function,
    are both caught by the topics' layers contract (and only by it: the layers between folders still hold)."""
    tmp = _installed_layout(tmp_path)
    contact = tmp / "railgen" / "solvers" / "contact" / "conicity.py"
    contact.write_text(contact.read_text() + "\nfrom railgen.solvers.sl.statlin import statlin as _statlin  # noqa\n")
    modes = tmp / "railgen" / "solvers" / "modes.py"
    modes.write_text(modes.read_text() + "\n\ndef _sneaky():\n    from .stability import sweep\n    return sweep\n")
    r = _lint(tmp)
    assert r.returncode != 0
    assert "1 kept, 1 broken" in r.stdout
    assert "railgen.solvers.contact is not allowed to import railgen.solvers.sl" in r.stdout
    assert "railgen.solvers.contact.conicity -> railgen.solvers.sl.statlin" in r.stdout
    assert "railgen.solvers.modes -> railgen.solvers.stability.sweep" in r.stdout


def test_solvers_have_no_import_circle(tmp_path):
    """The module graph of solvers/ (every import, at module level or in a function) has no cycle; a planted one
    (track_spectra -> track, which imports it) is found, so the check can fail."""
    def cycles(root):
        # the graph built in a child process (on the laid-out copy, not on the railgen this process imported)
        code = ("import json, grimp; g = grimp.build_graph('railgen', cache_dir=None); "
                "mods = sorted(m for m in g.modules if m.startswith('railgen.solvers.')); "
                "print(json.dumps({m: sorted(i for i in g.find_modules_directly_imported_by(m) if i in mods) "
                "for m in mods}))")
        env = {**os.environ, "PYTHONPATH": str(root)}
        r = subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True,
                           timeout=300, check=True)
        edges = json.loads(r.stdout)
        mods = sorted(edges)
        # Tarjan's strongly connected components: a cycle is a component of two or more modules (or a self-import)
        index, low, stack, on, found, counter = {}, {}, [], set(), [], [0]

        def visit(v):
            index[v] = low[v] = counter[0]
            counter[0] += 1
            stack.append(v)
            on.add(v)
            for w in edges[v]:
                if w not in index:
                    visit(w)
                    low[v] = min(low[v], low[w])
                elif w in on:
                    low[v] = min(low[v], index[w])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1 or v in edges[v]:
                    found.append(sorted(comp))
        for v in mods:
            if v not in index:
                visit(v)
        return found, len(mods)

    found, n = cycles(_installed_layout(tmp_path / "as_is"))
    assert n > 30 and found == [], found
    tmp = _installed_layout(tmp_path / "planted")
    f = tmp / "railgen" / "solvers" / "simulation" / "track_spectra.py"
    f.write_text(f.read_text() + "\n\ndef _circle():\n    from . import track\n    return track\n")
    found, _ = cycles(tmp)
    assert found == [["railgen.solvers.simulation.track", "railgen.solvers.simulation.track_spectra"]]


def test_layers_contract_fails_on_an_upward_import(tmp_path):
    """A solvers -> studies import, and a solvers -> face import inside a function, are both caught."""
    tmp = _installed_layout(tmp_path)
    track = tmp / "railgen" / "solvers" / "simulation" / "track.py"
    track.write_text(track.read_text() + "\n\ndef _sneaky():\n    from railgen.studies import speed_sweep\n"
                     "    import railgen.plots\n    return speed_sweep, railgen.plots\n")
    r = _lint(tmp)
    assert r.returncode != 0
    assert "railgen.solvers is not allowed to import railgen.studies" in r.stdout
    assert "railgen.solvers.simulation.track -> railgen.studies" in r.stdout
    assert "railgen.solvers is not allowed to import railgen.plots" in r.stdout


def test_derivation_and_solvers_are_independent(tmp_path):
    tmp = _installed_layout(tmp_path)
    f = tmp / "railgen" / "derivation" / "axes.py"
    f.write_text(f.read_text() + "\nfrom railgen.solvers.simulation import track as _track  # noqa\n")
    r = _lint(tmp)
    assert r.returncode != 0
    assert "railgen.derivation is not allowed to import railgen.solvers" in r.stdout
