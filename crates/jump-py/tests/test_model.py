"""jump.Model: built-in models, JSON and .osim files, and errors with the CLI's messages."""

import json
import subprocess

import pytest

import jump


def test_builtin_models_have_their_names_muscles_joints_and_measures():
    assert jump.BUILTIN_MODELS == ["human", "human-calibrated", "human-full", "ostrich", "fish"]
    fish = jump.Model.builtin("fish")
    assert fish.name == "fish"
    assert fish.source == "builtin:fish"
    assert fish.muscles == ["M1", "M2", "M3", "M4", "M5", "M6"]
    assert fish.joints == ["tail_joint", "head_joint"]
    assert fish.measures == ["head", "head_tip"]
    assert fish.bodies == ["tail", "body", "head"]
    assert fish.n_dof == 17
    assert fish.timestep == 0.0005
    human = jump.Model.builtin("human-calibrated")
    assert isinstance(human.muscles, list) and len(human.muscles) > 6
    assert all(isinstance(m, str) for m in human.muscles + human.joints + human.measures)


def test_a_json_file_loads_as_the_builtin_model(repo):
    path = repo / "models" / "fish.json"
    from_file = jump.Model.load(path)
    assert from_file.source == str(path)
    assert json.loads(from_file.to_json()) == json.loads(jump.Model.builtin("fish").to_json())


def test_an_osim_file_loads_through_the_importer_of_jump_import(repo, jump_bin, tmp_path):
    osim = repo / "crates" / "jump-osim" / "tests" / "fixtures" / "scone" / "H0914M_osim4.osim"
    with pytest.warns(UserWarning, match="note: "):
        model = jump.Model.load(str(osim))
    assert model.name == "H0914M"
    assert "pelvis" in model.measures
    out = tmp_path / "h.json"
    subprocess.run([jump_bin, "import", str(osim), "--out", str(out)], check=True, capture_output=True)
    # The CLI's import, loaded and written back with every default resolved, is the same model.
    assert json.loads(jump.Model.load(out).to_json()) == json.loads(model.to_json())


def cli_error(jump_bin, *args):
    """The CLI's error message: its stderr without `error: ` (causes on their own lines)."""
    run = subprocess.run([jump_bin, *args], capture_output=True, text=True)
    assert run.returncode == 2, run.stderr
    text = run.stderr.strip()
    assert text.startswith("error: "), text
    return text[len("error: "):]


def test_a_bad_model_file_is_a_model_error_with_the_clis_message(jump_bin, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{ "name": "box", "bodies": [ { "name": "box", "mass": -1.0, "inertia": 0.1, '
                   '"size": [0.2, 0.1], "position": [0, 1] } ] }')
    with pytest.raises(jump.ModelError) as e:
        jump.Model.load(bad)
    assert "mass" in str(e.value) and str(bad) in str(e.value)
    assert str(e.value) == cli_error(jump_bin, "models", str(bad))
    assert isinstance(e.value, jump.JumpError)


def test_a_missing_file_and_broken_json_are_model_errors_naming_the_file(jump_bin, tmp_path):
    missing = tmp_path / "missing.json"
    with pytest.raises(jump.ModelError) as e:
        jump.Model.load(missing)
    assert str(e.value) == cli_error(jump_bin, "models", str(missing))
    broken = tmp_path / "broken.json"
    broken.write_text('{ "name": "box", "bodies": [ ')
    with pytest.raises(jump.ModelError) as e:
        jump.Model.load(broken)
    assert str(broken) in str(e.value)
    assert str(e.value) == cli_error(jump_bin, "models", str(broken))


def test_starts_airborne_is_the_flags_override(repo):
    assert json.loads(jump.Model.builtin("fish").to_json()).get("starts_airborne", False) is False
    assert json.loads(jump.Model.builtin("fish", starts_airborne=True).to_json())["starts_airborne"] is True
    path = repo / "models" / "fish.json"
    assert json.loads(jump.Model.load(path, starts_airborne=True).to_json())["starts_airborne"] is True


def test_an_unknown_builtin_name_lists_the_builtin_models():
    with pytest.raises(jump.ModelError, match="built-in models: human, human-calibrated, human-full, ostrich, fish"):
        jump.Model.builtin("dragon")


def test_a_bad_osim_file_is_a_model_error_with_the_clis_message(jump_bin, tmp_path):
    bad = tmp_path / "bad.osim"
    bad.write_text("<NotOpenSim/>")
    with pytest.raises(jump.ModelError) as e:
        jump.Model.load(bad)
    assert str(e.value) == cli_error(jump_bin, "import", str(bad))
    # Every command's MODEL may be an .osim file: the same message.
    assert str(e.value) == cli_error(jump_bin, "models", str(bad))
