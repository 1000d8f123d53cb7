"""The tutorials' commands run as written (so the documentation cannot go stale)."""
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from railgen.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted((ROOT / "docs").glob("tutorial_*.md"))


def _blocks(path: Path):
    return re.findall(r"```(bash|python)\n(.*?)```", path.read_text(), flags=re.S)


@pytest.mark.parametrize("doc", DOCS, ids=[d.stem for d in DOCS])
def test_tutorial_runs(doc, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    blocks = _blocks(doc)
    assert blocks, f"{doc.name} has no code"
    for kind, code in blocks:
        code = code.replace("OUT", str(tmp_path))
        if kind == "bash":
            for line in code.strip().splitlines():
                argv = shlex.split(line)
                assert argv[0] == "railgen", line
                assert main(argv[1:]) == 0, line
        else:
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
            assert out.returncode == 0, out.stderr
            assert out.stdout.strip()
