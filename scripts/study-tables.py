#!/usr/bin/env python3
"""Prints the tables of docs/study.md ("The nine scenes") from a `kolsky study` output folder.

Usage: scripts/study-tables.py DIR [NO_HOLE_DIR]
  DIR as given to `kolsky study --out DIR`; NO_HOLE_DIR that of `kolsky study --without-hole`,
  which adds the table of "The hole's shielding" (the two runs side by side, scene by scene).

Tables: crack counts and first times per region; crack length per region (cracked, fully open,
open share); open cracks per region and the longest; stress-path peaks in the pre-failure window and over the whole run; sigma_1 and
tau_max profiles at the last frame of the pre-failure window, 100 MPa scenes. Only the standard
library: the numbers come from DIR/summary.csv and DIR/SCENE/stress_paths/PATH.csv as written.
"""
import csv
import sys
from pathlib import Path

PATHS = ("perpendicular_flaw", "inclined_flaw")


def fail(message):
    print(f"study-tables: {message}", file=sys.stderr)
    sys.exit(1)


def scene_label(name):
    # specimen-III-100MPa -> "III, 100 MPa"
    parts = name.split("-")
    if len(parts) != 3 or not parts[2].endswith("MPa"):
        fail(f"unexpected scene name '{name}' in summary.csv")
    return f"{parts[1]}, {int(parts[2][:-3])} MPa"


def num(row, key, where):
    try:
        return float(row[key])
    except (KeyError, ValueError):
        fail(f"{where}: column '{key}' is missing or not a number ('{row.get(key)}')")


def sig3(value):
    # Three significant digits, trailing zeros kept (46.0, not 46).
    magnitude = abs(value)
    return f"{value:.0f}" if magnitude >= 100 else f"{value:.1f}" if magnitude >= 10 else f"{value:.2f}"


def regions(row, suffix, where):
    return [num(row, f"T{k}_{suffix}", where) for k in range(1, 6)]


def read_summary(root):
    summary = root / "summary.csv"
    if not summary.is_file():
        fail(f"no summary at '{summary}'")
    with summary.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(f"'{summary}' has no scene")
    return summary, rows


def shielding_table(summary, rows, bare_summary, bare_rows):
    """The scenes with the hole and without it (--without-hole), one line per scene."""
    bare = {r.get("scene"): (i, r) for i, r in enumerate(bare_rows, start=2)}
    print("| scene | hole | open cracks (first formed, us): flaw to hole / hole to flaw / "
          "flaw to flaw | "
          "inclined flaw: first crack (us), sigma_1 peak before it (MPa) | "
          "cracked T2 / T3 / T4 (mm) | cracked of all semi-springs |")
    print("|---|---|---|---|---|---|")
    for i, r in enumerate(rows, start=2):
        if r["scene"] not in bare:
            fail(f"{bare_summary}: no row for {r['scene']}")
        j, b = bare[r["scene"]]
        for row, where, expected in ((r, f"{summary}, line {i}", "kept"),
                                     (b, f"{bare_summary}, line {j}", "removed")):
            if row.get("hole") != expected:
                fail(f"{where}: column 'hole' is '{row.get('hole')}', expected '{expected}'")
            cells = []
            for k in ("perpendicular_to_hole", "hole_to_inclined", "flaw_to_flaw"):
                for column in (f"open_cracks_{k}", f"{k}_link_us"):
                    if column not in row:
                        fail(f"{where}: no column '{column}' (a summary from before the links)")
                count, formed = row[f"open_cracks_{k}"], row[f"{k}_link_us"]
                cells.append(f"{count} ({float(formed):.0f})" if formed else count or "-")
            links = " / ".join(cells)
            end = row.get("inclined_flaw_prefailure_end_us", "")
            first = f"{float(end):.1f}" if end else "none"
            peak = num(row, "inclined_flaw_prefailure_peak_principal_MPa", where)
            cracked = " / ".join(f"{v:.0f}" for v in regions(row, "crack_mm", where)[1:4])
            fraction = (num(row, "broken_tension_fraction", where) +
                        num(row, "broken_shear_fraction", where))
            print(f"| {scene_label(row['scene'])} | {expected} | {links} | {first}, {peak:.2f} | "
                  f"{cracked} | {100.0 * fraction:.1f} % |")
    extra = sorted(set(bare) - {r["scene"] for r in rows})
    if extra:
        print(f"study-tables: {bare_summary}: rows not in {summary} left out: {', '.join(extra)}",
              file=sys.stderr)


