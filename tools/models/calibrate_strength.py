#!/usr/bin/env python3
"""Human joint strength against dynamometry: fit the peak forces, plot model against data.

Data: Anderson, Madigan & Nussbaum 2007 (J Biomech 40:3105), Table 3, men aged 18-25: the
maximum voluntary torque of one leg as a function of joint angle and angular velocity,

    T(theta, omega) = c1 m g h cos(c2 (theta - c3)) f(omega),
    f(omega) = (2 c4 c5 + omega (c5 - 3 c4)) / (2 c4 c5 + omega (2 c5 - 4 c4))  (concentric),

c1 normalised by body weight times height, c3 the angle of peak torque, c4 and c5 the angular
velocities at which the torque falls to 75% and 50% of isometric (so f(c4) = 0.75, f(c5) = 0.5;
the closed form above is the hyperbola through those two points). The coefficient table was
read from the RBDL muscle addon's transcription of Table 3 (Millard2016TorqueMuscle.cc,
`Anderson2007Table3Mean` / `Anderson2007Table3Std`); the paper itself was not opened. Angles:
hip and knee flexion positive, ankle dorsiflexion positive, 0 at the anatomical neutral (read
from the peaks: plantarflexion torque peaks 23 deg dorsiflexed, knee extension 65 deg flexed).

Model: the CSV of `validate torque-angle` (every muscle's moment about every joint it spans,
full activation isometric and shortening, and passive; the other joints at the initial pose).
An exertion's torque is the agonists' active moment plus every other spanning muscle's passive
moment. The model lumps both legs (its segment masses are two-leg values), so its torque is
compared with twice the one-leg data.

Fit (`--fit`): every moment is proportional to its muscle's F_max at a fixed geometry (the
tendon and fibre curves are normalised by F_max), so the force scales of the muscle groups
(GROUPS) that bring the isometric curves of their exertions closest to the data are a linear
least-squares problem (an unconstrained fit of all eight forces to all six curves is degenerate
here: it switches SOL, OPF and HAMS off). Residuals
are relative to each exertion's peak and taken where the data curve is at least half its peak
(the cosine fits are not meant far outside the tested range) and inside the model's joint
limits. Prints the fitted F_max; `make_models.py` carries them with this script as their source.

Usage:
    target/release/examples/validate torque-angle models/human-calibrated.json /tmp/torque.csv
    python3 tools/models/calibrate_strength.py /tmp/torque.csv [--fit] [--svg OUT.svg]
    python3 tools/models/calibrate_strength.py --fit-shape models/human-calibrated.json \
        target/release/examples/validate
"""

import csv
import math
import sys
from collections import defaultdict

# Table 3, men 18-25: c1 c2 c3 c4 c5 c6, and the SD of c1
ANDERSON_2007 = {
    ("hip", "extension"): ((0.161, 0.958, 0.932, 1.578, 3.190, 0.242), 0.049),
    ("hip", "flexion"): ((0.113, 0.738, -0.214, 2.095, 4.267, 0.218), 0.025),
    ("knee", "extension"): ((0.163, 1.258, 1.133, 1.517, 3.952, 0.095), 0.040),
    ("knee", "flexion"): ((0.087, 0.869, 0.522, 2.008, 5.233, 0.304), 0.015),
    ("ankle", "extension"): ((0.095, 1.391, 0.408, 0.987, 3.558, 0.295), 0.022),
    ("ankle", "flexion"): ((0.033, 1.510, -0.187, 0.699, 1.940, 0.828), 0.005),
}
EXERTION_NAMES = {
    ("hip", "extension"): "hip extension", ("hip", "flexion"): "hip flexion",
    ("knee", "extension"): "knee extension", ("knee", "flexion"): "knee flexion",
    ("ankle", "extension"): "plantarflexion", ("ankle", "flexion"): "dorsiflexion",
}
# The model's subject: total mass of models/human-calibrated.json and its standing height (the HAT box
# top, see the trunk's source note).
MASS_KG, HEIGHT_M, G = 82.25, 1.80, 9.81
LEGS = 2.0  # the model lumps both legs

