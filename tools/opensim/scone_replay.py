#!/usr/bin/env python3
"""A SCONE standing-high-jump solution replayed in OpenSim 4.6 as SCONE replays it, for the
tests of `jump simulate --scone-par` (crates/jump-cli/tests/cli_scone.rs).

    scone_replay.py MODEL.osim FILE.par OUT.json [--t-end 2.0] [--planar]
    scone_replay.py MODEL.osim RUN_FOLDER OUT.json ...

A run folder of `jump optimize --objective peak-com --initial-state scone` in place of the
`.par` replays that run's optimum (its result.json's `best_params`): piecewise-constant levels
as above, or our natural cubic splines through the run's knots over its duration (run.json),
clamped to [0, 1] and held over each of our 0.5 ms steps from its start, as our rollout
evaluates them.

What SCONE does (its ModelOpenSim4, FeedForwardController, PieceWiseConstant and JumpMeasure,
as docs/VALIDATION.md describes them), done here with OpenSim's Python API:

* the model's default coordinates at rest; the pelvis height moved (0.1 m steps, then
  bisection) until the feet's contact forces add up to 0.2 body weight within 10%;
* every activation 0.05, muscles equilibrated; then every activation at its control at t = 0
  and equilibrated again;
* per muscle `NAME_r`/`NAME_l` the parameters `NAME.Y0`, `NAME.DT0`, `NAME.Y1` (SCONE's
  `symmetric = 1`; a muscle's own name is taken first): excitation Y0, then Y1 from the first
  whole millisecond at or after DT0 (SCONE updates its controls every 1 ms);
* SemiExplicitEuler2, accuracy 1e-3, maximum step 1 ms, the state read every 1 ms;
* the jump measure (prepare 0.2 s, takeoff, flight; stops at the apex, at a failed takeoff,
  with the centre of mass below 0.75 of its start, or at --t-end) and its score.

With --planar every path point's and joint frame's z is set to 0 first (tools/osim/crosscheck.py's
projection, the model as `jump import` read it before path points kept their z), to measure
what the z does (on Human0914 the tutorial solution scores 80.95 so, 125.31 as it is).

OUT.json: {"time", "com_y", "com_vy", "contact_force", "pelvis_ty", "coordinates" (by name),
"tendon_force" and "activation" (by muscle)} every 1 ms up to the stop,
"initial": the state after the search, "measure": the score and its parts, "wall_s". Needs a
Python with the `opensim` package (4.6).
"""

import argparse
import json
import math
import pathlib
import sys
import time

import opensim as osim

CONTROL_STEP = 0.001
INITIAL_LOAD = 0.2
PREPARE_TIME = 0.2
TERMINATION_HEIGHT = 0.75


def read_par(path):
    values = {}
    with open(path) as f:
        for line in f:
            fields = line.split()
            if len(fields) >= 2:
                values[fields[0]] = float(fields[1])
    return values


def side_free(name):
    for suffix in ("_r", "_l"):
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)]
    return name


def parameter(values, muscle, which):
    for prefix in (muscle, side_free(muscle)):
        if f"{prefix}.{which}" in values:
            return values[f"{prefix}.{which}"]
    raise SystemExit(f"no parameter {side_free(muscle)}.{which} for muscle {muscle}")


def natural_spline(knots, duration):
    """Our control spline (crates/jump-opt/src/spline.rs): the natural cubic spline through
    `knots` at uniformly spaced times over [0, duration], the time clamped to that span."""
    n = len(knots)
    if n == 1:
        return lambda t: knots[0]
    h = duration / (n - 1)
    # Second derivatives: zero at the ends, the tridiagonal system inside (Thomas' algorithm).
    m = [0.0] * n
    if n > 2:
        a, b, c = [1.0] * (n - 2), [4.0] * (n - 2), [1.0] * (n - 2)
        d = [6.0 * (knots[i + 1] - 2.0 * knots[i] + knots[i - 1]) / (h * h) for i in range(1, n - 1)]
        for i in range(1, n - 2):
            w = a[i] / b[i - 1]
            b[i] -= w * c[i - 1]
            d[i] -= w * d[i - 1]
        x = [0.0] * (n - 2)
        x[-1] = d[-1] / b[-1]
        for i in range(n - 4, -1, -1):
            x[i] = (d[i] - c[i] * x[i + 1]) / b[i]
        m[1:-1] = x

    def f(t):
        t = min(max(t, 0.0), duration)
        i = min(int(t / h), n - 2)
        u = (t - i * h) / h
        y0, y1, m0, m1 = knots[i], knots[i + 1], m[i], m[i + 1]
        return (1 - u) * y0 + u * y1 + h * h / 6.0 * (((1 - u) ** 3 - (1 - u)) * m0 + (u**3 - u) * m1)

    return f


