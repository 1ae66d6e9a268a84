#!/usr/bin/env python3
"""Geometry checks for the JSON models in models/ (stdlib only).

For every model file it

* places the initial pose exactly as the model format describes it (first body from its
  `position`, every other body without `position` from the joint in which it is the child, so
  that parent_anchor and child_anchor coincide);
* checks that no corner of a contact body is below y = -1e-9, that the friction point is on the
  ground, and that every joint angle angle(child) - angle(parent) lies inside its limits;
* computes every muscle's musculotendon path length (sum of straight world-space segments through
  all nodes, sliding nodes included), its normalised fibre length
  l~ = (path - slack_length) / optimal_length, and its moment arm about every joint it spans,
  r = -dL/dq (central finite difference, rotating the distal chain about the joint), in the
  initial pose and over each joint's range in 15 degree steps;
* evaluates l~ (and the moment arms) in a few named reference poses of the model (squat,
  takeoff, ...), defined below, which are not part of the JSON.

The force columns use MuJoCo's piecewise-quadratic active force-length bump and passive curve
with the model's fl_min / fl_max / fp_max (defaults 0.5 / 1.6 / 1.3). That is an assumption
about the simulator's curves, printed only to judge whether a muscle can produce force.

Usage:  python3 tools/models/check_models.py [model.json ...]   (default: models/*.json)
Exit status 1 if any check fails.
"""

import glob
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
DEG = math.pi / 180.0

# --------------------------------------------------------------------------------------------
# Per-model annotations (not part of the model format): what +q means for each joint, and
# reference poses given as joint angles q (rad). The foot/root orientation does not change any
# path length, so a pose is fully described by its joint angles.
# --------------------------------------------------------------------------------------------
ANNOTATIONS = {
    "human": {
        "joints": {
            "ankle": "+q = plantarflexion (q = 90 deg: shank perpendicular to foot)",
            "knee": "+q = flexion (q = 0: straight)",
            "hip": "+q = extension (q = 0: trunk in line with thigh; flexion is negative)",
        },
        "poses": {
            # typical squat-jump start (Pandy 1990 / Bobbert 1996 style): ankle ~25 deg
            # dorsiflexed, knee ~95 deg flexed, hip ~85 deg flexed
            "deep squat": {"ankle": (90 - 25) * DEG, "knee": 95 * DEG, "hip": -85 * DEG},
            "half squat": {"ankle": (90 - 18) * DEG, "knee": 60 * DEG, "hip": -50 * DEG},
            # near takeoff: ankle ~30 deg plantarflexed, knee ~10 deg, hip ~5 deg flexed
            "takeoff": {"ankle": (90 + 30) * DEG, "knee": 10 * DEG, "hip": -5 * DEG},
        },
    },
    "human-full": {
        "joints": {
            "ankle": "+q = plantarflexion (q = 90 deg: shank perpendicular to foot)",
            "knee": "+q = flexion (q = 0: straight)",
            "hip": "+q = extension (q = 0: pelvis in line with thigh; flexion is negative)",
            "lumbar": "+q = extension (q = 0: torso in line with pelvis; flexion is negative)",
            "shoulder": "+q = flexion (arms raised forward; q = 0: arms along the torso)",
        },
        "poses": {
            # the human's three poses (the leg muscles' ranges are the human's) ...
            "deep squat": {"ankle": (90 - 25) * DEG, "knee": 95 * DEG, "hip": -85 * DEG},
            "half squat": {"ankle": (90 - 18) * DEG, "knee": 60 * DEG, "hip": -50 * DEG},
            "takeoff": {"ankle": (90 + 30) * DEG, "knee": 10 * DEG, "hip": -5 * DEG},
            # ... and the arm swing and trunk of a countermovement jump with arms: arms back
            # at the bottom of the dip, forward and up at takeoff; the trunk flexed in the dip
            "arms back": {"shoulder": -45 * DEG, "lumbar": -30 * DEG},
            "arms up": {"shoulder": 120 * DEG, "lumbar": 10 * DEG},
        },
        # muscle -> (joint, sign): the moment arm must keep this sign over the joint's whole
        # range (checked at every degree)
        "keeps_sign": {"SFLEX": ("shoulder", +1), "SEXT": ("shoulder", -1),
                       "ES": ("lumbar", +1), "ABD": ("lumbar", -1)},
    },
    "ostrich": {
        "joints": {
            "mtp": "+q = tarsometatarsus tilts back (human 'plantarflexion' sense)",
            "intertarsal": "+q = extension (backward-bending 'knee'; flexion is negative)",
            "hip": "+q = tibiotarsus rotates forward relative to the trunk (crouch)",
        },
        "poses": {
            # trunk kept horizontal (mtp + intertarsal + hip = 0): hip 0.30 m lower than standing
            "crouch": {"mtp": 130 * DEG, "intertarsal": -105 * DEG, "hip": -25 * DEG},
            # legs nearly straight: TMT 5 deg back, tibiotarsus 80 deg
            "takeoff": {"mtp": 95 * DEG, "intertarsal": -15 * DEG, "hip": -80 * DEG},
        },
    },
    "fish": {
        "joints": {
            "tail_joint": "+q = body bends up (CCW) relative to the tail",
            "head_joint": "+q = head bends up (CCW) relative to the body",
        },
        "poses": {
            "U up": {"tail_joint": 50 * DEG, "head_joint": 50 * DEG},
            "U down": {"tail_joint": -50 * DEG, "head_joint": -50 * DEG},
        },
    },
}
# the human with Human0914's muscles (make_models.py human_h0914): the human's joints and poses
ANNOTATIONS["human-h0914"] = ANNOTATIONS["human"]
# the calibrated human (make_models.py human) has the same skeleton, joints and poses as the
# human of Rajagopal 2016's muscles (make_models.py human_rajagopal, the built-in "human")
ANNOTATIONS["human-calibrated"] = ANNOTATIONS["human"]


