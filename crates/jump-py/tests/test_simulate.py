"""Model.simulate: one rollout as numpy arrays (dtypes, shapes) and the figures of
`jump simulate`'s result.json."""

import json
import subprocess

import numpy as np
import pytest

import jump


@pytest.fixture(scope="module")
def fish():
    return jump.Model.builtin("fish")


def test_arrays_have_one_row_per_state_and_float64(fish):
    s = fish.simulate()
    n = len(s)
    assert n == s.time.shape[0] > 100
    nm, nj = len(fish.muscles), len(fish.joints)
    shapes = {
        "time": (n,), "q": (n, fish.n_dof), "v": (n, fish.n_dof), "activations": (n, nm),
        "tensions": (n, nm), "com": (n, 2), "measure": (n, 2), "grf": (n, 2),
        "joint_angles": (n, nj), "params": (nm, 6),
    }
    for name, shape in shapes.items():
        a = getattr(s, name)
        assert isinstance(a, np.ndarray), name
        assert a.dtype == np.float64, name
        assert a.shape == shape, name
        assert np.isfinite(a).all(), name
    assert s.phase.shape == (n,) and s.phase.dtype.kind == "U"
    assert set(s.phase) <= {"stance", "flight", "apex", "descent", "landing", "falling"}
    assert s.time[0] == 0.0 and np.all(np.diff(s.time) > 0)
    assert np.allclose(np.diff(s.time), fish.timestep)
    assert s.muscles == fish.muscles and s.joints == fish.joints
    # The default: every knot at the optimisation's initial mean, 0.3.
    assert np.all(s.params == 0.3)


def test_figures_are_those_of_jump_simulates_result_json(fish, jump_bin, tmp_path):
    params = np.linspace(0.1, 0.9, 6 * 6).reshape(6, 6)
    s = fish.simulate(params)
    (tmp_path / "p.json").write_text(json.dumps({m: list(row) for m, row in zip(fish.muscles, params)}))
    out = tmp_path / "sim"
    subprocess.run([jump_bin, "simulate", "fish", "--params", str(tmp_path / "p.json"), "--out", str(out)],
                   check=True, capture_output=True)
    cli = json.loads((out / "result.json").read_text())
    assert s.result == cli
    assert s.objective == cli["objective"] and s.height_m == cli["height_m"]
    assert s.took_off == cli["took_off"] and s.flight_height_m == cli["flight_height_m"]
    assert s.takeoff_velocity_m_s == cli["takeoff_com_vy_m_s"]
    assert s.stop_reason == cli["stop_reason"]
    # The rollout's rows are trajectory.csv's.
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    rows = [line.split(",") for line in (out / "trajectory.csv").read_text().splitlines()[1:]]
    col = lambda name: np.array([float(r[header.index(name)]) for r in rows])
    assert np.array_equal(col("time_s"), s.time)
    assert np.array_equal(col("com_y_m"), s.com[:, 1])
    assert np.array_equal(col("act_M3"), s.activations[:, 2])
    assert np.array_equal(col("force_M1_n"), s.tensions[:, 0])
    assert list(s.phase) == [r[-1] for r in rows]


def test_params_flat_or_as_rows_and_constant_activations(fish):
    rows = np.full((6, 4), 0.6)
    a = fish.simulate(rows)
    b = fish.simulate(rows.ravel().tolist())
    c = fish.simulate(activations=0.6, knots=4)
    d = fish.simulate(activations=[0.6] * 6, knots=4)
    for s in (b, c, d):
        assert s.objective == a.objective
        assert np.array_equal(s.q, a.q)
    assert a.params.shape == (6, 4)


def test_other_time_step_and_duration(fish):
    s = fish.simulate(activations=0.5, h=0.001, duration=0.4)
    assert np.allclose(np.diff(s.time), 0.001)
    assert s.result["best_params"]["M1"] == [0.5] * 6


def test_bad_arguments_are_errors_with_their_fix(fish):
    with pytest.raises(jump.SimulationError, match=r"shape \(6, knots\)"):
        fish.simulate(np.zeros((5, 6)))
    with pytest.raises(jump.SimulationError, match="not both"):
        fish.simulate(np.zeros((6, 6)), activations=0.5)
    with pytest.raises(jump.SimulationError, match="one per muscle"):
        fish.simulate(activations=[0.5, 0.5])
    with pytest.raises(jump.SimulationError, match="positive time step"):
        fish.simulate(h=-1.0)
    with pytest.raises(jump.SimulationError, match=r"^--duration -1: use a positive duration"):
        fish.simulate(duration=-1.0)
    with pytest.raises(jump.SimulationError, match="head_tip"):
        fish.simulate(measure="tail_tip")
    with pytest.raises(ValueError, match="height"):
        fish.simulate(objective="width")