def run_controls(folder, muscles):
    """Per muscle name, ("pc", Y0, DT0, Y1) or ("spline", f, our time step) from a run
    folder's optimum."""
    run = json.load(open(pathlib.Path(folder) / "run.json"))
    best = json.load(open(pathlib.Path(folder) / "result.json"))["best_params"]
    jump = run["settings"]["jump"]
    kind = jump.get("controls", "spline")
    out = {}
    for name in muscles:
        p = best[name]
        if kind == "spline":
            out[name] = ("spline", natural_spline(p, jump["duration"]), run["model"]["timestep"])
        elif len(p) == 3:
            out[name] = ("pc", p[0], p[1], p[2])
        else:
            raise SystemExit(f"{folder}: controls {kind!r} with {len(p)} parameters are not replayed here")
    return out


def foot_load(model, state):
    """The feet's contact force, N: per HuntCrossleyForce the magnitude of its force on the
    ground (its first three record values, the ground's; the foot's own entries repeat once
    per contact sphere of the foot, so summing them would count a two-sphere foot twice),
    summed over the feet, as SCONE's Model::GetTotalContactForce."""
    model.realizeDynamics(state)
    total = 0.0
    forces = model.getForceSet()
    for i in range(forces.getSize()):
        force = forces.get(i)
        if force.getConcreteClassName() != "HuntCrossleyForce":
            continue
        values = force.getRecordValues(state)
        total += math.sqrt(sum(values.get(j) ** 2 for j in range(3)))
    return total


