#!/usr/bin/env python3
"""Plot strand-sim's step-time scaling benchmarks as a log-log SVG (stdlib only).

Reads criterion's median estimates from
    <criterion dir>/scaling_muscles/<count>/new/estimates.json
    <criterion dir>/scaling_bodies/<count>/new/estimates.json
    <criterion dir>/scaling_fish/<count>/new/estimates.json
(written by `cargo bench -p strand-sim`), prints a markdown table and writes an SVG with three
panels: step time vs muscle count (4-body chain), vs body count (2 muscles per joint) and vs
segment count (a many-segment fish lying on the ground), each
with the measured medians (error bars: criterion's 95% interval of the median), a dashed
line of slope 1 (linear scaling) through the first point, and a dotted slope-3 line.

    python3 tools/perf/plot_scaling.py [--criterion target/criterion] [--out docs/perf_scaling.svg]
"""

import argparse
import json
import math
import os
import sys

GROUPS = [
    ("scaling_muscles", "muscles (4-body chain)"),
    ("scaling_bodies", "bodies (2 muscles per joint)"),
    ("scaling_fish", "segments (fish on the ground)"),
]


def load(criterion_dir, group):
    base = os.path.join(criterion_dir, group)
    if not os.path.isdir(base):
        return []
    points = []
    for name in os.listdir(base):
        est = os.path.join(base, name, "new", "estimates.json")
        if not (name.isdigit() and os.path.isfile(est)):
            continue
        with open(est, encoding="utf-8") as f:
            e = json.load(f)["median"]
        ci = e["confidence_interval"]
        ns = 1e-3  # criterion reports nanoseconds; plot microseconds
        points.append((int(name), e["point_estimate"] * ns, ci["lower_bound"] * ns, ci["upper_bound"] * ns))
    return sorted(points)


def nice_ticks(lo, hi):
    """1-2-5 ticks covering [lo, hi] on a log axis."""
    ticks = []
    k = math.floor(math.log10(lo))
    while True:
        for m in (1, 2, 5):
            t = m * 10.0**k
            if t > hi * 1.0001:
                return ticks
            if t >= lo * 0.9999:
                ticks.append(t)
        k += 1


def fmt(v):
    if v >= 1000:
        return f"{v / 1000:g} ms"
    return f"{v:g} us"


def panel(x0, y0, w, h, pts, xlabel):
    """SVG elements for one panel whose plot area is (x0, y0, w, h)."""
    out = []
    xs = [p[0] for p in pts]
    ys = [p[2] for p in pts] + [p[3] for p in pts]
    xlo, xhi = min(xs) / 1.3, max(xs) * 1.3
    # y range: data, the slope-1 line and a sensible margin
    ylo = min(ys) / 1.6
    yhi = max(max(ys), pts[0][1] * max(xs) / min(xs)) * 1.6
    lx = lambda x: x0 + w * (math.log10(x) - math.log10(xlo)) / (math.log10(xhi) - math.log10(xlo))
    ly = lambda y: y0 + h - h * (math.log10(y) - math.log10(ylo)) / (math.log10(yhi) - math.log10(ylo))
    out.append(f'<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="none" stroke="#444"/>')
    for t in nice_ticks(ylo, yhi):
        y = ly(t)
        out.append(f'<line x1="{x0}" y1="{y:.1f}" x2="{x0 + w}" y2="{y:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{x0 - 6}" y="{y + 4:.1f}" text-anchor="end">{fmt(t)}</text>')
    for x in xs:
        px = lx(x)
        out.append(f'<line x1="{px:.1f}" y1="{y0}" x2="{px:.1f}" y2="{y0 + h}" stroke="#eee"/>')
        out.append(f'<text x="{px:.1f}" y="{y0 + h + 16}" text-anchor="middle">{x}</text>')
    out.append(f'<text x="{x0 + w / 2}" y="{y0 + h + 36}" text-anchor="middle">{xlabel}</text>')
    # reference slopes through the first point
    x1, y1 = pts[0][0], pts[0][1]
    for slope, dash, label in ((1, "6,4", "slope 1"), (3, "2,3", "slope 3")):
        xe = max(xs)
        ye = y1 * (xe / x1) ** slope
        if ye > yhi:  # clip at the top of the panel
            xe = x1 * (yhi / y1) ** (1.0 / slope)
            ye = yhi
        out.append(
            f'<line x1="{lx(x1):.1f}" y1="{ly(y1):.1f}" x2="{lx(xe):.1f}" y2="{ly(ye):.1f}" '
            f'stroke="#999" stroke-dasharray="{dash}"/>'
        )
        out.append(f'<text x="{lx(xe) - 4:.1f}" y="{ly(ye) + 14:.1f}" text-anchor="end" fill="#777">{label}</text>')
    # data
    path = " ".join(f"{'M' if i == 0 else 'L'}{lx(p[0]):.1f},{ly(p[1]):.1f}" for i, p in enumerate(pts))
    out.append(f'<path d="{path}" fill="none" stroke="#1f77b4" stroke-width="2"/>')
    for x, med, lo, hi in pts:
        px = lx(x)
        out.append(f'<line x1="{px:.1f}" y1="{ly(lo):.1f}" x2="{px:.1f}" y2="{ly(hi):.1f}" stroke="#1f77b4"/>')
        out.append(f'<circle cx="{px:.1f}" cy="{ly(med):.1f}" r="3.5" fill="#1f77b4"/>')
        out.append(f'<text x="{px + 6:.1f}" y="{ly(med) - 6:.1f}" fill="#1f77b4">{med:.3g}</text>')
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--criterion", default="target/criterion")
    ap.add_argument("--out", default="docs/perf_scaling.svg")
    args = ap.parse_args()
    data = [(g, label, load(args.criterion, g)) for g, label in GROUPS]
    if not any(pts for _, _, pts in data):
        sys.exit(f"no scaling estimates under {args.criterion}; run `cargo bench -p strand-sim` first")
    for g, label, pts in data:
        print(f"\n{g} ({label})\n| count | median step | 95% CI |\n|---:|---:|---:|")
        for x, med, lo, hi in pts:
            print(f"| {x} | {med:.2f} us | {lo:.2f} - {hi:.2f} us |")
    pw, ph, left, top, gap = 360, 280, 80, 50, 110
    width = left + len(GROUPS) * pw + (len(GROUPS) - 1) * gap + 30
    height = top + ph + 60
    el = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">',
        f'<rect width="{width}" height="{height}" fill="white"/>',
        f'<text x="{width / 2}" y="20" text-anchor="middle" font-size="15">'
        "strand-sim: median time of one step (h = 0.5 ms) vs model size, log-log</text>",
        f'<text x="{width / 2}" y="38" text-anchor="middle" fill="#555">'
        "generated planar chains, 0.3 excitation, state after 0.2 s; bars: 95% CI of the median</text>",
    ]
    for k, (g, label, pts) in enumerate(data):
        if pts:
            el += panel(left + k * (pw + gap), top, pw, ph, pts, label)
    el.append(
        f'<text x="18" y="{top + ph / 2}" text-anchor="middle" '
        f'transform="rotate(-90 18 {top + ph / 2})">time per step</text>'
    )
    el.append("</svg>")
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w", encoding="utf-8") as f:
        f.write("\n".join(el) + "\n")
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
