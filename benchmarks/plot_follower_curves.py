#!/usr/bin/env python3
"""Validation curves of follower runs as one SVG (SR and SPL against iterations, side by side),
and the same points as a Markdown table on stdout: the side-by-side plot of docs/follower.md.

    plot_follower_curves.py -o curves.svg LABEL=FILE [LABEL=FILE ...]

FILE is either the TSV envdrop_follower_side_by_side.py writes (iteration, sr, spl, ...) or a
train-follower log (its "iteration N: validation SR x SPL y" lines). No plotting library is
needed: the SVG is written directly.
"""
import argparse
import re

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf", "#7f7f7f"]


def read_points(path):
    points = []
    with open(path) as f:
        lines = f.read().splitlines()
    if lines and lines[0].startswith("iteration\t"):
        names = lines[0].split("\t")
        for line in lines[1:]:
            row = dict(zip(names, line.split("\t")))
            points.append((int(row["iteration"]), float(row["sr"]), float(row["spl"])))
    else:
        for line in lines:
            m = re.search(r"iteration (\d+): validation SR ([0-9.]+) SPL ([0-9.]+)", line)
            if m:
                points.append((int(m.group(1)), float(m.group(2)), float(m.group(3))))
    return points


def panel(x0, title, runs, column, xmax, ymax):
    w, h, left, bottom = 360, 240, 45, 30
    out = [f'<g transform="translate({x0},10)">',
           f'<text x="{left + w / 2}" y="12" text-anchor="middle" font-size="13">{title}</text>']
    sx = lambda x: left + w * x / xmax
    sy = lambda y: 20 + h - h * y / ymax
    out.append(f'<rect x="{left}" y="20" width="{w}" height="{h}" fill="none" stroke="#999"/>')
    for k in range(6):
        y = ymax * k / 5
        out.append(f'<text x="{left - 4}" y="{sy(y) + 4}" text-anchor="end" font-size="10">{y:.2f}</text>')
        out.append(f'<line x1="{left}" x2="{left + w}" y1="{sy(y)}" y2="{sy(y)}" stroke="#eee"/>')
    for k in range(7):
        x = xmax * k / 6
        out.append(f'<text x="{sx(x)}" y="{20 + h + 14}" text-anchor="middle" font-size="10">{x:.0f}</text>')
    out.append(f'<text x="{left + w / 2}" y="{20 + h + 28}" text-anchor="middle" font-size="11">iterations</text>')
    for i, (label, points) in enumerate(runs):
        colour = COLOURS[i % len(COLOURS)]
        dash = ' stroke-dasharray="5,3"' if "EnvDrop" in label else ""
        path = " ".join(f"{sx(p[0]):.1f},{sy(p[column]):.1f}" for p in points)
        out.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="2"{dash}/>')
        for p in points:
            out.append(f'<circle cx="{sx(p[0]):.1f}" cy="{sy(p[column]):.1f}" r="2.5" fill="{colour}"/>')
    out.append("</g>")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("runs", nargs="+", metavar="LABEL=FILE")
    a = ap.parse_args()
    runs = []
    for spec in a.runs:
        label, path = spec.split("=", 1)
        runs.append((label, read_points(path)))
    xmax = max(p[0] for _, points in runs for p in points)
    ymax = max(0.1, max(p[1] for _, points in runs for p in points))
    ymax = (int(ymax * 10) + 1) / 10
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="860" height="%d" font-family="sans-serif">'
           % (320 + 16 * len(runs)), '<rect width="100%" height="100%" fill="white"/>']
    svg += panel(0, "R2R val seen SR", runs, 1, xmax, ymax)
    svg += panel(420, "R2R val seen SPL", runs, 2, xmax, ymax)
    for i, (label, _) in enumerate(runs):
        y = 320 + 16 * i
        colour = COLOURS[i % len(COLOURS)]
        dash = ' stroke-dasharray="5,3"' if "EnvDrop" in label else ""
        svg.append(f'<line x1="60" x2="90" y1="{y - 4}" y2="{y - 4}" stroke="{colour}" stroke-width="2"{dash}/>')
        svg.append(f'<text x="96" y="{y}" font-size="11">{label}</text>')
    svg.append("</svg>")
    with open(a.output, "w") as f:
        f.write("\n".join(svg) + "\n")

    iterations = sorted({p[0] for _, points in runs for p in points})
    print("| run | " + " | ".join(str(i) for i in iterations) + " |")
    print("| --- |" + " --- |" * len(iterations))
    for label, points in runs:
        by = {p[0]: p for p in points}
        cells = [f"{by[i][1]:.3f} / {by[i][2]:.3f}" if i in by else "–" for i in iterations]
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
