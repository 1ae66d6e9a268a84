#!/usr/bin/env python3
"""Plot the engine's moment arms of the human model against literature bands (stdlib only).

Input: the CSV written by
    cargo run --release -p jump-report --example validate -- moment-arms models/human-calibrated.json \
        docs/validation/human_moment_arms.csv
(columns joint, angle_deg, initial, muscle, moment_arm_m; r = -dL/dq with q = angle(child) -
angle(parent): ankle q = 90 deg is the neutral foot, larger q is plantarflexion; knee q is flexion;
hip q < 0 is flexion).

Output: docs/validation/human_moment_arms.svg, one panel per joint, every spanning muscle as a
line (cm), the initial pose marked, and the literature ranges as shaded boxes over the joint range
they were measured in (see LIT below and docs/VALIDATION.md for the sources).

Usage: python3 tools/validation/plot_moment_arms.py [CSV] [SVG]
"""

import csv
import os
import sys
from collections import defaultdict

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))

# (joint, label, q_lo_deg, q_hi_deg, r_lo_cm, r_hi_cm) in the engine's sign convention
LIT = [
    ("ankle", "Achilles 4.3-5.6 cm (Maganaris 2000)", 75, 120, 4.3, 5.6),
    ("ankle", "Achilles 3.5-3.7 cm (Manal 2013, US)", 70, 110, 3.46, 3.69),
    ("ankle", "TA 2.9-4.5 cm (Maganaris 2000, J Biomech)", 75, 120, -4.5, -2.9),
    ("knee", "patellar tendon 3.6-6 cm (Krevolin 2004; MRI)", 0, 90, -6.0, -3.6),
    ("hip", "hip extensors 5-8 cm (brief)", -90, 0, 5.0, 8.0),
]
COLORS = {
    "SOL": "#1f77b4", "GAS": "#ff7f0e", "OPF": "#2ca02c", "TA": "#d62728",
    "VAS": "#9467bd", "RF": "#8c564b", "HAMS": "#e377c2", "GMAX": "#17becf",
}


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs/validation/human_moment_arms.csv")
    dst = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "docs/validation/human_moment_arms.svg")
    data = defaultdict(lambda: defaultdict(list))
    init = {}
    with open(src) as f:
        for r in csv.DictReader(f):
            q = float(r["angle_deg"])
            data[r["joint"]][r["muscle"]].append((q, 100.0 * float(r["moment_arm_m"])))
            if r["initial"] == "true":
                init[r["joint"]] = q
    joints = list(data.keys())
    W, H = 330, 300
    ml, mr, mt, mb = 48, 12, 30, 96
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W * len(joints)}" height="{H}" '
           f'font-family="sans-serif" font-size="10">',
           f'<rect width="{W * len(joints)}" height="{H}" fill="white"/>']
    for k, j in enumerate(joints):
        x0 = k * W
        pw, ph = W - ml - mr, H - mt - mb
        qs = [q for m in data[j].values() for q, _ in m]
        rs = [r for m in data[j].values() for _, r in m] + [b for L in LIT if L[0] == j for b in L[4:6]]
        qlo, qhi = min(qs), max(qs)
        rlo, rhi = min(rs + [0.0]) - 0.5, max(rs + [0.0]) + 0.5

        def X(q):
            return x0 + ml + (q - qlo) / (qhi - qlo) * pw

        def Y(r):
            return mt + (rhi - r) / (rhi - rlo) * ph

        out.append(f'<text x="{x0 + ml + pw / 2}" y="16" text-anchor="middle" font-size="12">'
                   f'{j}: moment arm (cm) vs joint angle (deg)</text>')
        for L in LIT:
            if L[0] != j:
                continue
            xa, xb = X(max(L[2], qlo)), X(min(L[3], qhi))
            ya, yb = Y(L[5]), Y(L[4])
            out.append(f'<rect x="{xa:.1f}" y="{ya:.1f}" width="{xb - xa:.1f}" height="{yb - ya:.1f}" '
                       f'fill="#888" fill-opacity="0.18" stroke="#888" stroke-dasharray="3,2"/>')
        # axes and grid
        out.append(f'<rect x="{x0 + ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
        step = 30 if qhi - qlo > 100 else 15
        q = (int(qlo) // step) * step
        while q <= qhi:
            if q >= qlo:
                out.append(f'<line x1="{X(q):.1f}" y1="{mt + ph}" x2="{X(q):.1f}" y2="{mt + ph + 4}" stroke="black"/>')
                out.append(f'<text x="{X(q):.1f}" y="{mt + ph + 14}" text-anchor="middle">{q}</text>')
            q += step
        r = int(rlo) - 1
        while r <= rhi:
            if r >= rlo:
                out.append(f'<line x1="{x0 + ml - 4}" y1="{Y(r):.1f}" x2="{x0 + ml + pw}" y2="{Y(r):.1f}" '
                           f'stroke="#ddd"/>')
                out.append(f'<text x="{x0 + ml - 6}" y="{Y(r) + 3:.1f}" text-anchor="end">{r}</text>')
            r += 1 if rhi - rlo < 8 else 2
        out.append(f'<line x1="{x0 + ml}" y1="{Y(0):.1f}" x2="{x0 + ml + pw}" y2="{Y(0):.1f}" stroke="#999"/>')
        if j in init:
            out.append(f'<line x1="{X(init[j]):.1f}" y1="{mt}" x2="{X(init[j]):.1f}" y2="{mt + ph}" '
                       f'stroke="black" stroke-dasharray="2,3"/>')
            out.append(f'<text x="{X(init[j]) + 3:.1f}" y="{mt + 10}">initial</text>')
        # curves
        ly = mt + ph + 28
        for i, (m, pts) in enumerate(sorted(data[j].items())):
            pts.sort()
            c = COLORS.get(m, "black")
            d = " ".join(f"{X(q):.1f},{Y(r):.1f}" for q, r in pts)
            out.append(f'<polyline points="{d}" fill="none" stroke="{c}" stroke-width="1.8"/>')
            for q, r in pts:
                out.append(f'<circle cx="{X(q):.1f}" cy="{Y(r):.1f}" r="2" fill="{c}"/>')
            lx = x0 + ml + (i % 4) * 62
            lyy = ly + (i // 4) * 12
            out.append(f'<line x1="{lx}" y1="{lyy - 3}" x2="{lx + 14}" y2="{lyy - 3}" stroke="{c}" stroke-width="2"/>')
            out.append(f'<text x="{lx + 17}" y="{lyy}">{m}</text>')
        ly += 28
        for L in LIT:
            if L[0] == j:
                out.append(f'<rect x="{x0 + ml}" y="{ly - 8}" width="12" height="8" fill="#888" fill-opacity="0.3"/>')
                out.append(f'<text x="{x0 + ml + 16}" y="{ly}">{L[1]}</text>')
                ly += 12
    out.append("</svg>")
    with open(dst, "w") as f:
        f.write("\n".join(out) + "\n")
    print(f"wrote {dst}")


if __name__ == "__main__":
    main()
