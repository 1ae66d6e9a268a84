"""One SCONE `.par` replayed by both tools, side by side in one run, several repeats: the wall
time of `jump simulate MODEL --scone-par PAR` (the whole process: the .osim import, SCONE's
initial state, the replay, the run folder's files) and of OpenSim 4.6's replay
(`scone_replay.py`: the whole process, and its integration alone, its `wall_s`), alternating so
that both see the same load. For docs/PERFORMANCE.md.

    scone_speed.py JUMP MODEL.osim FILE.par [--repeats 5] [--jump-python PY]

With --jump-python (a Python with our `jump` package) each repeat also times the rollout alone
in-process: `jump.Model.simulate` of the same `.par` (SCONE's controls, initial state and
measure; it records every state, so it is an upper bound of an optimiser's evaluation).

Prints one line per repeat and the medians, and the scores both tools reached. Run it with a
Python that has `opensim` (4.6).
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("jump")
    ap.add_argument("model")
    ap.add_argument("par")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--jump-python")
    a = ap.parse_args()
    replay = pathlib.Path(__file__).resolve().parent / "scone_replay.py"
    ours, theirs, integrating, simulated, rollout = [], [], [], [], []
    in_process = (
        "import json, sys, time, warnings\n"
        "import numpy as np, jump\n"
        "warnings.simplefilter('ignore')\n"
        "m = jump.Model.load(sys.argv[1])\n"
        "v = {l.split()[0]: float(l.split()[1]) for l in open(sys.argv[2]) if len(l.split()) >= 2}\n"
        "side = lambda n: n[:-2] if n[-2:] in ('_r', '_l') else n\n"
        "p = np.array([[v.get(n + '.' + k, v.get(side(n) + '.' + k)) for k in ('Y0', 'DT0', 'Y1')] for n in m.muscles])\n"
        "t0 = time.perf_counter()\n"
        "s = m.simulate(p, controls='piecewise-constant:2', initial_state='scone', objective='peak-com')\n"
        "print(json.dumps({'wall': time.perf_counter() - t0, 'simulated': float(s.time[-1]), 'steps': len(s)}))\n"
    )
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(a.repeats):
            out = os.path.join(tmp, "ours")
            t0 = time.perf_counter()
            subprocess.run(
                [a.jump, "simulate", a.model, "--scone-par", a.par, "--out", out, "--force"],
                check=True,
                capture_output=True,
            )
            ours.append(time.perf_counter() - t0)
            os_json = os.path.join(tmp, "opensim.json")
            t0 = time.perf_counter()
            subprocess.run([sys.executable, str(replay), a.model, a.par, os_json], check=True, capture_output=True)
            theirs.append(time.perf_counter() - t0)
            o = json.load(open(os_json))
            integrating.append(o["wall_s"])
            simulated.append(o["measure"]["end_s"])
            r = json.load(open(os.path.join(out, "result.json")))
            if a.jump_python:
                o2 = subprocess.run(
                    [a.jump_python, "-c", in_process, a.model, a.par], check=True, capture_output=True, text=True
                )
                rollout.append(json.loads(o2.stdout.strip().splitlines()[-1]))
                print(
                    f"  rollout in-process {rollout[-1]['wall']:.4f} s for {rollout[-1]['simulated']:.3f} s "
                    f"simulated ({rollout[-1]['steps']} steps)"
                )
            print(
                f"repeat {k + 1}: ours {ours[-1]:.3f} s (score {r['jump_measure']['score']:.2f}), "
                f"OpenSim {theirs[-1]:.3f} s, integrating {integrating[-1]:.3f} s "
                f"(score {o['measure']['score']:.2f}, {o['measure']['end_s']:.3f} s simulated)"
            )
    m = statistics.median
    if rollout:
        w = m([x["wall"] for x in rollout])
        per_s = m([x["wall"] / x["simulated"] for x in rollout])
        their_per_s = m([i / t for i, t in zip(integrating, simulated)])
        print(
            f"rollout in-process: median {w:.4f} s, {per_s:.4f} s per simulated second; OpenSim's "
            f"integration {their_per_s:.3f} s per simulated second: {their_per_s / per_s:.0f}x"
        )
    print(
        f"medians over {a.repeats}: ours {m(ours):.3f} s per replay (whole process), OpenSim "
        f"{m(theirs):.3f} s (whole process), {m(integrating):.3f} s integrating; "
        f"ratio {m(theirs) / m(ours):.1f}x (processes), {m(integrating) / m(ours):.1f}x "
        f"(OpenSim's integration alone against our whole process)"
    )


if __name__ == "__main__":
    main()
