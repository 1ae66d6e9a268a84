#!/usr/bin/env python3
"""Fits the human's leg-muscle path points to the source model's musculotendon lengths and
moment arms (stdlib only; used by make_models.py --fit-paths and --path-table).

The reference is docs/validation/human0914_paths.csv, written by human0914_reference.py with
OpenSim 4.6 from SCONE's Human0914.osim: per muscle, its length and its moment arms about the
source's coordinates on a grid over the joints it crosses (hip flexion 0-110 deg, knee flexion
0-120 deg, ankle -30..+40 deg, 10 deg steps). This model's straight-line strands through
body-fixed nodes (a sliding node is a via point the material slides through) have the same
length and moment arms, as functions of the source's joint angles, when their nodes sit where
the fit puts them: for each muscle, the node points (this model's body frames) that minimise

    mean over the grid of  sum_joints ((r - r_src) / 5 mm)^2  +  ((L - L_src) / 10 mm)^2
        + sum_nodes (|p - p0| / 50 mm)^2 / 10,

p0 being the source's point carried into this model's frames (make_models.py gait10_point:
the long axis scaled by the ratio of the segment lengths); the last term keeps a node on its
bone when the data leave a direction free. A downhill simplex with restarts from p0 does the
search (deterministic: no random numbers). The source's knee translates with flexion and its
vasti pass a moving patella; this model's knee is a pin, so its fitted points are those of the
pin knee with the same lengths and moment arms.
"""

import csv
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
REFERENCE = os.path.join(ROOT, "docs", "validation", "human0914_paths.csv")
JOINTS = ("hip", "knee", "ankle")
SIGMA_R = 0.005
SIGMA_L = 0.010
SIGMA_P = 0.050
W_P = 0.1


def source_q(hip_deg, knee_deg, ankle_deg):
    """This model's joint angles at the source's hip flexion, knee flexion and ankle
    dorsiflexion (deg): hip q = trunk - thigh (flexion negative), knee q = flexion, ankle
    q = 90 deg - dorsiflexion."""
    return {"hip": -math.radians(hip_deg), "knee": math.radians(knee_deg),
            "ankle": math.pi / 2 - math.radians(ankle_deg)}


# d(this model's q) / d(the source's coordinate): hip_flexion_r = -q_hip, knee_angle_r =
# -q_knee, ankle_angle_r = pi/2 - q_ankle; OpenSim's moment arm is -dL/d(coordinate).
DQ_DCOORD = {"hip": -1.0, "knee": -1.0, "ankle": -1.0}


def read_reference(path=REFERENCE):
    """{OpenSim muscle: [((hip, knee, ankle deg), L, {joint: r})]} from the reference CSV."""
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            angles = (float(row["hip_flexion_deg"]), float(row["knee_flexion_deg"]),
                      float(row["ankle_dorsiflexion_deg"]))
            r = {"hip": float(row["moment_arm_hip_flexion_r_m"]),
                 "knee": float(row["moment_arm_knee_angle_r_m"]),
                 "ankle": float(row["moment_arm_ankle_angle_r_m"])}
            out.setdefault(row["muscle"], []).append((angles, float(row["length_m"]), r))
    return out


class Poses:
    """The body poses of `model` (check_models.Model) at every reference angle and at +-h
    about each joint, computed once so that a path's length is a sum of distances."""

    def __init__(self, model, samples, h=1e-5):
        self.model = model
        self.h = h
        self.cache = {}
        for angles, _, _ in samples:
            q = source_q(*angles)
            self.cache[(angles, None, 0)] = model.place(q)
            for j in JOINTS:
                for s in (-1, 1):
                    qq = dict(q)
                    qq[j] = q[j] + s * h
                    self.cache[(angles, j, s)] = model.place(qq)

    def length(self, angles, nodes, joint=None, s=0):
        pose = self.cache[(angles, joint, s)]
        pts = [self.model.world(pose, b, p) for b, p in nodes]
        return sum(math.hypot(pts[i + 1][0] - pts[i][0], pts[i + 1][1] - pts[i][1])
                   for i in range(len(pts) - 1))

    def moment_arm(self, angles, nodes, joint):
        """OpenSim's moment arm about the source's coordinate of `joint`: -dL/d(coordinate)."""
        d = (self.length(angles, nodes, joint, 1) - self.length(angles, nodes, joint, -1))
        return -d / (2 * self.h) / DQ_DCOORD[joint]


