#!/usr/bin/env python3
"""Write the model variants used by docs/VALIDATION.md (stdlib only).

From models/human-calibrated.json it writes, into OUT_DIR (default /tmp):

* val_human_massless.json  every muscle's `mass` set to 0 (massless strands, row 5);
* val_human_lightmass.json every muscle's `mass` multiplied by 0.1 (row 5);
* val_human_squat.json     the human posed in a static squat for the squat-jump comparison
                           (row 3b): ankle 60 deg (30 deg dorsiflexion), knee 95 deg flexion, hip
                           110 deg flexion, trunk 45 deg above horizontal; the body CoM is over
                           the mid-foot (x = +0.034 m, the foot spans -0.045..+0.165 m) and
                           0.34 m below the upright CoM (checked with tools/models/check_models.py).

Usage: python3 tools/validation/make_variants.py [OUT_DIR [BASE_MODEL]]  (BASE_MODEL defaults to
models/human-calibrated.json)
"""

import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# The static squat of the squat-jump comparison: each body's angle, deg (foot flat, shank at
# 60 deg = 30 deg dorsiflexion, knee 95 deg and hip 110 deg of flexion, trunk 45 deg above
# horizontal). tools/experiments/cmj_curriculum.py poses its stages between it and the model's.
SQUAT_ANGLES_DEG = {"foot": 0.0, "shank": 60.0, "thigh": 155.0, "trunk": 45.0}
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "/tmp"
    base_path = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "models", "human-calibrated.json")
    with open(base_path) as f:
        base = json.load(f)
    # The variants are for single searches from their own start pose: a curriculum (which
    # `jump optimize` would otherwise run, from poses relative to the squat) is left out.
    base.pop("curriculum", None)
    name = os.path.basename(base_path)

    m = json.loads(json.dumps(base))
    for mu in m["muscles"]:
        mu["mass"] = 0.0
    m["source"] = (name + " with every muscle mass set to 0 (massless strands), for "
                   "docs/VALIDATION.md row 5. " + base["source"])
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "val_human_massless.json"), "w") as f:
        json.dump(m, f, indent=1)

    m = json.loads(json.dumps(base))
    for mu in m["muscles"]:
        mu["mass"] = round(mu["mass"] * 0.1, 6)
    m["source"] = (name + " with every muscle mass x 0.1, for docs/VALIDATION.md row 5. "
                   + base["source"])
    with open(os.path.join(out, "val_human_lightmass.json"), "w") as f:
        json.dump(m, f, indent=1)

    m = json.loads(json.dumps(base))
    for b in m["bodies"]:
        b["angle"] = round(math.radians(SQUAT_ANGLES_DEG[b["name"]]), 6)
    m["source"] = (name + " posed in a static squat (ankle 60 deg = 30 deg dorsiflexion, knee "
                   "95 deg, hip 110 deg flexion, trunk 45 deg from horizontal; CoM over the "
                   "mid-foot, 0.34 m below standing) for the squat-jump comparison of "
                   "docs/VALIDATION.md. " + base["source"])
    with open(os.path.join(out, "val_human_squat.json"), "w") as f:
        json.dump(m, f, indent=1)
    print(f"wrote {out}/val_human_massless.json, val_human_lightmass.json, val_human_squat.json")


if __name__ == "__main__":
    main()
