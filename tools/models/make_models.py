#!/usr/bin/env python3
"""Writes models/human.json (Rajagopal 2016's muscles), models/human-calibrated.json, models/ostrich.json,
models/fish.json and the other humans (stdlib only).

The model files are the product; this script is how they were made, so that attachment points
can be retuned and the files regenerated. Every tendon slack length is fitted to this simplified
geometry: slack = (initial musculotendon path length) - (target initial l~) * L_opt, so the
initial normalised fibre length is the stated target; the literature slack length is quoted in
each muscle's `source` for comparison. Check the result with check_models.py.

Usage:  python3 tools/models/make_models.py          (writes into models/)
        python3 tools/models/make_models.py --check  (exit 1 if a model file differs)
        python3 tools/models/make_models.py --fit-paths   (fits human-h0914's paths to
            docs/validation/human0914_paths.csv and prints H0914_FITTED; a few minutes)
        python3 tools/models/make_models.py --path-table  (writes docs/validation/
            human_paths.csv and .svg: human-h0914's paths beside OpenSim's Human0914)
"""

import csv
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True
from check_models import Model, norm, sub  # noqa: E402

PI2 = math.pi / 2
DEG = math.pi / 180


def r4(x):
    return round(x, 4)


def r6(x):
    return round(x, 6)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1]


def box_inertia(m, size):
    return m * (size[0] ** 2 + size[1] ** 2) / 12.0


def node(body, point, kind="attached"):
    n = {"body": body, "point": [r4(point[0]), r4(point[1])]}
    if kind != "attached":
        n["kind"] = kind
    return n


# Normalised fibre-length range the functional range of motion is mapped to: MuJoCo's default
# muscle `range` (0.75, 1.05), i.e. the longest length sits just past the optimum and the
# shortest at half force on the ascending limb.
L_RANGE = (0.75, 1.05)


def functional_path_lengths(spec, poses):
    """(muscle, path lengths) for every muscle: at the initial pose first, then at the named
    reference poses of check_models and at the extra `poses`."""
    from check_models import ANNOTATIONS
    model = Model(spec)
    named = ANNOTATIONS[spec["name"]]["poses"]
    for m in spec["muscles"]:
        lengths = [model.path_length(model.pose0, m)]
        lengths += [model.length_at(q, m) for q in named.values()]
        lengths += [model.length_at(extra, m) for extra in poses]
        yield m, lengths


def finish_functional(spec, poses):
    """Fit every muscle's effective optimal length and slack length to its excursion over the
    functional range of motion (the initial pose plus the named poses of check_models).

    With the simulator's rigid tendon, the whole musculotendon excursion goes to the fibres, so
    short literature fibre lengths would swing l~ far outside the force-producing range between a
    squat and takeoff (a real compliant tendon takes up much of it). The effective optimal
    length is max(literature L_opt, excursion / (1.05 - 0.75)) and the slack length maps the
    longest length to l~ = 1.05, as MuJoCo's default muscle length range does."""
    for m, lengths in functional_path_lengths(spec, poses):
        lo, hi = min(lengths), max(lengths)
        lit = m["optimal_length"]
        lopt = max(lit, (hi - lo) / (L_RANGE[1] - L_RANGE[0]))
        m["optimal_length"] = r4(lopt)
        # Keep the absolute maximum shortening speed of the literature fibres (10 L_opt/s of
        # the real fibre length): max_velocity is in effective optimal lengths per second.
        m["max_velocity"] = r4(10.0 * lit / m["optimal_length"])
        m["slack_length"] = r4(hi - L_RANGE[1] * lopt)
        L0 = lengths[0]
        l0 = (L0 - m["slack_length"]) / m["optimal_length"]
        m["source"] = (m["source"].replace("{L0}", f"{L0:.3f}").replace("{lt}", f"{l0:.2f}")
                       + f" Fitted for the rigid tendon: path length {lo:.3f}-{hi:.3f} m over the "
                       f"functional range (initial pose and the reference poses of "
                       f"tools/models/check_models.py) mapped to l~ in {L_RANGE} as MuJoCo's "
                       f"default muscle range does: effective L_opt = max({lit}, excursion/0.3) = "
                       f"{m['optimal_length']} m, slack {m['slack_length']} m (initial l~ {l0:.2f}); "
                       f"max_velocity {m['max_velocity']} L_opt/s keeps the literature fibres' "
                       f"10 L_opt/s ({10 * lit:.2f} m/s).")
    return spec


# mass_once takes at most this share of a segment's table inertia for the strands on it.
INERTIA_TAKEN_AT_MOST = 0.5


def mass_once(spec):
    """Take every strand's mass out of the segments it spans, so that bodies plus strands weigh
    what the segment tables say (their segment masses and inertias include the muscles).

    A strand's mass is spread along its rest length (as the simulator spreads it). A segment that
    stays on one body (both nodes on it) is a uniform rod from node to node: its mass and its
    second moment about the body's centre, (m/3)(|r_j|^2 + r_j.r_k + |r_k|^2), come off that
    body. A segment that crosses a joint is taken off its two bodies in proportion to their
    masses (the bellies sit on the heavy proximal segments, the light distal ones carry
    tendon), each part as a point mass w m at the node's point, w m |r|^2. The body's
    centre of mass is left where the table puts it (the strands' material lies close to the
    bones' axes; the shift is below 1 cm for every built-in segment)."""
    model = Model(spec)
    bodies = {b["name"]: b for b in spec["bodies"]}
    removed = {b["name"]: [0.0, 0.0] for b in spec["bodies"]}
    for m in spec["muscles"]:
        nodes = m["nodes"]
        pts = [model.world(model.pose0, n["body"], n["point"]) for n in nodes]
        seg = [norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1)]
        total = sum(seg)
        for i, ds in enumerate(seg):
            ms = m["mass"] * ds / total
            a, b = nodes[i], nodes[i + 1]
            ra, rb = a["point"], b["point"]
            if a["body"] == b["body"]:
                i_rod = ms / 3.0 * (dot(ra, ra) + dot(ra, rb) + dot(rb, rb))
                removed[a["body"]][0] += ms
                removed[a["body"]][1] += i_rod
            else:
                ma, mb = bodies[a["body"]]["mass"], bodies[b["body"]]["mass"]
                for n, r, w in ((a, ra, ma / (ma + mb)), (b, rb, mb / (ma + mb))):
                    removed[n["body"]][0] += w * ms
                    removed[n["body"]][1] += w * ms * dot(r, r)
    for name, (dm, di) in removed.items():
        b = bodies[name]
        if dm == 0.0:
            continue
        m0, i0 = b["mass"], b["inertia"]
        if dm >= 0.5 * m0:
            raise ValueError(f"body {name}: its strands ({dm:.3f} kg) weigh half the segment "
                             f"({m0} kg) or more")
        b["mass"] = r6(m0 - dm)
        note = ""
        if di > INERTIA_TAKEN_AT_MOST * i0:
            # The strands' uniform material reaches the ends of a small segment (the ostrich's
            # toes): keep the segment a body of its own.
            note = (f" (of the strands' {di:.4f} kg m^2 only {INERTIA_TAKEN_AT_MOST:g} of the "
                    f"segment's inertia is taken: a lighter body would be a rod of tendon)")
            di = INERTIA_TAKEN_AT_MOST * i0
        b["inertia"] = r6(i0 - di)
        b["source"] += (f" Strand material taken out (tools/models/make_models.py, mass_once): "
                        f"{dm:.3f} kg and {di:.4f} kg m^2{note} of the muscles on this segment, so "
                        f"the body is {b['mass']} kg, {b['inertia']} kg m^2 and body plus strands "
                        f"weigh the segment's {m0} kg.")
    return spec


# Series elastic element: tendon strain at peak isometric force (van Soest & Bobbert 1993 use
# 4% of the slack length; Zajac 1989 3.3%, Millard et al. 2012 4.9%).
TENDON_STRAIN = 0.04


# Shape of the human's torque-angle curves, calibrated per muscle group by
# `python3 tools/models/calibrate_strength.py --fit-shape` (on the model generated with every
# factor 1) against the one-leg dynamometry of men aged 18-25 (Anderson, Madigan & Nussbaum 2007,
# J Biomech 40:3105, Table 3): for each group, on a grid (w 1.0-4.0 by 0.25, s 0.60-1.30 by
# 0.05), the pair whose isometric curve with its best force scale is closest to twice the data
# (least squares relative to the data peak, where the data are above half their peak).
#   w: effective optimal fibre length = w x the literature L_opt (the width of the curve);
#      max_velocity = 10 / w L_opt/s keeps the literature fibres' absolute 10 L_opt/s.
#   s: relaxed-fibre length l~ at the middle of the functional range (where the curve peaks).
# Fitted (rms residual of the group's curve, of the data peak): plantarflexors w 4.0 (the grid's
# edge: the data are broader still), s 0.70 (0.052); dorsiflexor w 1.0, s 1.30 (the edge;
# 0.340); knee extensors w 2.25, s 0.85 (0.019); hip extensors w 1.25, s 1.10 (0.088).
HUMAN_FIBRE_SCALE = {"SOL": 4.0, "GAS": 4.0, "OPF": 4.0, "TA": 1.0, "VAS": 2.25, "RF": 2.25,
                     "HAMS": 1.25, "GMAX": 1.25}
HUMAN_RELAXED_AT_MID = {"SOL": 0.70, "GAS": 0.70, "OPF": 0.70, "TA": 1.30, "VAS": 0.85,
                        "RF": 0.85, "HAMS": 1.10, "GMAX": 1.10}


def finish_compliant(spec, poses, relaxed_at_mid=None, fibre_scale=None):
    """Give every muscle a compliant tendon and its literature fibres: L_opt as given (the
    literature value), max_velocity 10 L_opt/s (the default), tendon_strain TENDON_STRAIN, and
    the slack length that puts the relaxed fibre (tendon at slack length) at its optimum l~ = 1
    in the middle of the muscle's path-length range over the functional range of motion (the
    initial pose plus the reference poses of check_models): L_slack = mid - L_opt. Under load
    the tendon stretches (by TENDON_STRAIN x L_slack at F_max) and the fibre is shorter. No other
    length is adjusted: the tendon takes up what the fibres do not.

    (Measured alternatives, docs/VALIDATION.md: the same rule under F_max, L_slack = (mid -
    L_opt) / (1 + e0), leaves the relaxed plantarflexor fibres at l~ 1.36 in the upright pose, so
    their passive force lifts the relaxed model onto its toes; the rigid-tendon fit with
    effective fibres, finish_functional, gives tendons too short to store energy.)"""
    e0 = TENDON_STRAIN
    relaxed_at_mid = relaxed_at_mid or {}
    fibre_scale = fibre_scale or {}
    for m, lengths in functional_path_lengths(spec, poses):
        lo, hi = min(lengths), max(lengths)
        lit = m["optimal_length"]
        w = fibre_scale.get(m["name"], 1.0)
        lopt = r4(w * lit)
        m["optimal_length"] = lopt
        mid = 0.5 * (lo + hi)
        s_mid = relaxed_at_mid.get(m["name"], 1.0)
        m["slack_length"] = r4(mid - s_mid * lopt)
        m["tendon_strain"] = e0
        m.pop("max_velocity", None)
        if w != 1.0:
            m["max_velocity"] = r4(10.0 / w)
        span = (hi - lo) / lopt
        m["source"] = (m["source"].replace("{L0}", f"{lengths[0]:.3f}").replace("{lt}", "see below")
                       + f" Compliant tendon (tools/models/make_models.py, finish_compliant): "
                       + (f"literature L_opt {lit} m and 10 L_opt/s; " if w == 1.0 else
                          (f"CALIBRATED effective L_opt {lopt} m = {w:g} x the literature {lit} m "
                           f"(HUMAN_FIBRE_SCALE: the width of the measured torque-angle curve), "
                           if m["name"] in HUMAN_FIBRE_SCALE else
                           f"effective L_opt {lopt} m = {w:g} x the literature {lit} m "
                           f"(this model's choice, not calibrated), ")
                          + f"max_velocity {10.0 / w:.4g} L_opt/s keeps the literature fibres' "
                          f"{10 * lit:.2f} m/s; ")
                       + f"path length {lo:.3f}-{hi:.3f} m "
                       f"over the functional range (excursion {span:.2f} L_opt); slack "
                       f"{m['slack_length']} m puts the relaxed fibre at l~ = {s_mid:g} at its "
                       f"middle{relaxed_note(m['name'], s_mid)}; "
                       f"tendon strain {e0:g} at F_max (van Soest & Bobbert 1993).")
    return spec


def relaxed_note(name, s_mid):
    """Where a muscle's relaxed length at mid-range comes from, for its source."""
    if s_mid == 1.0:
        return ""
    if name in HUMAN_RELAXED_AT_MID:
        return " (calibrated: HUMAN_RELAXED_AT_MID)"
    return " (this model's choice, not calibrated)"


def finish(spec, targets):
    """Fit every muscle's slack length to its target initial l~ (in the muscle dict as
    '_l0'), remove helper keys, return the spec."""
    model = Model(spec)
    for m in spec["muscles"]:
        L = model.path_length(model.pose0, m)
        lt = targets[m["name"]]
        m["slack_length"] = r4(L - lt * m["optimal_length"])
        m["source"] = m["source"].replace("{L0}", f"{L:.3f}").replace("{lt}", f"{lt:.2f}")
    return spec


