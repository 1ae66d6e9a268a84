#!/usr/bin/env python3
"""Biomechanical summary of a `jump optimize` / `jump simulate` run folder (stdlib only).

Reads RUN/result.json, RUN/run.json (the model copy: joints and bodies) and RUN/trajectory.csv
and prints, as JSON on stdout:

* standing CoM height (first row), CoM rise (max CoM y - standing), CoM dip (min CoM y before
  takeoff - standing);
* takeoff: the first row whose phase is `flight` (the rollout's own definition: feet off the
  ground and the CoM rising); CoM height and the CoM vertical velocity there (result.json's
  takeoff_com_vy_m_s), and the ballistic flight height v^2 / 2g it implies;
* flight height: CoM apex after takeoff minus CoM at takeoff (measured from trajectory.csv);
* joint angles at takeoff and at the lowest CoM: angle(child) - angle(parent) from the body
  angles (for the human: ankle - 90 deg = plantarflexion, knee = flexion, -hip = hip flexion);
* muscle onsets (result.json onsets_s: first time the activation exceeds 0.5) in time order;
* every body's world angle at the apex of the measurement point (the last row, or the row
  whose phase is `apex`), e.g. the ostrich trunk's tilt;
* touchdowns / takeoffs seen in the phase column (hops with --landings N).

Usage: python3 tools/validation/analyze_run.py [--model MODEL.json] RUN_DIR [RUN_DIR ...]
(--model for `jump simulate` folders, which have no run.json)
"""

import csv
import json
import math
import os
import sys

G = 9.81
DEG = 180.0 / math.pi


def analyze(run, model_path=None):
    with open(os.path.join(run, "result.json")) as f:
        res = json.load(f)
    if os.path.exists(os.path.join(run, "run.json")):
        with open(os.path.join(run, "run.json")) as f:
            model = json.load(f)["model"]
    else:  # a `jump simulate` folder has no run.json: pass the model with --model
        if model_path is None:
            raise SystemExit(f"{run} has no run.json; give the model with --model PATH")
        with open(model_path) as f:
            model = json.load(f)
    with open(os.path.join(run, "trajectory.csv")) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_s"]) for r in rows]
    cy = [float(r["com_y_m"]) for r in rows]
    my = [float(r["measure_y_m"]) for r in rows]
    phase = [r["phase"] for r in rows]
    bodies = [b["name"] for b in model["bodies"]]

    def angle(i, b):
        return float(rows[i][f"{b}_angle_rad"])

    def joints_at(i):
        return {
            j["name"]: round((angle(i, j["child"]) - angle(i, j["parent"])) * DEG, 2)
            for j in model.get("joints", [])
        }

    # The run folder's name, not its path: the path is that of the machine that made it.
    out = {"run": os.path.basename(os.path.normpath(run)), "model": res["model"], "measure": res["measure"], "seed": res["seed"]}
    out["height_m"] = res["height_m"]
    out["objective"] = res["objective"]
    out["activation_cost"] = res["activation_cost"]
    out["stop_reason"] = res["stop_reason"]
    out["evaluations"] = res["evaluations"]
    out["com_standing_m"] = cy[0]
    out["com_rise_m"] = max(cy) - cy[0]
    i_to = next((i for i, p in enumerate(phase) if p == "flight"), None)
    i_low = min(range(len(cy) if i_to is None else i_to + 1), key=lambda i: cy[i])
    out["com_dip_m"] = cy[i_low] - cy[0]
    out["t_lowest_com_s"] = t[i_low]
    out["joint_angles_lowest_deg"] = joints_at(i_low)
    if i_to is not None:
        vy = res.get("takeoff_com_vy_m_s")
        out["takeoff_time_s"] = t[i_to]
        out["takeoff_com_y_m"] = cy[i_to]
        out["takeoff_com_above_standing_m"] = cy[i_to] - cy[0]
        out["takeoff_com_vy_m_s"] = vy
        # the CoM vertical velocity from the trajectory (central difference at takeoff)
        if 0 < i_to < len(rows) - 1:
            out["takeoff_com_vy_fd_m_s"] = (cy[i_to + 1] - cy[i_to - 1]) / (t[i_to + 1] - t[i_to - 1])
        i_apex_com = max(range(i_to, len(cy)), key=lambda i: cy[i])
        out["flight_height_m"] = cy[i_apex_com] - cy[i_to]
        out["com_apex_time_s"] = t[i_apex_com]
        if vy is not None:
            out["ballistic_flight_height_m"] = vy * vy / (2 * G)
        out["joint_angles_takeoff_deg"] = joints_at(i_to)
        out["body_angles_takeoff_deg"] = {b: round(angle(i_to, b) * DEG, 2) for b in bodies}
    i_apex = next((i for i, p in enumerate(phase) if p == "apex"), len(rows) - 1)
    # with several landings the scored apex is the highest measure point
    i_top = max(range(len(my)), key=lambda i: my[i])
    out["body_angles_at_top_deg"] = {b: round(angle(i_top, b) * DEG, 2) for b in bodies}
    out["top_time_s"] = t[i_top]
    out["first_apex_time_s"] = t[i_apex]
    out["body_angles_first_apex_deg"] = {b: round(angle(i_apex, b) * DEG, 2) for b in bodies}
    on = res.get("onsets_s") or {}
    out["onsets_order"] = [
        f"{k}@{v:.3f}" for k, v in sorted(((k, v) for k, v in on.items() if v is not None),
                                           key=lambda kv: kv[1])
    ] + [f"{k}@never" for k, v in on.items() if v is None]
    # peak activation per muscle and the time of the peak (before takeoff)
    muscles = [m["name"] for m in model.get("muscles", [])]
    end = len(rows) if i_to is None else i_to + 1
    peaks = {}
    for m in muscles:
        a = [float(rows[i][f"act_{m}"]) for i in range(end)]
        k = max(range(len(a)), key=lambda i: a[i])
        peaks[m] = f"{a[k]:.2f}@{t[k]:.3f}"
    out["peak_activation_before_takeoff"] = peaks
    # hops: count phase transitions
    flights = sum(1 for i in range(1, len(phase)) if phase[i] == "flight" and phase[i - 1] != "flight"
                  and phase[i - 1] != "apex")
    out["landings_seen"] = phase.count("landing")
    out["flight_phases"] = flights
    # per-flight apex heights of the measurement point
    hops = []
    cur = None
    for i, p in enumerate(phase):
        if p in ("flight", "apex", "descent"):
            cur = max(cur, my[i]) if cur is not None else my[i]
        elif cur is not None:
            hops.append(round(cur, 4))
            cur = None
    if cur is not None:
        hops.append(round(cur, 4))
    out["measure_max_per_flight_m"] = hops
    out["measure_standing_m"] = my[0]
    return out


def main():
    args = sys.argv[1:]
    model = None
    if "--model" in args:
        i = args.index("--model")
        model = args[i + 1]
        del args[i:i + 2]
    if not args:
        print(__doc__)
        sys.exit(2)
    for r in args:
        print(json.dumps(analyze(r, model), indent=1))


if __name__ == "__main__":
    main()
