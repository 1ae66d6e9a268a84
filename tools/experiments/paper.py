#!/usr/bin/env python3
"""Reproduce the paper's experiments (human; ostrich A; ostrich B; fish; ostrich with several
landings) with the `jump` binary, copy their convergence plots and filmstrips to
docs/experiments/ and print the README table (markdown) of what was measured.

    cargo build --release && python3 tools/experiments/paper.py [--seed N] [--reuse] [CASE...]

Each case runs `jump optimize` with its defaults (plus the case's flags) into
runs/paper/<case>; the command is recorded in the table. With --reuse a case whose folder
already holds a finished, uninterrupted run of the same command (the first command line in
its run.json, up to --out, --threads, --force and --quiet and the order of the flags) is not
run again: its files are
copied and its recorded wall time is shown.
"""
import json
import os
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
JUMP = os.path.join(ROOT, "target", "release", "jump")
DOCS = os.path.join(ROOT, "docs", "experiments")

# The ostrich's first measurement point, and so its default, is A.
CASES = [
    ("human", ["human"]),
    ("ostrich-A", ["ostrich"]),
    ("ostrich-B", ["ostrich", "--measure", "B"]),
    ("fish", ["fish"]),
    ("ostrich-A-hops", ["ostrich", "--landings", "3", "--duration", "1.6"]),
]


def reusable(out, args, seed):
    """Whether `out` holds a finished run whose recorded command is `jump optimize ARGS --seed
    SEED` (any --out, --force, --quiet, --threads)."""
    try:
        run = json.load(open(os.path.join(out, "run.json")))
        res = json.load(open(os.path.join(out, "result.json")))
    except (OSError, ValueError):
        return False
    if res.get("interrupted"):
        return False
    cmd = run["sessions"][0]["command"]
    kept, skip = [], False
    for a in cmd[1:]:
        if skip:
            skip = False
            continue
        if a in ("--out", "--threads"):
            skip = True
            continue
        if a in ("--force", "--quiet"):
            continue
        kept.append(a)
    return options(kept) == options(["optimize", *args, "--seed", seed])


def options(argv):
    """The words before the first flag, and the flags with their values in any order."""
    words = []
    while argv and not argv[0].startswith("--"):
        words.append(argv[0])
        argv = argv[1:]
    pairs = sorted(zip(argv[0::2], argv[1::2]))
    return words, pairs


def main(argv):
    seed = "1"
    if "--seed" in argv:
        seed = argv[argv.index("--seed") + 1]
    reuse = "--reuse" in argv
    only = [a for a in argv if not a.startswith("--") and a != seed]
    os.makedirs(DOCS, exist_ok=True)
    rows = []
    for name, args in CASES:
        if only and name not in only:
            continue
        out = os.path.join(ROOT, "runs", "paper", name)
        cmd = [JUMP, "optimize", *args, "--seed", seed, "--out", out, "--force", "--quiet"]
        if reuse and reusable(out, args, seed):
            r = json.load(open(os.path.join(out, "result.json")))
            wall = r["wall_time_s"]
        else:
            t0 = time.time()
            subprocess.run(cmd, check=True, cwd=ROOT)
            wall = time.time() - t0
            r = json.load(open(os.path.join(out, "result.json")))
        first = r["generations"][0]["best"] if r["generations"] else float("nan")
        for f in ("convergence.svg", "filmstrip.svg"):
            shutil.copy(os.path.join(out, f), os.path.join(DOCS, f"{name}-{f}"))
        shutil.copy(os.path.join(out, "result.json"), os.path.join(DOCS, f"{name}-result.json"))
        shown = " ".join(["jump", "optimize", *args, "--seed", seed])
        rows.append((name, r, first, wall, shown))
        print(f"{name}: height {r['height_m']:.3f} m, CoM rise {r['com_rise_m']:.3f} m, "
              f"dip {r['com_dip_m']:.3f} m, {r['evaluations']} evaluations, {wall:.1f} s",
              file=sys.stderr)
    print("| case | height H (m) | CoM rise (m) | CoM dip before takeoff (m) | takeoff (s) | "
          "stop | best of gen 1 -> final objective | evaluations | wall (s) | command |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, r, first, wall, shown in rows:
        t = r["takeoff_time_s"]
        print(f"| {name} | {r['height_m']:.3f} | {r['com_rise_m']:.3f} | {r['com_dip_m']:.3f} | "
              f"{'-' if t is None else f'{t:.3f}'} | {r['stop_reason']} | {first:.3f} -> "
              f"{r['objective']:.3f} | {r['evaluations']} | {wall:.1f} | `{shown}` |")


if __name__ == "__main__":
    main(sys.argv[1:])
