#!/usr/bin/env python3
"""The human-full's trunk muscles in their source model, Hamner, Seth & Delp 2010, as OpenSim
computes them (needs the OpenSim Python package, e.g. $JUMP_OPENSIM_PYTHON).

FullBodyModel_Hamner2010_v2_0.osim (opensim-org/opensim-models,
Models/Hamner/FullBodyModel_Hamner2010_v2_0.osim) is the source of the human-full's ES (its
ercspn_r and ercspn_l) and ABD (intobl and extobl, both sides) in tools/models/make_models.py
(HAMNER, ES_BEHIND, ABD_FRONT, HUMAN_FULL_FIBRE_AT_NEUTRAL). For each right-side muscle this
prints its peak force, optimal fibre length and tendon slack length, and at lumbar_extension
-50, -30, -15, 0, +10 and +20 deg (every other coordinate at its default) its musculotendon
length, its moment arm about lumbar_extension (OpenSim's computeMomentArm, + extension) and the
normalised fibre length a rigid tendon gives it, (length - slack) / L_opt; then the obliques'
moment arm and fibre length at 0 deg weighted by their peak forces.

Usage: PYTHON tools/models/hamner2010_reference.py FullBodyModel_Hamner2010_v2_0.osim
The .osim file is not in this repository (fetch github:opensim-org/opensim-models).
"""

import math
import sys

import opensim as osim

MUSCLES = ("ercspn_r", "intobl_r", "extobl_r")
ANGLES_DEG = (-50, -30, -15, 0, 10, 20)


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    model = osim.Model(argv[1])
    state = model.initSystem()
    lumbar = model.getCoordinateSet().get("lumbar_extension")
    muscles = model.getMuscles()
    at_zero = {}
    for name in MUSCLES:
        mu = muscles.get(name)
        f, lopt, slack = (mu.getMaxIsometricForce(), mu.getOptimalFiberLength(),
                          mu.getTendonSlackLength())
        print(f"{name}: F_max {f:g} N, L_opt {lopt:g} m, L_slack {slack:g} m")
        for a in ANGLES_DEG:
            lumbar.setValue(state, math.radians(a))
            model.realizePosition(state)
            length = mu.getLength(state)
            arm = mu.computeMomentArm(state, lumbar)
            fibre = (length - slack) / lopt
            print(f"  lumbar_extension {a:+4d} deg: length {length:.4f} m, moment arm "
                  f"{100 * arm:+.2f} cm, rigid-tendon fibre {fibre:.3f}")
            if a == 0:
                at_zero[name] = (f, arm, fibre)
    obliques = [at_zero[n] for n in ("intobl_r", "extobl_r")]
    ftot = sum(f for f, _, _ in obliques)
    arm = sum(f * r for f, r, _ in obliques) / ftot
    fibre = sum(f * x for f, _, x in obliques) / ftot
    print(f"obliques at 0 deg, weighted by F_max: moment arm {100 * arm:+.2f} cm, fibre {fibre:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