# The human and ostrich lump both legs into one (the segment data are two-leg values: foot
# 2.468 kg is both feet). Pandy-type peak forces describe one leg, so a lumped model needs
# twice that: with it the lumped knee extensors give ~2 x 250 N m at 4 cm, the measured
# isometric knee-extension strength of young adults per leg being about 200-300 N m. Without
# it the model can barely hold its weight in a deep squat (seen: no squat jump possible).
LEGS = 2.0


def lump_legs(muscles):
    """Double every peak force for the two lumped legs (see LEGS)."""
    for m in muscles:
        f = m["max_force"]
        m["max_force"] = r4(LEGS * f)
        m["source"] += (f" F_max x{LEGS:g} for the two lumped legs ({f:g} N per leg; see LEGS in "
                        f"tools/models/make_models.py).")
    return muscles


# Force scale of each human muscle group, fitted so that the model's isometric torque-angle
# curves (both legs, full activation, the other joints at the initial pose) are closest to
# twice the one-leg maximum voluntary torque of men aged 18-25 (Anderson, Madigan & Nussbaum
# 2007, Table 3) by `python3 tools/models/calibrate_strength.py TORQUE.csv --fit` on the model
# with HUMAN_FIBRE_SCALE and HUMAN_RELAXED_AT_MID: --fit-shape's scale of each group (fitted
# with the other groups unchanged) times the scale `--fit` then finds with every group's shape
# in place (plantarflexors 0.759 x 1.046, dorsiflexor 1.056 x 0.568, knee extensors 0.816 x
# 0.999, hip extensors 0.532 x 1.000: the passive moments of the reshaped antagonists move the
# dorsiflexor's curve). Inside a group the forces keep the ratios
# of their Pandy-like values. None of these numbers was chosen for the jump it produces.
HUMAN_STRENGTH_SCALE = {
    "plantarflexors": (("SOL", "GAS", "OPF"), 0.794),
    "dorsiflexor": (("TA",), 0.600),
    "knee extensors": (("VAS", "RF"), 0.815),
    "hip extensors": (("GMAX", "HAMS"), 0.532),
}


def calibrate_strength(muscles):
    """Scale the lumped forces by HUMAN_STRENGTH_SCALE, with the calibration in each source."""
    scale = {m: (g, k) for g, (ms, k) in HUMAN_STRENGTH_SCALE.items() for m in ms}
    for m in muscles:
        g, k = scale[m["name"]]
        f = m["max_force"]
        m["max_force"] = r4(round(k * f))
        m["source"] += (f" CALIBRATED: F_max {m['max_force']:g} N (both legs) = {k:g} x {f:g} N, "
                        f"the {g}' force scale that fits the model's isometric torque-angle curve "
                        f"to twice the one-leg dynamometry of men aged 18-25 (Anderson, Madigan & "
                        f"Nussbaum 2007, J Biomech 40:3105, Table 3; tools/models/"
                        f"calibrate_strength.py, HUMAN_STRENGTH_SCALE in make_models.py).")
    return muscles


def muscle(name, fmax, lopt, mass, nodes, source, vmax=None):
    m = {"name": name, "max_force": fmax, "optimal_length": lopt, "slack_length": 0.0}
    if vmax is not None:
        m["max_velocity"] = vmax
    m["mass"] = mass
    m["nodes"] = nodes
    m["source"] = source
    return m


# --------------------------------------------------------------------------------------------
# Human (Pandy et al. 1990 muscle set; van Soest / Bobbert segment data, both legs lumped)
# --------------------------------------------------------------------------------------------
def human(compliant=True):
    """The human: the raw spec of human_spec(), finished (tendons, calibration, mass once)."""
    return finish_human(human_spec(), compliant)


def finish_human(spec, compliant=True, relaxed_at_mid=None, fibre_scale=None):
    """Tendon and slack lengths for every muscle (the calibrated shapes of the leg muscles by
    name, and the given extra shapes; other muscles keep their literature fibres and l~ = 1 at
    the middle of their range), then the strands' mass taken out of the segments."""
    if compliant:
        return mass_once(finish_compliant(spec, [], {**HUMAN_RELAXED_AT_MID, **(relaxed_at_mid or {})},
                                          {**HUMAN_FIBRE_SCALE, **(fibre_scale or {})}))
    return mass_once(finish_functional(spec, []))


def human_spec():
    """The human before its tendons are fitted: segments, joints and the calibrated forces."""
    # segment frames: foot local x points to the toes, local y up. Shank, thigh and trunk:
    # local x runs along the segment from the distal joint to the proximal end, so an upright
    # segment has angle pi/2 and its local +y axis points backwards (-x, posterior).
    foot_size = [0.21, 0.06]
    shank_size = [0.458, 0.09]
    thigh_size = [0.485, 0.12]
    hat_size = [0.86, 0.30]
    ankle_on_foot = [-0.06, 0.05]  # 4.5 cm in front of the heel, 8 cm above the ground
    hip_on_hat = [-0.34, 0.0]  # HAT COM 0.34 m above the hip
    sh = shank_size[0] / 2
    th = thigh_size[0] / 2

    a_shank = PI2 - 0.08  # shank leans 4.6 deg forward
    a_thigh = a_shank + 0.0873  # knee flexed 5 deg
    a_hat = PI2 - 0.05  # trunk 2.9 deg forward of vertical: COM over the foot

    seg_src = ("van Soest & Bobbert 1993 / Bobbert et al. 1996 4-segment jumper, both legs "
               "lumped: ")
    bodies = [
        {"name": "foot", "mass": 2.468, "inertia": 0.020, "size": foot_size, "angle": 0.0,
         # ankle at world x = 0; box bottom on the ground
         "position": [r4(-ankle_on_foot[0]), foot_size[1] / 2],
         "source": seg_src + "mass 2.468 kg, I 0.020 kg m^2. The 0.165 m foot length is taken "
         "as the ankle-to-toe (MTP) distance; the box adds a 0.045 m heel behind the ankle for "
         "the Achilles insertion (box 0.21 x 0.06 m, ankle 0.08 m above the ground; these "
         "dimensions are this model's choice). COM at the box centre, 0.06 m in front of the "
         "ankle (approximate)."},
        {"name": "shank", "mass": 7.074, "inertia": 0.136, "size": shank_size,
         "angle": r4(a_shank),
         "source": seg_src + "length 0.458 m (ankle to knee), mass 7.074 kg, I 0.136 kg m^2. "
         "COM placed at mid-length (simplification; real shank COM is ~0.43 L from the knee). "
         "Thickness 0.09 m is a display/contact choice."},
        {"name": "thigh", "mass": 16.944, "inertia": 0.418, "size": thigh_size,
         "angle": r4(a_thigh),
         "source": seg_src + "length 0.485 m (knee to hip), mass 16.944 kg, I 0.418 kg m^2. "
         "COM at mid-length (simplification). Thickness 0.12 m is a display/contact choice."},
        {"name": "trunk", "mass": 55.767, "inertia": 3.902, "size": hat_size,
         "angle": r4(a_hat),
         "source": seg_src + "HAT (head-arms-trunk) mass 55.767 kg, I 3.902 kg m^2. The "
         "published 0.5 m HAT 'length' is not a box size; here the box is 0.86 x 0.30 m (its "
         "own inertia, 3.86 kg m^2, is close to the published 3.902) with the hip 0.34 m below "
         "the COM (a plausible HAT COM height above the hip for an adult male, e.g. Winter "
         "2009 / Anderson & Pandy 1999 pelvis+torso; this model's choice), so the box top is "
         "0.78 m above the hip (standing height ~1.80 m)."},
    ]
    joints = [
        {"name": "ankle", "parent": "foot", "child": "shank", "parent_anchor": ankle_on_foot,
         "child_anchor": [-sh, 0.0],
         # q = 90 deg neutral; 40 deg dorsiflexion .. 60 deg plantarflexion
         "limits": [r4(PI2 - 0.70), r4(PI2 + 1.05)]},
        {"name": "knee", "parent": "shank", "child": "thigh", "parent_anchor": [sh, 0.0],
         "child_anchor": [-th, 0.0],
         # 3 deg hyperextension .. 150 deg flexion
         "limits": [-0.05, 2.62]},
        {"name": "hip", "parent": "thigh", "child": "trunk", "parent_anchor": [th, 0.0],
         "child_anchor": hip_on_hat,
         # 140 deg flexion .. 25 deg extension (q = trunk - thigh, flexion negative)
         "limits": [-2.44, 0.44]},
    ]

    # attachment points (local coordinates, see the frames above; +y = posterior on the
    # shank/thigh/trunk, +y = up on the foot)
    heel = ["foot", [-0.105, 0.035]]  # calcaneal tuberosity: 4.5 cm behind, 1.5 cm below the ankle
    patella = ["thigh", [-th - 0.03, -0.04]]  # patella pulley: 4 cm anterior, 3 cm distal of the axis
    tibial_tub = ["shank", [sh - 0.09, -0.045]]  # tibial tuberosity line, 9 cm below the knee axis

    lit = "Literature (Delp et al. 1990 lower-limb model, per leg, quoted from memory)"
    muscles = [
        muscle("SOL", 4235.0, 0.05, 0.7, [
            node("shank", [0.09, 0.03]), node(*heel)],
            "Soleus, uniarticular plantarflexor. F_max 4235 N: Pandy-like lumped value "
            "(Pandy-like re-implementations; unchecked against Pandy et al. 1990's tables). L_opt 0.05 m: Delp 1990 (some Pandy-type models use a shorter "
            "~0.03 m, not verified; not used). " + lit +
            ": L_slack ~0.25 m; here fitted to this geometry (initial path {L0} m). Mass 0.7 kg both legs (Ward et al. 2009 cadaver ~0.28 kg/leg, scaled "
            "up for a young adult; approximate). Origin posterior shank, insertion calcaneus."),
        muscle("GAS", 3590.0, 0.06, 0.55, [
            node("thigh", [-th + 0.02, 0.02]), node(*heel)],
            "Gastrocnemius (medial+lateral), biarticular knee flexor / plantarflexor. F_max "
            "3590 N: Pandy-like lumped value (Pandy-like re-implementations; unchecked against Pandy et al. 1990's tables). L_opt 0.06 m: Delp 1990 "
            "(medial head 0.060, lateral 0.064). " + lit + ": L_slack ~0.39 m; here fitted "
            "(initial path {L0} m). Mass 0.55 kg both legs (approximate). Origin "
            "posterior femoral condyles, insertion calcaneus (shared Achilles insertion)."),
        muscle("OPF", 2500.0, 0.04, 0.6, [
            node("shank", [-0.05, 0.025]), node("foot", [-0.095, 0.02])],
            "Other plantarflexors (tibialis posterior, peronei, long toe flexors) lumped. "
            "F_max 2500 N: chosen inside the 1400-3000 N range of Pandy-like models (Pandy-like "
            "re-implementations; unchecked against Pandy et al. 1990's tables). L_opt 0.04 m: rough force-weighted mean of Delp 1990 (tib. post. "
            "0.031, FHL 0.043, FDL 0.034, peroneus longus 0.049, brevis 0.050); UNSURE of "
            "Pandy 1990's own value. Literature L_slack ~0.31-0.38 m; here fitted (initial "
            "path {L0} m). Mass 0.6 kg both legs (approximate). Moment arm made "
            "~3-3.5 cm (larger than the real ~1-2 cm of these muscles, as in lumped models)."),
        muscle("TA", 2000.0, 0.098, 0.25, [
            node("shank", [0.08, -0.035]), node("foot", [-0.02, 0.03])],
            "Tibialis anterior (dorsiflexor). F_max 2000 N: chosen inside the 1400-2370 N "
            "range (Pandy-like re-implementations; unchecked against Pandy et al. 1990's tables). L_opt 0.098 m: Delp 1990. " + lit + ": L_slack "
            "~0.22 m; here fitted (initial path {L0} m). Mass 0.25 kg both legs "
            "(approximate). Origin anterior tibia, insertion dorsum of the foot (medial "
            "cuneiform / 1st metatarsal base, here 4 cm in front of the ankle; the extensor "
            "retinaculum is not modelled)."),
        muscle("VAS", 6000.0, 0.09, 2.4, [
            node("thigh", [0.0, -0.045]), node(patella[0], patella[1], "sliding"),
            node(*tibial_tub)],
            "Vasti (lateralis, medialis, intermedius) lumped, uniarticular knee extensor. "
            "F_max 6000 N: upper end of 5400-6000 N (Pandy-like re-implementations; unchecked against Pandy et al. 1990's tables). L_opt 0.09 m: "
            "Delp 1990 vasti 0.084-0.089 m. Literature L_slack ~0.13-0.16 m; here fitted "
            "(initial path {L0} m). Mass 2.4 kg both legs (Ward et al. 2009 ~0.8 "
            "kg/leg cadaver, scaled; approximate). Origin anterior femoral shaft, a SLIDING "
            "node (frictionless pulley) at the patella on the front of the knee, insertion at "
            "the tibial tuberosity (patellar ligament), as in the paper (Figure 3)."),
        muscle("RF", 1200.0, 0.084, 0.35, [
            node("trunk", [hip_on_hat[0] + 0.04, -0.05]),
            node(patella[0], patella[1], "sliding"), node(*tibial_tub)],
            "Rectus femoris, biarticular hip flexor / knee extensor. F_max 1200 N: upper end "
            "of 930-1200 N (Pandy-like re-implementations; unchecked against Pandy et al. 1990's tables). L_opt 0.084 m: Delp 1990. " + lit +
            ": L_slack ~0.35 m; here fitted (initial path {L0} m). Mass 0.35 kg both "
            "legs (approximate). Origin anterior inferior iliac spine (5 cm anterior, 4 cm "
            "above the hip); like VAS it slides over the patella (sliding node) to the tibial "
            "tuberosity, so its knee moment arm does not collapse in flexion (this sliding "
            "node is this model's choice; the paper mentions only VAS sliding)."),
        muscle("HAMS", 2700.0, 0.10, 1.2, [
            node("trunk", [hip_on_hat[0] - 0.06, 0.06]), node("shank", [sh - 0.045, 0.025])],
            "Hamstrings (semimembranosus, semitendinosus, biceps femoris long head) lumped, "
            "biarticular hip extensor / knee flexor. F_max 2700 N: upper end of 2350-2700 N "
            "(Pandy-like re-implementations; unchecked against Pandy et al. 1990's tables). L_opt 0.10 m: rough force-weighted mean of Delp 1990 "
            "(SM 0.080, BFlh 0.109, ST 0.201). " + lit + ": L_slack ~0.34-0.36 m; here "
            "fitted (initial path {L0} m). Mass 1.2 kg both legs (approximate). "
            "Origin ischial tuberosity (6 cm posterior, 6 cm below the hip), insertion "
            "posterior proximal tibia/fibula 4.5 cm below the knee, 2.5 cm posterior."),
        muscle("GMAX", 3000.0, 0.14, 1.6, [
            node("trunk", [hip_on_hat[0] + 0.08, 0.10]),
            node("trunk", [hip_on_hat[0] - 0.05, 0.06], "sliding"),
            node("thigh", [th - 0.16, 0.03])],
            "Gluteus maximus, uniarticular hip extensor. F_max 3000 N: upper end of 2650-3000 "
            "N (Pandy-like re-implementations; unchecked against Pandy et al. 1990's tables). L_opt 0.14 m: Delp 1990 (three parts 0.142-0.147 m). "
            + lit + ": L_slack ~0.13-0.15 m; here fitted (initial path {L0} m). "
            "Mass 1.6 kg both legs (approximate). Origin posterior ilium/sacrum (10 cm "
            "behind, 8 cm above the hip), then a SLIDING node 6 cm behind and 5 cm below the "
            "hip (wrap over the ischial tuberosity / posterior hip; this model's choice: with a "
            "straight line the moment arm changes sign at ~75 deg of hip flexion, with it it "
            "stays ~4.4 cm at 90 deg), insertion gluteal tuberosity / iliotibial tract 16 cm "
            "below the hip, 3 cm posterior."),
    ]
    # initial l~ targets: extensors near or slightly above optimum in the upright pose so they
    # stay inside the force-producing range both in a squat and near takeoff
    calibrate_strength(lump_legs(muscles))
    targets = {"SOL": 1.1, "GAS": 1.05, "OPF": 1.1, "TA": 0.85, "VAS": 0.68, "RF": 0.9,
               "HAMS": 0.85, "GMAX": 0.72}
    spec = {
        "name": "human-calibrated",
        "source": "Human squat jumper after Pandy, Zajac, Sim & Levine 1990 (J Biomech 23:1185) "
        "as used in the paper (section 4.1, Figure 3): 4 planar segments (foot, shank, thigh, "
        "HAT), 3 hinges, 8 Hill muscles (SOL, GAS, OPF, TA, VAS, RF, HAMS, GMAX), VAS sliding "
        "over the knee (RF also slides over the same patella node and GMAX over a posterior "
        "hip node, this model's additions), Toe-Ground friction joint at the toe. Segment inertial data from the "
        "van Soest/Bobbert 4-segment model, both legs lumped, so every actuator stands for "
        "both legs (Pandy et al. 1990's and Anderson & Pandy 1999's own tables could not be "
        "consulted). Strength CALIBRATED to dynamometry: the peak forces (the ratios inside "
        "each group from Pandy-like re-implementations, unchecked), effective fibre lengths "
        "and slack lengths of the plantarflexors, dorsiflexor, knee and hip extensors are "
        "fitted so that the isometric torque-angle curves match twice the one-leg maximum "
        "voluntary torque of men aged 18-25 (Anderson, Madigan & Nussbaum 2007, J Biomech "
        "40:3105, Table 3; tools/models/calibrate_strength.py; HUMAN_STRENGTH_SCALE, "
        "HUMAN_FIBRE_SCALE, HUMAN_RELAXED_AT_MID in tools/models/make_models.py; model "
        "against data: docs/validation/human_strength.svg). Literature optimal fibre lengths "
        "from Delp et al. 1990 (OpenSim gait2392) quoted from memory (the GMAX values were "
        "cross-checked against a gait2392 parameter listing, the others not); attachment "
        "points chosen to give textbook moment arms (see each muscle, unchanged by the "
        "calibration); compliant tendons (4% strain at F_max, van Soest & Bobbert 1993). "
        "Starts upright: foot flat, knee 5 deg flexed, trunk "
        "3 deg forward. Faces +x. Generated by tools/models/make_models.py, checked by "
        "tools/models/check_models.py.",
        "bodies": bodies,
        "joints": joints,
        "ground": {"friction_body": "foot",
                   "friction_point": [foot_size[0] / 2, -foot_size[1] / 2],
                   "contact_bodies": ["foot", "shank", "thigh", "trunk"]},
        "muscles": muscles,
        "measures": [
            # top-left corner of the trunk in the picture (person faces +x, so left = back)
            {"name": "head", "body": "trunk", "point": [hat_size[0] / 2, hat_size[1] / 2]},
            {"name": "hat_top", "body": "trunk", "point": [hat_size[0] / 2, 0.0]},
            {"name": "toe", "body": "foot", "point": [foot_size[0] / 2, -foot_size[1] / 2]},
        ],
    }
    return spec


