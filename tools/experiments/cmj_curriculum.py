#!/usr/bin/env python3
"""A countermovement jump from upright, found by a curriculum of start poses (stdlib only).

`jump optimize` from the human's upright pose ends on its toes (docs/VALIDATION.md): the
countermovement is a narrow ridge that CMA-ES does not reach from a neutral mean. This script
finds it with `jump optimize` alone, stage by stage:

1. the squat jump's knots: --squat-params (default: docs/experiments/human-rajagopal-squat-
   params.json, the documented squat jump's seed-1 optimum, 6 knots over 0.8 s), or with
   --squat-from-scratch a `jump optimize` of the model posed in the static squat of
   tools/validation/make_variants.py from --initial-mean 0.5 (the squat-jump command);
2. its knots resampled onto the curriculum's grid (--knots over --duration) and delayed by
   --delay s (every knot before the delay at 0.3, the default mean): a squat jump that waits;
3. one `jump optimize` per stage of --stages: the model posed at that fraction of the way from
   its own pose (0) to the squat (1), each body's angle interpolated, each stage's search
   starting from the previous stage's best (`--initial-mean RUN_DIR`);
4. the last stage (0) is the model itself: its run folder is the result.

Every run is deterministic (its --seed), so the whole curriculum is. Each stage's run folder
(OUT/stage-K-f<FRACTION>) has the usual files; OUT/summary.json lists the stages.

Usage:
  python3 tools/experiments/cmj_curriculum.py --jump target/release/jump --out runs/cmj --seed 1
"""

import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools", "validation"))
from make_variants import SQUAT_ANGLES_DEG  # noqa: E402


def posed(model, fraction):
    """`model` with each body's angle `fraction` of the way to the squat's."""
    m = json.loads(json.dumps(model))
    for b in m["bodies"]:
        a0 = b["angle"]
        b["angle"] = a0 + fraction * (math.radians(SQUAT_ANGLES_DEG[b["name"]]) - a0)
    m["name"] = model["name"]
    m["source"] = (f"{model['name']} posed {fraction:g} of the way from its own pose to the static "
                   "squat of tools/validation/make_variants.py (cmj_curriculum.py). " + model["source"])
    return m


def interp(t, ts, ys):
    """Piecewise-linear interpolation of the knots (ts, ys) at t, held beyond the ends."""
    if t <= ts[0]:
        return ys[0]
    for i in range(1, len(ts)):
        if t <= ts[i]:
            w = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
            return ys[i - 1] + w * (ys[i] - ys[i - 1])
    return ys[-1]


def delayed(params, src_duration, knots, duration, delay, rest=0.3, rest_muscles=None):
    """Each muscle's knots on `knots` knots over `duration`: `rest` (or the muscle's own in
    `rest_muscles`) before `delay`, then the source's (over `src_duration`) shifted by `delay`."""
    out = {}
    for name, ys in params.items():
        rest_of = (rest_muscles or {}).get(name, rest)
        ts = [src_duration * i / (len(ys) - 1) for i in range(len(ys))]
        grid = [duration * i / (knots - 1) for i in range(knots)]
        out[name] = [rest_of if t < delay - 1e-9 else interp(t - delay, ts, ys) for t in grid]
    return out


