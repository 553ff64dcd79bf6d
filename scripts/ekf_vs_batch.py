#!/usr/bin/env python3
"""The EKF against the batch's smoothed reference, and both against the truth
where the dataset has it (a report: no estimator runs here).

    /usr/bin/python3 scripts/ekf_vs_batch.py DIR/frames.csv EKF_DIR/ekf.csv \\
        BATCH_DIR/trajectory.csv [--figure OUT.png] [--after_h 12]

Per frame, in the camera frame (the truth columns true_q_cam_from_j2000_*
when frames.csv has them, else the knowledge q_cam_from_body *
q_body_from_j2000, which differs by arcseconds):
- EKF - truth with the EKF's 3 sigma (its position covariance, ekf.csv
  cov_j2000_r*, rotated into the camera frame);
- batch - truth with the batch's 3 sigma (trajectory.csv sigma_r_cam_*);
- EKF - batch with the 3 sigma of the difference. For a filter and a
  smoother of the same data, cov(e_filter - e_smoother) = P_filter -
  P_smoother (the smoother's error is uncorrelated with the difference:
  Rauch, Tung and Striebel 1965; Bar-Shalom, Li and Kirubarajan 2001,
  Sec. 8.6). The batch is a fixed-interval smoother of the same limb
  points, so the bound is 3 sqrt(P_ekf - P_batch) per axis (diagonal
  terms; clipped at 0 where the batch is not the more certain).
Prints RMS over the frames after --after_h hours (the EKF's convergence),
per axis, and (EKF - batch) normalised both by the batch's sigma alone and
by the difference's sigma. A bias common to the EKF and the batch (the same
limb points, the same radius bias) is invisible in EKF - batch: only the
truth columns show it, and recorded data has none.
"""
import argparse
import csv
import sys

import numpy as np


def rotation(q):
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def read_rows(path, what):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit("ekf_vs_batch: cannot read %s %s: %s" % (what, path, e))
    if not rows:
        sys.exit("ekf_vs_batch: %s %s has no rows" % (what, path))
    return rows


def need(rows, path, columns):
    missing = [c for c in columns if c not in rows[0]]
    if missing:
        sys.exit("ekf_vs_batch: %s lacks the columns %s" % (path, ", ".join(missing)))