# --------------------------------------------------------------------------------------------
# The human's leg muscles: SCONE's Human0914, muscle by muscle
# --------------------------------------------------------------------------------------------
# Every leg muscle of the human is one muscle of Human0914, the model of SCONE's standing high
# jump tutorial (opensim-org/SCONE, scenarios/Tutorials/data/Human0914.osim; CC BY 3.0, by Ajay
# Seth, reduced by Frank C. Anderson, closely based on Delp et al. 1990 (IEEE TBME 37:757) and
# the gait2392 model of Thelen, Seth, Anderson and Delp). Replayed in OpenSim 4.6, SCONE's
# published solution of that tutorial takes off from a crouch at 1.79 m/s. Its values per leg:
# F_max N, L_opt m, L_slack m, pennation at L_opt rad; every muscle 10 L_opt/s, activation and
# deactivation time constants 0.01 and 0.04 s, Millard2012EquilibriumMuscle with OpenSim's
# default curves (the Thelen-style shape tags in that file are not read by OpenSim: tendon
# strain 0.049 at F_max, fibre damping 0.1), all of which the muscles here take unchanged
# (curves millard2012, pennation as OpenSim's constant-thickness pennation). The path of each
# is the source's points (OpenSim body, x forward and y up in its frame) in the same order,
# with the kind of node it becomes here (a via point = a sliding node: the material slides
# through it); conditional points are left out (the fit takes their effect into account).
H0914_SOURCE = ("SCONE's Human0914 (opensim-org/SCONE, scenarios/Tutorials/data/Human0914.osim, "
                "CC BY 3.0: A. Seth and F. C. Anderson after Delp et al. 1990 and gait2392)")
# name: (OpenSim muscle, F_max, L_opt, L_slack, pennation, joints crossed, source path)
HUMAN0914 = {
    "SOL": ("soleus_r", 5137.0, 0.05, 0.25, 0.43633231, ("ankle",),
            [("tibia", (-0.0024, -0.1533), "attached"), ("calcn", (0.0, 0.031), "attached")]),
    "GAS": ("gastroc_r", 2500.0, 0.09, 0.36, 0.29670597, ("knee", "ankle"),
            [("femur", (-0.019, -0.3929), "attached"), ("calcn", (0.0, 0.031), "attached")]),
    "TA": ("tib_ant_r", 3000.0, 0.098, 0.223, 0.08726646, ("ankle",),
           [("tibia", (0.0179, -0.1624), "attached"), ("tibia", (0.0329, -0.3951), "sliding"),
            ("calcn", (0.1166, 0.0178), "attached")]),
    "VAS": ("vasti_r", 5000.0, 0.107, 0.116, 0.05235988, ("knee",),
            [("femur", (0.029, -0.1924), "attached"), ("femur", (0.0343, -0.403), "sliding"),
             ("tibia", (0.0234582, 0.0275151), "attached")]),
    "HAMS": ("hamstrings_r", 2700.0, 0.109, 0.326, 0.0, ("hip", "knee"),
             [("pelvis", (-0.12596, -0.10257), "attached"),
              ("tibia", (-0.0234, -0.0563), "attached")]),
    "GMAX": ("glut_max_r", 1944.0, 0.147, 0.127, 0.0, ("hip",),
             [("pelvis", (-0.1349, 0.0176), "attached"), ("pelvis", (-0.1376, -0.052), "sliding"),
              ("femur", (-0.0426, -0.053), "sliding"), ("femur", (-0.0156, -0.1016), "attached")]),
    "ILPSO": ("iliopsoas_r", 2342.0, 0.1, 0.16, 0.13962634, ("hip",),
              [("pelvis", (-0.0647, 0.0887), "attached"), ("pelvis", (-0.0238, -0.057), "sliding"),
               ("femur", (0.0016, -0.0507), "sliding"), ("femur", (-0.0188, -0.0597), "attached")]),
}
H0914_ROLE = {
    "SOL": "Soleus (with the other uniarticular plantarflexors, as the source lumps them), "
           "uniarticular plantarflexor",
    "GAS": "Gastrocnemius, knee flexor and plantarflexor",
    "TA": "Tibialis anterior, dorsiflexor",
    "VAS": "Vasti, uniarticular knee extensor",
    "HAMS": "Hamstrings, hip extensor and knee flexor",
    "GMAX": "Gluteus maximus, hip extensor",
    "ILPSO": "Iliopsoas, hip flexor",
}
# The source's frames in its default pose (every coordinate 0; OpenSim 4.6): the hip in the
# pelvis, the knee (the tibia's origin at full extension; the source's knee also translates a
# few mm with flexion, a pin here) in the femur, the ankle in the tibia and in the calcaneus.
H0914_HIP_IN_PELVIS = (-0.0707, -0.0661)
H0914_KNEE_IN_FEMUR = (-0.0045, -0.3958)
H0914_ANKLE_IN_TIBIA = (0.0, -0.43)
H0914_ANKLE_IN_CALCN = (0.0488, 0.042)
# This model's nodes (body, point in its frame, m), one per source point, fitted to the
# source's musculotendon lengths and moment arms over the jumping range by
# `python3 tools/models/make_models.py --fit-paths` (tools/models/fit_paths.py, against
# docs/validation/human0914_paths.csv from tools/models/human0914_reference.py and OpenSim
# 4.6), starting from the source's points carried into these frames (h0914_point). The two
# biarticular muscles span this model's thigh (0.485 m, the source's 0.396 m) or shank (0.458
# m, 0.430 m): their moment arms are fitted with the length free by a constant, and that
# constant, this skeleton's longer bones, is added to their tendon slack length (finish_h0914),
# so that the fibres sit where the source's do at every angle. The fit's residuals are in
# docs/VALIDATION.md (issue 29) and docs/validation/human_paths.csv/.svg
# (`make_models.py --path-table`).
H0914_FITTED = {
    "SOL": [("shank", (0.0479, 0.0023)), ("foot", (-0.1087, 0.0392))],
    "GAS": [("thigh", (-0.2273, 0.0154)), ("foot", (-0.1088, 0.0396))],
    "TA": [("shank", (0.0475, -0.0184)), ("shank", (-0.1939, -0.0324)),
           ("foot", (0.0044, 0.032))],
    "VAS": [("thigh", (-0.035, -0.0328)), ("thigh", (-0.2064, -0.0301)),
            ("shank", (0.2572, -0.0374))],
    "HAMS": [("trunk", (-0.3775, 0.0541)), ("shank", (0.2092, 0.0281))],
    "GMAX": [("trunk", (-0.2604, 0.0639)), ("trunk", (-0.333, 0.0595)),
             ("thigh", (0.18, 0.042)), ("thigh", (0.1217, 0.0129))],
    "ILPSO": [("trunk", (-0.1822, -0.0052)), ("trunk", (-0.3292, -0.045)),
              ("thigh", (0.1809, -0.0049)), ("thigh", (0.1677, 0.0169))],
}
# Muscle masses, both legs, kg: the human's earlier approximations (Ward et al. 2009 cadaver
# masses scaled up for a young adult, approximate), not in the source (OpenSim's muscles are
# massless). The source's lumped forces are larger than one muscle's (its soleus carries the
# other plantarflexors), so m = rho F_max L_opt / sigma would give kilograms of strands on the
# shanks: not used.
H0914_MASS = {"SOL": 0.7, "GAS": 0.55, "TA": 0.25, "VAS": 2.4, "HAMS": 1.2, "GMAX": 1.6,
              "ILPSO": 0.6}
TENDON_STRAIN_MILLARD = 0.049
H0914_ACTIVATION = {"tau_act": 0.01, "tau_deact": 0.04}


