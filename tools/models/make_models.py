#!/usr/bin/env python3
"""Writes models/human.json, models/ostrich.json and models/fish.json (stdlib only).

The model files are the product; this script is how they were made, so that attachment points
can be retuned and the files regenerated. Every tendon slack length is fitted to this simplified
geometry: slack = (initial musculotendon path length) - (target initial l~) * L_opt, so the
initial normalised fibre length is the stated target; the literature slack length is quoted in
each muscle's `source` for comparison. Check the result with check_models.py.

Usage:  python3 tools/models/make_models.py          (writes into models/)
"""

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
                          f"CALIBRATED effective L_opt {lopt} m = {w:g} x the literature {lit} m "
                          f"(HUMAN_FIBRE_SCALE: the width of the measured torque-angle curve), "
                          f"max_velocity {10.0 / w:.4g} L_opt/s keeps the literature fibres' "
                          f"{10 * lit:.2f} m/s; ")
                       + f"path length {lo:.3f}-{hi:.3f} m "
                       f"over the functional range (excursion {span:.2f} L_opt); slack "
                       f"{m['slack_length']} m puts the relaxed fibre at l~ = {s_mid:g} at its "
                       f"middle{' (calibrated: HUMAN_RELAXED_AT_MID)' if s_mid != 1.0 else ''}; "
                       f"tendon strain {e0:g} at F_max (van Soest & Bobbert 1993).")
    return spec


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
        "name": "human",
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
    if compliant:
        return mass_once(finish_compliant(spec, [], HUMAN_RELAXED_AT_MID, HUMAN_FIBRE_SCALE))
    return mass_once(finish_functional(spec, []))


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
    h = "Human-model muscle (models/human.json) reused as in the paper; F_max and mass x1.2 " \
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


def write(spec):
    path = os.path.join(ROOT, "models", spec["name"] + ".json")
    with open(path, "w") as f:
        f.write(dumps(spec) + "\n")
    print("wrote", os.path.relpath(path, ROOT))


def main(argv):
    builders = {"human": human, "ostrich": ostrich, "fish": fish}
    for b in builders.values():
        write(b())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