def lift_to_load(model, state, target, coordinate="pelvis_ty"):
    """SCONE's search: step the coordinate up by 0.1 m while the load exceeds the target, then
    down until it does, then bisect until the load is within 10% of the target."""
    c = model.getCoordinateSet().get(coordinate)
    start = c.getValue(state)

    def load_at(y):
        c.setValue(state, y, False)
        return foot_load(model, state)

    top = start
    load = load_at(top)
    while load > target and top - start < 10.0:
        top += 0.1
        load = load_at(top)
    bottom = top
    while True:
        bottom -= 0.1
        load = load_at(bottom)
        if load > target or bottom - start <= -10.0:
            break
    for _ in range(100):
        middle = 0.5 * (top + bottom)
        load = load_at(middle)
        if abs(load - target) / target <= 0.1:
            break
        if load > target:
            bottom = middle
        else:
            top = middle
    return start, c.getValue(state), load


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model")
    ap.add_argument("par")
    ap.add_argument("out")
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--planar", action="store_true")
    a = ap.parse_args()
    osim.Logger.setLevelString("error")
    model = osim.Model(a.model)
    if a.planar:
        sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "osim"))
        from crosscheck import planarize

        planarize(model)
    controller = osim.PrescribedController()
    controller.setName("scone_feed_forward")
    muscles = model.getMuscles()
    names = [muscles.get(i).getName() for i in range(muscles.getSize())]
    if pathlib.Path(a.par).is_dir():
        controls = run_controls(a.par, names)
    else:
        values = read_par(a.par)
        controls = {n: ("pc",) + tuple(parameter(values, n, w) for w in ("Y0", "DT0", "Y1")) for n in names}
    first_level = {}
    for i in range(muscles.getSize()):
        mu = muscles.get(i)
        name = mu.getName()
        f = osim.PiecewiseLinearFunction()
        if controls[name][0] == "spline":
            _, u, h = controls[name]
            clamp = lambda x: min(max(x, 0.0), 1.0)
            steps = int(round(a.t_end / h))
            for k in range(steps + 1):
                level = clamp(u(k * h))
                f.addPoint(k * h, level)
                f.addPoint((k + 1) * h - 1e-9, level)
            f.addPoint(1000.0, clamp(u(steps * h)))
            y0 = clamp(u(0.0))
            switch = 0.0
        else:
            _, y0, dt0, y1 = controls[name]
            y0, y1 = min(max(y0, 0.0), 1.0), min(max(y1, 0.0), 1.0)
            switch = math.ceil(max(dt0, 0.0) / CONTROL_STEP - 1e-9) * CONTROL_STEP
            if switch > 0.0:
                f.addPoint(0.0, y0)
                f.addPoint(switch - 1e-9, y0)
            f.addPoint(switch, y1)
            f.addPoint(1000.0, y1)
        controller.addActuator(mu)
        controller.prescribeControlForActuator(name, f)
        first_level[name] = y0 if switch > 0.0 or controls[name][0] == "spline" else y1
    model.addController(controller)
    state = model.initSystem()
    weight = model.getTotalMass(state) * -model.getGravity()[1]
    start_ty, lifted_ty, load = lift_to_load(model, state, INITIAL_LOAD * weight)
    for i in range(muscles.getSize()):
        muscles.get(i).setActivation(state, 0.05)
    model.equilibrateMuscles(state)
    for i in range(muscles.getSize()):
        muscles.get(i).setActivation(state, first_level[muscles.get(i).getName()])
    model.equilibrateMuscles(state)
    pelvis_ty = model.getCoordinateSet().get("pelvis_ty")
    coords = model.getCoordinateSet()
    coordinates = {coords.get(i).getName(): [] for i in range(coords.getSize())}
    tendon_forces = {muscles.get(i).getName(): [] for i in range(muscles.getSize())}
    activations = {muscles.get(i).getName(): [] for i in range(muscles.getSize())}

    def sample(s):
        model.realizeAcceleration(s)
        for i in range(coords.getSize()):
            coordinates[coords.get(i).getName()].append(coords.get(i).getValue(s))
        for i in range(muscles.getSize()):
            mu = muscles.get(i)
            tendon_forces[mu.getName()].append(mu.getTendonForce(s))
            activations[mu.getName()].append(mu.getActivation(s))
        return (
            s.getTime(),
            model.calcMassCenterPosition(s)[1],
            model.calcMassCenterVelocity(s)[1],
            foot_load(model, s),
            pelvis_ty.getValue(s),
        )

    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_SemiExplicitEuler2)
    manager.setIntegratorAccuracy(1e-3)
    manager.setIntegratorMaximumStepSize(CONTROL_STEP)
    state.setTime(0.0)
    manager.initialize(state)
    rows = [sample(state)]
    y_start = rows[0][1]
    stage, peak, takeoff_begin, end = "prepare", y_start, None, None
    wall = time.time()
    for k in range(1, int(round(a.t_end / CONTROL_STEP)) + 1):
        state = manager.integrate(k * CONTROL_STEP)
        t, y, vy, force, ty = sample(state)
        rows.append((t, y, vy, force, ty))
        if y < TERMINATION_HEIGHT * y_start:
            end = "com_fell"
        else:
            peak = max(peak, y)
            if stage == "prepare":
                if t >= PREPARE_TIME and (vy > 0 or force <= 0):
                    stage, takeoff_begin = "takeoff", (t, y)
            elif stage == "takeoff":
                if force <= 0:
                    stage = "flight"
                elif vy < 0:
                    end = "failed_takeoff"
            elif stage == "flight" and (vy < 0 or force > 0):
                end = "apex"
        if end:
            break
    wall = time.time() - wall
    t_last, y_last = rows[-1][0], rows[-1][1]
    if takeoff_begin is None:
        score = 100 * (y_start + (y_last - y_start) / t_last)
        early = 0.0
    else:
        early = max(0.0, takeoff_begin[1] - y_start)
        score = 100 * peak - 100 * early
    out = {
        "time": [r[0] for r in rows],
        "com_y": [r[1] for r in rows],
        "com_vy": [r[2] for r in rows],
        "contact_force": [r[3] for r in rows],
        "pelvis_ty": [r[4] for r in rows],
        "coordinates": coordinates,
        "tendon_force": tendon_forces,
        "activation": activations,
        "initial": {
            "default_pelvis_ty": start_ty,
            "pelvis_ty": lifted_ty,
            "foot_load_n": load,
            "body_weight_n": weight,
            "com_y": y_start,
        },
        "measure": {
            "score": score,
            "peak_com_y": peak,
            "early_rise": early,
            "takeoff_begin_s": None if takeoff_begin is None else takeoff_begin[0],
            "end": end or "time_limit",
            "end_s": t_last,
        },
        "wall_s": wall,
    }
    with open(a.out, "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