def h0914_point(body, p, sh, th, hip_on_hat, ankle_on_foot):
    """A Human0914 point, (x forward, y up) in its body's frame, in this model's segment frame:
    the long axis scaled by the ratio of the segment lengths (thigh 0.485 / 0.396 m, shank
    0.458 / 0.430 m; the pelvis and the foot unscaled), the antero-posterior offset kept. The
    fit's starting point (fit_paths.py)."""
    if body == "pelvis":
        return "trunk", [hip_on_hat[0] + (p[1] - H0914_HIP_IN_PELVIS[1]),
                         -(p[0] - H0914_HIP_IN_PELVIS[0])]
    if body == "femur":
        k = 2 * th / -H0914_KNEE_IN_FEMUR[1]
        return "thigh", [-th + k * (p[1] - H0914_KNEE_IN_FEMUR[1]),
                         -(p[0] - H0914_KNEE_IN_FEMUR[0])]
    if body == "tibia":
        k = 2 * sh / -H0914_ANKLE_IN_TIBIA[1]
        return "shank", [-sh + k * (p[1] - H0914_ANKLE_IN_TIBIA[1]), -p[0]]
    if body == "calcn":
        return "foot", [ankle_on_foot[0] + p[0] - H0914_ANKLE_IN_CALCN[0],
                        ankle_on_foot[1] + p[1] - H0914_ANKLE_IN_CALCN[1]]
    raise ValueError(body)


def h0914_muscles(sh, th, hip_on_hat, ankle_on_foot, fitted=True):
    """The human's leg muscles from HUMAN0914 with their fitted nodes (or, `fitted=False`,
    the source's points carried into this model's frames, the fit's start); the lengths and
    forces are finished by finish_h0914."""
    out = []
    for name, (oname, f, lopt, lslack, pen, crossed, path) in HUMAN0914.items():
        if fitted:
            pts = H0914_FITTED[name]
        else:
            pts = [h0914_point(b, p, sh, th, hip_on_hat, ankle_on_foot) for b, p, _ in path]
        nodes = [node(b, q, kind) for (b, q), (_, _, kind) in zip(pts, path)]
        m = muscle(name, f, lopt, 0.0, nodes, f"{H0914_ROLE[name]}: {H0914_SOURCE}, {oname}.")
        m["_h0914"] = name
        out.append(m)
    return out


def path_offsets(spec):
    """{muscle: (rms moment-arm error, rms length error, mean of this model's musculotendon
    length - the source's)} over the reference grid for the HUMAN0914 muscles of `spec`
    (fit_paths.errors)."""
    import fit_paths
    muscles = {name: (v[0], v[5]) for name, v in HUMAN0914.items()}
    return fit_paths.errors(Model(spec), spec, fit_paths.read_reference(), muscles)


def finish_h0914(spec):
    """Lengths, forces and dynamics of the HUMAN0914 muscles of `spec`, in place: the source's
    F_max (x LEGS for the two lumped legs), L_opt, pennation, 10 L_opt/s, activation dynamics
    and curves; its L_slack, plus, for the biarticular HAMS and GAS, the mean by which this
    skeleton's path is longer than the source's (path_offsets)."""
    offsets = path_offsets(spec)
    for m in spec["muscles"]:
        name = m.pop("_h0914", None)
        if name is None:
            continue
        oname, f, lopt, lslack, pen, crossed, _ = HUMAN0914[name]
        rms_r, rms_l, mean_l = offsets[name]
        biarticular = len(crossed) > 1
        m["max_force"] = r4(LEGS * f)
        m["optimal_length"] = lopt
        m["slack_length"] = r4(lslack + mean_l) if biarticular else lslack
        m["tendon_strain"] = TENDON_STRAIN_MILLARD
        m["curves"] = "millard2012"
        m["pennation"] = pen
        m["activation_dynamics"] = dict(H0914_ACTIVATION)
        m["mass"] = H0914_MASS[name]
        joints = ", ".join(crossed)
        length = (f"with its length free by a constant: this model's path is {100 * mean_l:.1f} "
                  f"cm longer (mean; rms {100 * rms_l:.1f} cm) on the longer bones here, which "
                  f"the tendon takes: slack {lslack:g} + {mean_l:.4f} = {m['slack_length']} m, "
                  f"so the fibre lengths are the source's"
                  if biarticular else
                  f"length within {100 * rms_l:.2f} cm rms (mean {100 * mean_l:+.2f} cm): the "
                  f"source's slack length unchanged")
        m["source"] += (
            f" Per leg in the source: F_max {f:g} N, L_opt {lopt:g} m, L_slack {lslack:g} m, "
            f"pennation {pen:g} rad ({math.degrees(pen):.0f} deg), 10 L_opt/s, activation "
            f"0.01 s and deactivation 0.04 s, OpenSim's Millard 2012 curves with their defaults "
            f"(curves millard2012; tendon strain 0.049 at F_max), all unchanged here. Path: "
            f"nodes fitted to the source's musculotendon length and moment arms about the "
            f"{joints} over the jumping range, OpenSim 4.6 (make_models.py --fit-paths, "
            f"H0914_FITTED): moment arms within {100 * rms_r:.2f} cm rms, {length}. Both legs "
            f"lumped: F_max {m['max_force']:g} N = {LEGS:g} x {f:g}. Mass {m['mass']:g} kg both "
            f"legs (approximate, make_models.py H0914_MASS).")
    return spec


def fit_h0914_paths():
    """Fit every HUMAN0914 muscle's nodes (fit_paths.fit_all) and print H0914_FITTED."""
    import fit_paths
    spec = h0914_spec(fitted=False)
    muscles = {name: (v[0], v[5]) for name, v in HUMAN0914.items()}
    return fit_paths.fit_all(Model(spec), spec, fit_paths.read_reference(), muscles,
                             "H0914_FITTED")




def h0914_spec(fitted=True):
    """The human of Human0914's muscles before they are finished: the human's segments, joints,
    ground, initial pose and measures (human_spec) with the HUMAN0914 leg muscles in place of
    the calibrated ones (their fitted nodes, or with `fitted=False` the fit's start)."""
    spec = human_spec()
    bodies = {b["name"]: b for b in spec["bodies"]}
    joints = {j["name"]: j for j in spec["joints"]}
    sh, th = bodies["shank"]["size"][0] / 2, bodies["thigh"]["size"][0] / 2
    spec["name"] = "human-h0914"
    spec["source"] = H0914_HUMAN_SOURCE
    spec["muscles"] = h0914_muscles(sh, th, joints["hip"]["child_anchor"],
                                    joints["ankle"]["parent_anchor"], fitted)
    return spec


def human_h0914():
    """The human of Human0914's muscles, finished (finish_h0914, then the strands' mass taken
    out of the segments)."""
    return mass_once(finish_h0914(h0914_spec()))


H0914_HUMAN_SOURCE = (
    "The human (models/human-calibrated.json: 4 planar segments foot, shank, thigh, HAT with the segment "
    "inertial data of the van Soest/Bobbert 4-segment model, both legs lumped, 3 hinges, the "
    "same initial pose and measures) with every leg muscle of SCONE's Human0914, the model of "
    "SCONE's standing high jump (opensim-org/SCONE, scenarios/Tutorials/data/Human0914.osim, "
    "CC BY 3.0; A. Seth and F. C. Anderson after Delp et al. 1990 and gait2392) in place of "
    "the calibrated ones: SOL, GAS, TA, VAS, HAMS, GMAX, ILPSO, each with the source's peak "
    "force (doubled for the two legs), optimal fibre length, tendon slack length, pennation, "
    "top speed 10 L_opt/s, activation and deactivation time constants 0.01 and 0.04 s and "
    "OpenSim's Millard 2012 curves (curves millard2012, compliant tendons strained 0.049 at "
    "F_max); paths fitted to the source's musculotendon lengths and moment arms as OpenSim 4.6 "
    "computes them over the jumping range (hip 0-110, knee 0-120, ankle -30..40 deg; the "
    "biarticular HAMS and GAS with their length free by a constant that their tendon takes); "
    "VAS slides over a node at the femoral condyles, the paper's VAS. Nothing is fitted to "
    "dynamometry or to jumping. Not the default human: measured in docs/VALIDATION.md (issue "
    "29), it cannot hold the documented static squat (nor can Human0914 in OpenSim) and from "
    "upright it flies 6-7 cm. Every value's source is in its muscle (HUMAN0914 and "
    "finish_h0914 in tools/models/make_models.py). Generated by tools/models/make_models.py, "
    "checked by tools/models/check_models.py.")


# --------------------------------------------------------------------------------------------
# The human of Rajagopal et al. 2016's leg muscles (issue 29)
# --------------------------------------------------------------------------------------------
RAJ16_SOURCE = ("Rajagopal et al. 2016 (A. Rajagopal, C. L. Dembia, M. S. DeMers, D. D. Delp, "
                "J. L. Hicks and S. L. Delp, Full-body musculoskeletal model for muscle-driven "
                "simulation of human gait, IEEE Trans Biomed Eng 63:2068; "
                "opensim-org/opensim-models, Models/Rajagopal/Rajagopal2016.osim)")
RAJ16_REFERENCE = os.path.join(ROOT, "docs", "validation", "rajagopal2016_paths.csv")
RAJ16_MEMBERS = os.path.join(ROOT, "docs", "validation", "rajagopal2016_paths.members.csv")
# name: (role, joints crossed, the node kinds of this model's path). The members of each group
# (the source's right-leg muscles it lumps) are in tools/models/rajagopal2016_reference.py
# (GROUPS) and their parameters, as OpenSim 4.6 reads them from the source, in
# docs/validation/rajagopal2016_paths.members.csv.
RAJ16_GROUPS = {
    "SOL": ("Soleus, uniarticular plantarflexor", ("ankle",), ("attached", "attached")),
    "GAS": ("Gastrocnemius (medial and lateral heads), knee flexor and plantarflexor",
            ("knee", "ankle"), ("attached", "attached")),
    "TA": ("Tibialis anterior, dorsiflexor", ("ankle",), ("attached", "sliding", "attached")),
    "VAS": ("Vasti (lateralis, medialis, intermedius), uniarticular knee extensor", ("knee",),
            ("attached", "sliding", "attached")),
    "RF": ("Rectus femoris, hip flexor and knee extensor", ("hip", "knee"),
           ("attached", "sliding", "attached")),
    "HAMS": ("Hamstrings (biceps femoris long head, semimembranosus, semitendinosus), hip "
             "extensor and knee flexor", ("hip", "knee"), ("attached", "attached")),
    "GMAX": ("Gluteus maximus (its three bundles), hip extensor", ("hip",),
             ("attached", "sliding", "sliding", "attached")),
    "ILPSO": ("Iliacus and psoas, hip flexor", ("hip",),
              ("attached", "sliding", "sliding", "attached")),
}
# The fit's start: Human0914's fitted nodes (the same anatomical muscles on this skeleton,
# H0914_FITTED); RF, which Human0914 has not, from the source's anterior inferior iliac spine
# (4 cm above and 3.2 cm in front of the hip centre) over VAS's condyle node to VAS's insertion.
RAJ16_START = dict(H0914_FITTED, RF=[("trunk", (-0.30, -0.032)), ("thigh", (-0.2064, -0.0301)),
                                     ("shank", (0.2572, -0.0374))])
# This model's nodes (body, point in its frame, m) for the RAJ16 groups, fitted to the groups'
# musculotendon lengths and moment arms over the jumping range by
# `python3 tools/models/make_models.py --fit-paths-rajagopal` (fit_paths.py against
# docs/validation/rajagopal2016_paths.csv, from rajagopal2016_reference.py and OpenSim 4.6),
# starting from RAJ16_START; the fit's residuals are in each muscle's source and in
# docs/validation/human_rajagopal_paths.csv/.svg (`make_models.py --path-table-rajagopal`).
RAJ16_FITTED = {
    'SOL': [('shank', (0.0807, 0.0024)), ('foot', (-0.103, 0.0395))],
    'GAS': [('thigh', (-0.2149, 0.0114)), ('foot', (-0.1035, 0.0437))],
    'TA': [('shank', (0.0471, -0.0184)),
           ('shank', (-0.1957, -0.0288)),
           ('foot', (0.0041, 0.0312))],
    'VAS': [('thigh', (0.0338, -0.0293)),
            ('thigh', (-0.2389, -0.0433)),
            ('shank', (0.2198, -0.0425))],
    'RF': [('trunk', (-0.3013, -0.0334)),
           ('thigh', (-0.2051, -0.0305)),
           ('shank', (0.2575, -0.0389))],
    'HAMS': [('trunk', (-0.3789, 0.0446)), ('shank', (0.1918, 0.0263))],
    'GMAX': [('trunk', (-0.2604, 0.0639)),
             ('trunk', (-0.356, 0.0602)),
             ('thigh', (0.2016, 0.0494)),
             ('thigh', (0.1217, 0.0129))],
    'ILPSO': [('trunk', (-0.1968, -0.0083)),
              ('trunk', (-0.3211, -0.0348)),
              ('thigh', (0.1854, 0.0023)),
              ('thigh', (0.1793, 0.0074))],
}


# The Millard curve properties (muscles' "millard_curves"), as rajagopal2016_reference.py
# writes them per member.
RAJ16_SHAPE = ("min_norm_active_fiber_length", "transition_norm_fiber_length",
               "max_norm_active_fiber_length", "shallow_ascending_slope", "strain_at_zero_force",
               "strain_at_one_norm_force", "stiffness_at_low_force",
               "stiffness_at_one_norm_force", "curviness")


def raj16_members():
    """{group: [member rows of RAJ16_MEMBERS]} (values as floats, rigid_tendon as bool)."""
    out = {}
    with open(RAJ16_MEMBERS) as f:
        for row in csv.DictReader(f):
            r = {k: (row[k] == "true" if k == "rigid_tendon" else
                     row[k] if k in ("group", "muscle") else float(row[k])) for k in row}
            out.setdefault(row["group"], []).append(r)
    return out


