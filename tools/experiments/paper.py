#!/usr/bin/env python3
"""Reproduce the paper's experiments (human; ostrich A; ostrich B; fish; ostrich with several
landings) and its future work (the human with arms and a spine, human-full; the standing long
jump of both humans) with the `jump` binary, copy their convergence plots and filmstrips (and
the future work's viewers) to docs/experiments/ and print the README tables (markdown) of what
was measured: heights, and the distances of the forward jumps.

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
# The binary: $JUMP_BIN if set (a copy, so that a rebuild during a long run does not change
# it), else target/release/jump.
JUMP = os.environ.get("JUMP_BIN") or os.path.join(ROOT, "target", "release", "jump")
DOCS = os.path.join(ROOT, "docs", "experiments")

# The ostrich's first measurement point, and so its default, is A.
CASES = [
    ("human-calibrated", ["human-calibrated"]),
    ("ostrich-A", ["ostrich"]),
    ("ostrich-B", ["ostrich", "--measure", "B"]),
    ("fish", ["fish"]),
    ("ostrich-A-hops", ["ostrich", "--landings", "3", "--duration", "1.6"]),
    ("human-full", ["human-full"]),
    ("human-distance", ["human-calibrated", "--objective", "distance"]),
    ("human-full-distance", ["human-full", "--objective", "distance"]),
    # The standing long jump with the timing prior and 4x the budget: the default budget from
    # the neutral mean finds only small hops (docs/VALIDATION.md, issue 17).
    ("human-distance-long", ["human-calibrated", "--objective", "distance", "--initial-mean",
                             "relax-then-push", "--generations", "480", "--run-generations", "60"]),
    ("human-full-distance-long", ["human-full", "--objective", "distance", "--initial-mean",
                                  "relax-then-push", "--generations", "480",
                                  "--run-generations", "60"]),
]
# Cases whose viewer.html is copied too: those the README links (its paragraph on the arms
# and the standing long jump), at every VIEWER_EVERY-th frame to keep the repository small.
VIEWERS = {"human-full", "human-distance-long", "human-full-distance-long"}
VIEWER_EVERY = 4
# The viewer's per-frame lists (crates/jump-report/src/export/viewer.rs, ViewerData).
PER_FRAME = ("t", "phase", "body", "nodes", "act", "force", "com", "measure")


def copy_viewer_thinned(src, dst, every=VIEWER_EVERY):
    """Copy the viewer page `src` to `dst` with every `every`-th frame of its data (and the
    first, the last and the first of each phase), so that it plays the same jump in a quarter
    of the size."""
    text = open(src).read()
    start = text.index('id="jump-data">') + len('id="jump-data">')
    end = text.index("</script>", start)
    data = json.loads(text[start:end])
    n = len(data["t"])
    keep = [i for i in range(n)
            if i % every == 0 or i == n - 1 or (i > 0 and data["phase"][i] != data["phase"][i - 1])]
    for key in PER_FRAME:
        if key in data and isinstance(data[key], list) and len(data[key]) == n:
            data[key] = [data[key][i] for i in keep]
    body = json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")
    with open(dst, "w") as f:
        f.write(text[:start] + body + text[end:])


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


def curriculum_stages(out):
    """The result.json of each search of a curriculum run folder, in order ([] for a single
    search)."""
    try:
        cur = json.load(open(os.path.join(out, "curriculum.json")))
    except (OSError, ValueError):
        return []
    return [json.load(open(os.path.join(out, st["dir"], "result.json"))) for st in cur["stages"]]


def options(argv):
    """The words before the first flag, and the flags with their values (None for a flag
    without one, such as --unbounded) in any order."""
    words = []
    while argv and not argv[0].startswith("--"):
        words.append(argv[0])
        argv = argv[1:]
    pairs = []
    i = 0
    while i < len(argv):
        if i + 1 < len(argv) and not argv[i + 1].startswith("--"):
            pairs.append((argv[i], argv[i + 1]))
            i += 2
        else:
            pairs.append((argv[i], None))
            i += 1
    return words, sorted(pairs, key=lambda p: (p[0], p[1] or ""))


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
        reused = reuse and reusable(out, args, seed)
        if reused:
            r = json.load(open(os.path.join(out, "result.json")))
            wall = r["wall_time_s"]
        else:
            t0 = time.time()
            subprocess.run(cmd, check=True, cwd=ROOT)
            wall = time.time() - t0
            r = json.load(open(os.path.join(out, "result.json")))
        first = r["generations"][0]["best"] if r["generations"] else float("nan")
        stages = curriculum_stages(out)
        if stages:
            # A curriculum (the built-in human and human-full): the folder's result.json is its
            # last search's; the row counts every search's evaluations (and, reused, wall
            # time) and starts from the first search's first generation.
            r = dict(r, evaluations=sum(x["evaluations"] for x in stages))
            if reused:
                wall = sum(x["wall_time_s"] for x in stages)
            first = stages[0]["generations"][0]["best"]
        for f in ("convergence.svg", "filmstrip.svg"):
            shutil.copy(os.path.join(out, f), os.path.join(DOCS, f"{name}-{f}"))
        if name in VIEWERS:
            copy_viewer_thinned(os.path.join(out, "viewer.html"),
                                os.path.join(DOCS, f"{name}-viewer.html"))
        shutil.copy(os.path.join(out, "result.json"), os.path.join(DOCS, f"{name}-result.json"))
        shown = " ".join(["jump", "optimize", *args, "--seed", seed])
        rows.append((name, r, first, wall, shown))
        print(f"{name}: height {r['height_m']:.3f} m, CoM rise {r['com_rise_m']:.3f} m, "
              f"dip {r['com_dip_m']:.3f} m, {r['evaluations']} evaluations, {wall:.1f} s",
              file=sys.stderr)
    heights = [row for row in rows if row[1].get("distance_m") is None]
    distances = [row for row in rows if row[1].get("distance_m") is not None]
    if heights:
        print_heights(heights)
    if distances:
        print()
        print_distances(distances)


def print_heights(rows):
    print("| case | flight (m) | takeoff v (m/s) | height H (m) | CoM rise (m) | CoM dip before "
          "takeoff (m) | takeoff (s) | stop | at half the step | best of gen 1 -> final objective "
          "| evaluations | wall (s) | command |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, r, first, wall, shown in rows:
        t = r["takeoff_time_s"]
        took_off = r.get("took_off", t is not None)
        flight = r.get("flight_height_m")
        vy = r.get("takeoff_com_vy_m_s")
        flight_s = "no takeoff" if not took_off or flight is None else f"{flight:.3f}"
        vy_s = "-" if not took_off or vy is None else f"{vy:.2f}"
        print(f"| {name} | {flight_s} | {vy_s} | {r['height_m']:.3f} | {r['com_rise_m']:.3f} | "
              f"{r['com_dip_m']:.3f} | {'-' if t is None else f'{t:.3f}'} | {r['stop_reason']} | "
              f"{half_step(r)} | {first:.3f} -> {r['objective']:.3f} | {r['evaluations']} | "
              f"{wall:.1f} | `{shown}` |")


def print_distances(rows):
    print("| case | D: heel past the toes' start line (m) | falls back (m) | scored (m) | "
          "takeoff speed (m/s) at angle (deg) | takeoff / landing (s) | stop | at half the step "
          "| best of gen 1 -> final objective | wall (s) | command |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, r, first, wall, shown in rows:
        t, land = r["takeoff_time_s"], r.get("landing_time_s")
        speed, angle = r.get("takeoff_speed_m_s"), r.get("takeoff_angle_deg")
        fmt = lambda x, f: "-" if x is None else format(x, f)  # noqa: E731
        # What the objective counted (D less the fall back, bounded after a fall or without a
        # flight); older result.json files lack it.
        scored = r.get("scored_m", r["distance_m"] - r["fall_back_m"])
        print(f"| {name} | {r['distance_m']:.3f} | {r['fall_back_m']:.3f} | {scored:.3f} | "
              f"{fmt(speed, '.2f')} at {fmt(angle, '.1f')} | {fmt(t, '.3f')} / "
              f"{fmt(land, '.3f')} | {r['stop_reason']} | {half_step(r)} | "
              f"{first:+.3f} -> {r['objective']:+.3f} | {wall:.1f} | `{shown}` |")


def half_step(r):
    """Whether the reported optimum holds at half the time step, or how far it moves."""
    check = r.get("step_check")
    if not check:
        return "-"
    if check["holds"]:
        return "holds"
    # None held: the chosen one is the best by fitness, the first checked.
    c = check["checked"][0]
    if c["half_step_score_m"] is None:
        return "does not hold"
    return f"moves {1000 * abs(c['half_step_score_m'] - c['score_m']):.0f} mm"



if __name__ == "__main__":
    main(sys.argv[1:])
