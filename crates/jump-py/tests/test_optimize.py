"""jump.optimize: the same bits as `jump optimize --seed S`, the callback, the GIL released
while the generations run, Ctrl-C at a generation boundary."""

import json
import os
import pathlib
import signal
import struct
import subprocess
import threading
import time

import numpy as np
import pytest

import jump

# Small budgets: the whole Python suite runs in seconds.
SETTINGS = dict(generations=3, population=8, seed=7)


def bits(x: float) -> bytes:
    return struct.pack("<d", x)


def without_wall_time(result: dict) -> dict:
    return {k: v for k, v in result.items() if k not in ("wall_time_s", "threads")}


@pytest.mark.parametrize(
    "model,settings",
    [
        ("fish", SETTINGS),
        ("fish", {**SETTINGS, "objective": "distance", "knots": 4, "initial_mean": 0.25}),
        ("fish", {**SETTINGS, "unbounded": True, "sigma": 0.7}),
        ("fish", {**SETTINGS, "knot_bounds": (-1.0, 2.0), "initial_mean": "relax-then-push"}),
        ("human-calibrated", {"generations": 2, "population": 4, "seed": 7, "duration": 0.5}),
    ],
)
def test_the_same_bits_as_jump_optimize(jump_bin, tmp_path, model, settings):
    cli_out, py_out = tmp_path / "cli", tmp_path / "py"
    cmd = [jump_bin, "optimize", model, "--quiet", "--out", str(cli_out), "--threads", "2"]
    for key, value in settings.items():
        flag = f"--{key.replace('_', '-')}"
        if isinstance(value, tuple):
            value = ",".join(map(str, value))
        cmd.append(flag if value is True else f"{flag}={value}")
    subprocess.run(cmd, check=True, capture_output=True)
    run = jump.optimize(jump.Model.builtin(model), threads=1, out=py_out, **settings)
    for name in ["journal.jsonl", "trajectory.csv", "trajectory.sto", "convergence.svg", "viewer.html"]:
        assert (py_out / name).read_bytes() == (cli_out / name).read_bytes(), name
    cli = json.loads((cli_out / "result.json").read_text())
    py = json.loads((py_out / "result.json").read_text())
    assert without_wall_time(py) == without_wall_time(cli)
    assert bits(run.objective) == bits(cli["objective"])
    for m, row in zip(run.model.muscles, run.params):
        assert [bits(x) for x in row] == [bits(x) for x in cli["best_params"][m]]
    assert run.out == str(py_out)
    # run.json's settings too, but for the thread count.
    cli_settings = json.loads((cli_out / "run.json").read_text())["settings"]
    py_settings = json.loads((py_out / "run.json").read_text())["settings"]
    assert (cli_settings["cmaes"].pop("threads"), py_settings["cmaes"].pop("threads")) == (2, 1)
    assert py_settings == cli_settings


def test_without_out_nothing_is_kept_and_the_result_is_the_same():
    fish = jump.Model.builtin("fish")
    before = set(os.listdir(os.environ.get("TMPDIR", "/tmp")))
    a = jump.optimize(fish, threads=2, **SETTINGS)
    b = jump.optimize(fish, threads=1, **SETTINGS)
    assert a.out is None and a.folder is None
    assert bits(a.objective) == bits(b.objective)
    assert np.array_equal(a.params, b.params)
    after = set(os.listdir(os.environ.get("TMPDIR", "/tmp")))
    assert not [d for d in after - before if d.startswith("jump-py-")]
    assert a.generations == 3 and a.evaluations == 24 and not a.interrupted
    assert a.result["generations"][-1]["generation"] == 3
    # The reported optimum replays to its objective.
    s = a.simulate()
    assert bits(s.objective) == bits(a.objective)
    assert a.params.shape == (6, 6) and a.params.dtype == np.float64