def path_error(poses, samples, crossed, nodes):
    """(rms moment-arm error over the crossed joints, rms length error, mean length error)."""
    se_r = se_l = sum_l = 0.0
    n_r = 0
    for angles, L_src, r_src in samples:
        dl = poses.length(angles, nodes) - L_src
        se_l += dl * dl
        sum_l += dl
        for j in crossed:
            dr = poses.moment_arm(angles, nodes, j) - r_src[j]
            se_r += dr * dr
            n_r += 1
    n = len(samples)
    return math.sqrt(se_r / n_r), math.sqrt(se_l / n), sum_l / n


def objective(poses, samples, crossed, bodies, p0, x, offset_free=False):
    nodes = [(b, (x[2 * i], x[2 * i + 1])) for i, b in enumerate(bodies)]
    j = 0.0
    dls = [poses.length(angles, nodes) - L_src for angles, L_src, _ in samples]
    c = sum(dls) / len(dls) if offset_free else 0.0
    for (angles, _, r_src), dl in zip(samples, dls):
        dl = (dl - c) / SIGMA_L
        j += dl * dl
        for jt in crossed:
            dr = (poses.moment_arm(angles, nodes, jt) - r_src[jt]) / SIGMA_R
            j += dr * dr
    j /= len(samples)
    for i in range(len(bodies)):
        d = math.hypot(x[2 * i] - p0[i][0], x[2 * i + 1] - p0[i][1]) / SIGMA_P
        j += W_P * d * d
    return j