# --------------------------------------------------------------------------------------------
# Field names accepted by crates/strand-sim/src/spec.rs (every struct has deny_unknown_fields)
# --------------------------------------------------------------------------------------------
FIELDS = {
    "model": ({"name", "bodies"}, {"source", "gravity", "timestep", "joints", "ground",
                                   "muscles", "measures", "solver", "starts_airborne",
                                   "standing", "poses", "curriculum"}),
    "curriculum": ({"pose"}, {"first_knots", "first_duration", "first_initial_mean",
                              "first_population", "first_generations", "delay", "rest",
                              "rest_muscles", "knots", "duration", "stages", "population",
                              "generations", "sigma", "max_loss", "min_step", "max_stages"}),
    "body": ({"name", "mass", "inertia", "size"}, {"angle", "position", "velocity", "source"}),
    "joint": ({"name", "parent", "child", "parent_anchor", "child_anchor"}, {"limits"}),
    "ground": ({"friction_body", "friction_point"}, {"contact_bodies"}),
    "muscle": ({"name", "max_force", "optimal_length", "slack_length", "nodes"},
               {"max_velocity", "mass", "strain_max", "min_segment_fraction", "fl_min",
                "fl_max", "fv_max", "fp_max", "activation_dynamics", "initial_activation",
                "tendon_strain", "fibre_damping", "curves", "millard_curves", "pennation",
                "source"}),
    "node": ({"body", "point"}, {"kind", "s"}),
    "measure": ({"name", "body", "point"}, set()),
    "solver": (set(), {"implicit_strands", "post_stabilization", "active_set_iterations",
                       "kkt_tolerance", "liftoff_height", "strand_mass_floor",
                       "tendon_stiffness_damping"}),
    "activation": (set(), {"tau_act", "tau_deact"}),
}