def raj16_group(members):
    """A group's parameters from its members: F_max their sum; L_opt, L_slack and pennation
    their means weighted by F_max (so is the group's path, rajagopal2016_reference.py); the
    tendon rigid when every member's is."""
    f = sum(m["max_force_n"] for m in members)

    def mean(k):
        return sum(m["max_force_n"] * m[k] for m in members) / f
    return {"label": "+".join(m["muscle"] for m in members), "f": f,
            "lopt": mean("optimal_fiber_length_m"), "lslack": mean("tendon_slack_length_m"),
            "pen": mean("pennation_rad"), "rigid": all(m["rigid_tendon"] for m in members),
            "vmax": members[0]["max_contraction_velocity_lopt_per_s"],
            "shape": {k: mean(k) for k in RAJ16_SHAPE},
            "tau": (members[0]["activation_s"], members[0]["deactivation_s"])}


def raj16_spec(fitted=True):
    """The human of Rajagopal 2016's leg muscles before they are finished: the human's segments,
    joints, ground, initial pose and measures (human_spec) with the RAJ16_GROUPS muscles (their
    fitted nodes, or with `fitted=False` the fit's start RAJ16_START)."""
    spec = human_spec()
    spec["name"] = "human"
    spec["source"] = RAJ16_HUMAN_SOURCE
    pts_of = RAJ16_FITTED if (fitted and RAJ16_FITTED) else RAJ16_START
    groups = raj16_members()
    out = []
    for name, (role, crossed, kinds) in RAJ16_GROUPS.items():
        nodes = [node(b, q, kind) for (b, q), kind in zip(pts_of[name], kinds)]
        g = raj16_group(groups[name])
        m = muscle(name, g["f"], g["lopt"], 0.0, nodes, f"{role}: {RAJ16_SOURCE}, {g['label']}.")
        m["_raj16"] = name
        out.append(m)
    spec["muscles"] = out
    return spec


def raj16_offsets(spec):
    """{muscle: (rms r, rms L, mean L - L_src)} of the RAJ16 muscles of `spec` against the
    reference grid (fit_paths.errors)."""
    import fit_paths
    muscles = {name: (label, crossed) for name, (label, *_, crossed) in
               raj16_table_muscles().items()}
    return fit_paths.errors(Model(spec), spec, fit_paths.read_reference(RAJ16_REFERENCE),
                            muscles)


def finish_raj16(spec):
    """Lengths, forces and dynamics of the RAJ16 muscles of `spec`, in place: the groups' F_max
    (x LEGS for the two lumped legs), L_opt, pennation, top speed, activation dynamics, Millard
    2012 curves, rigid or compliant tendons; L_slack, plus, for the biarticular groups, the mean
    by which this skeleton's path is longer than the source's (raj16_offsets), so that the
    fibres sit where the source's do."""
    offsets = raj16_offsets(spec)
    groups = raj16_members()
    for m in spec["muscles"]:
        name = m.pop("_raj16", None)
        if name is None:
            continue
        g = raj16_group(groups[name])
        rms_r, rms_l, mean_l = offsets[name]
        m["max_force"] = r4(LEGS * g["f"])
        m["optimal_length"] = r4(g["lopt"])
        biarticular = len(RAJ16_GROUPS[name][1]) > 1
        m["slack_length"] = r4(g["lslack"] + mean_l) if biarticular else r4(g["lslack"])
        m["max_velocity"] = r4(g["vmax"])
        if not g["rigid"]:
            m["tendon_strain"] = TENDON_STRAIN_MILLARD
        m["curves"] = "millard2012"
        m["millard_curves"] = {k: r6(v) for k, v in g["shape"].items()}
        m["pennation"] = r6(g["pen"])
        m["activation_dynamics"] = {"tau_act": g["tau"][0], "tau_deact": g["tau"][1]}
        m["mass"] = RAJ16_MASS[name]
        members = ", ".join(
            f"{x['muscle']} {x['max_force_n']:.0f} N, L_opt {x['optimal_fiber_length_m']:.4f}, "
            f"L_slack {x['tendon_slack_length_m']:.4f} m, pennation "
            f"{math.degrees(x['pennation_rad']):.0f} deg" for x in groups[name])
        m["source"] += (
            f" Per leg in the source: {members}; {g['vmax']:g} L_opt/s, activation "
            f"{g['tau'][0]:g} s and deactivation {g['tau'][1]:g} s, "
            + ("rigid tendons" if g["rigid"] else "compliant tendons (Millard's default tendon "
               "curve, strain 0.049 at F_max)")
            + f". Lumped: F_max their sum; L_opt {g['lopt']:.4f} m, L_slack {g['lslack']:.4f} m "
            f"and pennation {math.degrees(g['pen']):.1f} deg their means weighted by F_max. Path: "
            f"nodes fitted to the group's musculotendon length and moment arms (its members' "
            f"means weighted by F_max) about the {', '.join(RAJ16_GROUPS[name][1])} over the "
            f"jumping range, OpenSim 4.6 (make_models.py --fit-paths-rajagopal, RAJ16_FITTED): "
            f"moment arms within {100 * rms_r:.2f} cm rms, "
            + (f"the length free by a constant (rms {100 * rms_l:.2f} cm about it): this path "
               f"is {100 * mean_l:+.1f} cm longer than the source's on this skeleton's bones, "
               f"which the tendon takes (slack {g['lslack']:.4f} {mean_l:+.4f} = "
               f"{m['slack_length']} m)" if biarticular else
               f"the length within {100 * rms_l:.2f} cm rms (mean {100 * mean_l:+.2f} cm): the "
               f"source's slack length")
            + f". Both legs lumped: F_max "
            f"{m['max_force']:g} N = {LEGS:g} x {g['f']:.1f}. Mass {m['mass']:g} kg both legs "
            f"(approximate, make_models.py RAJ16_MASS).")
    return spec


# Muscle masses, both legs, kg: approximate (Ward et al. 2009 cadaver masses scaled up for a
# young adult), as the other humans'; OpenSim's muscles are massless.
RAJ16_MASS = dict(H0914_MASS, RF=0.5)


def fit_raj16_paths():
    """Fit every RAJ16 group's nodes (fit_paths.fit_all; a biarticular group's length free by
    a constant) and print RAJ16_FITTED."""
    import fit_paths
    spec = raj16_spec(fitted=False)
    muscles = {name: (label, crossed) for name, (label, *_, crossed) in
               raj16_table_muscles().items()}
    return fit_paths.fit_all(Model(spec), spec, fit_paths.read_reference(RAJ16_REFERENCE),
                             muscles, "RAJ16_FITTED")


def raj16_table_muscles():
    """{name: (the source's group label, ..., joints crossed)} in the shape fit_paths.write_table
    reads (HUMAN0914's: index 0 the source's name, index 5 the joints crossed)."""
    groups = raj16_members()
    return {name: (raj16_group(groups[name])["label"], None, None, None, None, crossed)
            for name, (_, crossed, _) in RAJ16_GROUPS.items()}


def squat_pose():
    """The static squat of the squat-jump comparison (tools/validation/make_variants.py's
    SQUAT_ANGLES_DEG: ankle 30 deg dorsiflexed, knee 95 deg, hip 110 deg flexed, trunk 45 deg
    from horizontal), as a model's named pose: each body's world angle in radians."""
    sys.path.insert(0, os.path.join(ROOT, "tools", "validation"))
    from make_variants import SQUAT_ANGLES_DEG
    return {b: math.radians(SQUAT_ANGLES_DEG[b]) for b in sorted(SQUAT_ANGLES_DEG)}


def human_rajagopal():
    """The human of Rajagopal 2016's leg muscles, finished (finish_raj16, then the strands'
    mass taken out of the segments), with the static squat as its pose "squat" (the squat
    jump's start: the first search of `jump optimize human`, its curriculum) and its curriculum,
    a standing jump (its feet stay on the ground until the takeoff)."""
    spec = mass_once(finish_raj16(raj16_spec()))
    spec["standing"] = True
    spec["poses"] = {"squat": squat_pose()}
    spec["curriculum"] = RAJ16_CURRICULUM
    spec["solver"] = {"tendon_stiffness_damping": RAJ16_TENDON_STIFFNESS_DAMPING}
    return spec


# The human's `solver.tendon_stiffness_damping` (the solver's default is 0.2): the numerical
# damping of its tendons' recoil, which shrinks with the step, so the less of it the closer a
# jump is to its replay at half the step. With the compliant tendon re-linearised where it goes
# taut or slack within a step (docs/PHYSICS.md, section 5) the knee extensors' ringing that the
# damping held back is gone at any setting (60 of 60 perturbed rollouts land at 0, 0.05 and
# 0.2); the optima of `jump optimize human` seeds 1-5 found at 0.2 moved 0.06-1.70 mm at h/2
# replayed at 0.05 and up to 10.5 mm at 0.2 (docs/VALIDATION.md, "the re-linearised tendon").
RAJ16_TENDON_STIFFNESS_DAMPING = 0.05


# `jump optimize human` (its curriculum; README, "A curriculum of start poses";
# docs/VALIDATION.md, "The curriculum in the binary" and "the built-in human"): from the squat
# jump (the first search) to the countermovement jump from upright. Before the delay the
# dorsiflexors, the hip flexors and RF pull the body down with every other muscle relaxed, the
# start every countermovement optimum found so far makes (VALIDATION, "A countermovement from
# upright"); a stage may lose 3 cm (a tenth of the squat jump's flight) before the step is
# halved. The delay is 0.2 s: with the standing rule (the feet down until the takeoff) every
# seed of 1-5 jumps with it, 2 of 4 with 0.3 s (VALIDATION). The other fields are the defaults:
# tools/experiments/cmj_curriculum.py's stages.
RAJ16_CURRICULUM = {"pose": "squat", "delay": 0.2, "rest": 0.0,
                    "rest_muscles": {"ILPSO": 0.6, "RF": 0.6, "TA": 0.6}, "max_loss": 0.03}


RAJ16_HUMAN_SOURCE = (
    "The human (models/human-calibrated.json's 4 planar segments foot, shank, thigh, HAT with the segment "
    "inertial data of the van Soest/Bobbert 4-segment model, both legs lumped, 3 hinges, the "
    "same initial pose and measures) with the sagittal leg muscles of Rajagopal et al. 2016 "
    "(IEEE Trans Biomed Eng 63:2068; opensim-org/opensim-models, Rajagopal2016.osim), lumped "
    "into 8 groups: SOL, GAS, TA, VAS, RF, HAMS, GMAX, ILPSO, each with its members' summed peak "
    "force (doubled for the two legs), force-weighted optimal fibre length, tendon slack length "
    "and pennation, top speed 10 L_opt/s, activation and deactivation time constants 0.01 and "
    "0.04 s, OpenSim's Millard 2012 curves and the source's rigid or compliant tendons; paths "
    "fitted to the groups' force-weighted musculotendon lengths and moment arms as OpenSim 4.6 "
    "computes them over the jumping range (hip 0-110, knee 0-120, ankle -30..30 deg; the "
    "biarticular GAS, RF and HAMS with their length free by a constant that the tendon takes, "
    "this skeleton's bones being longer). VAS and RF slide over a node at the "
    "femoral condyles, the paper's VAS. Nothing is fitted to dynamometry or to jumping. Every "
    "value's source is in its muscle (RAJ16_GROUPS and finish_raj16 in "
    "tools/models/make_models.py). Generated by tools/models/make_models.py, checked by "
    "tools/models/check_models.py.")


# --------------------------------------------------------------------------------------------
# Human with arms and a bendable spine (issue: the paper's future work): the human's legs, the
# HAT split into pelvis, torso (thorax, abdomen, head) and both arms
# --------------------------------------------------------------------------------------------
# Zatsiorsky-Seluyanov segment parameters as adjusted by de Leva 1996 (J Biomech 29:1223),
# males: mass fraction of the body, centre of mass from the proximal end point and sagittal
# radius of gyration, both as fractions of the segment length; and the segment length (m).
# The fractions are those of de Leva's Table 4 (as tabulated in BMClab's BSPmale_ZdeLeva.txt);
# the lengths are de Leva's mean lengths for males (stature 1.741 m), quoted from memory.
DE_LEVA_MALE = {
    # segment: (mass fraction, CM from proximal, Rg sagittal, length m, end points)
    "head": (0.0694, 0.5002, 0.303, 0.2429, "vertex-cervicale"),
    "upper trunk": (0.1596, 0.2999, 0.716, 0.1707, "suprasternale-xiphion"),
    "middle trunk": (0.1633, 0.4502, 0.482, 0.2155, "xiphion-omphalion"),
    "lower trunk": (0.1117, 0.6115, 0.615, 0.1457, "omphalion-mid-hip"),
    "upper arm": (0.0271, 0.5772, 0.285, 0.2817, "shoulder-elbow joint centres"),
    "forearm": (0.0162, 0.4574, 0.276, 0.2689, "elbow-wrist joint centres"),
    "hand": (0.0061, 0.7900, 0.628, 0.0862, "wrist-3rd metacarpale"),
}
# The lumbar joint lies this far behind the hip-shoulder axis (the L3/L4 disc behind the
# abdomen's centre; this model's choice), and the shoulder joint centre this far below the
# suprasternale (the glenohumeral centre a few cm below the acromion; this model's choice).
LUMBAR_BEHIND_AXIS = 0.05
# Shoulder range, deg (q = 0: arms along the torso, + flexion): the arm swing of a jump (arms
# back to about 50 deg of extension in the dip, forward and up to 120 deg at takeoff) inside
# the AAOS normal range (60 deg extension, 180 deg flexion); planar straight-line muscles keep
# the sign of their moment arm over at most half a turn (see human_full_muscles).
SHOULDER_RANGE = (-50.0, 120.0)
# The shoulder flexors' path changes by 0.8 L_opt over SHOULDER_RANGE: with Millard's active
# force-length curve (active from l~ 0.44 to 1.8) they keep force over the whole range, so
# their fibres are the literature's (the calibrated human-full of before issue 29 doubled them
# for MuJoCo's narrower curve).
SHOULDER_BELOW_SUPRASTERNALE = 0.03