# engine angle q (deg) -> data angle (deg); direction of the exertion in q
def data_angle(joint, q):
    return {"ankle": 90.0 - q, "knee": q, "hip": -q}[joint]


def q_direction(joint, direction):
    ext = {"ankle": 1.0, "knee": -1.0, "hip": 1.0}[joint]
    return ext if direction == "extension" else -ext


def data_torque(key, theta_deg, omega=0.0, c1=None):
    (k1, c2, c3, c4, c5, _c6), _sd = ANDERSON_2007[key]
    k1 = k1 if c1 is None else c1
    th = math.radians(theta_deg)
    iso = k1 * MASS_KG * G * HEIGHT_M * max(0.0, math.cos(c2 * (th - c3)))
    f = (2 * c4 * c5 + omega * (c5 - 3 * c4)) / (2 * c4 * c5 + omega * (2 * c5 - 4 * c4))
    return LEGS * iso * max(0.0, f)


def in_fit_range(key, theta_deg):
    (_c1, c2, c3, *_rest), _sd = ANDERSON_2007[key]
    return math.cos(c2 * (math.radians(theta_deg) - c3)) >= 0.5


def load(path):
    """rows[(joint, q, muscle, omega)] = (active, passive, max_force, r); muscles; angles."""
    rows = {}
    angles = defaultdict(set)
    fmax = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            key = (r["joint"], float(r["angle_deg"]), r["muscle"], float(r["omega_rad_s"]))
            rows[key] = (float(r["active_moment_nm"]), float(r["passive_moment_nm"]),
                         float(r["moment_arm_m"]))
            angles[r["joint"]].add(float(r["angle_deg"]))
            fmax[r["muscle"]] = float(r["max_force_n"])
    return rows, {j: sorted(a) for j, a in angles.items()}, fmax


def contributions(rows, key, q, omega):
    """{muscle: moment in the exertion's direction, N m} at engine angle q."""
    joint, direction = key
    d = q_direction(joint, direction)
    out = {}
    for (j, qq, m, w), (act, pas, r) in rows.items():
        if j != joint or qq != q or w != omega:
            continue
        out[m] = d * (act if r * d > 0 else pas)
    return out


def model_torque(rows, key, q, omega, scale):
    return sum(scale.get(m, 1.0) * t for m, t in contributions(rows, key, q, omega).items())


# Muscle groups that share one force scale, and the exertions they are fitted to. Every
# muscle of a group keeps its share of the group's force (the literature ratios of its
# source); each group is fitted to the exertion it is the agonist of. Hip flexion has one
# flexor in this model (RF; no iliopsoas) and knee flexion is made by HAMS and GAS, whose
# forces the hip extension and plantarflexion fits already fix: both are reported, not fitted.
GROUPS = {
    "plantarflexors": (("SOL", "GAS", "OPF"), ("ankle", "extension")),
    "dorsiflexor": (("TA",), ("ankle", "flexion")),
    "knee extensors": (("VAS", "RF"), ("knee", "extension")),
    "hip extensors": (("GMAX", "HAMS"), ("hip", "extension")),
}


def fit(rows, angles, muscles):
    """Least squares for one force scale per group (GROUPS) over the isometric curves of the
    fitted exertions, by coordinate descent (each step is a one-variable linear fit; the
    passive moments of the other groups couple them weakly)."""
    eqs = []  # (coefficients {group: a}, target, weight)
    group_of = {m: g for g, (ms, _k) in GROUPS.items() for m in ms}
    for _g, (_ms, key) in GROUPS.items():
        joint = key[0]
        peak = data_torque(key, math.degrees(ANDERSON_2007[key][0][2]))
        for q in angles[joint]:
            th = data_angle(joint, q)
            if not in_fit_range(key, th):
                continue
            a = defaultdict(float)
            for m, t in contributions(rows, key, q, 0.0).items():
                a[group_of[m]] += t
            eqs.append((dict(a), data_torque(key, th), 1.0 / peak))
    k = {g: 1.0 for g in GROUPS}
    for _ in range(1000):
        change = 0.0
        for g in GROUPS:
            num = den = 0.0
            for a, t, w in eqs:
                ag = a.get(g, 0.0)
                rest = sum(k[n] * v for n, v in a.items() if n != g)
                num += w * w * ag * (t - rest)
                den += w * w * ag * ag
            new = max(0.0, num / den)
            change = max(change, abs(new - k[g]))
            k[g] = new
        if change < 1e-12:
            break
    rms = math.sqrt(sum((w * (sum(k[n] * v for n, v in a.items()) - t)) ** 2 for a, t, w in eqs)
                    / len(eqs))
    scale = {m: k[group_of[m]] for m in muscles}
    return scale, k, rms


