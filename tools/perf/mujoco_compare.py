#!/usr/bin/env python3
"""MuJoCo beside jump: a planar 4-segment, 8-muscle jumper stepped in MuJoCo's C rollout loop,
and the 2000-rollout CMA-ES jump optimisation (pycma) on 2 processes; with `--jump BIN`, jump's
human step and its 2000-rollout optimisation measured in the same run, alternating with MuJoCo's,
and the ratios. Prints one JSON object.

    python3 tools/perf/mujoco_compare.py [--rollouts 20] [--popsize 40] [--generations 50]
                                         [--processes 2] [--seed 1] [--timestep 0.0005]
                                         [--jump target/release/jump] [--repeats 3]
                                         [--bench-rollouts 40] [--bench-generations 5]

Needs the Python packages `mujoco` and `cma` (not a dependency of the workspace; see
docs/PERFORMANCE.md for the venv). Not run by CI.

The model (built here as MJCF): foot, shank, thigh and trunk (the human's lumped two legs:
segment lengths and masses as models/human-calibrated.json) on planar root joints (slide x, slide z,
hinge y), ankle, knee and hip hinges with limits, and 8 MuJoCo muscle actuators on spatial
tendons through sites: soleus, tibialis anterior, gastrocnemius (knee and ankle), vastus,
rectus femoris (hip and knee), hamstrings (hip and knee), gluteus, iliopsoas. The foot is a box
on a ground plane (soft contact, MuJoCo's default solver, pyramidal friction cones).

Controls, as in jump: per muscle a natural cubic spline... here a piecewise-linear excitation
through 5 knots over 0.6 s (40 parameters in [0, 1]), then held. Objective: the highest
centre-of-mass height over a 1 s rollout (2000 steps at 0.5 ms), a simpler stand-in for jump's
apex height (no takeoff detection).

Timing: `steps_per_s_rollout` is mujoco.rollout (C loop, one thread) over `--rollouts` rollouts
of 2000 steps each with distinct controls; `steps_per_s_python_loop` is mj_step called from
Python, for reference. The optimisation runs pycma's ask/tell with a multiprocessing pool of
`--processes` workers, each evaluating its share of a generation with mujoco.rollout.

With `--jump`, each of `--repeats` rounds measures, one after the other: MuJoCo's step; `jump
bench human --samples cmaes --threads PROCESSES --json` (steps/s on one thread over the rollouts
of a CMA-ES run's first generations, and the 2-thread speedup, its one- and two-thread runs
alternating by generation); MuJoCo's optimisation; `jump optimize human --population POPSIZE
--generations GENERATIONS --seed SEED --threads PROCESSES` (the paper's experiment), timed from
outside; and the one-thread bench pinned to vCPU 0 and vCPU 1 at once (`taskset`: do the host's
vCPUs run at the same speed?); and both steps again pinned to vCPU 0, then to vCPU 1 (MuJoCo's
in this process, jump's `bench --samples synthetic --threads 1` with `taskset`), each pair on one
vCPU, so that an unequal pair of vCPUs does not pass for an engine's speed (`pinned`). Every figure carries the 1-minute load average at its start.
Beside the wall-clock figures, CPU time, which another job's load moves least: MuJoCo's C loop's
thread time per step, `jump bench human --samples synthetic --threads 1`'s process CPU time per
step (loading included), and each optimisation's CPU seconds (pycma's process and its workers;
`jump optimize`'s process).
`summary` holds medians over the rounds and the ratios issue 31 asks about, `best` the fastest
round of each figure and the same ratios of those (another job's load only slows a figure): jump's steps per
second over MuJoCo's (one thread) and jump's optimisation wall time over MuJoCo's. Throughput is
rollout steps per second per core (jump's rollouts end at the apex or the time limit, MuJoCo's
last 2000 steps each).
"""

import argparse
import json
import multiprocessing as mp
import os
import platform
import resource
import statistics
import subprocess
import tempfile
import time

import numpy as np

import cma
import mujoco

try:
    from mujoco import rollout as mj_rollout
except ImportError:  # older mujoco: the plain loop only
    mj_rollout = None

KNOTS = 5
T_CONTROL = 0.6
T_ROLLOUT = 1.0