def human_full():
    """The human with arms and a lumbar joint: the built-in human's feet, shanks, thighs and
    leg muscles (Rajagopal et al. 2016's, finish_raj16) unchanged; its HAT (mass, total height,
    initial pose) split by de Leva's fractions into a pelvis, a torso and both arms lumped
    (elbow locked straight), joined at a lumbar joint (erector spinae and abdominals, Hamner et
    al. 2010's) and a shoulder joint (flexors and extensors, Holzbaur et al. 2005's values);
    the human's squat, curriculum, standing rule and solver settings."""
    spec = finish_raj16(raj16_spec())
    bodies = {b["name"]: b for b in spec["bodies"]}
    hat = bodies["trunk"]
    hip = next(j for j in spec["joints"] if j["name"] == "hip")
    hip_on_hat = hip["child_anchor"]
    hat_top = hat["size"][0] / 2 - hip_on_hat[0]  # the HAT box top above the hip, 0.77 m
    a_hat = hat["angle"]
    d = DE_LEVA_MALE
    arm_frac = d["upper arm"][0] + d["forearm"][0] + d["hand"][0]
    hat_frac = (d["head"][0] + d["upper trunk"][0] + d["middle trunk"][0]
                + d["lower trunk"][0] + 2 * arm_frac)
    kg = hat["mass"] / hat_frac  # the human's HAT mass, shared out by de Leva's fractions
    # heights above the hip along the trunk axis; de Leva's lengths scaled so that hip to
    # vertex is the human's 0.77 m (the cervicale taken at the suprasternale's height)
    k = hat_top / (d["lower trunk"][3] + d["middle trunk"][3] + d["upper trunk"][3]
                   + d["head"][3])
    h_lumbar = k * d["lower trunk"][3]
    h_xyph = h_lumbar + k * d["middle trunk"][3]
    h_supr = h_xyph + k * d["upper trunk"][3]
    h_shoulder = h_supr - SHOULDER_BELOW_SUPRASTERNALE

    def part(name, top):
        """(mass, CM height above the hip, own inertia) of a trunk part whose proximal end
        point is its top at height `top`."""
        f, cm, rg, length, _ = d[name]
        L = k * length
        return f * kg, top - cm * L, f * kg * (rg * L) ** 2

    def lump(parts):
        m = sum(p[0] for p in parts)
        c = sum(p[0] * p[1] for p in parts) / m
        i = sum(p[2] + p[0] * (p[1] - c) ** 2 for p in parts)
        return m, c, i

    m_pel, c_pel, i_pel = part("lower trunk", h_lumbar)
    m_tor, c_tor, i_tor = lump([part("middle trunk", h_xyph), part("upper trunk", h_supr),
                                part("head", hat_top)])
    # both arms hanging straight from the shoulder: distances below the shoulder centre
    arm_parts = []
    top = 0.0
    for name in ("upper arm", "forearm", "hand"):
        f, cm, rg, length, _ = d[name]
        L = k * length
        arm_parts.append((2 * f * kg, -(top + cm * L), 2 * f * kg * (rg * L) ** 2))
        top += L
    m_arm, c_arm, i_arm = lump(arm_parts)  # c_arm < 0: below the shoulder
    arm_len = 2 * -c_arm  # box from the shoulder to twice the CM distance (about the knuckles)

    pelvis_size = [r4(2 * (c_pel + (hat["size"][0] / 2 + hip_on_hat[0]))), hat["size"][1]]
    torso_size = [r4(2 * (hat_top - c_tor)), hat["size"][1]]
    arm_size = [r4(arm_len), 0.09]
    src = ("de Leva 1996 (J Biomech 29:1223) male fractions of the human's HAT (55.767 kg, "
           "tools/models/make_models.py DE_LEVA_MALE; lengths scaled so that hip to vertex is "
           f"the human's {hat_top:.2f} m): ")
    new_bodies = [
        {"name": "pelvis", "mass": r6(m_pel), "inertia": r6(i_pel), "size": pelvis_size,
         "angle": a_hat,
         "source": src + f"lower trunk (omphalion to the hip joints), {m_pel:.3f} kg, CM "
         f"{c_pel:.4f} m above the hip, I {i_pel:.4f} kg m^2 (its sagittal radius of gyration). "
         f"The box reaches {hip_on_hat[0] + hat['size'][0] / 2:.2f} m below the hip as the "
         "human's HAT box does (contact)."},
        {"name": "torso", "mass": r6(m_tor), "inertia": r6(i_tor), "size": torso_size,
         "angle": a_hat,
         "source": src + f"middle trunk, upper trunk and head lumped (omphalion to vertex), "
         f"{m_tor:.3f} kg, CM {c_tor:.4f} m above the hip, I {i_tor:.4f} kg m^2 about its CM "
         "(the parts' radii of gyration and the parallel-axis terms). The box top is the "
         "human's HAT top, so the `head` measure starts where the human's does."},
        {"name": "arms", "mass": r6(m_arm), "inertia": r6(i_arm), "size": arm_size,
         "angle": r4(PI2),
         "source": src + f"both arms lumped (upper arm, forearm, hand; the elbow locked "
         f"straight, this model's choice), {m_arm:.3f} kg, CM {-c_arm:.4f} m below the "
         f"shoulder centre, I {i_arm:.4f} kg m^2 about its CM. Hanging vertically at the "
         "start. Box to about the knuckles (display and contact)."},
    ]
    spec["bodies"] = [b for b in spec["bodies"] if b["name"] != "trunk"] + new_bodies
    hip_on_pelvis = [r4(-c_pel), 0.0]
    lumbar = [h_lumbar, LUMBAR_BEHIND_AXIS]  # in hip-relative trunk coordinates
    shoulder = [h_shoulder, 0.0]

    def on(body, p):
        """A point given in hip-relative trunk coordinates (x up the axis from the hip, +y
        posterior), in the local frame of the pelvis or the torso."""
        c = {"pelvis": c_pel, "torso": c_tor}[body]
        return [r4(p[0] - c), r4(p[1])]

    hip["child"] = "pelvis"
    hip["child_anchor"] = hip_on_pelvis
    spec["joints"] += [
        {"name": "lumbar", "parent": "pelvis", "child": "torso",
         "parent_anchor": on("pelvis", lumbar), "child_anchor": on("torso", lumbar),
         # q = torso - pelvis, flexion negative as at the hip: 50 deg flexion .. 20 deg
         # extension (the lumbar spine's sagittal range, L1-S1, about 50 and 15-20 deg;
         # Pearcy, Portek & Shepherd 1984, Spine 9:294, quoted from memory)
         "limits": [r4(-50 * DEG), r4(20 * DEG)]},
        {"name": "shoulder", "parent": "torso", "child": "arms",
         "parent_anchor": on("torso", shoulder), "child_anchor": [r4(-c_arm), 0.0],
         # q = arms - torso, +q = flexion (arms raised forward): 60 deg extension .. 180 deg
         # flexion (AAOS normal range of motion)
         "limits": [r4(SHOULDER_RANGE[0] * DEG), r4(SHOULDER_RANGE[1] * DEG)]},
    ]
    # the leg muscles' hip attachments move from the HAT to the pelvis (same world points)
    for m in spec["muscles"]:
        for n in m["nodes"]:
            if n["body"] == "trunk":
                n["body"] = "pelvis"
                n["point"] = on("pelvis", [n["point"][0] - hip_on_hat[0], n["point"][1]])
    upper = human_full_muscles(on, lumbar, shoulder, -c_arm)
    spec["muscles"] += upper
    spec["name"] = "human-full"
    spec["ground"]["contact_bodies"] = ["foot", "shank", "thigh", "pelvis", "torso", "arms"]
    spec["measures"] = [
        {"name": "head", "body": "torso", "point": [r4(torso_size[0] / 2), hat["size"][1] / 2]},
        {"name": "hat_top", "body": "torso", "point": [r4(torso_size[0] / 2), 0.0]},
        {"name": "toe", "body": "foot",
         "point": [bodies["foot"]["size"][0] / 2, -bodies["foot"]["size"][1] / 2]},
    ]
    spec["source"] = HUMAN_FULL_SOURCE
    finish_upper(spec, [m["name"] for m in upper])
    spec["standing"] = True
    # the human's squat, the pelvis and the torso at its trunk's angle, the arms hanging
    squat = squat_pose()
    trunk = squat.pop("trunk")
    spec["poses"] = {"squat": {**squat, "pelvis": trunk, "torso": trunk, "arms": r4(PI2)}}
    spec["curriculum"] = RAJ16_CURRICULUM
    spec["solver"] = {"tendon_stiffness_damping": RAJ16_TENDON_STIFFNESS_DAMPING}
    return mass_once(spec)


# The upper body's muscles of human_full are Millard 2012 muscles with rigid tendons (the
# source's tendons are shorter than their fibres or not given), top speed 10 L_opt/s (the
# default), OpenSim's default activation and deactivation time constants 0.01 and 0.04 s (Hamner
# et al. 2010's for the trunk muscles), no pennation (Hamner's trunk muscles have none; the
# shoulder muscles' is not modelled). HUMAN_FULL_FIBRE_AT_NEUTRAL: the normalised fibre length
# at the initial pose (lumbar and shoulder as in the initial pose), the source's at
# lumbar_extension 0 for the trunk muscles (FullBodyModel_Hamner2010_v2_0.osim in OpenSim 4.6:
# ercspn_r 0.1497 m = 0.12 + 0.03 -> 0.998; intobl_r 0.1991 m, L_slack 0.10, L_opt 0.10 ->
# 0.991 and extobl_r 0.2741, 0.14, 0.12 -> 1.117, weighted by F_max 1.05;
# tools/models/hamner2010_reference.py prints them). The shoulder
# muscles, with no source path at hand, have their relaxed fibre at l~ = 1 at the middle of
# the shoulder's range (this model's choice).
HUMAN_FULL_FIBRE_AT_NEUTRAL = {"ES": 0.998, "ABD": 1.05}
UPPER_TAU = (0.01, 0.04)


def finish_upper(spec, names):
    """Lengths, curves and dynamics of human_full's upper-body muscles `names`, in place (see
    HUMAN_FULL_FIBRE_AT_NEUTRAL)."""
    model = Model(spec)
    mid = {}
    sub = dict(spec, muscles=[m for m in spec["muscles"] if m["name"] in names])
    for m, lengths in functional_path_lengths(sub, []):
        mid[m["name"]] = (0.5 * (min(lengths) + max(lengths)), min(lengths), max(lengths))
    for m in spec["muscles"]:
        if m["name"] not in names:
            continue
        lopt = m["optimal_length"]
        if m["name"] in HUMAN_FULL_FIBRE_AT_NEUTRAL:
            lt = HUMAN_FULL_FIBRE_AT_NEUTRAL[m["name"]]
            L = model.path_length(model.pose0, m)
            m["slack_length"] = r4(L - lt * lopt)
            rule = (f"slack {m['slack_length']} m puts the fibre at l~ = {lt:g} in the initial "
                    f"pose (path {L:.4f} m), the source's at lumbar_extension 0 "
                    "(make_models.py HUMAN_FULL_FIBRE_AT_NEUTRAL)")
        else:
            c, lo, hi = mid[m["name"]]
            m["slack_length"] = r4(c - lopt)
            rule = (f"path {lo:.3f}-{hi:.3f} m over the shoulder's range; slack "
                    f"{m['slack_length']} m puts the relaxed fibre at l~ = 1 at its middle "
                    "(this model's choice: no source path)")
        m["max_velocity"] = 10.0
        m["curves"] = "millard2012"
        m["activation_dynamics"] = {"tau_act": UPPER_TAU[0], "tau_deact": UPPER_TAU[1]}
        m["source"] += (f" Millard 2012 curves (OpenSim's defaults), rigid tendon, 10 L_opt/s, "
                        f"activation {UPPER_TAU[0]:g} s and deactivation {UPPER_TAU[1]:g} s "
                        f"(OpenSim's defaults; Hamner et al. 2010's trunk muscles'), no "
                        f"pennation; {rule}.")
    return spec


HUMAN_FULL_SOURCE = (
    "The human (models/human.json) with arms and a bendable spine, the report's future work: "
    "feet, shanks, thighs and the 8 leg muscles of Rajagopal et al. 2016 as in the human; the "
    "human's HAT split by de Leva's (1996) male mass fractions into a pelvis (lower trunk), a "
    "torso (middle and upper trunk with the head) and both arms lumped with the elbow locked "
    "straight, with the HAT's total mass and height. A lumbar joint (L3/L4, at the omphalion) "
    "with the erector spinae (ES) and the obliques (ABD) of Hamner, Seth & Delp 2010 "
    "(opensim-org/opensim-models, FullBodyModel_Hamner2010_v2_0.osim); a shoulder joint with "
    "the flexors (SFLEX: anterior deltoid, clavicular pectoralis major, coracobrachialis) and "
    "the extensors (SEXT: latissimus dorsi, teres major, posterior deltoid) of Holzbaur, Murray "
    "& Delp 2005 (quoted from memory: no copy of that model was at hand). Every muscle has "
    "Millard 2012 curves and first-order activation dynamics; the upper body's tendons are "
    "rigid. Every value names its source in the body or muscle. The human's initial pose, "
    "squat (the arms hanging), curriculum, standing rule and `head` measure. Generated by "
    "tools/models/make_models.py, checked by tools/models/check_models.py.")