def test_the_callback_sees_every_generation_and_false_stops_the_run(tmp_path):
    seen = []

    def callback(generation, best, mean, sigma):
        seen.append((generation, best, mean, sigma))
        return generation < 3  # False after the third: stop there

    run = jump.optimize(jump.Model.builtin("fish"), generations=50, population=8, seed=3,
                        out=tmp_path / "run", callback=callback)
    assert [g for g, *_ in seen] == [1, 2, 3]
    assert run.generations == 3 and run.interrupted and run.stopped_by == "callback"
    result = jump.RunFolder(tmp_path / "run").result
    assert result["interrupted"] and result["interrupted_by"] == "callback"
    assert len(jump.RunFolder(tmp_path / "run").journal) == 3
    for (g, best, mean, sigma), r in zip(seen, result["generations"]):
        assert (g, bits(best), bits(mean), bits(sigma)) == (
            r["generation"], bits(r["best"]), bits(r["mean"]), bits(r["sigma"]))
    # None (no return value) goes on.
    full = jump.optimize(jump.Model.builtin("fish"), generations=2, population=8, seed=3,
                         callback=lambda *a: None)
    assert full.generations == 2 and not full.interrupted and full.stopped_by is None


def test_an_exception_in_the_callback_stops_the_run_and_is_raised(tmp_path):
    def callback(generation, best, mean, sigma):
        raise RuntimeError(f"stop at {generation}")

    with pytest.raises(RuntimeError, match="stop at 1"):
        jump.optimize(jump.Model.builtin("fish"), generations=50, population=8, out=tmp_path / "r",
                      callback=callback)
    assert len(jump.RunFolder(tmp_path / "r").journal) == 1


def test_a_second_python_thread_runs_while_the_generations_run():
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        start = time.monotonic()
        run = jump.optimize(jump.Model.builtin("fish"), generations=12, population=16, seed=1, threads=1)
        end = time.monotonic()
    finally:
        done.set()
        t.join()
    assert run.generations == 12
    during = [x for x in ticks if start < x < end]
    # Holding the GIL for the whole run would leave the ticker a tick at most where the GIL is
    # taken back between generations (12 here); released, it ticks every 5 ms (at least a
    # sixth of that on a loaded machine: 50 ticks in 1.5 s).
    assert end - start > 0.3, "the run is too short to tell"
    assert len(during) >= max((end - start) / 0.005 / 6, 3 * run.generations), (len(during), end - start)


def test_ctrl_c_stops_at_a_generation_boundary_and_raises_keyboard_interrupt(tmp_path):
    # Python's own SIGINT handler, whatever the process inherited: a job a non-interactive
    # shell starts in the background ignores SIGINT, and then Python installs none (CI may run
    # so; the test would hang at 100 000 generations).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        run_ctrl_c(tmp_path)
    finally:
        signal.signal(signal.SIGINT, previous)


def run_ctrl_c(tmp_path):
    out = tmp_path / "run"
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    started = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            jump.optimize(jump.Model.builtin("fish"), generations=100_000, population=8, seed=2,
                          threads=1, out=out)
    finally:
        timer.cancel()
    assert time.monotonic() - started < 10
    folder = jump.RunFolder(out)
    result = folder.result
    assert result["interrupted"] and result["interrupted_by"] == "SIGINT"
    assert 0 < len(folder.journal) == len(result["generations"]) < 100_000
    # The folder resumes like one of `jump optimize` stopped by Ctrl-C.
    assert (out / "trajectory.csv").exists()