MJCF = """
<mujoco model="jumper4">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{h}" gravity="0 0 -9.81" integrator="implicitfast"/>
  <default>
    <geom contype="1" conaffinity="1" friction="1.0 0.005 0.0001" rgba="0.7 0.7 0.7 1"/>
    <site size="0.01"/>
    <muscle ctrllimited="true" ctrlrange="0 1"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="5 5 0.1" pos="0 0 0"/>
    <body name="foot" pos="0 0 0.03">
      <joint name="root_x" type="slide" axis="1 0 0"/>
      <joint name="root_z" type="slide" axis="0 0 1"/>
      <joint name="root_rot" type="hinge" axis="0 1 0"/>
      <inertial pos="0.04 0 0" mass="2.2" diaginertia="0.004 0.004 0.004"/>
      <geom name="foot" type="box" size="0.11 0.05 0.03" pos="0.04 0 0"/>
      <site name="heel" pos="-0.06 0 0.02"/>
      <site name="toe_top" pos="0.1 0 0.03"/>
      <body name="shank" pos="0 0 0.02">
        <joint name="ankle" type="hinge" axis="0 1 0" range="-0.8 0.8" limited="true"/>
        <inertial pos="0 0 0.22" mass="7.0" diaginertia="0.1 0.1 0.01"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.43" size="0.04" contype="0" conaffinity="0"/>
        <site name="shank_back_low" pos="-0.04 0 0.1"/>
        <site name="shank_back_high" pos="-0.04 0 0.3"/>
        <site name="shank_front_low" pos="0.04 0 0.1"/>
        <site name="shank_front_high" pos="0.045 0 0.36"/>
        <site name="tibial_tub" pos="0.05 0 0.38"/>
        <body name="thigh" pos="0 0 0.43">
          <joint name="knee" type="hinge" axis="0 1 0" range="-0.05 2.4" limited="true"/>
          <inertial pos="0 0 0.2" mass="17.0" diaginertia="0.3 0.3 0.03"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.42" size="0.06" contype="0" conaffinity="0"/>
          <site name="thigh_back_low" pos="-0.05 0 0.05"/>
          <site name="thigh_back_mid" pos="-0.06 0 0.2"/>
          <site name="thigh_front_low" pos="0.06 0 0.1"/>
          <site name="thigh_front_mid" pos="0.06 0 0.25"/>
          <site name="knee_front" pos="0.07 0 0.0"/>
          <body name="trunk" pos="0 0 0.42">
            <joint name="hip" type="hinge" axis="0 1 0" range="-2.2 0.5" limited="true"/>
            <inertial pos="0 0 0.3" mass="50.0" diaginertia="2.0 2.0 0.3"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.6" size="0.12" contype="0" conaffinity="0"/>
            <site name="pelvis_back" pos="-0.1 0 0.08"/>
            <site name="pelvis_front" pos="0.1 0 0.1"/>
            <site name="pelvis_front_low" pos="0.08 0 0.02"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="SOL"><site site="shank_back_high"/><site site="heel"/></spatial>
    <spatial name="TA"><site site="shank_front_high"/><site site="toe_top"/></spatial>
    <spatial name="GAS"><site site="thigh_back_low"/><site site="shank_back_low"/><site site="heel"/></spatial>
    <spatial name="VAS"><site site="thigh_front_mid"/><site site="knee_front"/><site site="tibial_tub"/></spatial>
    <spatial name="RF"><site site="pelvis_front_low"/><site site="knee_front"/><site site="tibial_tub"/></spatial>
    <spatial name="HAM"><site site="pelvis_back"/><site site="thigh_back_low"/><site site="shank_back_high"/></spatial>
    <spatial name="GLU"><site site="pelvis_back"/><site site="thigh_back_mid"/></spatial>
    <spatial name="ILI"><site site="pelvis_front"/><site site="thigh_front_low"/></spatial>
  </tendon>
  <actuator>
    <muscle name="SOL" tendon="SOL" force="8000" lengthrange="0.1 0.4"/>
    <muscle name="TA" tendon="TA" force="2000" lengthrange="0.1 0.4"/>
    <muscle name="GAS" tendon="GAS" force="3000" lengthrange="0.2 0.6"/>
    <muscle name="VAS" tendon="VAS" force="12000" lengthrange="0.1 0.4"/>
    <muscle name="RF" tendon="RF" force="2000" lengthrange="0.3 0.7"/>
    <muscle name="HAM" tendon="HAM" force="5000" lengthrange="0.3 0.8"/>
    <muscle name="GLU" tendon="GLU" force="3000" lengthrange="0.1 0.4"/>
    <muscle name="ILI" tendon="ILI" force="2000" lengthrange="0.1 0.4"/>
  </actuator>
  <sensor>
    <subtreecom name="com" body="foot"/>
  </sensor>
  <keyframe>
    <key name="crouch" qpos="0 0 0 0.35 0.7 -0.5"/>
  </keyframe>
</mujoco>
"""