def model_peak_angle(rows, angles, key, scale=None):
    """Data-convention angle (deg) of the model's largest isometric torque for `key`."""
    joint = key[0]
    best = max(angles[joint], key=lambda q: model_torque(rows, key, q, 0.0, scale or {}))
    return data_angle(joint, best)


def group_residual(rows, angles, key, ms):
    """Best force scale of the muscles `ms` for exertion `key` (isometric, fit range) and the
    rms residual relative to the data peak."""
    joint = key[0]
    peak = data_torque(key, math.degrees(ANDERSON_2007[key][0][2]))
    eqs = []
    for q in angles[joint]:
        th = data_angle(joint, q)
        if not in_fit_range(key, th):
            continue
        c = contributions(rows, key, q, 0.0)
        a = sum(v for m, v in c.items() if m in ms)
        b = sum(v for m, v in c.items() if m not in ms)
        eqs.append((a, b, data_torque(key, th)))
    num = sum(a * (t - b) for a, b, t in eqs)
    den = sum(a * a for a, b, t in eqs)
    k = max(0.0, num / den) if den > 0 else 0.0
    rms = math.sqrt(sum((k * a + b - t) ** 2 for a, b, t in eqs) / len(eqs)) / peak
    return k, rms


def fit_shape(model_path, validate):
    """For each group (the others unchanged), the fibre-length factor w (effective L_opt = w x
    the model's L_opt, max_velocity 10 / w L_opt/s so the absolute shortening speed is kept)
    and the relaxed-fibre length s at the middle of the functional range (slack = mid - s x
    effective L_opt) whose isometric curve, with its best force scale, is closest to the data
    in least squares (relative to the data peak, over the fit range). Grid: w 1.0-4.0 by 0.25,
    s 0.60-1.30 by 0.05 (skipping negative slack lengths). The model must have been generated with s = 1 and w = 1."""
    import json
    import subprocess
    import tempfile
    with open(model_path) as f:
        spec = json.load(f)
    lopt0 = {m["name"]: m["optimal_length"] for m in spec["muscles"]}
    mid = {m["name"]: m["slack_length"] + m["optimal_length"] for m in spec["muscles"]}
    result = {}
    with tempfile.TemporaryDirectory() as tmp:
        for g, (ms, key) in GROUPS.items():
            best = None
            for wi in range(4, 17):
                w = wi / 4
                for si in range(60, 131, 5):
                    sv = si / 100
                    if any(mid[n] - sv * w * lopt0[n] < 0.0 for n in ms):
                        continue
                    for m in spec["muscles"]:
                        n = m["name"]
                        if n in ms:
                            m["optimal_length"] = w * lopt0[n]
                            m["max_velocity"] = 10.0 / w
                            m["slack_length"] = mid[n] - sv * w * lopt0[n]
                        else:
                            m["optimal_length"] = lopt0[n]
                            m.pop("max_velocity", None)
                            m["slack_length"] = mid[n] - lopt0[n]
                    mp, cp = f"{tmp}/m.json", f"{tmp}/t.csv"
                    with open(mp, "w") as f:
                        json.dump(spec, f)
                    subprocess.run([validate, "torque-angle", mp, cp], check=True,
                                   stdout=subprocess.DEVNULL)
                    rows, angles, _ = load(cp)
                    k, rms = group_residual(rows, angles, key, ms)
                    if best is None or rms < best[0]:
                        best = (rms, w, sv, k)
            rms, w, sv, k = best
            result[g] = (w, sv, k)
            print(f"  {g:15s} w = {w:.1f}, s = {sv:.2f}, force scale {k:.3f}: rms residual "
                  f"{rms:.3f} of the peak")
    return result


