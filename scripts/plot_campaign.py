#!/usr/bin/python3
"""Per-epoch errors of a Monte Carlo campaign, per camera axis.

Usage: /usr/bin/python3 scripts/plot_campaign.py OUT.png DIR2 [LABEL]
       [DIR2 LABEL ...]
DIR2 is a campaign directory of `limbnav montecarlo` (its epochs.csv).
For each campaign and camera axis (x, y in-plane, z boresight) the figure
shows, position on the top row and velocity below, over the arc:
  - the RMS error over the runs, sqrt(mean^2 + sigma^2), which includes
    the error common to all runs (solid),
  - the 1 sigma across runs (dotted),
  - the filter's mean 3 sigma bound (dashed),
each averaged over SMOOTH_EPOCHS epochs (1 h): the camera axes turn with
the STR pointing from frame to frame, so the per-epoch values jump. The
statistics window (summary.json window_start_h) is shaded. Needs Debian's
python3-numpy and python3-matplotlib.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = ["tab:blue", "tab:red", "tab:green", "tab:purple"]


def load(dir2):
    path = os.path.join(dir2, "epochs.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"plot_campaign: {e}")
    if not rows:
        sys.exit(f"plot_campaign: {path} has no epochs")
    start_h = 12.0
    try:
        with open(os.path.join(dir2, "summary.json")) as f:
            start_h = float(json.load(f).get("window_start_h", start_h))
    except (OSError, ValueError):
        pass
    data = {"t_h": np.array([float(r["t_h"]) for r in rows])}
    for key in rows[0]:
        if key.startswith(("pos_cam_", "vel_cam_")):
            data[key] = np.array([float(r[key] or "nan") for r in rows])
    return data, start_h


SMOOTH_EPOCHS = 12


def smooth(values):
    """Centred running mean; near the ends, over the epochs that exist."""
    kernel = np.ones(SMOOTH_EPOCHS)
    valid = np.isfinite(values)
    sums = np.convolve(np.where(valid, values, 0.0), kernel, mode="same")
    counts = np.convolve(valid.astype(float), kernel, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / counts, np.nan)


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    out, rest = args[0], args[1:]
    campaigns = []
    while rest:
        dir2 = rest.pop(0)
        label = rest.pop(0) if rest and not os.path.isdir(rest[0]) else dir2
        campaigns.append((dir2, label))
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    start_h, end_h = 12.0, 0.0
    top = np.zeros((2, 3))
    for c, (dir2, label) in enumerate(campaigns):
        data, start_h = load(dir2)
        color = COLORS[c % len(COLORS)]
        t = data["t_h"]
        end_h = max(end_h, t[-1])
        window = t >= start_h
        for row, (quantity, suffix) in enumerate([("pos", "km"),
                                                  ("vel", "mps")]):
            for col, axis in enumerate("xyz"):
                key = f"{quantity}_cam_{axis}_"
                mean = data[key + f"err_mean_{suffix}"]
                sigma = data[key + f"err_1sigma_{suffix}"]
                bound = smooth(data[key + f"filter_3sigma_{suffix}"])
                rms = smooth(np.sqrt(mean**2 + sigma**2))
                spread = smooth(sigma)
                ax = axes[row][col]
                ax.plot(t, rms, color=color, linewidth=1.2,
                        label=f"{label}: RMS over runs")
                ax.plot(t, spread, color=color, linestyle=":",
                        linewidth=1.0, label=f"{label}: 1 sigma across runs")
                ax.plot(t, bound, color=color, linestyle="--",
                        linewidth=0.9, label=f"{label}: filter 3 sigma")
                if window.any():
                    top[row][col] = max(top[row][col],
                                        np.nanmax(rms[window]),
                                        np.nanmax(bound[window]))
    for row, name in enumerate(["position error", "velocity error"]):
        unit = "km" if row == 0 else "m/s"
        for col, axis in enumerate(["x (in-plane)", "y (in-plane)",
                                    "z (boresight)"]):
            ax = axes[row][col]
            ax.set_xlim(0.0, end_h)
            ax.axvspan(start_h, end_h, color="0.93", zorder=-1)
            ax.set_title(f"{name}, camera {axis}", fontsize=9)
            ax.set_ylabel(unit)
            if top[row][col] > 0.0:
                ax.set_ylim(0.0, 1.1 * top[row][col])
    for ax in axes[1]:
        ax.set_xlabel("time from the first frame [h]")
    axes[0][2].legend(fontsize=7, loc="upper right")
    fig.suptitle("Monte Carlo errors per camera axis, 1 h averages (shaded: "
                 "statistics window; y axes fitted to it)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
