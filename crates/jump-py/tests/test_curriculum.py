"""jump.curriculum: the same stages and bits as `jump optimize MODEL --curriculum`, the last
stage as the result, and the refusals."""

import json
import pathlib
import subprocess

import pytest

import jump

ROOT = pathlib.Path(__file__).resolve().parents[3]


def tiny_model(tmp_path) -> pathlib.Path:
    """models/human.json with a tiny curriculum (every search a few rollouts)."""
    m = json.loads((ROOT / "models" / "human.json").read_text())
    m["curriculum"] = {"pose": "squat", "first_population": 16, "first_generations": 8, "population": 4,
                       "generations": 2, "stages": [0.5, 0], "rest": 0.0, "rest_muscles": {"TA": 0.6},
                       "max_loss": 1.0}
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(m))
    return path


def stages(folder) -> list:
    record = json.loads((pathlib.Path(folder) / "curriculum.json").read_text())
    return [(s["dir"], s["objective"], s["accepted"]) for s in record["stages"]]


def test_the_same_bits_as_jump_optimize_curriculum(jump_bin, tmp_path):
    path = tiny_model(tmp_path)
    cli = tmp_path / "cli"
    subprocess.run([jump_bin, "optimize", str(path), "--curriculum", "--seed", "5", "--threads", "1",
                    "--quiet", "--out", str(cli)], check=True, capture_output=True)
    run = jump.curriculum(jump.Model.load(str(path)), out=tmp_path / "py", seed=5, threads=2)
    assert stages(tmp_path / "py") == stages(cli)
    assert [d for d, _, _ in stages(cli)] == ["stage-0-squat", "stage-1-f0.5", "stage-2-f0"]
    result = json.loads((cli / "result.json").read_text())
    assert run.objective == result["objective"]
    assert run.settings["jump"]["knots"] == 9 and run.params.shape == (8, 9)
    assert run.folder.result["objective"] == run.objective
    # The last stage's rollout again, from the result.
    assert run.simulate().objective == run.objective


def test_a_model_without_a_curriculum_is_refused():
    with pytest.raises(jump.OptimizeError, match="has no \"curriculum\""):
        jump.curriculum(jump.Model.builtin("fish"))
