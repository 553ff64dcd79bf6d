#!/usr/bin/python3
"""The limb chain's per-frame position estimates against each dataset's
truth, as the spacecraft-position error they imply, in the line-of-sight
frame of scripts/batch_los_errors.py, averaged over the datasets: the part
of the chain's error that every dataset shares. Prints, every 12 frames
common to at least 3/4 of the datasets, the mean over 12 such frames of that
error split along and across the Sun's direction in the image plane [px at
the limb, km / range * fx] and along the line of sight [% of the range].

  /usr/bin/python3 scripts/chain_los_errors.py DATASET [DATASET ...] [--images nominal] [--config default]

DATASET holds frames.csv (truth columns) and
results/IMAGES-CONFIG/measurements.csv. A report only: no estimator reads the
truth here.
"""
import argparse
import csv
import os
import sys

import numpy as np

from ekf_vs_batch import rotation


def vec(row, fmt):
    return np.array([float(row[fmt % c]) for c in "xyz"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("datasets", nargs="+")
    ap.add_argument("--images", default="nominal")
    ap.add_argument("--config", default="default")
    a = ap.parse_args()
    errors, geometry, fx_px = {}, {}, None
    for d in a.datasets:
        path = os.path.join(d, "results", "%s-%s" % (a.images, a.config), "measurements.csv")
        if not os.path.exists(path):
            sys.exit("chain_los_errors: %s not found" % path)
        frames = {r["frame"]: r for r in csv.DictReader(open(os.path.join(d, "frames.csv")))}
        if fx_px is None:
            for line in open(os.path.join(d, "calibration.yaml")):
                if line.strip().startswith("fx_px:"):
                    fx_px = float(line.split(":")[1].split("#")[0])
        for m in csv.DictReader(open(path)):
            r = frames.get(m["frame"])
            if m["status"] != "ok" or r is None or not r.get("true_q_cam_from_j2000_w"):
                continue
            cam = rotation([float(r["true_q_cam_from_j2000_" + c]) for c in "wxyz"])
            # The spacecraft-position error that the Moon-in-camera error implies.
            e = -(cam.T @ (vec(m, "moon_in_cam_%s_km") - vec(r, "moon_in_cam_%s_km")))
            sc, moon = vec(r, "r_sc_j2000_%s_km"), vec(r, "r_moon_j2000_%s_km")
            z = (moon - sc) / np.linalg.norm(moon - sc)
            x = np.cross(z, [0.0, 0.0, 1.0])
            x /= np.linalg.norm(x)
            y = np.cross(z, x)
            sun = cam.T @ vec(r, "sun_in_cam_%s")
            s = np.array([x @ sun, y @ sun])
            s /= np.linalg.norm(s)
            geometry[int(m["frame"])] = (float(r["t_s"]) / 3600.0, s, np.linalg.norm(moon - sc))
            errors.setdefault(int(m["frame"]), []).append([x @ e, y @ e, z @ e])
    if fx_px is None:
        sys.exit("chain_los_errors: no fx_px in the first dataset's calibration.yaml")
    need = max(1, (3 * len(a.datasets)) // 4)
    frames = sorted(f for f in errors if len(errors[f]) >= need)
    if not frames:
        sys.exit("chain_los_errors: no frame is ok in %d of the datasets" % need)
    print("%d datasets, %d frames ok in at least %d of them" % (len(a.datasets), len(frames), need))
    print("mean over the datasets: along the Sun / across it [px], along the LOS [% of range]")
    for k in range(0, len(frames), 12):
        group = frames[k:k + 12]
        px, rng = [], []
        for f in group:
            t, s, range_km = geometry[f]
            e = np.mean(errors[f], axis=0)
            px.append([e[:2] @ s / range_km * fx_px,
                       e[:2] @ np.array([-s[1], s[0]]) / range_km * fx_px,
                       100.0 * e[2] / range_km])
        px = np.mean(px, axis=0)
        print("  frames %3d-%3d (t %4.1f h): %+.3f / %+.3f px, %+.4f %%" %
              (group[0], group[-1], geometry[group[0]][0], *px))


if __name__ == "__main__":
    main()
