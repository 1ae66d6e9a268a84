#!/usr/bin/env python3
"""Measure the knots' boundary transformation on the paper's cases: each case and seed is
optimised twice with the same defaults, bounded (the default: every knot searched in [0, 1])
and with `--unbounded` (the search before: knots unbounded, the splines clamped), and a
markdown table compares the optima, how many evaluations each needed to reach the unbounded
run's best, and how far the unbounded knots and step size strayed.

    cargo build --release && python3 tools/experiments/knot_bounds.py [--seeds 1,2] [--reuse] [CASE...]

CASE is one of paper.py's cases (default: human ostrich-A ostrich-B fish). Runs go to
runs/knot-bounds/<case>-seed<N>-<bounded|unbounded>; with --reuse a finished run of the same
command is kept (paper.py's rule). The bounded seed-1 run is the command paper.py runs, so its
folder may be copied to runs/paper/<case> for `paper.py --reuse`.
"""
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paper import CASES, JUMP, ROOT, reusable  # noqa: E402

DEFAULT_CASES = ["human", "ostrich-A", "ostrich-B", "fish"]


def run_case(name, args, seed, reuse):
    """Run (or reuse) the case; return its result.json and wall time."""
    out = os.path.join(ROOT, "runs", "knot-bounds",
                       f"{name}-seed{seed}-{'unbounded' if '--unbounded' in args else 'bounded'}")
    if not (reuse and reusable(out, args, seed)):
        t0 = time.time()
        subprocess.run([JUMP, "optimize", *args, "--seed", seed, "--out", out, "--force",
                        "--quiet"], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
        print(f"{os.path.basename(out)}: {time.time() - t0:.1f} s", file=sys.stderr)
    return json.load(open(os.path.join(out, "result.json")))


def best_so_far(r):
    """The best objective after each generation (raw, before the half-step check)."""
    out, best = [], float("inf")
    for g in r["generations"]:
        best = min(best, g["best"])
        out.append(best)
    return out


def evaluations_to_reach(r, target):
    """Evaluations until the run's best first reached `target` (None if it never did)."""
    per_gen = r["evaluations"] / max(1, len(r["generations"]))
    for i, b in enumerate(best_so_far(r)):
        if b <= target:
            return int(round((i + 1) * per_gen))
    return None


def flight(r):
    f = r.get("flight_height_m")
    return "no takeoff" if f is None or not r.get("took_off", True) else f"{f:.3f}"


def main(argv):
    seeds = ["1", "2"]
    if "--seeds" in argv:
        seeds = argv[argv.index("--seeds") + 1].split(",")
    reuse = "--reuse" in argv
    skip = {argv[argv.index("--seeds") + 1]} if "--seeds" in argv else set()
    only = [a for a in argv if not a.startswith("--") and a not in skip] or DEFAULT_CASES
    cases = dict(CASES)
    unknown = [c for c in only if c not in cases]
    if unknown:
        sys.exit(f"unknown case(s) {unknown}: use {', '.join(cases)}")
    print("| case | seed | objective bounded / unbounded | flight (m) bounded / unbounded | "
          "evaluations to the unbounded best: bounded / unbounded | unbounded knots span | "
          "final sigma bounded / unbounded |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name in only:
        for seed in seeds:
            b = run_case(name, cases[name], seed, reuse)
            u = run_case(name, [*cases[name], "--unbounded"], seed, reuse)
            target = best_so_far(u)[-1]
            eb, eu = evaluations_to_reach(b, target), evaluations_to_reach(u, target)
            knots = [v for ks in u["best_params"].values() for v in ks]
            sb = b["generations"][-1]["sigma"]
            su = u["generations"][-1]["sigma"]
            print(f"| {name} | {seed} | {b['objective']:+.4f} / {u['objective']:+.4f} | "
                  f"{flight(b)} / {flight(u)} | {'never' if eb is None else eb} / {eu} | "
                  f"[{min(knots):.2f}, {max(knots):.2f}] | {sb:.3f} / {su:.3f} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