def summary(rows, angles, scale):
    """Per exertion: model and data peak over the fit range, and the ratio at the data peak."""
    out = []
    for key in ANDERSON_2007:
        joint = key[0]
        c3 = math.degrees(ANDERSON_2007[key][0][2])
        sd = ANDERSON_2007[key][1] / ANDERSON_2007[key][0][0]
        qs = angles[joint]
        q_at = min(qs, key=lambda q: abs(data_angle(joint, q) - c3))
        th = data_angle(joint, q_at)
        m, d = model_torque(rows, key, q_at, 0.0, scale), data_torque(key, th)
        best_q = max(qs, key=lambda q: model_torque(rows, key, q, 0.0, scale))
        out.append((EXERTION_NAMES[key], th, m, d, d * (1 - sd), d * (1 + sd),
                    data_angle(joint, best_q), model_torque(rows, key, best_q, 0.0, scale)))
    return out


# ------------------------------------------------------------------------------------------
# SVG (stdlib): 6 torque-angle panels, 6 torque-velocity panels
# ------------------------------------------------------------------------------------------
def svg(rows, angles, scale, path):
    W, H = 330, 230
    L, R, T, B = 52, 12, 28, 38
    keys = list(ANDERSON_2007)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{3 * W}" height="{4 * H + 30}" '
             f'font-family="sans-serif" font-size="11">',
             f'<rect width="100%" height="100%" fill="white"/>',
             f'<text x="10" y="18" font-size="13">Human model (both legs, full activation, '
             f'other joints at the initial pose) against 2 x Anderson, Madigan &amp; Nussbaum '
             f'2007 (men 18-25, mean and +-1 SD of c1). Blue: model; black: data; grey: SD band.'
             f'</text>']

    def panel(ix, iy, title, xs, model_ys, data_ys, band, xlabel, fit_xs=None):
        x0, y0 = ix * W + L, 30 + iy * H + T
        pw, ph = W - L - R, H - T - B
        lo_x, hi_x = min(xs), max(xs)
        hi_y = max(max(model_ys), max(b[1] for b in band), 1.0) * 1.08
        sx = lambda x: x0 + (x - lo_x) / (hi_x - lo_x) * pw  # noqa: E731
        sy = lambda y: y0 + ph - y / hi_y * ph  # noqa: E731
        parts.append(f'<text x="{x0}" y="{y0 - 8}" font-size="12">{title}</text>')
        parts.append(f'<rect x="{x0}" y="{y0}" width="{pw}" height="{ph}" fill="none" '
                     f'stroke="#888"/>')
        if fit_xs:
            a, b = sx(min(fit_xs)), sx(max(fit_xs))
            parts.append(f'<rect x="{a:.1f}" y="{y0}" width="{b - a:.1f}" height="{ph}" '
                         f'fill="#f3f3ff"/>')
        pts = [f"{sx(x):.1f},{sy(b[1]):.1f}" for x, b in zip(xs, band)]
        pts += [f"{sx(x):.1f},{sy(b[0]):.1f}" for x, b in reversed(list(zip(xs, band)))]
        parts.append(f'<polygon points="{" ".join(pts)}" fill="#ccc" opacity="0.6"/>')
        line = " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in zip(xs, data_ys))
        parts.append(f'<polyline points="{line}" fill="none" stroke="black" stroke-width="1.5"/>')
        line = " ".join(f"{sx(x):.1f},{sy(max(0.0, y)):.1f}" for x, y in zip(xs, model_ys))
        parts.append(f'<polyline points="{line}" fill="none" stroke="#1f5fbf" stroke-width="2"/>')
        for i in range(5):
            v = hi_y * i / 4
            parts.append(f'<text x="{x0 - 4}" y="{sy(v) + 4:.1f}" text-anchor="end">{v:.0f}</text>')
        for i in range(5):
            v = lo_x + (hi_x - lo_x) * i / 4
            parts.append(f'<text x="{sx(v):.1f}" y="{y0 + ph + 14}" text-anchor="middle">'
                         f'{v:.0f}</text>')
        parts.append(f'<text x="{x0 + pw / 2}" y="{y0 + ph + 28}" text-anchor="middle">'
                     f'{xlabel}</text>')
        parts.append(f'<text x="{x0 - 40}" y="{y0 + ph / 2}" transform="rotate(-90 {x0 - 40} '
                     f'{y0 + ph / 2})" text-anchor="middle">N m</text>')

    xlabels = {"hip": "hip flexion, deg", "knee": "knee flexion, deg",
               "ankle": "dorsiflexion, deg (&lt; 0: plantarflexion)"}
    for i, key in enumerate(keys):
        joint = key[0]
        qs = angles[joint]
        pts = sorted((data_angle(joint, q), q) for q in qs)
        xs = [p[0] for p in pts]
        (c1, *_r), sd = ANDERSON_2007[key]
        panel(i % 3, i // 3, f"{EXERTION_NAMES[key]}, isometric", xs,
              [model_torque(rows, key, q, 0.0, scale) for _, q in pts],
              [data_torque(key, x) for x in xs],
              [(data_torque(key, x, c1=c1 - sd), data_torque(key, x, c1=c1 + sd)) for x in xs],
              xlabels[joint], [x for x in xs if in_fit_range(key, x)])
    omegas = sorted({k[3] for k in rows})
    for i, key in enumerate(keys):
        joint = key[0]
        c3 = math.degrees(ANDERSON_2007[key][0][2])
        q_at = min(angles[joint], key=lambda q: abs(data_angle(joint, q) - c3))
        th = data_angle(joint, q_at)
        (c1, *_r), sd = ANDERSON_2007[key]
        ws = [w for w in omegas if w <= 6.0]
        panel(i % 3, 2 + i // 3, f"{EXERTION_NAMES[key]}, concentric at {th:.0f} deg", ws,
              [model_torque(rows, key, q_at, w, scale) for w in ws],
              [data_torque(key, th, w) for w in ws],
              [(data_torque(key, th, w, c1=c1 - sd), data_torque(key, th, w, c1=c1 + sd))
               for w in ws], "joint angular velocity, rad/s")
    parts.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(parts) + "\n")
    print("wrote", path)


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    if argv[1] == "--fit-shape":
        fit_shape(argv[2], argv[3])
        return 0
    rows, angles, fmax = load(argv[1])
    muscles = sorted(fmax)
    scale = {m: 1.0 for m in muscles}
    if "--fit" in argv:
        scale, groups, rms = fit(rows, angles, muscles)
        print(f"fit: rms residual {rms:.3f} of each fitted exertion's peak; group scales "
              + ", ".join(f"{g} x {v:.3f}" for g, v in groups.items()))
        for m in muscles:
            print(f"  {m:5s} x {scale[m]:.3f}: F_max {fmax[m]:.0f} -> {fmax[m] * scale[m]:.0f} N "
                  f"(both legs; {fmax[m] * scale[m] / LEGS:.0f} N per leg)")
    print("exertion, data peak angle (deg), model, data (N m, both legs) [data +-1 SD], "
          "model's own peak (angle, N m)")
    for name, th, m, d, lo, hi, bq, bm in summary(rows, angles, scale):
        flag = "inside" if lo <= m <= hi else "OUTSIDE"
        print(f"  {name:15s} {th:6.1f}  model {m:6.0f}  data {d:6.0f} [{lo:.0f}, {hi:.0f}] "
              f"{flag} (ratio {m / d:.2f}); model peak {bm:.0f} at {bq:.1f}")
    if "--svg" in argv:
        svg(rows, angles, scale, argv[argv.index("--svg") + 1])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