def test_bad_settings_are_optimize_errors_with_the_clis_message(jump_bin, tmp_path):
    fish = jump.Model.builtin("fish")
    with pytest.raises(jump.OptimizeError) as e:
        jump.optimize(fish, sigma=-1.0)
    run = subprocess.run([jump_bin, "optimize", "fish", "--sigma=-1", "--out", str(tmp_path / "x")],
                         capture_output=True, text=True)
    assert run.returncode == 2
    assert run.stderr.strip() == f"error: {e.value}"
    with pytest.raises(jump.OptimizeError, match="--generations 0: use a count from 1 to 100000"):
        jump.optimize(fish, generations=0)
    with pytest.raises(jump.OptimizeError, match=r"--knot-bounds 2,1: give two numbers LO,HI with LO < HI"):
        jump.optimize(fish, knot_bounds=(2, 1))
    with pytest.raises(jump.OptimizeError, match="give one of them"):
        jump.optimize(fish, knot_bounds=(0, 1), unbounded=True)
    with pytest.raises(jump.OptimizeError, match=r"--initial-mean 5.5: use a value in \[-4, 5\]"):
        jump.optimize(fish, initial_mean=5.5)
    with pytest.raises(jump.OptimizeError, match="tail_tip"):
        jump.optimize(fish, measure="tail_tip")
    with pytest.warns(UserWarning, match="hardly learns"):
        jump.optimize(fish, generations=1, population=2)
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("")
    with pytest.raises(jump.OptimizeError, match="full.*give force=True to reuse it"):
        jump.optimize(fish, generations=1, population=4, out=tmp_path / "full")
    run = jump.optimize(fish, generations=1, population=4, out=tmp_path / "full", force=True)
    assert run.generations == 1


def test_symmetric_shares_a_pairs_knots_with_the_same_bits_as_jump_optimize(jump_bin, repo, tmp_path):
    osim = repo / "crates" / "jump-osim" / "tests" / "fixtures" / "scone" / "H0914M_osim4.osim"
    cli_out, py_out = tmp_path / "cli", tmp_path / "py"
    budget = dict(generations=2, population=6, seed=7)
    subprocess.run([jump_bin, "optimize", str(osim), "--symmetric", "--quiet", "--threads", "2",
                    "--out", str(cli_out)] + [f"--{k}={v}" for k, v in budget.items()],
                   check=True, capture_output=True)
    with pytest.warns(UserWarning):  # the importer's notes
        model = jump.Model.load(str(osim))
    run = jump.optimize(model, threads=1, out=py_out, symmetric=True, **budget)
    assert (py_out / "journal.jsonl").read_bytes() == (cli_out / "journal.jsonl").read_bytes()
    cli = json.loads((cli_out / "result.json").read_text())
    assert without_wall_time(json.loads((py_out / "result.json").read_text())) == without_wall_time(cli)
    assert run.settings["jump"]["symmetric"] is True
    # Every muscle's knots, a pair's two rows bit for bit the same.
    muscles = run.model.muscles
    assert run.params.shape == (14, 6)
    for i, name in enumerate(muscles):
        if name.endswith("_r"):
            j = muscles.index(name[:-2] + "_l")
            assert run.params[i].tobytes() == run.params[j].tobytes(), name
    s = run.simulate()
    assert bits(s.objective) == bits(run.objective)
    acts = s.activations
    i, j = muscles.index("vasti_r"), muscles.index("vasti_l")
    assert acts[:, i].tobytes() == acts[:, j].tobytes() and acts[:, i].max() > 0.01
    # The run folder replays to the same bits.
    assert bits(jump.RunFolder(py_out).trajectory().objective) == bits(run.objective)
    with pytest.raises(jump.OptimizeError, match='--symmetric: model "fish" has no muscle pair'):
        jump.optimize(jump.Model.builtin("fish"), generations=1, symmetric=True)


def test_a_warm_start_from_a_run_folder_has_the_same_bits_as_jump_optimize(jump_bin, tmp_path):
    first = jump.optimize(jump.Model.builtin("fish"), threads=1, out=tmp_path / "first", **SETTINGS)
    cli_out = tmp_path / "cli"
    subprocess.run([jump_bin, "optimize", "fish", "--quiet", "--out", str(cli_out), "--generations=2",
                    "--population=8", "--seed=8", f"--initial-mean={first.out}"], check=True, capture_output=True)
    warm = jump.optimize(jump.Model.builtin("fish"), generations=2, population=8, seed=8, threads=1,
                         out=tmp_path / "py", initial_mean=first.out)
    cli = json.loads((cli_out / "result.json").read_text())
    assert bits(warm.objective) == bits(cli["objective"])
    settings = json.loads((tmp_path / "py" / "run.json").read_text())["settings"]
    assert settings["initial_mean"]["knots"]["values"] == [x for row in first.params for x in row]
