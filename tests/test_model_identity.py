"""Generated models live in the user cache, never in the package, and a description is identified by its content:
the same file read from another directory (or copied) is the same model; an edited one is a new model."""
from __future__ import annotations

import json
from importlib import resources

import pytest

from railgen.cli import main
from railgen.cli.common import model_for
from railgen.models import StaleModelError, check_model, generated_dir, load_model


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("RAILGEN_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache" / "models"


def _my_coach(folder, extra=""):
    text = resources.files("railgen").joinpath("data/coach.toml").read_text()
    text = text.replace('name = "coach"', 'name = "mycoach"').replace('Mw = "2400 kg"', f'Mw = "2400 kg"{extra}')
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "my_coach.toml"
    path.write_text(text)
    return path


def test_generate_writes_to_the_user_cache_and_identity_is_content(tmp_path, cache, monkeypatch, capsys):
    path = _my_coach(tmp_path / "a")
    monkeypatch.chdir(tmp_path / "a")
    assert main(["generate", "--vehicle", "my_coach.toml", "--carbody", "half"]) == 0
    folder = cache / "mycoach_half_thesis"
    assert (folder / "manifest.json").is_file() and (folder / "description.json").is_file()
    assert not (generated_dir() / "mycoach_half_thesis").exists()
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["builtin"] is False and manifest["description_source"] == "description.json"

    # from another directory, by name: up to date (the path typed is not its identity)
    (tmp_path / "b").mkdir()
    monkeypatch.chdir(tmp_path / "b")
    m = load_model("mycoach_half_thesis")
    assert m.folder == folder and check_model(m.manifest, m.folder) == []
    # the same content under another path is the same model: found, not regenerated
    copy = tmp_path / "b" / "elsewhere.toml"
    copy.write_text(path.read_text())
    stamp = (folder / "rhs_local.casadi").stat().st_mtime_ns
    assert model_for(str(copy)).folder == folder
    assert (folder / "rhs_local.casadi").stat().st_mtime_ns == stamp


def test_an_edited_description_is_a_new_model(tmp_path, cache):
    path = _my_coach(tmp_path / "a")
    first = model_for(str(path))
    old_hash = first.manifest["description_hash"]
    path.write_text(path.read_text().replace('Mt = "3000 kg"', 'Mt = "3100 kg"'))
    second = model_for(str(path))                  # regenerated into the cache for the new content
    assert second.manifest["description_hash"] != old_hash
    assert second.parameters()[second.parameter_names.index("Mt")] == pytest.approx(3100 / 175.12683524647636)


def test_a_tampered_description_copy_is_stale(tmp_path, cache):
    model = model_for(str(_my_coach(tmp_path / "a")))
    copy = model.folder / "description.json"
    raw = json.loads(copy.read_text())
    raw["parameters"]["Mw"] = "2500 kg"
    copy.write_text(json.dumps(raw))
    with pytest.raises(StaleModelError, match="description.json is missing or does not match"):
        load_model(model.name, folder=cache)