def main():
    if len(sys.argv) not in (2, 3):
        fail("usage: scripts/study-tables.py DIR [NO_HOLE_DIR]")
    root = Path(sys.argv[1])
    summary, rows = read_summary(root)

    print("| scene | first crack (us) | cracked of all semi-springs (tension + shear) | "
          "T1 / T2 / T3 / T4 / T5 cracked | T1 / T2 / T3 / T4 / T5 first (us) | wall (s) |")
    print("|---|---|---|---|---|---|")
    for i, r in enumerate(rows, start=2):
        where = f"{summary}, line {i}"
        broken = [int(v) for v in regions(r, "broken", where)]
        total = sum(broken)
        springs = num(r, "semi_springs", where)
        shear = round(num(r, "broken_shear_fraction", where) * springs)
        firsts = " / ".join(f"{v:.1f}" for v in regions(r, "first_us", where))
        print(f"| {scene_label(r['scene'])} | {num(r, 'first_crack_us', where):.1f} | "
              f"{100.0 * total / springs:.1f} % ({total - shear} + {shear}) | "
              f"{' / '.join(str(v) for v in broken)} | {firsts} | {r['wall_s']} |")

    print()
    print("| scene | cracked (mm) | fully open (mm) | open share (%) |")
    print("|---|---|---|---|")
    for i, r in enumerate(rows, start=2):
        where = f"{summary}, line {i}"
        cracked = regions(r, "crack_mm", where)
        opened = regions(r, "open_mm", where)
        share = [100.0 * o / c if c > 0 else 0.0 for o, c in zip(opened, cracked)]
        print(f"| {scene_label(r['scene'])} | {' / '.join(f'{v:.0f}' for v in cracked)} | "
              f"{' / '.join(f'{v:.0f}' for v in opened)} | "
              f"{' / '.join(f'{v:.1f}' for v in share)} |")

    print()
    print("| scene | open cracks T1 / T2 / T3 / T4 / T5 | longest open crack (mm) "
          "T1 / T2 / T3 / T4 / T5 |")
    print("|---|---|---|")
    for i, r in enumerate(rows, start=2):
        where = f"{summary}, line {i}"
        counts = " / ".join(f"{v:.0f}" for v in regions(r, "open_cracks", where))
        longest = " / ".join(f"{v:.1f}" for v in regions(r, "longest_open_mm", where))
        print(f"| {scene_label(r['scene'])} | {counts} | {longest} |")

    print()
    print("| scene | perpendicular: window end (us) | sigma_1 peak (point, us) | "
          "tau_max peak (point) | inclined: window end (us) | sigma_1 peak (point, us) | "
          "tau_max peak (point) | whole run, perpendicular: sigma_1 / tau_max (point, us) | "
          "whole run, inclined: sigma_1 / tau_max (point, us) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for i, r in enumerate(rows, start=2):
        where = f"{summary}, line {i}"
        cells = []
        for p in PATHS:
            pre = f"{p}_prefailure"
            end = r.get(f"{pre}_end_us", "")
            cells.append(f"{float(end):.1f}" if end else "none")
            cells.append(f"{num(r, f'{pre}_peak_principal_MPa', where):.2f} "
                         f"({r[f'{pre}_peak_principal_point']}, "
                         f"{num(r, f'{pre}_peak_principal_us', where):.0f})")
            cells.append(f"{num(r, f'{pre}_peak_shear_MPa', where):.2f} "
                         f"({r[f'{pre}_peak_shear_point']})")
        for p in PATHS:
            cells.append(f"{sig3(num(r, f'{p}_peak_principal_MPa', where))} "
                         f"({r[f'{p}_peak_principal_point']}, "
                         f"{num(r, f'{p}_peak_principal_us', where):.0f}) / "
                         f"{sig3(num(r, f'{p}_peak_shear_MPa', where))} "
                         f"({r[f'{p}_peak_shear_point']}, "
                         f"{num(r, f'{p}_peak_shear_us', where):.0f})")
        print(f"| {scene_label(r['scene'])} | " + " | ".join(cells) + " |")

    print()
    print("| path, scene, frame | sigma_1 at Points 1 .. 11 | tau_max at Points 1 .. 11 |")
    print("|---|---|---|")
    for p in PATHS:
        for r in rows:
            if not r["scene"].endswith("-100MPa"):
                continue
            end = r.get(f"{p}_prefailure_end_us", "")
            limit_us = float(end) if end else float("inf")
            path_csv = root / r["scene"] / "stress_paths" / f"{p}.csv"
            if not path_csv.is_file():
                fail(f"no stress path at '{path_csv}'")
            frames = {}
            with path_csv.open(newline="") as f:
                for line, s in enumerate(csv.DictReader(f), start=2):
                    try:
                        t_us = float(s["time_s"]) * 1e6
                        point = int(s["point"])
                        values = (float(s["max_principal_MPa"]), float(s["max_shear_MPa"]))
                    except (KeyError, ValueError):
                        fail(f"{path_csv}, line {line}: not a stress-path row")
                    if t_us <= limit_us:
                        frames.setdefault(t_us, {})[point] = values
            if not frames:
                fail(f"{path_csv}: no frame before {limit_us} us")
            t_us = max(frames)
            points = [frames[t_us][k] for k in sorted(frames[t_us])]
            name = p.split("_")[0]
            label = r["scene"].split("-")[1]
            sigma = " ".join(f"{v[0]:.1f}" for v in points)
            tau = " ".join(f"{v[1]:.1f}" for v in points)
            print(f"| {name}, {label}, {t_us:.0f} us | {sigma} | {tau} |")

    if len(sys.argv) == 3:
        print()
        shielding_table(summary, rows, *read_summary(Path(sys.argv[2])))


if __name__ == "__main__":
    main()
