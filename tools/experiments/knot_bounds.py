#!/usr/bin/env python3
"""Measure the knots' boundary transformation on the paper's cases: each case and seed is
optimised twice with the same defaults, bounded (the default: every knot searched in [0, 1])
and with `--unbounded` (the search before: knots unbounded, the splines clamped), and a
markdown table compares the optima (with --variants, each variant's flags, separated by `;`,
against the default; the last variant is the reference), how many evaluations each needed to reach the unbounded
run's best, and how far the unbounded knots and step size strayed.

    cargo build --release && python3 tools/experiments/knot_bounds.py [--seeds 1,2]
        [--variants "--unbounded;--knot-bounds -1,2"] [--reuse] [CASE...]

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

DEFAULT_CASES = ["human-calibrated", "ostrich-A", "ostrich-B", "fish"]


def run_case(name, args, seed, reuse, label):
    """Run (or reuse) the case; return its result.json."""
    out = os.path.join(ROOT, "runs", "knot-bounds", f"{name}-seed{seed}-{label}")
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
    variants = [["--unbounded"]]
    reuse = "--reuse" in argv
    rest = []
    i = 0
    while i < len(argv):
        if argv[i] == "--seeds":
            seeds = argv[i + 1].split(",")
            i += 2
        elif argv[i] == "--variants":
            variants = [v.split() for v in argv[i + 1].split(";")]
            i += 2
        else:
            rest.append(argv[i])
            i += 1
    only = [a for a in rest if not a.startswith("--")] or DEFAULT_CASES
    cases = dict(CASES)
    unknown = [c for c in only if c not in cases]
    if unknown:
        sys.exit(f"unknown case(s) {unknown}: use {', '.join(cases)}")
    # The last variant is the reference whose best the others must reach.
    runs = [([], "default")] + [(v, "".join(v).strip("-").replace(",", "_")) for v in variants]
    names = " / ".join(label for _, label in runs)
    print(f"| case | seed | objective {names} | flight (m) {names} | evaluations to the "
          f"{runs[-1][1]} run's best: {names} | its knots span | final sigma {names} |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name in only:
        for seed in seeds:
            rs = [run_case(name, [*cases[name], *v], seed, reuse, label) for v, label in runs]
            ref = rs[-1]
            target = best_so_far(ref)[-1]
            reach = [evaluations_to_reach(r, target) for r in rs]
            knots = [v for ks in ref["best_params"].values() for v in ks]
            objectives = " / ".join(format(r["objective"], "+.4f") for r in rs)
            flights = " / ".join(flight(r) for r in rs)
            reached = " / ".join("never" if e is None else str(e) for e in reach)
            sigmas = " / ".join(format(r["generations"][-1]["sigma"], ".3f") for r in rs)
            print(f"| {name} | {seed} | {objectives} | {flights} | {reached} | "
                  f"[{min(knots):.2f}, {max(knots):.2f}] | {sigmas} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