def human_full_muscles(on, lumbar, shoulder, arm_cm):
    """The four muscles of human_full: points in hip-relative trunk coordinates (torso and
    pelvis) or arm coordinates (local x from the hand towards the shoulder, +y posterior)."""
    lx, ly = lumbar
    sx, sy = shoulder
    # A straight line from a torso point to an arm point changes the sign of its moment arm
    # where the arm point crosses the line through the torso point and the joint, so each
    # shoulder muscle's torso point lies on the line through the joint at the direction the
    # arm takes 5 deg beyond either end of SHOULDER_RANGE (at -55 and +125 deg): its moment arm
    # keeps its sign over the whole range and is largest in the middle.
    # The arm's direction at shoulder angle q is (up, forward) = (-cos q, sin q) in the torso's
    # frame; at q_mid +- 90 deg it is +-(sin q_mid, cos q_mid).
    assert abs(SHOULDER_RANGE[1] - SHOULDER_RANGE[0] - 170.0) < 1e-9
    q_mid = (SHOULDER_RANGE[0] + SHOULDER_RANGE[1]) / 2 * DEG
    up, fwd = math.sin(q_mid), math.cos(q_mid)

    def arm(below_shoulder, y):
        return [r4(arm_cm - below_shoulder), r4(y)]

    ho = "Holzbaur, Murray & Delp 2005 (Ann Biomed Eng 33:829) upper-limb model, per arm, " \
         "quoted from memory; x2 for the two lumped arms"
    return [
        muscle("SFLEX", 2 * 1749.0, 0.10, 0.7, [
            node("torso", on("torso", [sx + 0.02, sy - 0.11])),
            node("torso", on("torso", [sx + 0.04 * up, sy - 0.04 * fwd]), "sliding"),
            node("arms", arm(0.13, 0.0))],
            "Shoulder flexors lumped: anterior deltoid, clavicular pectoralis major and "
            f"coracobrachialis. F_max {2 * 1749:g} N = 2 x (1142.6 + 364.4 + 242.5) N "
            f"(DELT1, PECM1, CORB; {ho}). L_opt 0.10 m: their force-weighted optimal fibre "
            "length (0.098, 0.144, 0.068 m, same source). Mass 0.7 kg both arms (approximate). "
            "Origin on the medial clavicle (the clavicular pectoralis' origin, 11 cm in front "
            "of and 2 cm above the shoulder centre), a SLIDING node over the coracoid and "
            "acromion 4 cm from the shoulder centre, in front of and above it (the direction "
            "of the arm at 125 deg of flexion; see human_full_muscles), insertion at the "
            "deltoid tuberosity, 13 cm below the shoulder: flexion moment arm 2.7 cm hanging, 4.0 cm at 50 deg, 0.5 cm at the "
            "range's ends. Peak isometric moment of both arms 139 N m at 50 deg (`validate "
            "torque-angle`), about 70 N m per arm, of the order of the 60-75 N m of "
            "isometric shoulder flexion in young men (quoted from memory; a check, not a fit)."),
        muscle("SEXT", 2 * 1745.0, 0.21, 1.1, [
            node("torso", on("torso", [lx + 0.04, 0.13])),
            node("torso", on("torso", [sx - 0.10 * up, sy + 0.10 * fwd]), "sliding"),
            node("arms", arm(0.05, 0.0))],
            "Shoulder extensors lumped: latissimus dorsi, teres major and posterior deltoid. "
            f"F_max {2 * 1745:g} N = 2 x (389.1 + 389.1 + 281.7 + 425.4 + 259.9) N (LAT1-3, "
            f"TMAJ, DELT3; {ho}). L_opt 0.21 m: their force-weighted optimal fibre length "
            "(LAT 0.23-0.28, TMAJ 0.16, DELT3 0.14 m, same source). Mass 1.1 kg both arms "
            "(approximate). Origin on the lower posterior thorax 4 cm above the lumbar joint "
            "(the latissimus' thoracic part; its lumbar and iliac origins are not modelled, so "
            "it does not span the lumbar joint), a SLIDING node 10 cm behind and below the "
            "shoulder centre (the scapula's lower angle, in the direction of the arm at 55 deg "
            "of extension; see human_full_muscles), insertion on the proximal humerus 5 cm "
            "below the shoulder: extension moment arm 5.0 cm hanging, 0.3-1.7 cm at the "
            "range's ends. Peak isometric moment of both arms 173 N m at 10 deg (`validate "
            "torque-angle`), about 87 N m per arm, of the order of the 80-100 N m of isometric "
            "shoulder extension in young men (quoted from memory; a check, not a fit)."),
        muscle("ES", 2 * 2500.0, 0.12, 1.4, [
            node("pelvis", on("pelvis", [lx - 0.07, ly + ES_BEHIND])),
            node("torso", on("torso", [lx + 0.03, ly + ES_BEHIND]), "sliding"),
            node("torso", on("torso", [lx + 0.16, ly + ES_BEHIND]))],
            "Lumbar erector spinae, both sides (trunk extensors): ercspn_r and ercspn_l of "
            f"{HAMNER}: F_max 2 x 2500 N, L_opt 0.12 m (its tendon slack length 0.03 m). "
            "Mass 1.4 kg (approximate). Sacrum and iliac crest, 7 cm below the lumbar joint, to "
            f"the lower ribs, 16 cm above it, {100 * ES_BEHIND:.1f} cm behind the joint: the "
            "source's moment arm about lumbar_extension at 0 deg (OpenSim 4.6: 4.27 cm; 2.70 "
            "cm at 30 deg of flexion, 5.01 cm at 20 deg of extension; ours 4.27 cm at 0, 2.99 at 30 deg of flexion and 4.76 "
            "at 15 deg of extension). Peak isometric extension moment 228 N m at 15 deg of extension (`validate "
            "torque-angle`), inside the 200-300 N m of maximal trunk extension in young men "
            "(e.g. McGill 1998; quoted from memory; a check, not a fit)."),
        muscle("ABD", 2 * (900.0 + 900.0), 0.11, 0.9, [
            node("pelvis", on("pelvis", [0.03, ly - ABD_FRONT])),
            node("torso", on("torso", [lx + 0.22, ly - ABD_FRONT]))],
            "Abdominals, both sides (trunk flexors): the internal and external obliques of "
            f"{HAMNER} (intobl 900 N, L_opt 0.10 m; extobl 900 N, L_opt 0.12 m; per side): "
            "F_max 2 x (900 + 900) N, L_opt 0.11 m (their mean weighted by F_max; rectus "
            "abdominis is not in the source). Mass 0.9 kg (approximate). Pubic crest, 3 cm "
            "above the hip, to the costal cartilages 22 cm above the lumbar joint, "
            f"{100 * ABD_FRONT:.1f} cm in front of it: the source's moment arm about "
            "lumbar_extension at 0 deg (OpenSim 4.6, the two muscles' mean weighted by F_max: "
            "5.78 cm; intobl 5.28, extobl 6.28 cm; at 30 deg of flexion 6.69 cm, ours 9.40 cm: this line's moment arm grows faster "
            "with flexion than the source's). "
            "Peak isometric flexion moment 267 N m at 22 deg of flexion (`validate "
            "torque-angle`): above the 140-200 N m of maximal trunk flexion in young men "
            "(quoted from memory; a check, not a fit: the source's obliques, projected into "
            "the plane, would pull less)."),
    ]


HAMNER = ("Hamner, Seth & Delp 2010 (J Biomech 43:2709; opensim-org/opensim-models, "
          "Models/Hamner/FullBodyModel_Hamner2010_v2_0.osim, Thelen 2003 muscles)")
# The trunk muscles' lines lie this far behind (ES) and in front of (ABD) the lumbar joint
# centre: their source's moment arms about lumbar_extension at 0 deg, OpenSim 4.6 on
# FullBodyModel_Hamner2010_v2_0.osim (ercspn_r 4.27 cm; intobl_r 5.28 and extobl_r 6.28 cm,
# weighted by F_max 5.78 cm), as tools/models/hamner2010_reference.py prints them.
ES_BEHIND = 0.0427
ABD_FRONT = 0.0578


