#!/usr/bin/env python3
"""The human's leg muscles in their source model, SCONE's Human0914, as OpenSim computes them
(needs the OpenSim Python package, e.g. /work/opensim-venv/bin/python or $JUMP_OPENSIM_PYTHON).

Human0914.osim (opensim-org/SCONE, scenarios/Tutorials/data/Human0914.osim, CC BY 3.0; the
model of SCONE's standing-high-jump tutorial, derived from Delp et al. 1990 and gait2392) is the
source of every leg muscle of models/human-calibrated.json (HUMAN0914 in make_models.py). For each
right-leg muscle this writes, as CSV, its musculotendon length and its moment arms about
hip_flexion_r, knee_angle_r and ankle_angle_r (OpenSim's computeMomentArm: -dL/dq about the
coordinate) on a grid over the joints it crosses and the jumping range of each (hip flexion
0-110 deg, knee flexion 0-120 deg, ankle -30 (plantarflexion) to +40 deg (dorsiflexion), 10 deg
steps), every other coordinate 0 (pelvis level, the other joints straight). The angles are
in the source's convention: hip flexion, knee flexion and ankle dorsiflexion positive in degrees
(OpenSim's knee coordinate is minus the flexion, so a knee extensor's moment arm about it is
positive). make_models.py --fit-paths fits this model's path points to this table and
make_models.py --path-table writes docs/validation/human_paths.csv (ours beside it).

Usage: PYTHON tools/models/human0914_reference.py Human0914.osim OUT.csv
The .osim file is not in this repository (fetch github:opensim-org/SCONE).
"""

import csv
import itertools
import math
import sys

import opensim as osim

# muscle: the joints it crosses (the others' moment arms are 0 in the source)
MUSCLES = {"hamstrings_r": ("hip", "knee"), "glut_max_r": ("hip",), "iliopsoas_r": ("hip",),
           "vasti_r": ("knee",), "gastroc_r": ("knee", "ankle"), "soleus_r": ("ankle",),
           "tib_ant_r": ("ankle",)}
# joint: (coordinate, angles in the source's convention, deg, coordinate value per degree)
SWEEPS = {"hip": ("hip_flexion_r", range(0, 111, 10), 1.0),
          "knee": ("knee_angle_r", range(0, 121, 10), -1.0),
          "ankle": ("ankle_angle_r", range(-30, 41, 10), 1.0)}
JOINTS = ("hip", "knee", "ankle")


def rows(model):
    """(muscle, F_max, hip, knee, ankle deg, length, r_hip, r_knee, r_ankle) for every grid
    point of every muscle."""
    state = model.initSystem()
    coords = model.getCoordinateSet()
    for name, crossed in MUSCLES.items():
        mu = model.getMuscles().get(name)
        grids = [SWEEPS[j][1] if j in crossed else (0,) for j in JOINTS]
        for angles in itertools.product(*grids):
            for i in range(coords.getSize()):
                coords.get(i).setValue(state, 0.0, False)
            for j, a in zip(JOINTS, angles):
                coords.get(SWEEPS[j][0]).setValue(state, SWEEPS[j][2] * math.radians(a), False)
            model.realizePosition(state)
            r = [mu.computeMomentArm(state, coords.get(SWEEPS[j][0])) for j in JOINTS]
            yield [name, mu.getMaxIsometricForce(), *angles, f"{mu.getLength(state):.5f}",
                   *(f"{x:.5f}" for x in r)]


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    with open(argv[2], "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["muscle", "max_force_n", "hip_flexion_deg", "knee_flexion_deg",
                    "ankle_dorsiflexion_deg", "length_m", "moment_arm_hip_flexion_r_m",
                    "moment_arm_knee_angle_r_m", "moment_arm_ankle_angle_r_m"])
        for row in rows(osim.Model(argv[1])):
            w.writerow(row)
    print("wrote", argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
