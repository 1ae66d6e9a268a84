#!/usr/bin/env python3
"""One markdown table of every optimisation `tools/validation/run_all.sh OUT` made: for each
run folder OUT/NAME with its analysis OUT/NAME.json (tools/validation/analyze_run.py), the
command, H, the flight (CoM apex minus CoM at takeoff), the takeoff velocity, the CoM dip, the
ankle angle at takeoff, the stop, whether the reported optimum holds at half the time step, the
failed evaluations and the wall time (stdlib only).

    python3 tools/validation/summarize.py /tmp/val3 > table.md
"""

import json
import os
import sys


def fmt(v, f):
    return "-" if v is None else format(v, f)


def row(out, name):
    res = json.load(open(os.path.join(out, name, "result.json")))
    run = json.load(open(os.path.join(out, name, "run.json")))
    path = os.path.join(out, name + ".json")
    a = json.load(open(path)) if os.path.exists(path) else {}
    cmd = run["sessions"][0]["command"]
    kept, skip = [], False
    for w in cmd[1:]:
        if skip:
            skip = False
            continue
        if w in ("--out", "--threads"):
            skip = True
            continue
        if w in ("--quiet", "--force"):
            continue
        kept.append(w.replace(out.rstrip("/") + "/", "OUT/"))
    check = res.get("step_check") or {}
    holds = "-" if not check else ("holds" if check.get("holds") else "moves")
    took_off = res.get("took_off", True)
    flight = a.get("flight_height_m") if took_off else None
    vy = res.get("takeoff_com_vy_m_s") if took_off else None
    ankle = (a.get("joint_angles_takeoff_deg") or {}).get("ankle") if took_off else None
    distance = res.get("distance_m")
    return (f"| {name} | `jump {' '.join(kept)}` | {res['height_m']:.3f} | "
            f"{'no takeoff' if not took_off else fmt(flight, '.3f')} | {fmt(vy, '.2f')} | "
            f"{fmt(res.get('com_dip_m'), '.3f')} | {fmt(ankle, '.0f')} | "
            f"{fmt(distance, '.3f')} | {res['stop_reason']} | {holds} | "
            f"{res.get('failed_evaluations', 0)} | {res.get('wall_time_s', 0):.0f} |")


def main(argv):
    if len(argv) != 1:
        sys.exit("usage: summarize.py OUT (the folder tools/validation/run_all.sh wrote)")
    out = argv[0]
    names = sorted(n for n in os.listdir(out)
                   if os.path.exists(os.path.join(out, n, "result.json"))
                   and os.path.exists(os.path.join(out, n, "run.json")))
    print("| run | command | H (m) | flight (m) | takeoff v (m/s) | CoM dip (m) | ankle at "
          "takeoff (deg) | D (m) | stop | at h/2 | failed | wall (s) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in names:
        print(row(out, n))


if __name__ == "__main__":
    main(sys.argv[1:])