def simplex(f, x0, step, iters):
    """Nelder-Mead downhill simplex from x0 (deterministic)."""
    n = len(x0)
    pts = [list(x0)]
    for i in range(n):
        x = list(x0)
        x[i] += step
        pts.append(x)
    vals = [f(x) for x in pts]
    for _ in range(iters):
        order = sorted(range(n + 1), key=lambda k: vals[k])
        pts = [pts[k] for k in order]
        vals = [vals[k] for k in order]
        c = [sum(p[i] for p in pts[:-1]) / n for i in range(n)]
        xr = [c[i] + (c[i] - pts[-1][i]) for i in range(n)]
        fr = f(xr)
        if fr < vals[0]:
            xe = [c[i] + 2 * (c[i] - pts[-1][i]) for i in range(n)]
            fe = f(xe)
            pts[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < vals[-2]:
            pts[-1], vals[-1] = xr, fr
        else:
            xc = [c[i] + 0.5 * (pts[-1][i] - c[i]) for i in range(n)]
            fc = f(xc)
            if fc < vals[-1]:
                pts[-1], vals[-1] = xc, fc
            else:
                for k in range(1, n + 1):
                    pts[k] = [pts[0][i] + 0.5 * (pts[k][i] - pts[0][i]) for i in range(n)]
                    vals[k] = f(pts[k])
    k = min(range(n + 1), key=lambda k: vals[k])
    return pts[k], vals[k]


def fit_muscle(model, samples, crossed, nodes0, offset_free=False, restarts=4, iters=1500):
    """The node points (rounded to 0.1 mm) closest to the reference, starting from nodes0
    [(body, point)]; returns (nodes, (rms r, rms L, mean L error))."""
    poses = Poses(model, samples)
    bodies = [b for b, _ in nodes0]
    p0 = [tuple(p) for _, p in nodes0]
    x = [c for p in p0 for c in p]
    f = lambda x: objective(poses, samples, crossed, bodies, p0, x, offset_free)  # noqa: E731
    best = f(x)
    for k in range(restarts):
        x, v = simplex(f, x, 0.02 / (k + 1), iters)
        best = min(best, v)
    nodes = [(b, (round(x[2 * i], 4), round(x[2 * i + 1], 4))) for i, b in enumerate(bodies)]
    return nodes, path_error(poses, samples, crossed, nodes)


def errors(model, spec, ref, muscles):
    """{muscle: path_error} for the muscles of `spec` named in `muscles` ({name: (the
    reference's name, joints crossed)}), against the reference table `ref` (read_reference);
    `model` is check_models.Model(spec)."""
    out = {}
    for m in spec["muscles"]:
        if m["name"] not in muscles:
            continue
        label, crossed = muscles[m["name"]]
        samples = ref[label]
        nodes = [(n["body"], n["point"]) for n in m["nodes"]]
        out[m["name"]] = path_error(Poses(model, samples), samples, crossed, nodes)
    return out


def fit_all(model, spec, ref, muscles, title):
    """Fit the nodes of every muscle of `spec` named in `muscles` ({name: (the reference's
    name, joints crossed)}; a biarticular muscle's length free by a constant), print each
    fit's errors and the result as the Python constant `title`, and return it."""
    out = {}
    for m in spec["muscles"]:
        if m["name"] not in muscles:
            continue
        label, crossed = muscles[m["name"]]
        nodes0 = [(n["body"], n["point"]) for n in m["nodes"]]
        nodes, (rms_r, rms_l, mean_l) = fit_muscle(model, ref[label], crossed, nodes0,
                                                   offset_free=len(crossed) > 1)
        print(f"# {m['name']}: moment arms rms {100 * rms_r:.2f} cm, length rms "
              f"{100 * rms_l:.2f} cm (mean {100 * mean_l:+.2f} cm)", flush=True)
        out[m["name"]] = [(b, tuple(p)) for b, p in nodes]
    print(f"{title} = {{")
    for name, nodes in out.items():
        print(f"    {name!r}: {nodes!r},")
    print("}")
    return out


def table_rows(spec, muscles, reference=REFERENCE):
    """Per reference row: (name, angles, L_src, L, {joint: r_src}, {joint: r}) for the muscles
    of `spec` named in `muscles` (make_models.HUMAN0914: name -> (OpenSim name, ..., crossed,
    path)), this model's values beside the source's."""
    from check_models import Model
    ref = read_reference(reference)
    model = Model(spec)
    for m in spec["muscles"]:
        if m["name"] not in muscles:
            continue
        oname = muscles[m["name"]][0]
        samples = ref[oname]
        poses = Poses(model, samples)
        nodes = [(n["body"], n["point"]) for n in m["nodes"]]
        for angles, L_src, r_src in samples:
            r = {j: poses.moment_arm(angles, nodes, j) for j in JOINTS}
            yield m["name"], oname, angles, L_src, poses.length(angles, nodes), r_src, r


def write_table(spec, muscles, reference=REFERENCE, csv_path=None, svg_path=None,
                source_name="SCONE's Human0914"):
    """docs/validation/human_paths.csv (every reference row, this model beside OpenSim's
    `source_name`, by default Human0914) and human_paths.svg (each muscle's moment arm about each joint it crosses
    against that joint's angle, the others at 0 deg; a biarticular muscle also with the other
    joint at 60 deg of knee flexion or 20 deg of dorsiflexion)."""
    out = os.path.join(ROOT, "docs", "validation")
    csv_path = csv_path or os.path.join(out, "human_paths.csv")
    svg_path = svg_path or os.path.join(out, "human_paths.svg")
    rows = list(table_rows(spec, muscles, reference))
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["muscle", "opensim_muscle", "hip_flexion_deg", "knee_flexion_deg",
                    "ankle_dorsiflexion_deg", "length_opensim_m", "length_here_m",
                    "length_here_minus_opensim_m"]
                   + [f"moment_arm_{j}_{who}_m" for j in JOINTS for who in ("opensim", "here")])
        for name, oname, angles, L_src, L, r_src, r in rows:
            w.writerow([name, oname, *(f"{a:g}" for a in angles), f"{L_src:.5f}", f"{L:.5f}",
                        f"{L - L_src:.5f}"]
                       + [f"{x:.5f}" for j in JOINTS for x in (r_src[j], r[j])])
    print("wrote", os.path.relpath(csv_path, ROOT))
    write_svg(rows, muscles, svg_path, source_name)
    print("wrote", os.path.relpath(svg_path, ROOT))


