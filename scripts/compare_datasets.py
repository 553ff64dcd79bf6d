#!/usr/bin/env python3
"""Compares the rendered outputs of two simulated datasets, file by file.

    compare_datasets.py OLD_DIR NEW_DIR [--frames 0,432,864]

For every frame of frames.csv (or --frames) and every image set present in
OLD_DIR/images: the PNGs (bit-identical, or the largest absolute difference
in DN and the number of differing pixels, decoded with Pillow) and the STR
segment files (byte-identical, or the number of differing rows). Also
frames.csv and images/imaging.csv without its render_ms column (a wall
time). Prints one summary line per set and exits 1 if anything differs.
"""
import argparse
import csv
import filecmp
import os
import sys

import numpy as np
from PIL import Image


def read_png(path):
    return np.asarray(Image.open(path), dtype=np.int64)


def rows_without(path, drop):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return [{k: v for k, v in row.items() if k not in drop} for row in reader]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--frames", default="")
    args = parser.parse_args()
    if args.frames:
        frames = [int(x) for x in args.frames.split(",")]
    else:
        with open(os.path.join(args.new, "frames.csv"), newline="") as f:
            frames = [int(r["frame"]) for r in csv.DictReader(f)]
    differ = False
    sets = sorted(
        d for d in os.listdir(os.path.join(args.old, "images"))
        if os.path.isdir(os.path.join(args.old, "images", d)))
    for s in sets:
        if not os.path.isdir(os.path.join(args.new, "images", s)):
            continue
        n_png = n_png_same = n_seg = n_seg_same = 0
        max_dn = 0
        px_differ = 0
        seg_rows_differ = 0
        missing = []
        for k in frames:
            name = "%04d" % k
            a = os.path.join(args.old, "images", s, name + ".png")
            b = os.path.join(args.new, "images", s, name + ".png")
            if not (os.path.exists(a) and os.path.exists(b)):
                missing.append(name + ".png")
                continue
            n_png += 1
            if filecmp.cmp(a, b, shallow=False):
                n_png_same += 1
            else:
                ia, ib = read_png(a), read_png(b)
                if ia.shape != ib.shape:
                    missing.append(name + ".png shape")
                    continue
                d = np.abs(ia - ib)
                max_dn = max(max_dn, int(d.max()))
                px_differ += int((d > 0).sum())
            a = os.path.join(args.old, "str", s, name + ".segments.csv")
            b = os.path.join(args.new, "str", s, name + ".segments.csv")
            if os.path.exists(a):
                if not os.path.exists(b):
                    missing.append(name + ".segments.csv")
                    continue
                n_seg += 1
                if filecmp.cmp(a, b, shallow=False):
                    n_seg_same += 1
                else:
                    la = open(a).read().splitlines()
                    lb = open(b).read().splitlines()
                    seg_rows_differ += len(set(la) ^ set(lb))
        ok = (n_png_same == n_png and n_seg_same == n_seg and not missing)
        differ |= not ok
        print("%s: PNG %d/%d identical (max |diff| %d DN, %d pixels differ); "
              "segments %d/%d identical (%d rows differ); missing %s" %
              (s, n_png_same, n_png, max_dn, px_differ, n_seg_same, n_seg,
               seg_rows_differ, missing[:5] if missing else "none"))
    for name, drop in (("frames.csv", set()),
                       (os.path.join("images", "imaging.csv"), {"render_ms"})):
        a = os.path.join(args.old, name)
        b = os.path.join(args.new, name)
        if not os.path.exists(b):
            continue
        ra, rb = rows_without(a, drop), rows_without(b, drop)
        if args.frames:
            keep = set(frames)
            ra = [r for r in ra if int(r["frame"]) in keep]
            rb = [r for r in rb if int(r["frame"]) in keep]
        same = ra == rb
        differ |= not same
        print("%s%s: %s" % (name, " (without %s)" % ",".join(drop) if drop
                            else "", "identical" if same else "DIFFERENT"))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