def check_fields(spec):
    """Errors for unknown or missing fields (a mirror of the serde structs)."""
    errs = []

    def chk(obj, kind, where):
        req, opt = FIELDS[kind]
        if not isinstance(obj, dict):
            errs.append(f"{where}: not an object")
            return
        for k in obj:
            if k not in req and k not in opt:
                errs.append(f"{where}: unknown field {k!r}")
        for k in req:
            if k not in obj:
                errs.append(f"{where}: missing field {k!r}")

    chk(spec, "model", "model")
    for b in spec.get("bodies", []):
        chk(b, "body", f"body {b.get('name')}")
        if b.get("mass", 1) <= 0 or b.get("inertia", 1) <= 0 or min(b.get("size", [1, 1])) <= 0:
            errs.append(f"body {b.get('name')}: mass, inertia and size must be > 0")
    for j in spec.get("joints", []):
        chk(j, "joint", f"joint {j.get('name')}")
    if "ground" in spec:
        chk(spec["ground"], "ground", "ground")
    if "solver" in spec:
        chk(spec["solver"], "solver", "solver")
    names = [b.get("name") for b in spec.get("bodies", [])]
    for pose, angles in spec.get("poses", {}).items():
        for body in angles:
            if body not in names:
                errs.append(f"pose {pose}: unknown body {body!r}")
    if "curriculum" in spec:
        chk(spec["curriculum"], "curriculum", "curriculum")
        if spec["curriculum"].get("pose") not in spec.get("poses", {}):
            errs.append(f"curriculum: unknown pose {spec['curriculum'].get('pose')!r}")
        muscle_names = [m.get("name") for m in spec.get("muscles", [])]
        for name in spec["curriculum"].get("rest_muscles", {}):
            if name not in muscle_names:
                errs.append(f"curriculum: unknown muscle {name!r} in rest_muscles")
    for m in spec.get("muscles", []):
        chk(m, "muscle", f"muscle {m.get('name')}")
        if "activation_dynamics" in m:
            chk(m["activation_dynamics"], "activation", f"muscle {m.get('name')} activation")
        if len(m.get("nodes", [])) < 2:
            errs.append(f"muscle {m.get('name')}: fewer than two nodes")
        ss = [n for n in m.get("nodes", []) if "s" in n]
        if ss and len(ss) != len(m["nodes"]):
            errs.append(f"muscle {m.get('name')}: give s on every node or on none")
        for n in m.get("nodes", []):
            chk(n, "node", f"muscle {m.get('name')} node")
            if n.get("kind", "attached") not in ("attached", "sliding", "free"):
                errs.append(f"muscle {m.get('name')}: bad node kind {n.get('kind')!r}")
            if n.get("body") not in names:
                errs.append(f"muscle {m.get('name')}: unknown body {n.get('body')!r}")
    for ms in spec.get("measures", []):
        chk(ms, "measure", f"measure {ms.get('name')}")
        if ms.get("body") not in names:
            errs.append(f"measure {ms.get('name')}: unknown body {ms.get('body')!r}")
    return errs


# --------------------------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------------------------
def rot(a, p):
    c, s = math.cos(a), math.sin(a)
    return (c * p[0] - s * p[1], s * p[0] + c * p[1])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def norm(a):
    return math.hypot(a[0], a[1])


class Model:
    def __init__(self, spec):
        self.spec = spec
        self.bodies = spec["bodies"]
        self.names = [b["name"] for b in self.bodies]
        self.bidx = {n: i for i, n in enumerate(self.names)}
        if len(self.bidx) != len(self.names):
            raise ValueError("duplicate body names")
        self.joints = spec.get("joints", [])
        for j in self.joints:
            for k in ("parent", "child"):
                if j[k] not in self.bidx:
                    raise ValueError(f"joint {j['name']}: unknown body {j[k]}")
        self.child_joint = {}
        for j in self.joints:
            if j["child"] in self.child_joint:
                raise ValueError(f"body {j['child']} is the child of two joints")
            self.child_joint[j["child"]] = j
        self.jidx = {j["name"]: i for i, j in enumerate(self.joints)}
        # initial pose straight from the spec
        self.pose0 = self.place_initial()
        self.q0 = {j["name"]: self.pose0[j["child"]][1] - self.pose0[j["parent"]][1]
                   for j in self.joints}

    # -- placement -----------------------------------------------------------------------------
    def place_initial(self):
        """The initial pose as the model format defines it."""
        pose = {}
        if "position" not in self.bodies[0]:
            raise ValueError("the first body must have a position")
        for b in self.bodies:
            a = b.get("angle", 0.0)
            if "position" in b:
                pose[b["name"]] = (tuple(b["position"]), a)
                continue
            j = self.child_joint.get(b["name"])
            if j is None:
                raise ValueError(f"body {b['name']} has no position and is no joint's child")
            if j["parent"] not in pose:
                raise ValueError(f"body {b['name']}: parent {j['parent']} is placed later")
            pc, pa = pose[j["parent"]]
            anchor = add(pc, rot(pa, j["parent_anchor"]))
            pose[b["name"]] = (sub(anchor, rot(a, j["child_anchor"])), a)
        return pose

    def place(self, q):
        """Pose with joint angles q (dict, missing joints keep their initial value); the first
        body keeps its initial position and angle; other bodies follow their parent joint.
        (Bodies that are not any joint's child keep their initial placement.)"""
        pose = {}
        root = self.names[0]
        pose[root] = self.pose0[root]
        for b in self.bodies[1:]:
            n = b["name"]
            j = self.child_joint.get(n)
            if j is None:
                pose[n] = self.pose0[n]
                continue
            pc, pa = pose[j["parent"]]
            a = pa + q.get(j["name"], self.q0[j["name"]])
            anchor = add(pc, rot(pa, j["parent_anchor"]))
            pose[n] = (sub(anchor, rot(a, j["child_anchor"])), a)
        return pose

    @staticmethod
    def world(pose, body, point):
        c, a = pose[body]
        return add(c, rot(a, point))

    def corners(self, pose, body):
        b = self.bodies[self.bidx[body]]
        hx, hy = b["size"][0] / 2, b["size"][1] / 2
        return [self.world(pose, body, (sx * hx, sy * hy))
                for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]

    # -- muscles -------------------------------------------------------------------------------
    def path_length(self, pose, m):
        pts = [self.world(pose, n["body"], n["point"]) for n in m["nodes"]]
        return sum(norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1))

    def length_at(self, q, m):
        return self.path_length(self.place(q), m)

    def moment_arm(self, q, m, joint, h=1e-6):
        qp = dict(q)
        qm = dict(q)
        base = q.get(joint, self.q0[joint])
        qp[joint] = base + h
        qm[joint] = base - h
        return -(self.length_at(qp, m) - self.length_at(qm, m)) / (2 * h)

    def spanned_joints(self, m):
        out = []
        for j in self.joints:
            if abs(self.moment_arm(self.q0, m, j["name"])) > 1e-9:
                out.append(j["name"])
                continue
            # a joint could have zero moment arm exactly at q0 but not elsewhere
            lo, hi = self.range_of(j)
            for t in (0.25, 0.5, 0.75):
                q = dict(self.q0)
                q[j["name"]] = lo + t * (hi - lo)
                if abs(self.moment_arm(q, m, j["name"])) > 1e-9:
                    out.append(j["name"])
                    break
        return out

    def range_of(self, j):
        if "limits" in j:
            return tuple(j["limits"])
        q0 = self.q0[j["name"]]
        return (q0 - math.pi / 2, q0 + math.pi / 2)

    def total_mass_com(self, pose):
        mt = 0.0
        cx = cy = 0.0
        for b in self.bodies:
            c, _ = pose[b["name"]]
            mt += b["mass"]
            cx += b["mass"] * c[0]
            cy += b["mass"] * c[1]
        return mt, (cx / mt, cy / mt)


