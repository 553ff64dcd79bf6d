#!/usr/bin/python3
"""Star-frame centroids against the truth (an evaluation: reads the truth).

    star_centroid_eval.py DATASET_DIR

For every star frame of DATASET_DIR (star_frames.csv, str/stars/NNNN.
segments.csv, images/stars/NNNN.png, images/stars/stars_truth.csv):

1. segment centroids as lib/limbnav/batch/star_measurement.h computes them
   (8-connected blobs, rows weighted by the segment sums above the
   background, columns by segment midpoints), blobs of at least 3 pixels
   not touching the detector border,
   matched to the true star position within 2 px when no other drawn star
   is within 10 px;
2. image centroids of the same isolated stars brighter than V = 6: first
   moment of the 9 x 9 pixels around the true position, background
   subtracted, unsaturated stars only (what the segments lose);

and prints for each the rms and mean error per axis and the slope of the
error against the position (for the segments also per half of the arc and
for blobs smaller and larger than 8 pixels) (a scale error of the measurement: slope times
the focal length is the focal-length error it would cause) with its 1 sigma.
The background is bias + dark current x exposure / gain of calibration.yaml
values of the default detector (100 DN, 500 e-/s, 20 e-/DN).
"""
import collections
import csv
import glob
import sys

import numpy as np
from PIL import Image

FOCAL_PX = 2903.0  # for the focal-length equivalent of a slope
CENTRE_PX = 511.5


def slope(x, e):
    A = np.vstack([np.ones_like(x), x - CENTRE_PX]).T
    c, *_ = np.linalg.lstsq(A, e, rcond=None)
    resid = e - A @ c
    sigma = resid.std() / ((x - CENTRE_PX).std() * np.sqrt(len(x)))
    return c[1], sigma


def report(name, u, v, eu, ev):
    print("%s: %d stars, rms error u %.3f v %.3f px, mean u %+.4f v %+.4f px"
          % (name, len(u), eu.std(), ev.std(), eu.mean(), ev.mean()))
    for axis, x, e in (("u", u, eu), ("v", v, ev)):
        s, ss = slope(x, e)
        print("  %s error slope %+.2e +- %.1e per px: focal-length equivalent "
              "%+.4f +- %.4f px" % (axis, s, ss, s * FOCAL_PX, ss * FOCAL_PX))


def main():
    ds = sys.argv[1]
    exposure = {int(r["frame"]): float(r["exposure_s"])
                for r in csv.DictReader(open(ds + "/star_frames.csv"))}
    truth = collections.defaultdict(list)
    for r in csv.DictReader(open(ds + "/images/stars/stars_truth.csv")):
        truth[int(r["frame"])].append(
            (float(r["u_px"]), float(r["v_px"]), float(r["vmag"])))
    seg_rows, img_rows = [], []
    for frame, stars in sorted(truth.items()):
        background = 100.0 + 500.0 * exposure[frame] / 20.0
        T = np.array([(u, v) for u, v, _ in stars])
        segs = [(int(r["row"]), int(r["col_start"]), int(r["length"]),
                 float(r["sum"]))
                for r in csv.DictReader(
                    open(ds + "/str/stars/%04d.segments.csv" % frame))]
        parent = list(range(len(segs)))

        def find(i):
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        by_row = collections.defaultdict(list)
        for i, s in enumerate(segs):
            by_row[s[0]].append(i)
        for i, s in enumerate(segs):
            for j in by_row.get(s[0] - 1, []):
                t = segs[j]
                if t[1] <= s[1] + s[2] and s[1] <= t[1] + t[2]:
                    parent[find(i)] = find(j)
        blobs = collections.defaultdict(list)
        for i, s in enumerate(segs):
            blobs[find(i)].append(s)
        for b in blobs.values():
            w = np.array([s[3] - s[2] * background for s in b])
            if w.sum() <= 0 or sum(s[2] for s in b) < 3:
                continue
            # As the batch: blobs touching the detector border are not used.
            if any(s[0] in (0, 1023) or s[1] == 0 or s[1] + s[2] - 1 == 1023
                   for s in b):
                continue
            u = sum(wi * (s[1] + 0.5 * (s[2] - 1)) for wi, s in zip(w, b)) / w.sum()
            v = sum(wi * s[0] for wi, s in zip(w, b)) / w.sum()
            d = np.hypot(T[:, 0] - u, T[:, 1] - v)
            k = d.argmin()
            others = np.delete(d, k)
            if d[k] < 2.0 and (others.size == 0 or others.min() > 10.0):
                seg_rows.append((T[k, 0], T[k, 1], u - T[k, 0], v - T[k, 1],
                                 frame, sum(s[2] for s in b)))
        image = np.asarray(Image.open(ds + "/images/stars/%04d.png" % frame),
                           dtype=float)
        for i, (u, v, vmag) in enumerate(stars):
            if vmag > 6.0:
                continue
            d = np.hypot(T[:, 0] - u, T[:, 1] - v)
            d[i] = 1e9
            if d.min() < 12.0:
                continue
            uc, vc, h = int(round(u)), int(round(v)), 4
            if uc < h or vc < h or uc >= image.shape[1] - h or vc >= image.shape[0] - h:
                continue
            win = image[vc - h:vc + h + 1, uc - h:uc + h + 1]
            if win.max() >= 4095:
                continue
            w = win - background
            cc, rr = np.meshgrid(np.arange(uc - h, uc + h + 1),
                                 np.arange(vc - h, vc + h + 1))
            img_rows.append((u, v, (w * cc).sum() / w.sum() - u,
                             (w * rr).sum() / w.sum() - v))
    a = np.array(seg_rows)
    report("segment centroids", a[:, 0], a[:, 1], a[:, 2], a[:, 3])
    middle = np.median(a[:, 4])
    for name, m in (("  frames < %d" % middle, a[:, 4] < middle),
                    ("  frames >= %d" % middle, a[:, 4] >= middle),
                    ("  blobs < 8 px", a[:, 5] < 8),
                    ("  blobs >= 8 px", a[:, 5] >= 8)):
        report(name, a[m, 0], a[m, 1], a[m, 2], a[m, 3])
    b = np.array(img_rows)
    report("image centroids (9 x 9, V <= 6)", b[:, 0], b[:, 1], b[:, 2], b[:, 3])


if __name__ == "__main__":
    main()
