#!/usr/bin/env python3
"""The human's leg muscles in their source model, as OpenSim computes them (needs the OpenSim
Python package, e.g. /work/opensim-venv/bin/python or $JUMP_OPENSIM_PYTHON).

For gait10dof18musc.osim (opensim-org/opensim-models, Models/Gait10dof18musc; the source of
every leg muscle of models/human.json, see GAIT10 in make_models.py) it writes, as CSV, every
right-leg muscle's musculotendon length and its moment arm about the hip, knee and ankle, one
joint at a time in 10 deg steps from the default pose (every coordinate 0): hip flexion 0-120
deg, knee flexion 0-120 deg, ankle -30 (plantarflexion) to +40 deg (dorsiflexion). The
angles are in the source's convention (hip flexion, knee flexion and ankle dorsiflexion
positive; OpenSim's knee coordinate is negative in flexion, its moment arms are about the
coordinate, so a knee extensor's is positive). GAIT10's lengths at the default pose and
G10_VAS_KNEE_MOMENT_ARM come from this table; with a second model (Rajagopal2016.osim) it also
writes that model's gluteus maximus hip moment arms (RAJAGOPAL_GMAX_HIP_MOMENT_ARM is their
force-weighted mean).

Usage: PYTHON tools/models/opensim_reference.py gait10dof18musc.osim OUT.csv [Rajagopal2016.osim]
The .osim files are not in this repository (fetch github:opensim-org/opensim-models).
"""

import csv
import math
import sys

import opensim as osim

MUSCLES = ["soleus_r", "gastroc_r", "tib_ant_r", "vasti_r", "rect_fem_r", "hamstrings_r",
           "bifemsh_r", "glut_max_r", "iliopsoas_r"]
SWEEPS = {"hip": ("hip_flexion_r", range(0, 121, 10), 1.0),
          "knee": ("knee_angle_r", range(0, 121, 10), -1.0),
          "ankle": ("ankle_angle_r", range(-30, 41, 10), 1.0)}
RAJAGOPAL_GMAX = ["glmax1_r", "glmax2_r", "glmax3_r"]


def sweep(model, names, joints, writer, label):
    state = model.initSystem()
    coords = model.getCoordinateSet()
    for name in names:
        mu = model.getMuscles().get(name)
        for joint in joints:
            cname, angles, sign = SWEEPS[joint]
            for a in angles:
                for i in range(coords.getSize()):
                    coords.get(i).setValue(state, coords.get(i).getDefaultValue(), False)
                coords.get(cname).setValue(state, sign * math.radians(a), False)
                model.realizePosition(state)
                r = mu.computeMomentArm(state, coords.get(cname))
                writer.writerow([label, name, mu.getMaxIsometricForce(), joint, a,
                                 f"{mu.getLength(state):.5f}", f"{r:.5f}"])


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    with open(argv[2], "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["model", "muscle", "max_force_n", "joint", "angle_deg", "length_m",
                    "moment_arm_m"])
        sweep(osim.Model(argv[1]), MUSCLES, ("hip", "knee", "ankle"), w, "gait10dof18musc")
        if len(argv) > 3:
            sweep(osim.Model(argv[3]), RAJAGOPAL_GMAX, ("hip",), w, "Rajagopal2016")
    print("wrote", argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