# --------------------------------------------------------------------------------------------
# Force curves (MuJoCo's; assumption, for information only)
# --------------------------------------------------------------------------------------------
def fl_active(l, lmin=0.5, lmax=1.6):
    if l <= lmin or l >= lmax:
        return 0.0
    a = 0.5 * (lmin + 1.0)
    b = 0.5 * (1.0 + lmax)
    if l <= a:
        x = (l - lmin) / (a - lmin)
        return 0.5 * x * x
    if l <= 1.0:
        x = (1.0 - l) / (1.0 - a)
        return 1.0 - 0.5 * x * x
    if l <= b:
        x = (l - 1.0) / (b - 1.0)
        return 1.0 - 0.5 * x * x
    x = (lmax - l) / (lmax - b)
    return 0.5 * x * x


def fl_passive(l, lmax=1.6, fpmax=1.3):
    if l <= 1.0:
        return 0.0
    b = 0.5 * (1.0 + lmax)
    x = (l - 1.0) / (b - 1.0)
    if x <= 1.0:
        return fpmax * 0.5 * x * x
    return fpmax * (0.5 + (x - 1.0))


def muscle_curves(m, lt):
    lmin = m.get("fl_min", 0.5)
    lmax = m.get("fl_max", 1.6)
    fpmax = m.get("fp_max", 1.3)
    return fl_active(lt, lmin, lmax), fl_passive(lt, lmax, fpmax)


def ltilde(m, L):
    """The normalised fibre length with the tendon at its slack length; a pennated fibre
    (constant thickness L_opt sin(pennation), as OpenSim's) is longer than its projection."""
    along = L - m["slack_length"]
    h = m["optimal_length"] * math.sin(m.get("pennation", 0.0))
    return math.copysign(math.hypot(along, h), along) / m["optimal_length"]


