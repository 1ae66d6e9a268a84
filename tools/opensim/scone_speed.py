"""One SCONE `.par` replayed by both tools, side by side in one run, several repeats: the wall
time of `jump simulate MODEL --scone-par PAR` (the whole process: the .osim import, SCONE's
initial state, the replay, the run folder's files) and of OpenSim 4.6's replay
(`scone_replay.py`: the whole process, and its integration alone, its `wall_s`), alternating so
that both see the same load. For docs/PERFORMANCE.md.

    scone_speed.py JUMP MODEL.osim FILE.par [--repeats 5]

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
    a = ap.parse_args()
    replay = pathlib.Path(__file__).resolve().parent / "scone_replay.py"
    ours, theirs, integrating = [], [], []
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
            r = json.load(open(os.path.join(out, "result.json")))
            print(
                f"repeat {k + 1}: ours {ours[-1]:.3f} s (score {r['jump_measure']['score']:.2f}), "
                f"OpenSim {theirs[-1]:.3f} s, integrating {integrating[-1]:.3f} s "
                f"(score {o['measure']['score']:.2f}, {o['measure']['end_s']:.3f} s simulated)"
            )
    m = statistics.median
    print(
        f"medians over {a.repeats}: ours {m(ours):.3f} s per replay (whole process), OpenSim "
        f"{m(theirs):.3f} s (whole process), {m(integrating):.3f} s integrating; "
        f"ratio {m(theirs) / m(ours):.1f}x (processes), {m(integrating) / m(ours):.1f}x "
        f"(OpenSim's integration alone against our whole process)"
    )


if __name__ == "__main__":
    main()