# --------------------------------------------------------------------------------------------
# Ostrich (paper section 4.1, Figure 4): the human leg with the short knee removed and RF, HAMS,
# VAS flipped to the back of the backward-bending middle joint
# --------------------------------------------------------------------------------------------
def ostrich():
    # segment frames as in the human model: foot (toes) local x forward, y up; tarsometatarsus
    # ("shank"), tibiotarsus ("thigh"): local x from the distal to the proximal joint, local +y
    # posterior; trunk: local x forward (towards the neck), local +y dorsal (up). This is the
    # human trunk pitched forward by 90 deg, so the human attachment points carry over.
    foot_size = [0.27, 0.05]
    tmt_size = [0.48, 0.07]
    tib_size = [0.50, 0.14]
    trunk_size = [1.0, 0.45]
    mtp_on_foot = [-0.09, 0.065]  # 4.5 cm in front of the back of the toe pad, 9 cm up
    hip_on_trunk = [-0.025, -0.12]  # hip 2.5 cm behind, 12 cm below the trunk COM
    sh = tmt_size[0] / 2
    th = tib_size[0] / 2
    a_tmt = PI2 + 20 * math.pi / 180  # tarsometatarsus leans 20 deg back
    a_tib = PI2 - 30 * math.pi / 180  # tibiotarsus leans 30 deg forward
    a_trunk = 0.0  # horizontal trunk
    m_foot, m_tmt, m_tib, m_trunk = 1.5, 3.0, 15.5, 80.0
    src = ("Approximate ostrich data (the paper gives none: 'we can not get the real anatomical "
           "data'); both legs lumped, total 100 kg, an adult ostrich weighing 90-130 kg. ")
    bodies = [
        {"name": "foot", "mass": m_foot, "inertia": r6(box_inertia(m_foot, foot_size)),
         "size": foot_size, "angle": 0.0,
         "position": [r4(-mtp_on_foot[0]), foot_size[1] / 2],
         "source": src + "Toes (digits III+IV) with the metatarsophalangeal pad, 0.27 x 0.05 m "
         "box, MTP joint 9 cm above the ground, toes 0.225 m long in front of it; 1.5 kg; "
         "inertia of a uniform box."},
        {"name": "tmt", "mass": m_tmt, "inertia": r6(box_inertia(m_tmt, tmt_size)),
         "size": tmt_size, "angle": r4(a_tmt),
         "source": src + "Tarsometatarsus (plays the human shank), 0.48 m (ostrich TMT "
         "~0.45-0.5 m), 3.0 kg (bone, tendons, skin; little muscle), uniform-box inertia."},
        {"name": "tibiotarsus", "mass": m_tib, "inertia": r6(box_inertia(m_tib, tib_size)),
         "size": tib_size, "angle": r4(a_tib),
         "source": src + "Tibiotarsus (plays the human thigh; the short femur/knee is removed "
         "as in the paper, so it joins the trunk directly), 0.50 m (ostrich tibiotarsus "
         "~0.5-0.55 m), 15.5 kg (the heavy 'drumstick' muscles), uniform-box inertia with the "
         "COM at mid-length (real COM is more proximal)."},
        {"name": "trunk", "mass": m_trunk, "inertia": r6(box_inertia(m_trunk, trunk_size)),
         "size": trunk_size, "angle": a_trunk,
         "source": src + "Trunk with neck, head, wings, femora and thigh muscles: 80 kg, "
         "horizontal 1.0 x 0.45 m box (uniform-box inertia); hip 2.5 cm behind and 12 cm below "
         "the COM so the whole-body COM is over the toes."},
    ]
    joints = [
        {"name": "mtp", "parent": "foot", "child": "tmt", "parent_anchor": mtp_on_foot,
         "child_anchor": [-sh, 0.0],
         # q = 90 deg: TMT vertical; 15 deg forward .. 75 deg back
         "limits": [r4(75 * math.pi / 180), r4(165 * math.pi / 180)]},
        {"name": "intertarsal", "parent": "tmt", "child": "tibiotarsus",
         "parent_anchor": [sh, 0.0], "child_anchor": [-th, 0.0],
         # backward-bending: 150 deg flexion (negative) .. 3 deg hyperextension
         "limits": [-2.62, 0.05]},
        {"name": "hip", "parent": "tibiotarsus", "child": "trunk", "parent_anchor": [th, 0.0],
         "child_anchor": hip_on_trunk,
         # q = trunk - tibiotarsus; -90 deg: tibiotarsus perpendicular to the trunk
         "limits": [-2.1, 0.05]},
    ]
    pad = ["foot", [mtp_on_foot[0] - 0.04, mtp_on_foot[1] - 0.02]]  # flexor tendons behind MTP
    itj_pulley = ["tibiotarsus", [-th - 0.03, 0.04]]  # back of the intertarsal joint
    tmt_top_back = ["tmt", [sh - 0.09, 0.045]]  # 'hypotarsus' insertion, back of the TMT
    hx, hy = hip_on_trunk
    k = 1.2  # force and muscle-mass scale: 100 kg ostrich / 82.3 kg human model
    h = "Human-model muscle (models/human-calibrated.json) reused as in the paper; F_max and mass x1.2 " \
        "(body-mass ratio 100/82.3); slack fitted to this geometry (initial path {L0} m, " \
        "l~ {lt}). Approximate: no ostrich data were used. "
    hl = h + "L_opt as in the human model. "
    hp = h + ("L_opt 0.18 m instead of the human value: ostrich hip/thigh muscles have long "
              "fascicles (of order 0.1-0.3 m, e.g. Smith et al. 2006, J Anat; from memory, "
              "approximate), and this biarticular path has a large excursion. ")
    muscles = [
        muscle("SOL", r4(k * 4235.0), 0.05, r4(k * 0.7), [
            node("tmt", [0.09, 0.03]), node(*pad)],
            hl + "Posterior tarsometatarsus to the toe pad behind the MTP joint (a digital "
            "flexor / 'plantarflexor' of the MTP joint)."),
        muscle("GAS", r4(k * 3590.0), 0.06, r4(k * 0.55), [
            node("tibiotarsus", [-th + 0.06, 0.045]),
            node(itj_pulley[0], itj_pulley[1], "sliding"), node(*pad)],
            hl + "Posterior distal tibiotarsus, over the posterior intertarsal pulley (sliding "
            "node; this model's choice, so that the straight line does not cut through the "
            "flexed joint), to the toe pad. Not flipped: on the posterior side it is an "
            "intertarsal EXTENSOR and MTP 'plantarflexor' (like the bird's long digital "
            "flexors)."),
        muscle("OPF", r4(k * 2500.0), 0.04, r4(k * 0.6), [
            node("tmt", [-0.05, 0.025]), node("foot", [pad[1][0] + 0.01, pad[1][1] - 0.015])],
            hl + "Lower posterior tarsometatarsus to the toe pad."),
        muscle("TA", r4(k * 2000.0), 0.098, r4(k * 0.25), [
            node("tmt", [0.08, -0.035]), node("foot", [mtp_on_foot[0] + 0.04, 0.025])],
            hl + "Anterior tarsometatarsus to the top of the toes 4 cm in front of the MTP "
            "joint (digital extensor)."),
        muscle("VAS", r4(k * 6000.0), 0.09, r4(k * 2.4), [
            node("tibiotarsus", [0.0, 0.045]), node(itj_pulley[0], itj_pulley[1], "sliding"),
            node(*tmt_top_back)],
            hl + "FLIPPED to the back of the leg: posterior tibiotarsus, SLIDING over a pulley "
            "at the back of the intertarsal joint (the bird's tibial cartilage), to the back "
            "of the proximal tarsometatarsus: the main intertarsal extensor (cf. the bird's "
            "gastrocnemius)."),
        muscle("RF", r4(k * 1200.0), 0.18, r4(k * 0.35), [
            node("trunk", [hx + 0.04, hy - 0.05]),
            node(itj_pulley[0], itj_pulley[1], "sliding"), node(*tmt_top_back)],
            hp + "FLIPPED at the intertarsal joint: origin ventral, 4 cm in front of the hip "
            "(as in the human), then over the posterior intertarsal pulley (sliding) to the "
            "back of the tarsometatarsus: rotates the tibiotarsus back towards vertical "
            "relative to the trunk and extends the intertarsal joint."),
        muscle("HAMS", r4(k * 2700.0), 0.18, r4(k * 1.2), [
            node("trunk", [hx - 0.06, hy + 0.06]), node("tmt", [sh - 0.045, -0.025])],
            hp + "FLIPPED at the intertarsal joint: origin dorsal, 6 cm behind the hip "
            "(postacetabular ilium), insertion on the FRONT of the proximal tarsometatarsus: "
            "intertarsal flexor."),
        muscle("GMAX", r4(k * 3000.0), 0.18, r4(k * 1.6), [
            node("trunk", [hx + 0.08, hy + 0.10]),
            node("trunk", [hx - 0.05, hy + 0.06], "sliding"),
            node("tibiotarsus", [th - 0.16, 0.03])],
            h + "L_opt 0.18 m instead of the human 0.14 m: ostrich hip muscles have long "
            "fascicles (of order 0.1-0.3 m, e.g. Smith et al. 2006, J Anat; from memory, "
            "approximate). Not flipped: dorsal to the hip, wrapping over a sliding node 5 cm behind and "
            "6 cm above the hip, to the posterior tibiotarsus 16 cm below the hip."),
    ]
    # initial l~ chosen so that both a crouch and the extended takeoff posture stay inside the
    # force-producing range (see the 'crouch' / 'takeoff' poses in check_models.py)
    lump_legs(muscles)
    targets = {"SOL": 0.95, "GAS": 0.95, "OPF": 0.95, "TA": 0.95, "VAS": 0.95, "RF": 0.9,
               "HAMS": 0.95, "GMAX": 1.0}
    spec = {
        "name": "ostrich",
        "source": "Ostrich after the paper (section 4.1, Figure 4): 'the human leg with the "
        "short knee joint removed and RF, HAMS, VAS flipped' to suit the backward-bending "
        "leg. Segments: toes (foot), tarsometatarsus, tibiotarsus, trunk; joints mtp (plays "
        "the human ankle), intertarsal (the human knee, bending backward), hip. All anatomical "
        "and inertial values are approximate (the paper had no anatomical data); see each "
        "body and muscle. Faces +x, trunk horizontal. Measures A (top-left corner of the "
        "trunk) and B (top-middle). Generated by tools/models/make_models.py.",
        "bodies": bodies,
        "joints": joints,
        "ground": {"friction_body": "foot",
                   "friction_point": [foot_size[0] / 2, -foot_size[1] / 2],
                   "contact_bodies": ["foot", "tmt", "tibiotarsus", "trunk"]},
        "muscles": muscles,
        "measures": [
            {"name": "A", "body": "trunk", "point": [-trunk_size[0] / 2, trunk_size[1] / 2]},
            {"name": "B", "body": "trunk", "point": [0.0, trunk_size[1] / 2]},
            {"name": "toe", "body": "foot", "point": [foot_size[0] / 2, -foot_size[1] / 2]},
        ],
    }
    return mass_once(finish_functional(spec, []))


# --------------------------------------------------------------------------------------------
# Fish (paper section 4.1, Figure 5): three segments lying on the ground, long tail at the left
# --------------------------------------------------------------------------------------------
def fish():
    w = 0.06  # in-plane thickness: the fish lies on its side, so this is its width
    tail_size = [0.24, w]
    body_size = [0.16, w]
    head_size = [0.10, w]
    m_tail, m_body, m_head = 0.7, 1.0, 0.35
    tl, bl, hl = tail_size[0] / 2, body_size[0] / 2, head_size[0] / 2
    y = w / 2
    src = ("Approximate, invented for a ~2 kg fish lying on its side (the paper gives no "
           "data): ")
    bodies = [
        {"name": "tail", "mass": m_tail, "inertia": r6(box_inertia(m_tail, tail_size)),
         "size": tail_size, "angle": 0.0, "position": [-(bl + tl), y],
         "source": src + "long tail segment (caudal peduncle + fin) 0.24 m, 0.7 kg, uniform "
         "box; lies flat on the ground, left of the body."},
        {"name": "body", "mass": m_body, "inertia": r6(box_inertia(m_body, body_size)),
         "size": body_size, "angle": 0.0,
         "source": src + "middle trunk segment 0.16 m, 1.0 kg, uniform box."},
        {"name": "head", "mass": m_head, "inertia": r6(box_inertia(m_head, head_size)),
         "size": head_size, "angle": 0.0,
         "source": src + "short head segment 0.10 m, 0.35 kg, uniform box, at the right."},
    ]
    lim = [-1.05, 1.05]  # +-60 deg of lateral bending at each joint
    joints = [
        {"name": "tail_joint", "parent": "tail", "child": "body", "parent_anchor": [tl, 0.0],
         "child_anchor": [-bl, 0.0], "limits": lim},
        {"name": "head_joint", "parent": "body", "child": "head", "parent_anchor": [bl, 0.0],
         "child_anchor": [-hl, 0.0], "limits": lim},
    ]
    fsrc = ("Approximate: the paper's fish muscles are unspecified. Nodes on the flank "
            "surface (moment arm 3 cm, half the width, when straight); a SLIDING node at the "
            "flank corner over each spanned joint keeps the line on its own side of the joint "
            "when bending (without it the convex-side strand cuts across the joint and its "
            "moment arm changes sign beyond ~45 deg). ")
    per = " Initial path {L0} m, slack fitted so l~ = {lt} when straight."
    muscles = []
    for side, sgn, a, b, c in (("upper", 1, "M1", "M3", "M5"), ("lower", -1, "M2", "M4", "M6")):
        muscles.append(muscle(a, 400.0, 0.12, 0.08, [
            node("tail", [tl - 0.10, sgn * y]), node("tail", [tl, sgn * y], "sliding"),
            node("body", [-bl + 0.08, sgn * y])],
            fsrc + f"{side.capitalize()} side across the tail joint (10 cm on the tail, 8 cm on the body). "
            "F_max 400 N (max moment with M5/M6: ~21 Nm at the tail joint, ~14x the "
            "gravitational moment of body+head about it, ~25x that of the tail); L_opt 0.12 m "
            "(so +-60 deg of bending keeps l~ in ~0.75-1.25); mass 0.08 kg." + per))
        muscles.append(muscle(b, 150.0, 0.12, 0.04, [
            node("body", [bl - 0.08, sgn * y]), node("body", [bl, sgn * y], "sliding"),
            node("head", [-hl + 0.08, sgn * y])],
            fsrc + f"{side.capitalize()} side across the head joint (8 cm on the body, 8 cm on the head). "
            "F_max 150 N (with M5/M6 ~13 Nm, ~80x the head's gravitational moment); L_opt "
            "0.12 m; mass 0.04 kg." + per))
        muscles.append(muscle(c, 300.0, 0.25, 0.10, [
            node("tail", [-0.02, sgn * y]), node("tail", [tl, sgn * y], "sliding"),
            node("body", [bl, sgn * y], "sliding"), node("head", [-hl + 0.08, sgn * y])],
            fsrc + f"{side.capitalize()} side from the tail (14 cm before the tail joint) along the whole "
            "body flank (sliding over both joint corners) to the head, spanning both joints. "
            "F_max 300 N; L_opt 0.25 m; mass 0.10 kg." + per))
    muscles.sort(key=lambda m: int(m["name"][1:]))
    targets = {f"M{i}": 1.0 for i in range(1, 7)}
    spec = {
        "name": "fish",
        "source": "Simplified fish after the paper (section 4.1, Figure 5): three segments "
        "lying on the ground in a row, long tail at the left (-x), short head at the right, "
        "two hinges, six muscles placed symmetrically on the upper (+y) and lower (-y) side "
        "(M1/M2 tail joint, M3/M4 head joint, M5/M6 both joints; every strand slides over "
        "a flank-corner node at each joint it spans), the friction joint at the tail's bottom-left corner, measurement point on the "
        "head. All values approximate (~2 kg fish). Generated by tools/models/make_models.py.",
        "bodies": bodies,
        "joints": joints,
        "ground": {"friction_body": "tail", "friction_point": [-tl, -y],
                   "contact_bodies": ["tail", "body", "head"]},
        "muscles": muscles,
        "measures": [
            {"name": "head", "body": "head", "point": [0.0, 0.0]},
            {"name": "head_tip", "body": "head", "point": [hl, y]},
        ],
    }
    return mass_once(finish_functional(spec, []))


# --------------------------------------------------------------------------------------------
# JSON output with short numeric arrays on one line
# --------------------------------------------------------------------------------------------
def dumps(obj, indent=0):
    pad = "  " * indent
    if isinstance(obj, dict):
        items = [f'{pad}  {json.dumps(k)}: {dumps(v, indent + 1).lstrip()}'
                 for k, v in obj.items()]
        return pad + "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list):
        if all(isinstance(x, (int, float, str)) for x in obj):
            return pad + "[" + ", ".join(json.dumps(x) for x in obj) + "]"
        return pad + "[\n" + ",\n".join(dumps(x, indent + 1) for x in obj) + "\n" + pad + "]"
    return pad + json.dumps(obj)


def write(spec, check=False):
    """Write models/<name>.json, or with `check` only compare: True if the file holds exactly
    what this script generates."""
    path = os.path.join(ROOT, "models", spec["name"] + ".json")
    text = dumps(spec) + "\n"
    rel = os.path.relpath(path, ROOT)
    if check:
        try:
            with open(path) as f:
                same = f.read() == text
        except FileNotFoundError:
            same = False
        print(("up to date: " if same else "DIFFERS from what make_models.py generates: ") + rel)
        return same
    with open(path, "w") as f:
        f.write(text)
    print("wrote", rel)
    return True


def main(argv):
    """`make_models.py` writes every model; `make_models.py --check` writes nothing and exits 1
    if a model file differs from what this script generates (edit the script, not the file)."""
    if "--fit-paths" in argv[1:]:
        fit_h0914_paths()
        return 0
    if "--fit-paths-rajagopal" in argv[1:]:
        fit_raj16_paths()
        return 0
    if "--path-table-rajagopal" in argv[1:]:
        import fit_paths
        fit_paths.write_table(raj16_spec(), raj16_table_muscles(), RAJ16_REFERENCE,
                              os.path.join(ROOT, "docs", "validation", "human_rajagopal_paths.csv"),
                              os.path.join(ROOT, "docs", "validation", "human_rajagopal_paths.svg"),
                              "Rajagopal et al. 2016")
        return 0
    if "--path-table" in argv[1:]:
        import fit_paths
        fit_paths.write_table(h0914_spec(), HUMAN0914)
        return 0
    check = "--check" in argv[1:]
    builders = {"human-calibrated": human, "human-full": human_full, "human-h0914": human_h0914,
                "human": human_rajagopal,
                "ostrich": ostrich, "fish": fish}
    ok = all([write(b(), check) for b in builders.values()])
    if not ok:
        print("regenerate with: python3 tools/models/make_models.py")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