# --------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------
def check_model(path, out=print):
    with open(path) as f:
        spec = json.load(f)
    ok = True

    def fail(msg):
        nonlocal ok
        ok = False
        out(f"  FAIL: {msg}")

    out("=" * 100)
    out(f"model {spec.get('name')!r}  ({os.path.relpath(path, ROOT)})")
    errs = check_fields(spec)
    for e in errs:
        fail(e)
    if errs:
        return False
    model = Model(spec)
    name = spec["name"]
    ann = ANNOTATIONS.get(name, {"joints": {}, "poses": {}})
    pose = model.pose0
    mt, com = model.total_mass_com(pose)
    mm = sum(m.get("mass", 0.0) for m in spec.get("muscles", []))
    out(f"  body mass {mt:.3f} kg (+ muscle mass {mm:.3f} kg); COM of bodies "
        f"({com[0]:+.4f}, {com[1]:.4f}) m")

    # bodies
    out("  bodies (initial pose):")
    for b in model.bodies:
        c, a = pose[b["name"]]
        ys = [p[1] for p in model.corners(pose, b["name"])]
        xs = [p[0] for p in model.corners(pose, b["name"])]
        out(f"    {b['name']:<10} m={b['mass']:7.3f} I={b['inertia']:6.3f} size={b['size']} "
            f"c=({c[0]:+.4f},{c[1]:.4f}) angle={a / DEG:7.2f} deg "
            f"x=[{min(xs):+.3f},{max(xs):+.3f}] y=[{min(ys):.4f},{max(ys):.4f}]")
    # bodies with explicit position that are also children: anchors must coincide
    for j in model.joints:
        pa = model.world(pose, j["parent"], j["parent_anchor"])
        ca = model.world(pose, j["child"], j["child_anchor"])
        if norm(sub(pa, ca)) > 1e-9:
            fail(f"joint {j['name']}: anchors {pa} and {ca} do not coincide")

    # ground
    g = spec.get("ground")
    contact = model.names
    if g is not None:
        contact = g.get("contact_bodies", model.names)
        fp = model.world(pose, g["friction_body"], g["friction_point"])
        out(f"  friction point on {g['friction_body']} at ({fp[0]:+.4f}, {fp[1]:.2e})")
        if abs(fp[1]) > 1e-9:
            fail(f"friction point at y = {fp[1]:.3e}, not on the ground")
        fb = model.bodies[model.bidx[g["friction_body"]]]
        if not (abs(abs(g["friction_point"][1]) - fb["size"][1] / 2) < 1e-12
                and abs(g["friction_point"][0]) <= fb["size"][0] / 2 + 1e-12):
            out("  note: friction point is not on the boundary of its box")
    for bn in contact:
        ymin = min(p[1] for p in model.corners(pose, bn))
        if ymin < -1e-9:
            fail(f"body {bn}: corner at y = {ymin:.4e} < 0")
    out(f"  contact bodies: {', '.join(contact)}; lowest corner y = "
        f"{min(min(p[1] for p in model.corners(pose, bn)) for bn in contact):.2e}")

    # support (corners touching the ground) vs COM, informative
    xs = [p[0] for bn in contact for p in model.corners(pose, bn) if abs(p[1]) < 1e-9]
    if xs:
        out(f"  corners on the ground span x = [{min(xs):+.4f}, {max(xs):+.4f}];"
            f" body COM x {com[0]:+.4f} -> "
            f"{'over the support' if min(xs) <= com[0] <= max(xs) else 'NOT over the support'}")

    # joints
    out("  joints (q = angle(child) - angle(parent)):")
    for j in model.joints:
        q = model.q0[j["name"]]
        lim = j.get("limits")
        s = f"    {j['name']:<12} q0 = {q:+.4f} rad ({q / DEG:+7.2f} deg)"
        if lim:
            s += f"  limits [{lim[0] / DEG:+.1f}, {lim[1] / DEG:+.1f}] deg"
            if not (lim[0] <= q <= lim[1]):
                fail(f"joint {j['name']}: q0 {q:.4f} outside limits {lim}")
            if lim[0] >= lim[1]:
                fail(f"joint {j['name']}: empty limits")
        s += "   " + ann["joints"].get(j["name"], "")
        out(s)

    # measures
    for ms in spec.get("measures", []):
        p = model.world(pose, ms["body"], ms["point"])
        out(f"  measure {ms['name']:<8} on {ms['body']:<8} at ({p[0]:+.4f}, {p[1]:.4f})")

    # muscles, initial pose
    muscles = spec.get("muscles", [])
    spans = {m["name"]: model.spanned_joints(m) for m in muscles}
    out("  muscles, initial pose (r > 0: tension drives +q; see joint notes above):")
    out(f"    {'muscle':<6} {'Fmax':>6} {'Lopt':>6} {'Lslack':>6} {'mass':>5} {'path':>7} "
        f"{'l~':>6} {'fl':>5} {'fp':>5}  moment arms (cm)")
    for m in muscles:
        L = model.path_length(pose, m)
        lt = ltilde(m, L)
        fa, fpv = muscle_curves(m, lt)
        arms = ", ".join(f"{jn} {100 * model.moment_arm(model.q0, m, jn):+.2f}"
                         for jn in spans[m["name"]])
        kinds = "".join("S" if n.get("kind", "attached") == "sliding" else
                        ("F" if n.get("kind") == "free" else "") for n in m["nodes"])
        out(f"    {m['name']:<6} {m['max_force']:6.0f} {m['optimal_length']:6.3f} "
            f"{m['slack_length']:6.3f} {m.get('mass', 0):5.2f} {L:7.4f} {lt:6.3f} "
            f"{fa:5.2f} {fpv:5.2f}  {arms}" + (f"  [{kinds} node]" if kinds else ""))
        if not (0.5 < lt < 1.6):
            out(f"    WARNING: {m['name']} l~ = {lt:.3f} outside the force-producing range")

    # sweeps
    out("  sweeps: one joint at a time, others at their initial value; "
        "cells are 'moment arm cm / l~'")
    for j in model.joints:
        jn = j["name"]
        ms = [m for m in muscles if jn in spans[m["name"]]]
        if not ms:
            continue
        lo, hi = model.range_of(j)
        qs = []
        k = math.ceil(lo / (15 * DEG) - 1e-9)
        while k * 15 * DEG <= hi + 1e-9:
            qs.append(k * 15 * DEG)
            k += 1
        out(f"    joint {jn}: {ann['joints'].get(jn, '')}")
        out("      " + f"{'q deg':>7} " + "".join(f"{m['name']:>13}" for m in ms))
        for qv in qs:
            q = dict(model.q0)
            q[jn] = qv
            cells = []
            for m in ms:
                r = model.moment_arm(q, m, jn)
                lt = ltilde(m, model.length_at(q, m))
                cells.append(f"{100 * r:+6.2f}/{lt:5.2f}")
            out("      " + f"{qv / DEG:7.1f} " + "".join(f"{c:>13}" for c in cells))

    # moment arms that must keep their sign over the whole range
    byname = {m["name"]: m for m in muscles}
    for mn, (jn, sign) in ann.get("keeps_sign", {}).items():
        lo, hi = model.range_of(model.joints[model.jidx[jn]])
        n = max(1, math.ceil((hi - lo) / DEG))
        worst = min(sign * model.moment_arm({**model.q0, jn: lo + (hi - lo) * i / n},
                                            byname[mn], jn) for i in range(n + 1))
        if worst <= 0.0:
            fail(f"muscle {mn}: its moment arm about {jn} changes sign inside the joint's "
                 f"limits (smallest {sign:+d} x r = {100 * worst:.2f} cm)")
        else:
            out(f"  {mn} keeps its sign about {jn} over the range (|r| >= {100 * worst:.2f} cm)")

    # reference poses
    for pn, pq in ann["poses"].items():
        q = dict(model.q0)
        q.update(pq)
        ps = model.place(q)
        out(f"  pose '{pn}': " + ", ".join(f"{k} {v / DEG:+.0f}" for k, v in pq.items())
            + " deg")
        for j in model.joints:
            lim = j.get("limits")
            if lim and not (lim[0] <= q[j["name"]] <= lim[1]):
                out(f"    note: {j['name']} outside its limits in this pose")
        for m in muscles:
            L = model.path_length(ps, m)
            lt = ltilde(m, L)
            fa, fpv = muscle_curves(m, lt)
            arms = ", ".join(f"{jn} {100 * model.moment_arm(q, m, jn):+.2f}"
                             for jn in spans[m["name"]])
            out(f"    {m['name']:<6} l~ {lt:5.2f}  fl {fa:4.2f}  fp {fpv:4.2f}   r(cm): {arms}")
    out(f"  result: {'OK' if ok else 'FAILED'}")
    return ok


def main(argv):
    paths = argv[1:] or sorted(glob.glob(os.path.join(ROOT, "models", "*.json")))
    if not paths:
        print("no model files found")
        return 1
    allok = True
    for p in paths:
        try:
            allok &= check_model(p)
        except (ValueError, KeyError) as e:
            print(f"{p}: ERROR {e}")
            allok = False
    return 0 if allok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