def optimize(args, model_path, out, extra):
    cmd = [args.jump, "optimize", model_path, "--no-curriculum", "--seed", str(args.seed), "--threads", str(args.threads),
           "--out", out, "--force"] + extra
    print("+", " ".join(cmd), flush=True)
    with open(out + ".log", "w") as log:  # its progress lines
        subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT)
    with open(os.path.join(out, "result.json")) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jump", default=os.path.join(ROOT, "target", "release", "jump"))
    ap.add_argument("--model", default=os.path.join(ROOT, "models", "human.json"))
    ap.add_argument("--out", required=True, help="folder for the stages' run folders")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--squat-params", default=os.path.join(ROOT, "docs", "experiments",
                                                          "human-rajagopal-squat-params.json"),
                    help="the squat jump's knots (a params file or result.json, 6 knots over 0.8 s)")
    ap.add_argument("--squat-from-scratch", action="store_true",
                    help="optimise the squat jump first (with this --seed) instead")
    ap.add_argument("--stages", default="0.6,0.4,0.2,0.1,0")
    ap.add_argument("--delay", type=float, default=0.3)
    ap.add_argument("--rest", type=float, default=0.3, help="every knot before the delay")
    ap.add_argument("--rest-muscles", default="",
                    help="NAME=LEVEL,...: these muscles' knots before the delay (others: --rest)")
    ap.add_argument("--knots", type=int, default=9)
    ap.add_argument("--duration", type=float, default=1.2)
    ap.add_argument("--population", type=int, default=16)
    ap.add_argument("--generations", type=int, default=80, help="per stage")
    ap.add_argument("--sigma", type=float, default=0.3)
    ap.add_argument("--max-loss", type=float, default=None,
                    help="reject a stage flying more than this (m) below the last accepted one and "
                         "try the pose half-way to it first (default: accept every stage)")
    ap.add_argument("--min-step", type=float, default=0.02,
                    help="the smallest step in pose fraction a rejection may halve to")
    ap.add_argument("--max-stages", type=int, default=16)
    args = ap.parse_args()
    stages = [float(x) for x in args.stages.split(",")]
    if not stages or stages[-1] != 0.0:
        sys.exit("--stages must end with 0 (the model's own pose)")
    os.makedirs(args.out, exist_ok=True)
    with open(args.model) as f:
        model = json.load(f)
    summary = {"seed": args.seed, "stages": []}

    if not args.squat_from_scratch:
        with open(args.squat_params) as f:
            sj = json.load(f)
        if "best_params" in sj:
            summary["squat_jump"] = {k: sj[k] for k in ("objective", "flight_height_m", "takeoff_com_vy_m_s")}
        sj = sj.get("best_params", sj)
        sj_duration = 0.8
    else:
        path = os.path.join(args.out, "squat.json")
        with open(path, "w") as f:
            json.dump(posed(model, 1.0), f, indent=1)
        r = optimize(args, path, os.path.join(args.out, "squat-jump"), ["--initial-mean", "0.5"])
        summary["squat_jump"] = {k: r[k] for k in ("objective", "flight_height_m", "takeoff_com_vy_m_s")}
        print(f"squat jump: flight {r['flight_height_m']:.3f} m", flush=True)
        sj, sj_duration = r["best_params"], 0.8
    mean_path = os.path.join(args.out, "stage-0-mean.json")
    with open(mean_path, "w") as f:
        rest_muscles = {k: float(v) for k, v in (kv.split("=") for kv in args.rest_muscles.split(",") if kv)}
        json.dump(delayed(sj, sj_duration, args.knots, args.duration, args.delay, args.rest, rest_muscles),
                  f, indent=1)
    previous = mean_path
    # The last accepted stage: its pose fraction and flight (the squat jump's, if known).
    accepted = (1.0, summary.get("squat_jump", {}).get("flight_height_m"))
    pending = list(stages)
    k = 0
    while pending:
        fraction = pending[0]
        k += 1
        if k > args.max_stages:
            sys.exit(f"more than --max-stages {args.max_stages} stages: the curriculum did not reach the "
                     f"model's own pose (last accepted pose {accepted[0]:g})")
        path = os.path.join(args.out, f"stage-{k}-f{fraction:g}.json")
        with open(path, "w") as f:
            json.dump(posed(model, fraction) if fraction else model, f, indent=1)
        run = os.path.join(args.out, f"stage-{k}-f{fraction:g}")
        r = optimize(args, path, run, [
            "--knots", str(args.knots), "--duration", str(args.duration), "--initial-mean", previous,
            "--population", str(args.population), "--generations", str(args.generations),
            "--run-generations", str(args.generations), "--sigma", str(args.sigma)])
        flight = r["flight_height_m"] or 0.0
        # --max-loss: a stage that flies more than this below the last accepted one is
        # rejected, and the pose half-way to it is tried first (continuation with step halving).
        rejected = (args.max_loss is not None and accepted[1] is not None
                    and flight < accepted[1] - args.max_loss)
        row = {"stage": k, "fraction": fraction, "run": run, "accepted": not rejected,
               **{key: r[key] for key in ("objective", "flight_height_m", "takeoff_com_vy_m_s",
                                          "com_dip_m", "takeoff_time_s", "stop_reason")}}
        summary["stages"].append(row)
        print(f"stage {k} (pose {fraction:g}): objective {r['objective']:.4f}, flight "
              f"{r['flight_height_m']}, dip {r['com_dip_m']}" + (" (rejected)" if rejected else ""),
              flush=True)
        if rejected:
            # Rounded to 6 decimals before the step check, as the binary does
            # (jump_report::curriculum::next).
            mid = round(0.5 * (accepted[0] + fraction), 6)
            if accepted[0] - mid < args.min_step or mid == fraction:
                sys.exit(f"stage {k} (pose {fraction:g}) lost more than --max-loss {args.max_loss} m "
                         f"and the step from pose {accepted[0]:g} is already below --min-step")
            pending.insert(0, mid)
            continue
        pending.pop(0)
        accepted = (fraction, flight)
        previous = run
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)


if __name__ == "__main__":
    main()
