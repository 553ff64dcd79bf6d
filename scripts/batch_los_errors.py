#!/usr/bin/python3
"""The batch's position errors (against each dataset's truth) in a frame that
is the same for every dataset, the line of sight to the Moon: z along the true
spacecraft-to-Moon direction, x = normalize(z x J2000 z), y = z x x. The
camera frame (sigma_r_cam_* of trajectory.csv) differs from dataset to dataset
when the pointing is random, so an error common to all datasets looks random
there; here it shows as the mean over the datasets. Prints, per axis, the RMS
over frames of the mean error across the datasets (the common part), of the
scatter about that mean, and of the batch's sigma; writes a figure of every
dataset's error history with --figure. With --sun_split, the common part
across the line of sight every 6 h, split along and across the Sun's
direction in that plane (sun_in_cam of frames.csv, rotated by the true
attitude), in km and in pixels at the limb (km / range * fx, fx from the
first dataset's calibration.yaml).

  /usr/bin/python3 scripts/batch_los_errors.py DATASET:BATCH_DIR [...] [--figure OUT.png] [--sun_split]

DATASET holds frames.csv with the truth columns; BATCH_DIR trajectory.csv of
`limbnav batch` on it. A report only: no estimator reads the truth here.
"""
import argparse
import csv
import sys

import numpy as np

from ekf_vs_batch import rotation


def los_errors(dataset, batch):
    frames = {r["frame"]: r for r in csv.DictReader(open(dataset + "/frames.csv"))}
    out = {}
    for b in csv.DictReader(open(batch + "/trajectory.csv")):
        r = frames.get(b["frame"])
        if r is None or b["r_j2000_x_km"] == "" or not r.get("r_sc_j2000_x_km"):
            continue
        sc = np.array([float(r["r_sc_j2000_%s_km" % c]) for c in "xyz"])
        moon = np.array([float(r["r_moon_j2000_%s_km" % c]) for c in "xyz"])
        z = (moon - sc) / np.linalg.norm(moon - sc)
        x = np.cross(z, [0.0, 0.0, 1.0])
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        e = np.array([float(b["r_j2000_%s_km" % c]) for c in "xyz"]) - sc
        sigma = np.array([float(b["sigma_r_cam_%s_km" % c]) for c in "xyz"])
        sun = rotation([float(r["true_q_cam_from_j2000_" + c]) for c in "wxyz"]).T @ \
            np.array([float(r["sun_in_cam_" + c]) for c in "xyz"])
        sun_xy = np.array([x @ sun, y @ sun])
        out[int(b["frame"])] = (float(r["t_s"]) / 3600.0, np.array([x @ e, y @ e, z @ e]), sigma,
                                sun_xy / np.linalg.norm(sun_xy), np.linalg.norm(moon - sc))
    if not out:
        sys.exit("batch_los_errors: no frame with truth in %s and %s" % (dataset, batch))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("pairs", nargs="+", help="DATASET:BATCH_DIR")
    ap.add_argument("--figure")
    ap.add_argument("--sun_split", action="store_true")
    a = ap.parse_args()
    runs = []
    for p in a.pairs:
        if ":" not in p:
            sys.exit("batch_los_errors: expected DATASET:BATCH_DIR, got '%s'" % p)
        d, b = p.split(":", 1)
        runs.append((b, los_errors(d, b)))
    common = sorted(set.intersection(*(set(r) for _, r in runs)))
    if not common:
        sys.exit("batch_los_errors: the batches have no frame in common")
    t = np.array([runs[0][1][f][0] for f in common])
    e = np.array([[r[f][1] for f in common] for _, r in runs])  # datasets x frames x 3
    s = np.array([[r[f][2] for f in common] for _, r in runs])
    mean = e.mean(axis=0)
    rms = lambda v: np.sqrt(np.mean(v ** 2, axis=tuple(range(v.ndim - 1))))
    print("%d datasets, %d frames in common; LOS frame x, y (across), z (along) [km]" %
          (len(runs), len(common)))
    print("RMS error, all datasets:          %s" % np.round(rms(e.reshape(-1, 3)), 2))
    print("RMS of the mean across datasets:  %s" % np.round(rms(mean), 2))
    if len(runs) > 1:
        print("RMS scatter about that mean:      %s" % np.round(rms((e - mean).reshape(-1, 3)), 2))
    print("RMS batch sigma (camera axes):    %s" % np.round(rms(s.reshape(-1, 3)), 2))
    if a.sun_split:
        fx_px = None
        for line in open(a.pairs[0].split(":", 1)[0] + "/calibration.yaml"):
            if line.strip().startswith("fx_px:"):
                fx_px = float(line.split(":")[1].split("#")[0])
        if fx_px is None:
            sys.exit("batch_los_errors: no fx_px in the first dataset's calibration.yaml")
        print("common part across the LOS, along / across the Sun [km] and [px at the limb]:")
        for k in range(0, len(common), 72):
            f = common[k]
            _, _, _, sun_xy, range_km = runs[0][1][f]
            along = mean[k, :2] @ sun_xy
            across = mean[k, :2] @ np.array([-sun_xy[1], sun_xy[0]])
            print("  t %5.1f h, range %6.0f km: %+.2f / %+.2f km = %+.3f / %+.3f px" %
                  (t[k], range_km, along, across, along / range_km * fx_px, across / range_km * fx_px))
    if a.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
        for i, name in enumerate(["across LOS, x [km]", "across LOS, y [km]", "along LOS [km]"]):
            for k in range(len(runs)):
                ax[i].plot(t, e[k, :, i], lw=0.6, color="0.6")
            ax[i].plot(t, mean[:, i], "b", lw=1.5, label="mean over datasets")
            sig = np.sqrt(np.mean(s[:, :, i] ** 2, axis=0))
            ax[i].plot(t, 3 * sig, "k:", t, -3 * sig, "k:", lw=0.8)
            ax[i].set_ylabel(name)
        ax[0].legend(loc="upper left")
        ax[2].set_xlabel("t [h]")
        ax[0].set_title("batch - truth, %d datasets (grey), 3 sigma dotted" % len(runs))
        fig.tight_layout()
        fig.savefig(a.figure, dpi=80)


if __name__ == "__main__":
    main()