def build(h):
    model = mujoco.MjModel.from_xml_string(MJCF.format(h=h))
    return model


def controls(params, h):
    """(n_steps, 8) excitations: piecewise linear through KNOTS knots over T_CONTROL, held after."""
    p = np.clip(np.asarray(params, dtype=float).reshape(8, KNOTS), 0.0, 1.0)
    n = int(round(T_ROLLOUT / h))
    t = np.minimum(np.arange(n) * h, T_CONTROL)
    knots_t = np.linspace(0.0, T_CONTROL, KNOTS)
    return np.stack([np.interp(t, knots_t, p[m]) for m in range(8)], axis=1)


def initial_state(model, data):
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    st = np.empty(size)
    mujoco.mj_getState(model, data, st, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    return st


def run_batch(model, data, x0, ctrl):
    """Roll out len(ctrl) control sequences from x0; returns the COM sensor (nroll, nstep, 3)."""
    nroll, nstep = ctrl.shape[0], ctrl.shape[1]
    if mj_rollout is not None:
        init = np.tile(x0, (nroll, 1))
        _state, sens = mj_rollout.rollout(model, data, init, ctrl)
        return sens.reshape(nroll, nstep, -1)
    out = np.empty((nroll, nstep, 3))
    for r in range(nroll):
        mujoco.mj_setState(model, data, x0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        for k in range(nstep):
            data.ctrl[:] = ctrl[r, k]
            mujoco.mj_step(model, data)
            out[r, k] = data.sensordata[:3]
    return out


_WORKER = {}


def _cpu_seconds(_):
    """A pool worker's CPU seconds so far (user + system)."""
    time.sleep(0.05)  # so that each worker takes one of the calls
    return time.process_time()


def _init_worker(h):
    model = build(h)
    data = mujoco.MjData(model)
    _WORKER.update(model=model, data=data, x0=initial_state(model, data), h=h)


def _evaluate(chunk):
    w = _WORKER
    ctrl = np.stack([controls(p, w["h"]) for p in chunk])
    com = run_batch(w["model"], w["data"], w["x0"], ctrl)
    return [-float(c[:, 2].max()) for c in com]


def load():
    """The 1-minute load average, read beside each figure (another job on the host moves it)."""
    return round(os.getloadavg()[0], 2)


def mujoco_steps(model, data, x0, ctrl, n_steps):
    """One thread: steps/s of the C rollout loop, then of mj_step called from Python."""
    run_batch(model, data, x0, ctrl[:1])  # warm-up
    t0, c0 = time.perf_counter(), time.thread_time()
    run_batch(model, data, x0, ctrl)
    t_roll, c_roll = time.perf_counter() - t0, time.thread_time() - c0
    n_loop = max(1, len(ctrl) // 4)
    t0 = time.perf_counter()
    for r in range(n_loop):
        mujoco.mj_setState(model, data, x0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        for k in range(n_steps):
            data.ctrl[:] = ctrl[r, k]
            mujoco.mj_step(model, data)
    t_loop = time.perf_counter() - t0
    steps = len(ctrl) * n_steps
    return {
        "rollout_steps": steps,
        "steps_per_s_rollout": steps / t_roll,
        "us_per_step_rollout": 1e6 * t_roll / steps,
        # CPU time of this thread (the C loop runs in it): what another job's load does not add.
        "cpu_us_per_step_rollout": 1e6 * c_roll / steps,
        "steps_per_s_python_loop": n_loop * n_steps / t_loop,
    }


def mujoco_optimisation(args, h, n_steps):
    """pycma ask/tell, popsize x generations rollouts on a pool of `processes` workers."""
    es = cma.CMAEvolutionStrategy(
        [0.3] * (8 * KNOTS), 0.2,
        {"popsize": args.popsize, "bounds": [0.0, 1.0], "seed": args.seed, "verbose": -9},
    )
    ctx = mp.get_context("fork")
    pool = ctx.Pool(args.processes, initializer=_init_worker, initargs=(h,))
    try:
        pool.map(_evaluate, [[[0.3] * (8 * KNOTS)]] * args.processes)  # start the workers
        pool.map(_cpu_seconds, [None] * args.processes)
        cpu_workers0 = sum(pool.map(_cpu_seconds, range(args.processes), chunksize=1))
        t0, c0 = time.perf_counter(), time.process_time()
        evals = 0
        for _ in range(args.generations):
            xs = es.ask()
            chunks = [xs[i :: args.processes] for i in range(args.processes)]
            parts = pool.map(_evaluate, chunks)
            f = [0.0] * len(xs)
            for i, part in enumerate(parts):
                for j, v in enumerate(part):
                    f[i + j * args.processes] = v
            es.tell(xs, f)
            evals += len(xs)
        t_opt, c_main = time.perf_counter() - t0, time.process_time() - c0
        cpu_workers = sum(pool.map(_cpu_seconds, range(args.processes), chunksize=1)) - cpu_workers0
    finally:
        pool.terminate()
        pool.join()
    return {
        "rollouts": evals,
        "processes": args.processes,
        "wall_s": t_opt,
        # Every rollout is n_steps long: steps per second per process (= per core).
        "steps_per_s_per_core": evals * n_steps / t_opt / args.processes,
        # CPU seconds of pycma's process and of the workers (approximate: the workers' are
        # summed per call of a pool task, and a worker may answer for another's share).
        "cpu_s": c_main + cpu_workers,
        "best_com_height_m": -float(es.result.fbest),
    }


def jump_bench(args, extra=(), threads=None, pin=None):
    """`jump bench human --json` (its one- and two-thread runs alternate by generation)."""
    cmd = [args.jump, "bench", "human-calibrated", "--rollouts", str(args.bench_rollouts),
           "--generations", str(args.bench_generations), "--samples", "cmaes", "--json",
           "--threads", str(threads or args.processes), *extra]
    if pin is not None:
        cmd = ["taskset", "-c", str(pin), *cmd]
    return cmd


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_json(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)[0]


def jump_cpu_per_step(args, pin=None):
    """CPU microseconds per step of `jump bench human --samples synthetic --threads 1`, from the
    process's own CPU time (user + system) over every step it takes (its two runs of each
    generation on one thread; loading included), beside its wall-clock figure; on vCPU `pin`
    alone if given."""
    cmd = [args.jump, "bench", "human-calibrated", "--rollouts", str(args.bench_rollouts),
           "--generations", str(args.bench_generations), "--samples", "synthetic", "--json",
           "--threads", "1"]
    if pin is not None:
        cmd = ["taskset", "-c", str(pin), *cmd]
    c0 = child_cpu()
    row = run_json(cmd)
    cpu = child_cpu() - c0
    steps = 2 * args.bench_rollouts * args.bench_generations * row["steps_per_rollout"]
    return {"cpu_us_per_step": 1e6 * cpu / steps, "us_per_step_wall": 1e6 / row["steps_per_s"],
            "steps_per_rollout": row["steps_per_rollout"]}


def jump_optimisation(args, out_dir):
    """The paper's experiment: `jump optimize human`, popsize x generations, `processes` threads."""
    cmd = [args.jump, "optimize", "human-calibrated", "--population", str(args.popsize),
           "--generations", str(args.generations), "--run-generations", str(args.generations),
           "--seed", str(args.seed), "--threads", str(args.processes), "--quiet",
           "--out", out_dir, "--force"]
    t0, c0 = time.perf_counter(), child_cpu()
    subprocess.run(cmd, check=True, capture_output=True)
    wall, cpu = time.perf_counter() - t0, child_cpu() - c0
    with open(os.path.join(out_dir, "result.json")) as f:
        result = json.load(f)
    return {"rollouts": args.popsize * args.generations, "threads": args.processes,
            "wall_s": wall, "cpu_s": cpu, "result": {k: result.get(k) for k in ("objective", "evaluations")}}


def vcpu_check(args):
    """The same one-thread benchmark pinned to vCPU 0 and to vCPU 1 at once: us per step each."""
    cmds = [[*jump_bench(args, threads=1, pin=c)] for c in range(2)]
    for c in cmds:  # a short run: rollouts of the first generations
        c[c.index("--generations") + 1] = "3"
        c[c.index("--rollouts") + 1] = "8"
    procs = [subprocess.Popen(c, stdout=subprocess.PIPE, text=True) for c in cmds]
    outs = [json.loads(p.communicate()[0])[0] for p in procs]
    return [o["us_per_step"] for o in outs]


def median(xs):
    return statistics.median(xs) if xs else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rollouts", type=int, default=20)
    ap.add_argument("--popsize", type=int, default=40)
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timestep", type=float, default=0.0005)
    ap.add_argument("--jump", help="path of a `jump` binary: measure it beside MuJoCo, alternating")
    ap.add_argument("--repeats", type=int, default=1, help="rounds of the alternation")
    ap.add_argument("--bench-rollouts", type=int, default=40)
    ap.add_argument("--bench-generations", type=int, default=5)
    ap.add_argument("--skip-optimisation", action="store_true")
    args = ap.parse_args()
    h = args.timestep
    model = build(h)
    data = mujoco.MjData(model)
    x0 = initial_state(model, data)
    rng = np.random.default_rng(args.seed)
    n_steps = int(round(T_ROLLOUT / h))
    ctrl = np.stack([controls(rng.uniform(0.2, 0.6, 8 * KNOTS), h) for _ in range(args.rollouts)])

    rounds = []
    tmp = tempfile.mkdtemp(prefix="mujoco_compare_")
    for _ in range(args.repeats):
        r = {}
        r["mujoco_step"] = {"load": load(), **mujoco_steps(model, data, x0, ctrl, n_steps)}
        if args.jump:
            r["jump_bench"] = {"load": load(), **run_json(jump_bench(args))}
            r["jump_cpu"] = {"load": load(), **jump_cpu_per_step(args)}
            # Both steps on the same vCPU, one vCPU after the other: the host's vCPUs may run
            # at unequal speeds, which an unpinned pair of runs would read as an engine's.
            if hasattr(os, "sched_setaffinity") and len(os.sched_getaffinity(0)) >= 2:
                everywhere = os.sched_getaffinity(0)
                r["pinned"] = []
                for cpu in sorted(everywhere)[:2]:
                    os.sched_setaffinity(0, {cpu})
                    try:
                        mj = mujoco_steps(model, data, x0, ctrl, n_steps)
                    finally:
                        os.sched_setaffinity(0, everywhere)
                    jc = jump_cpu_per_step(args, pin=cpu)
                    r["pinned"].append({
                        "cpu": cpu, "load": load(),
                        "mujoco_us_per_step": mj["us_per_step_rollout"],
                        "mujoco_cpu_us_per_step": mj["cpu_us_per_step_rollout"],
                        "jump_us_per_step": jc["us_per_step_wall"],
                        "jump_cpu_us_per_step": jc["cpu_us_per_step"],
                        "step_speed_ratio_jump_over_mujoco":
                            mj["us_per_step_rollout"] / jc["us_per_step_wall"],
                    })
        if not args.skip_optimisation:
            r["mujoco_optimisation"] = {"load": load(), **mujoco_optimisation(args, h, n_steps)}
            if args.jump:
                r["jump_optimisation"] = {"load": load(),
                                          **jump_optimisation(args, os.path.join(tmp, "opt"))}
        if args.jump:
            r["vcpu_us_per_step"] = {"load": load(), "vcpu0_vcpu1": vcpu_check(args)}
        r["load_end"] = load()
        rounds.append(r)

    report = {
        "mujoco": mujoco.__version__,
        "cma": cma.__version__,
        "machine": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "timestep": h,
        "nv": int(model.nv),
        "nu": int(model.nu),
        "c_rollout_loop": mj_rollout is not None,
        "rounds": rounds,
    }
    # Medians over the rounds, and the ratios the issue asks for.
    mj_sps = median([r["mujoco_step"]["steps_per_s_rollout"] for r in rounds])
    summary = {"mujoco_steps_per_s": mj_sps, "mujoco_us_per_step": 1e6 / mj_sps}
    if args.jump:
        j_sps = median([r["jump_bench"]["steps_per_s"] for r in rounds])
        summary.update({
            "jump_steps_per_s": j_sps,
            "jump_us_per_step": 1e6 / j_sps,
            # > 1: jump steps faster (issue 31 asks for 3).
            "step_speed_ratio_jump_over_mujoco": j_sps / mj_sps,
            "jump_speedup_2_threads": median([r["jump_bench"]["speedup"] for r in rounds]),
            "jump_steps_per_rollout": median([r["jump_bench"]["steps_per_rollout"] for r in rounds]),
            # CPU time per step: the ratio another job's load moves least.
            "mujoco_cpu_us_per_step": median([r["mujoco_step"]["cpu_us_per_step_rollout"] for r in rounds]),
            "jump_cpu_us_per_step": median([r["jump_cpu"]["cpu_us_per_step"] for r in rounds]),
        })
        summary["step_cpu_ratio_mujoco_over_jump"] = (
            summary["mujoco_cpu_us_per_step"] / summary["jump_cpu_us_per_step"])
    if not args.skip_optimisation:
        mj_wall = median([r["mujoco_optimisation"]["wall_s"] for r in rounds])
        summary["mujoco_optimisation_wall_s"] = mj_wall
        summary["mujoco_optimisation_steps_per_s_per_core"] = median(
            [r["mujoco_optimisation"]["steps_per_s_per_core"] for r in rounds])
        if args.jump:
            j_wall = median([r["jump_optimisation"]["wall_s"] for r in rounds])
            summary["jump_optimisation_wall_s"] = j_wall
            # < 1: jump's optimisation is faster (issue 31 asks for at most 0.35).
            summary["optimisation_wall_ratio_jump_over_mujoco"] = j_wall / mj_wall
            summary["optimisation_cpu_ratio_jump_over_mujoco"] = median(
                [r["jump_optimisation"]["cpu_s"] for r in rounds]) / median(
                [r["mujoco_optimisation"]["cpu_s"] for r in rounds])
    # The least disturbed round of each figure (the fastest: another job's load only slows).
    best = {"mujoco_us_per_step": min(r["mujoco_step"]["us_per_step_rollout"] for r in rounds),
            "mujoco_cpu_us_per_step": min(r["mujoco_step"]["cpu_us_per_step_rollout"] for r in rounds)}
    if args.jump:
        best["jump_us_per_step"] = min(1e6 / r["jump_bench"]["steps_per_s"] for r in rounds)
        best["jump_cpu_us_per_step"] = min(r["jump_cpu"]["cpu_us_per_step"] for r in rounds)
        best["step_speed_ratio_jump_over_mujoco"] = best["mujoco_us_per_step"] / best["jump_us_per_step"]
        best["step_cpu_ratio_mujoco_over_jump"] = (
            best["mujoco_cpu_us_per_step"] / best["jump_cpu_us_per_step"])
    if not args.skip_optimisation:
        best["mujoco_optimisation_wall_s"] = min(r["mujoco_optimisation"]["wall_s"] for r in rounds)
        if args.jump:
            best["jump_optimisation_wall_s"] = min(r["jump_optimisation"]["wall_s"] for r in rounds)
            best["optimisation_wall_ratio_jump_over_mujoco"] = (
                best["jump_optimisation_wall_s"] / best["mujoco_optimisation_wall_s"])
    pinned = [p for r in rounds for p in r.get("pinned", [])]
    if pinned:
        summary["pinned_step_speed_ratio_jump_over_mujoco"] = median(
            [p["step_speed_ratio_jump_over_mujoco"] for p in pinned])
    report["summary"] = summary
    report["best"] = best
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
