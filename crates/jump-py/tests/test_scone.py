"""SCONE's parametrisation in Python: piecewise-constant controls, SCONE's initial state and
its jump measure give the same rollout as `jump simulate --scone-par` (bit for bit), and
`jump.optimize` searches them."""

import json
import subprocess
import warnings

import numpy as np
import pytest

import jump

SIDES = ["hamstrings", "glut_max", "iliopsoas", "vasti", "gastroc", "soleus", "tib_ant"]


@pytest.fixture(scope="module")
def h0914m(repo):
    path = repo / "crates" / "jump-osim" / "tests" / "fixtures" / "scone" / "H0914M_osim4.osim"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return path, jump.Model.load(str(path))


def scone_params(par, model):
    """A SCONE `.par` file's levels and switch times as `params` of shape (muscles, 3): each
    muscle's `[Y0, DT0, Y1]` under its name without the side."""
    values = {}
    for line in par.read_text().splitlines():
        name, value = line.split()[:2]
        values[name] = float(value)
    return np.array(
        [[values[f"{m.rsplit('_', 1)[0]}.{p}"] for p in ("Y0", "DT0", "Y1")] for m in model.muscles]
    )


def cli_replay(jump_bin, model, par, out):
    """`jump simulate MODEL --scone-par PAR --out OUT`: its result.json."""
    subprocess.run(
        [jump_bin, "simulate", str(model), "--scone-par", str(par), "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return json.loads((out / "result.json").read_text())


def test_a_scone_parametrisation_replays_as_the_clis_scone_par(repo, jump_bin, h0914m, tmp_path):
    path, model = h0914m
    par = repo / "crates" / "jump-cli" / "tests" / "fixtures" / "scone" / "h0914m_push.par"
    params = scone_params(par, model)
    s = model.simulate(
        params,
        controls="piecewise-constant:2",
        initial_state="scone",
        objective="peak-com",
    )
    assert s.params.shape == (len(model.muscles), 3)
    assert np.all(s.activations[0] == 0.3)
    cli = cli_replay(jump_bin, path, par, tmp_path / "cli")
    assert s.result["objective"] == cli["objective"]
    assert s.result["jump_measure"] == cli["jump_measure"]
    assert s.result["objective"] == -cli["jump_measure"]["score"] / 100


def test_optimize_searches_scones_levels_and_switch_times(h0914m):
    _, model = h0914m
    r = jump.optimize(
        model,
        generations=2,
        population=4,
        threads=1,
        symmetric=True,
        controls="piecewise-constant:2",
        objective="peak-com",
        initial_state="scone",
        initial_mean="scone",
    )
    assert r.params.shape == (len(model.muscles), 3)
    with pytest.raises(ValueError, match="piecewise-constant:N"):
        jump.optimize(model, generations=1, controls="steps")


def test_load_with_the_hunt_crossley_contact_is_jump_imports(repo, jump_bin, h0914m, tmp_path):
    """`Model.load(path, contact="hunt-crossley")` is `jump import --contact hunt-crossley`:
    the same SCONE push replays to the same bits; a bad value and a JSON model are refused."""
    path, _ = h0914m
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = jump.Model.load(str(path), contact="hunt-crossley")
    imported = tmp_path / "h0914m-hc.json"
    subprocess.run(
        [jump_bin, "import", str(path), "--contact", "hunt-crossley", "--out", str(imported)],
        check=True,
        capture_output=True,
    )
    par = repo / "crates" / "jump-cli" / "tests" / "fixtures" / "scone" / "h0914m_push.par"
    cli = cli_replay(jump_bin, imported, par, tmp_path / "cli")
    params = scone_params(par, model)
    s = model.simulate(params, controls="piecewise-constant:2", initial_state="scone", objective="peak-com")
    assert s.result["jump_measure"] == cli["jump_measure"]
    with pytest.raises(jump.ModelError, match="hunt-crossley"):
        jump.Model.load(str(path), contact="soft")
    with pytest.raises(jump.ModelError, match="ground.hunt_crossley"):
        jump.Model.load(str(imported), contact="hunt-crossley")
