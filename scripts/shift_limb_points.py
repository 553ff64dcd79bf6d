#!/usr/bin/env python3
"""Moves every limb point of a dataset by D pixels against the Sun's
direction in the image, into a new limb_points directory (a diagnostic of
the batch, docs/batch.md "Honesty over independent datasets"):

    /usr/bin/python3 scripts/shift_limb_points.py DATASET OUT_DIR D_PX [SET-CONFIG]

The Sun's direction is frames.csv's knowledge column sun_in_cam (x, y
normalised), the convention of the chain's calibrated Sun offset
(pipeline/limb_chain.h, limb_sun_offset_px): p' = p - D * unit(sun_x, sun_y).
Reads DATASET/results/SET-CONFIG/limb_points (default nominal-default).
"""
import csv
import math
import os
import sys


def main():
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    src, dst = sys.argv[1], sys.argv[2]
    try:
        d_px = float(sys.argv[3])
    except ValueError:
        sys.exit("shift_limb_points: D_PX must be a number, got %r" % sys.argv[3])
    results = sys.argv[4] if len(sys.argv) == 5 else "nominal-default"
    pdir = os.path.join(src, "results", results, "limb_points")
    if not os.path.isdir(pdir):
        sys.exit("shift_limb_points: no limb points directory %s" % pdir)
    with open(os.path.join(src, "frames.csv"), newline="") as f:
        frames = {int(r["frame"]): r for r in csv.DictReader(f)}
    if os.path.exists(dst):
        sys.exit("shift_limb_points: %s exists; choose a new directory" % dst)
    tmp = dst + ".tmp"
    os.makedirs(tmp)
    n = 0
    for name in sorted(os.listdir(pdir)):
        frame = int(name.split(".")[0])
        if frame not in frames:
            sys.exit("shift_limb_points: frame %d of %s is not in frames.csv" % (frame, name))
        r = frames[frame]
        sx, sy = float(r["sun_in_cam_x"]), float(r["sun_in_cam_y"])
        norm = math.hypot(sx, sy)
        if not norm > 0:
            sys.exit("shift_limb_points: frame %d: the Sun is along the boresight" % frame)
        ux, uy = sx / norm, sy / norm
        with open(os.path.join(pdir, name), newline="") as f:
            reader = csv.DictReader(f)
            fields = reader.fieldnames
            rows = list(reader)
        with open(os.path.join(tmp, name), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
            w.writeheader()
            for p in rows:
                p["u_px"] = "%.6f" % (float(p["u_px"]) - d_px * ux)
                p["v_px"] = "%.6f" % (float(p["v_px"]) - d_px * uy)
                w.writerow(p)
        n += 1
    os.rename(tmp, dst)
    print("shift_limb_points: %d frames moved by %g px against the Sun -> %s" % (n, d_px, dst))


if __name__ == "__main__":
    main()
