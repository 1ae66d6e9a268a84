"""jump.RunFolder: run.json, result.json, the journal, the best rollout as numpy arrays and
trajectory.csv as a pandas DataFrame."""

import csv

import numpy as np
import pytest

import jump


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "fish"
    jump.optimize(jump.Model.builtin("fish"), generations=3, population=8, seed=11, out=out)
    return jump.RunFolder(out)


def csv_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(rows[0])}


def test_records_of_the_folder(folder):
    assert folder.run["model_source"] == "builtin:fish"
    assert folder.settings["cmaes"]["seed"] == 11
    assert folder.model.muscles == jump.Model.builtin("fish").muscles
    result = folder.result
    assert len(result["generations"]) == 3 and result["evaluations"] == 24
    journal = folder.journal
    assert [line["generation"] for line in journal] == [0, 1, 2]
    assert all(len(line["fitness"]) == 8 for line in journal)
    assert folder.params.shape == (6, 6)
    assert [list(r) for r in folder.params] == [result["best_params"][m] for m in folder.model.muscles]


def test_the_trajectory_is_trajectory_csv_bit_for_bit(folder):
    t = folder.trajectory()
    cols = csv_columns(f"{folder.path}/trajectory.csv")
    assert np.array_equal(np.array(cols["time_s"], dtype=float), t.time)
    assert np.array_equal(np.array(cols["com_x_m"], dtype=float), t.com[:, 0])
    assert np.array_equal(np.array(cols["com_y_m"], dtype=float), t.com[:, 1])
    for k, m in enumerate(t.muscles):
        assert np.array_equal(np.array(cols[f"act_{m}"], dtype=float), t.activations[:, k])
    assert list(t.phase) == cols["phase"]
    assert t.objective == folder.result["objective"]


def test_the_dataframe_holds_the_files_numbers(folder):
    import pandas as pd  # required: .ci/run installs it
    df = folder.dataframe()
    assert isinstance(df, pd.DataFrame)
    t = folder.trajectory()
    assert len(df) == len(t)
    assert np.array_equal(df["com_y_m"].to_numpy(), t.com[:, 1])
    assert list(df["phase"]) == list(t.phase)


def test_a_folder_without_run_json_is_a_run_folder_error(tmp_path):
    with pytest.raises(jump.RunFolderError, match="run.json"):
        jump.RunFolder(tmp_path)
