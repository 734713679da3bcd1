#!/usr/bin/env python3
"""Speed-accuracy chart of the DIC engine from a BM_Tradeoff run (issue 6).

Reads the console output of
  kolsky_dic_benchmark --benchmark_filter=Tradeoff
(lines "BM_Tradeoff/<radius>/<0 bicubic|1 biquintic>/real_time ... frame_s=... rms_error_px=...")
and writes an SVG line chart: rms displacement error (px) against the time per frame (s), one
line per interpolation, one marker per subset radius. Standard library only.

usage: tradeoff_svg.py BENCH_OUTPUT.txt OUT.svg [--title TEXT]
"""
import re
import sys

SI = {"": 1.0, "m": 1e-3, "u": 1e-6, "n": 1e-9, "k": 1e3}


def value(text):
    m = re.fullmatch(r"([0-9.eE+-]+)([kmun]?)(s|/s)?", text)
    if not m:
        raise ValueError(f"cannot read benchmark value '{text}'")
    return float(m.group(1)) * SI[m.group(2)]


def read(path):
    rows = []
    with open(path) as f:
        for line in f:
            m = re.match(r"BM_Tradeoff/(\d+)/(\d)/real_time\s", line)
            if not m:
                continue
            counters = dict(kv.split("=", 1) for kv in line.split() if "=" in kv)
            rows.append((int(m.group(1)), "biquintic" if m.group(2) == "1" else "bicubic",
                         value(counters["frame_s"]), value(counters["rms_error_px"]),
                         value(counters["points"])))
    if not rows:
        sys.exit(f"{path}: no BM_Tradeoff lines")
    return rows


def chart(rows, title):
    w, h, left, right, top, bottom = 640, 420, 70, 20, 40, 60
    xs = [r[2] for r in rows]
    ys = [r[3] for r in rows]
    x0, x1 = 0.0, max(xs) * 1.1
    y0, y1 = 0.0, max(ys) * 1.15

    def px(x):
        return left + (x - x0) / (x1 - x0) * (w - left - right)

    def py(y):
        return h - bottom - (y - y0) / (y1 - y0) * (h - top - bottom)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{w / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>']
    for i in range(6):
        x = x0 + (x1 - x0) * i / 5
        y = y0 + (y1 - y0) * i / 5
        out.append(f'<line x1="{px(x):.1f}" y1="{py(y0)}" x2="{px(x):.1f}" y2="{py(y1)}" '
                   'stroke="#ddd"/>')
        out.append(f'<text x="{px(x):.1f}" y="{h - bottom + 16}" text-anchor="middle">'
                   f'{x:.2f}</text>')
        out.append(f'<line x1="{px(x0)}" y1="{py(y):.1f}" x2="{px(x1)}" y2="{py(y):.1f}" '
                   'stroke="#ddd"/>')
        out.append(f'<text x="{left - 6}" y="{py(y) + 4:.1f}" text-anchor="end">'
                   f'{y:.4f}</text>')
    out.append(f'<rect x="{left}" y="{top}" width="{w - left - right}" '
               f'height="{h - top - bottom}" fill="none" stroke="black"/>')
    out.append(f'<text x="{(left + w - right) / 2}" y="{h - 20}" text-anchor="middle">'
               'time per frame (s)</text>')
    out.append(f'<text transform="translate(18 {(top + h - bottom) / 2}) rotate(-90)" '
               'text-anchor="middle">rms displacement error (px)</text>')
    colours = {"bicubic": "#d62728", "biquintic": "#1f77b4"}
    for k, (name, colour) in enumerate(colours.items()):
        series = sorted((r for r in rows if r[1] == name), key=lambda r: r[0])
        if not series:
            continue
        pts = " ".join(f"{px(r[2]):.1f},{py(r[3]):.1f}" for r in series)
        out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="2"/>')
        for r in series:
            out.append(f'<circle cx="{px(r[2]):.1f}" cy="{py(r[3]):.1f}" r="4" fill="{colour}"/>')
            out.append(f'<text x="{px(r[2]) + 6:.1f}" y="{py(r[3]) - 6:.1f}" '
                       f'fill="{colour}">R{r[0]}</text>')
        lx, ly = w - right - 130, top + 18 + 18 * k
        out.append(f'<line x1="{lx}" y1="{ly - 4}" x2="{lx + 24}" y2="{ly - 4}" '
                   f'stroke="{colour}" stroke-width="2"/>')
        out.append(f'<text x="{lx + 30}" y="{ly}">{name}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    title = "DIC error against time (924 x 768 pair, spacing 10, 2 threads; R = subset radius)"
    if "--title" in argv:
        title = argv[argv.index("--title") + 1]
    rows = read(argv[1])
    with open(argv[2], "w") as f:
        f.write(chart(rows, title))
    for r in sorted(rows, key=lambda r: (r[1], r[0])):
        print(f"{r[1]:9s} R{r[0]:<3d} frame {r[2]:.3f} s  rms {r[3]:.5f} px  points {r[4]:.0f}")


if __name__ == "__main__":
    main(sys.argv)
