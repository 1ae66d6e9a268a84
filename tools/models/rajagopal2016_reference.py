#!/usr/bin/env python3
"""The human's leg muscle groups in their source model, Rajagopal et al. 2016, as OpenSim
computes them (needs the OpenSim Python package, e.g. $JUMP_OPENSIM_PYTHON).

Rajagopal2016.osim (opensim-org/opensim-models, Models/Rajagopal/Rajagopal2016.osim: Rajagopal,
Dembia, DeMers, Delp, Hicks and Delp 2016, "Full-body musculoskeletal model for muscle-driven
simulation of human gait", IEEE Trans Biomed Eng 63:2068, with fiber_damping 0.1) is the source
of every leg muscle of models/human-calibrated.json (RAJAGOPAL in make_models.py). This model lumps the
source's right-leg muscles into the groups of a planar jumper (GROUPS below: the three vasti
are VAS, the three gluteus maximus bundles GMAX, ...). For each group this writes, as CSV, the
group's musculotendon length and moment arms about hip_flexion_r, knee_angle_r and
ankle_angle_r, each the mean of its members' weighted by their peak isometric force (so that
F_max times the group's moment arm is the sum of its members' moments when they pull alike),
on a grid over the joints the group crosses and the jumping range of each (hip flexion 0-110
deg, knee flexion 0-120 deg, ankle -30 (plantarflexion) to +30 deg (dorsiflexion, the
source's limit), 10 deg steps), every other coordinate 0. OpenSim's moment arm is -dL/dq about the coordinate
(computeMomentArm, with the patella's coupler constraint enforced). In Rajagopal 2016 the knee
coordinate is the flexion itself (knee_angle_r > 0 flexed), so the file's knee moment arms are
turned to the convention of tools/models/fit_paths.py (Human0914's: about minus the flexion,
a knee extensor's moment arm positive).

It also writes each member's parameters (F_max, L_opt, L_slack, pennation, rigid tendon) to
OUT.members.csv, from which make_models.py takes the groups' parameters.

Usage: PYTHON tools/models/rajagopal2016_reference.py Rajagopal2016.osim OUT.csv
The .osim file is not in this repository (fetch github:opensim-org/opensim-models).
"""

import csv
import itertools
import math
import sys

import opensim as osim

# group: (members, joints crossed)
GROUPS = {
    "GMAX": (("glmax1_r", "glmax2_r", "glmax3_r"), ("hip",)),
    "HAMS": (("bflh_r", "semimem_r", "semiten_r"), ("hip", "knee")),
    "ILPSO": (("iliacus_r", "psoas_r"), ("hip",)),
    "RF": (("recfem_r",), ("hip", "knee")),
    "VAS": (("vaslat_r", "vasmed_r", "vasint_r"), ("knee",)),
    "GAS": (("gasmed_r", "gaslat_r"), ("knee", "ankle")),
    "SOL": (("soleus_r",), ("ankle",)),
    "TA": (("tibant_r",), ("ankle",)),
}
# joint: (coordinate, angles in fit_paths' convention, deg, coordinate value per degree,
# sign that turns OpenSim's moment arm about the coordinate into fit_paths' convention)
SWEEPS = {"hip": ("hip_flexion_r", range(0, 111, 10), 1.0, 1.0),
          "knee": ("knee_angle_r", range(0, 121, 10), 1.0, -1.0),
          "ankle": ("ankle_angle_r", range(-30, 31, 10), 1.0, 1.0)}
JOINTS = ("hip", "knee", "ankle")


def group_label(members):
    return "+".join(members)


def rows(model):
    """(group label, F_max sum, hip, knee, ankle deg, length, r_hip, r_knee, r_ankle) for every
    grid point of every group."""
    state = model.initSystem()
    coords = model.getCoordinateSet()
    muscles = model.getMuscles()
    for _, (members, crossed) in GROUPS.items():
        ms = [muscles.get(n) for n in members]
        fs = [m.getMaxIsometricForce() for m in ms]
        ftot = sum(fs)
        grids = [SWEEPS[j][1] if j in crossed else (0,) for j in JOINTS]
        for angles in itertools.product(*grids):
            for i in range(coords.getSize()):
                c = coords.get(i)
                if not c.isDependent(state):
                    c.setValue(state, 0.0, False)
            for j, a in zip(JOINTS, angles):
                coords.get(SWEEPS[j][0]).setValue(state, SWEEPS[j][2] * math.radians(a), False)
            model.assemble(state)
            model.realizePosition(state)
            length = sum(f * m.getLength(state) for f, m in zip(fs, ms)) / ftot
            r = [SWEEPS[j][3] * sum(f * m.computeMomentArm(state, coords.get(SWEEPS[j][0]))
                                    for f, m in zip(fs, ms)) / ftot for j in JOINTS]
            yield [group_label(members), f"{ftot:.4f}", *angles, f"{length:.5f}",
                   *(f"{x:.5f}" for x in r)]


SHAPE = ("min_norm_active_fiber_length", "transition_norm_fiber_length",
         "max_norm_active_fiber_length", "shallow_ascending_slope", "strain_at_zero_force",
         "strain_at_one_norm_force", "stiffness_at_low_force", "stiffness_at_one_norm_force",
         "curviness")


def curve_shape(m):
    """The muscle's active and passive force-length curve properties, as OpenSim uses them
    (the passive curve's fitted values where the file leaves them out)."""
    a = m.getActiveForceLengthCurve()
    p = m.getFiberForceLengthCurve()
    return [f"{x:.12g}" for x in (
        a.getMinActiveFiberLength(), a.getTransitionFiberLength(),
        a.getMaxActiveFiberLength(), a.getShallowAscendingSlope(),
        p.getStrainAtZeroForce(), p.getStrainAtOneNormForce(), p.getStiffnessAtLowForceInUse(),
        p.getStiffnessAtOneNormForceInUse(), p.getCurvinessInUse())]


def member_rows(model):
    muscles = model.getMuscles()
    for group, (members, _) in GROUPS.items():
        for n in members:
            m = osim.Millard2012EquilibriumMuscle.safeDownCast(muscles.get(n))
            yield [group, n, f"{m.getMaxIsometricForce():.6f}", f"{m.getOptimalFiberLength():.6f}",
                   f"{m.getTendonSlackLength():.6f}", f"{m.getPennationAngleAtOptimalFiberLength():.6f}",
                   "true" if m.get_ignore_tendon_compliance() else "false",
                   f"{m.getMaxContractionVelocity():g}", f"{m.get_activation_time_constant():g}",
                   f"{m.get_deactivation_time_constant():g}", *curve_shape(m)]


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    model = osim.Model(argv[1])
    with open(argv[2], "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["muscle", "max_force_n", "hip_flexion_deg", "knee_flexion_deg",
                    "ankle_dorsiflexion_deg", "length_m", "moment_arm_hip_flexion_r_m",
                    "moment_arm_knee_angle_r_m", "moment_arm_ankle_angle_r_m"])
        for row in rows(model):
            w.writerow(row)
    members = argv[2].rsplit(".csv", 1)[0] + ".members.csv"
    with open(members, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["group", "muscle", "max_force_n", "optimal_fiber_length_m",
                    "tendon_slack_length_m", "pennation_rad", "rigid_tendon",
                    "max_contraction_velocity_lopt_per_s", "activation_s", "deactivation_s",
                    *SHAPE])
        for row in member_rows(model):
            w.writerow(row)
    print("wrote", argv[2], "and", members)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