def vec(row, fmt):
    return np.array([float(row[fmt % c]) for c in "xyz"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("frames_csv")
    ap.add_argument("ekf_csv")
    ap.add_argument("batch_csv")
    ap.add_argument("--figure", help="PNG of the three error histories with their 3 sigma bounds")
    ap.add_argument("--after_h", type=float, default=12.0,
                    help="RMS over the frames after this time [h] (default 12)")
    a = ap.parse_args()

    frames = read_rows(a.frames_csv, "frames file")
    ekf_rows = read_rows(a.ekf_csv, "EKF output")
    batch_rows = read_rows(a.batch_csv, "batch trajectory")
    need(ekf_rows, a.ekf_csv, ["frame", "r_sc_j2000_x_km"] +
         ["cov_j2000_r%s_r%s" % (p, q) for p, q in
          ("xx", "xy", "xz", "yy", "yz", "zz")])
    need(batch_rows, a.batch_csv, ["frame", "r_j2000_x_km", "sigma_r_cam_x_km"])
    has_truth = bool(frames[0].get("true_q_cam_from_j2000_w")) and \
        bool(frames[0].get("r_sc_j2000_x_km"))

    info = {}
    for r in frames:
        if has_truth:
            cam = rotation([float(r["true_q_cam_from_j2000_" + c]) for c in "wxyz"])
            r_true = vec(r, "r_sc_j2000_%s_km")
        else:
            cam = rotation([float(r["q_cam_from_body_" + c]) for c in "wxyz"]) @ \
                rotation([float(r["q_body_from_j2000_" + c]) for c in "wxyz"])
            r_true = None
        info[r["frame"]] = (float(r["t_s"]), cam, r_true)
    batch = {r["frame"]: r for r in batch_rows}

    t_h, e_ekf, s_ekf, e_bat, s_bat, d, s_d = [], [], [], [], [], [], []
    for r in ekf_rows:
        f = r["frame"]
        if f not in batch or f not in info or r["r_sc_j2000_x_km"] == "":
            continue
        t_s, cam, r_true = info[f]
        b = batch[f]
        if b["r_j2000_x_km"] == "" or b["sigma_r_cam_x_km"] == "":
            continue
        ekf = vec(r, "r_sc_j2000_%s_km")
        bat = vec(b, "r_j2000_%s_km")
        p = np.empty((3, 3))
        for i, ci in enumerate("xyz"):
            for j, cj in enumerate("xyz"):
                key = "cov_j2000_r%s_r%s" % ((ci, cj) if i <= j else (cj, ci))
                p[i, j] = float(r[key])
        p_cam = cam @ p @ cam.T
        sig_ekf = np.sqrt(np.diag(p_cam))
        sig_bat = vec(b, "sigma_r_cam_%s_km")
        t_h.append(t_s / 3600.0)
        s_ekf.append(sig_ekf)
        s_bat.append(sig_bat)
        d.append(cam @ (ekf - bat))
        s_d.append(np.sqrt(np.clip(sig_ekf ** 2 - sig_bat ** 2, 0.0, None)))
        if r_true is not None:
            e_ekf.append(cam @ (ekf - r_true))
            e_bat.append(cam @ (bat - r_true))
    if not t_h:
        sys.exit("ekf_vs_batch: the EKF and the batch have no frame in common")
    t_h = np.array(t_h)
    s_ekf, s_bat, d, s_d = map(np.array, (s_ekf, s_bat, d, s_d))
    late = t_h >= a.after_h
    if not late.any():
        sys.exit("ekf_vs_batch: no common frame after %g h" % a.after_h)

    def rms(x):
        return np.sqrt(np.mean(x[late] ** 2, axis=0))

    print("frames in common: %d, after %g h: %d; camera frame: %s" %
          (len(t_h), a.after_h, late.sum(), "true" if has_truth else "knowledge"))
    lines = []
    if has_truth:
        e_ekf, e_bat = np.array(e_ekf), np.array(e_bat)
        lines += [("EKF - truth [km]", rms(e_ekf)),
                  ("EKF 1 sigma [km]", rms(s_ekf)),
                  ("batch - truth [km]", rms(e_bat)),
                  ("batch 1 sigma [km]", rms(s_bat))]
    lines += [("EKF - batch [km]", rms(d)),
              ("(EKF - batch) / batch sigma", rms(d / s_bat))]
    ok = s_d[late] > 0
    nd = np.where(ok, d[late] / np.where(ok, s_d[late], 1.0), np.nan)
    for label, v in lines:
        print("%-34s rms x %9.3f  y %9.3f  z %9.3f" % (label, *v))
    print("%-34s rms x %9.3f  y %9.3f  z %9.3f  (frames with P_ekf > P_batch: %d/%d)" %
          ("(EKF - batch) / sqrt(Pekf - Pbatch)",
           *np.sqrt(np.nanmean(nd ** 2, axis=0)), ok.all(axis=1).sum(), late.sum()))

    if a.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        panels = []
        if has_truth:
            panels += [("EKF - truth", e_ekf, s_ekf, "C0"),
                       ("batch - truth", e_bat, s_bat, "C2")]
        panels.append(("EKF - batch", d, s_d, "C3"))
        fig, axes = plt.subplots(3, len(panels), figsize=(4.6 * len(panels), 7.5),
                                 sharex=True, squeeze=False)
        for col, (title, e, s, color) in enumerate(panels):
            for i, axis in enumerate("xyz"):
                ax = axes[i, col]
                ax.plot(t_h, e[:, i], ".", ms=2, color=color, label="error")
                ax.plot(t_h, 3 * s[:, i], "k-", lw=0.8, label="3 sigma")
                ax.plot(t_h, -3 * s[:, i], "k-", lw=0.8)
                lim = 4 * np.percentile(np.abs(s[late, i]), 90) + 1e-9
                lim = max(lim, 1.2 * np.percentile(np.abs(e[late, i]), 98))
                ax.set_ylim(-lim, lim)
                ax.grid(alpha=0.3)
                if col == 0:
                    ax.set_ylabel("camera %s%s [km]" % (axis, " (boresight)" if axis == "z" else ""))
                if i == 0:
                    ax.set_title(title)
                if i == 2:
                    ax.set_xlabel("time [h]")
        axes[0, 0].legend(loc="upper right", fontsize=8)
        fig.suptitle("position errors and their 3 sigma bounds (%s camera frame)" %
                     ("true" if has_truth else "knowledge"))
        fig.tight_layout()
        fig.savefig(a.figure, dpi=110)
        print("figure: %s" % a.figure)


if __name__ == "__main__":
    main()
