#!/usr/bin/python3
"""The tables of issue 13 from scripts/statistics_results.sh's campaigns:
ROOT/tune-<set>-<setting>/summary.json (the tuning) and
ROOT/eval-<set>[-configuration]/summary.json (the evaluation), as Markdown.

  /usr/bin/python3 scripts/statistics_tables.py ROOT
"""
import glob
import json
import math
import os
import sys


def row(name, s):
    p, v = s["position_rms_cam_km"], s["velocity_rms_cam_mps"]
    c, sp = s["common_position_rms_cam_km"], s["spread_position_rms_cam_km"]
    sig = s["position_1sigma_cam_km"]
    inside = s["within_3sigma_fraction_cam"]
    score = max(abs(math.log(s["anees"] / 6.0)), abs(math.log(s["nis"] / 3.0)))
    return (f"| {name} | {s['runs_used']}/{s['runs']} | "
            f"{p[0]:.1f} / {p[1]:.1f} / {p[2]:.1f} | "
            f"{c[0]:.1f} / {c[1]:.1f} / {c[2]:.1f} | {sp[0]:.1f} / {sp[1]:.1f} / {sp[2]:.1f} | "
            f"{sig[0]:.1f} / {sig[1]:.1f} / {sig[2]:.1f} | "
            f"{v[0]:.3f} / {v[1]:.3f} / {v[2]:.3f} | "
            f"{s['anees']:.2f} [{s['anees_bounds'][0]:.2f}, {s['anees_bounds'][1]:.2f}] | "
            f"{s['nis']:.2f} [{s['nis_bounds'][0]:.2f}, {s['nis_bounds'][1]:.2f}] | "
            f"{inside[0]:.3f} / {inside[1]:.3f} / {inside[2]:.3f} | "
            f"{'yes' if s['consistent'] else 'no'} | {score:.2f} |")


HEADER = ("| campaign | runs used | RMS position x/y/z [km] | common to a dataset [km] | "
          "across draws [km] | 1 sigma across runs [km] | RMS velocity x/y/z [m/s] | "
          "ANEES [region] | NIS [region] | inside 3 sigma | consistent | max abs ln |\n"
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: statistics_tables.py ROOT")
    root = sys.argv[1]
    for title, pattern in (("Tuning (replicas 0 and 101, 20 draws each)", "tune-*"),
                           ("Evaluation (replicas 1-10, 50 draws each)", "eval-*")):
        dirs = sorted(d for d in glob.glob(os.path.join(root, pattern))
                      if os.path.isfile(os.path.join(d, "summary.json")))
        if not dirs:
            continue
        s0 = json.load(open(os.path.join(dirs[0], "summary.json")))
        print(f"**{title}**, K = {s0['datasets']}, M = {s0['runs_per_dataset']}, "
              f"t >= {s0['window_start_h']:g} h:\n")
        print(HEADER)
        for d in dirs:
            print(row(os.path.basename(d), json.load(open(os.path.join(d, "summary.json")))))
        print()


if __name__ == "__main__":
    main()