SECOND = {("HAMS", "hip"): ("knee", 60.0), ("HAMS", "knee"): ("hip", 60.0),
          ("RF", "hip"): ("knee", 60.0), ("RF", "knee"): ("hip", 60.0),
          ("GAS", "knee"): ("ankle", 20.0), ("GAS", "ankle"): ("knee", 60.0)}


def write_svg(rows, muscles, path, source_name="SCONE's Human0914"):
    panels = [(name, j) for name, spec in muscles.items() for j in spec[5]]
    cols = 3
    pw, ph = 300, 210
    rows_n = (len(panels) + cols - 1) // cols
    W, H = cols * pw, rows_n * ph + 40
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           f'viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="11">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="10" y="18" font-size="13">Moment arms, this model\'s fitted paths (dashed, '
           f'circles) against OpenSim 4.6 on {source_name} (solid); cm, about the source\'s '
           f'coordinates</text>',
           '<text x="10" y="34">black: the other joints at 0 deg; grey: the other joint the '
           'muscle crosses at the angle named in the panel</text>']
    idx = {"hip": 0, "knee": 1, "ankle": 2}
    for k, (name, joint) in enumerate(panels):
        x0, y0 = (k % cols) * pw, 40 + (k // cols) * ph
        crossed = muscles[name][5]
        series = []
        other = SECOND.get((name, joint))
        for colour, fix in (("black", None), ("#888", other)):
            if colour == "#888" and fix is None:
                continue
            pts = []
            for n, _, angles, _, _, r_src, r in rows:
                if n != name:
                    continue
                ok = all(angles[idx[j]] == (fix[1] if fix and j == fix[0] else 0.0)
                         for j in crossed if j != joint)
                if ok:
                    pts.append((angles[idx[joint]], 100 * r_src[joint], 100 * r[joint]))
            pts.sort()
            series.append((colour, pts))
        allx = [p[0] for _, s in series for p in s]
        ally = [v for _, s in series for p in s for v in p[1:]]
        xlo, xhi = min(allx), max(allx)
        ylo, yhi = min(ally + [0.0]), max(ally + [0.0])
        pad = 0.1 * (yhi - ylo or 1.0)
        ylo, yhi = ylo - pad, yhi + pad
        L, R, T, B = x0 + 45, x0 + pw - 10, y0 + 22, y0 + ph - 30

        def X(v):
            return L + (v - xlo) / (xhi - xlo) * (R - L)

        def Y(v):
            return B - (v - ylo) / (yhi - ylo) * (B - T)
        title = f"{name}, {joint}" + (f" (grey: {other[0]} {other[1]:g} deg)" if other else "")
        out.append(f'<text x="{x0 + 45}" y="{y0 + 15}">{title}</text>')
        out.append(f'<rect x="{L}" y="{T}" width="{R - L}" height="{B - T}" fill="none" '
                   f'stroke="#ccc"/>')
        if ylo < 0 < yhi:
            out.append(f'<line x1="{L}" x2="{R}" y1="{Y(0):.1f}" y2="{Y(0):.1f}" '
                       f'stroke="#ddd"/>')
        for v in (ylo + pad, yhi - pad):
            out.append(f'<text x="{L - 4}" y="{Y(v) + 4:.1f}" text-anchor="end">{v:.1f}</text>')
        for v in (xlo, xhi):
            out.append(f'<text x="{X(v):.1f}" y="{B + 14}" text-anchor="middle">{v:g}</text>')
        out.append(f'<text x="{(L + R) / 2:.1f}" y="{B + 26}" text-anchor="middle">{joint} '
                   f'angle, deg (flexion / dorsiflexion +)</text>')
        for colour, pts in series:
            src = " ".join(f"{X(a):.1f},{Y(s):.1f}" for a, s, _ in pts)
            here = " ".join(f"{X(a):.1f},{Y(h):.1f}" for a, _, h in pts)
            out.append(f'<polyline points="{src}" fill="none" stroke="{colour}" '
                       f'stroke-width="1.5"/>')
            out.append(f'<polyline points="{here}" fill="none" stroke="{colour}" '
                       f'stroke-dasharray="4 3" stroke-width="1.5"/>')
            for a, _, h in pts:
                out.append(f'<circle cx="{X(a):.1f}" cy="{Y(h):.1f}" r="2" fill="none" '
                           f'stroke="{colour}"/>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")
