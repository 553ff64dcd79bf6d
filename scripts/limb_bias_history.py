#!/usr/bin/env python3
"""How the limb points' offset from the true limb changes over an arc (a
report: it reads frames.csv's truth columns; no estimator runs here).

    /usr/bin/python3 scripts/limb_bias_history.py DATASET [SET-CONFIG] [--bins_h 12]
    /usr/bin/python3 scripts/limb_bias_history.py --drift DATASET [DATASET...] [--bins_h 6]

Per frame: the mean over its limb points (results/SET-CONFIG/limb_points,
default nominal-default) of the distance from the true limb, approximated by
the true limb circle of frames.csv (center_u_px, center_v_px, radius_px),
positive outwards; beside it the chain's topography excess of that frame
(measurements.csv topography_excess_px, from the navigation shape model).
Printed per time bin with the mean limb radius and phase, and the
correlations over frames. The batch models this offset as one constant
(its radius bias); docs/batch.md, "What limits it", says what a drift of it
costs.

With --drift, for one or more datasets (tuning datasets: the result sets
the batch's --radius_bias_drift_px, so it must not come from the data it is
evaluated on): the RMS, pooled over the datasets, of the change of the
mean offset from one time bin to the next, and the random-walk rate it
implies, RMS / sqrt(bins_h / 24 h) [px per sqrt(day)]. The bin means carry
their own noise, so this rate is an upper value.
"""
import argparse
import csv
import os
import sys

import numpy as np


def offsets(dataset, results):
    """Per frame: time [h], limb radius [px], mean point offset [px],
    topography excess [px], phase [deg]."""
    res = os.path.join(dataset, "results", results)
    pdir = os.path.join(res, "limb_points")
    for p in (os.path.join(dataset, "frames.csv"), os.path.join(res, "measurements.csv"), pdir):
        if not os.path.exists(p):
            sys.exit("limb_bias_history: %s does not exist" % p)
    with open(os.path.join(dataset, "frames.csv"), newline="") as f:
        frames = {int(r["frame"]): r for r in csv.DictReader(f)}
    if "radius_px" not in next(iter(frames.values())):
        sys.exit("limb_bias_history: frames.csv has no truth columns (recorded data)")
    with open(os.path.join(res, "measurements.csv"), newline="") as f:
        meas = {int(r["frame"]): r for r in csv.DictReader(f)}
    rows = []
    for name in sorted(os.listdir(pdir)):
        k = int(name.split(".")[0])
        r = frames.get(k)
        if r is None or r["radius_px"] == "":
            continue
        pts = np.loadtxt(os.path.join(pdir, name), delimiter=",", skiprows=1, ndmin=2)
        if pts.size == 0:
            continue
        c = np.array([float(r["center_u_px"]), float(r["center_v_px"])])
        d = np.hypot(pts[:, 0] - c[0], pts[:, 1] - c[1]) - float(r["radius_px"])
        topo = meas.get(k, {}).get("topography_excess_px", "")
        rows.append((float(r["t_s"]) / 3600.0, float(r["radius_px"]), d.mean(),
                     float(topo) if topo not in ("", None) else np.nan, float(r["phase_deg"])))
    if not rows:
        sys.exit("limb_bias_history: %s: no frame with limb points and truth" % dataset)
    return np.array(rows)


def bin_means(o, bins_h):
    edges = np.arange(0.0, o[:, 0].max() + bins_h, bins_h)
    means = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (o[:, 0] >= lo) & (o[:, 0] < hi)
        means.append(o[m, 2].mean() if m.any() else np.nan)
    return np.array(means)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset", nargs="+")
    ap.add_argument("--results", default="nominal-default", help="SET-CONFIG (default nominal-default)")
    ap.add_argument("--bins_h", type=float, default=None, help="time bin [h] (default 12; 6 with --drift)")
    ap.add_argument("--drift", action="store_true", help="the random-walk rate of the bin means")
    a = ap.parse_args()
    if a.drift:
        bins_h = a.bins_h or 6.0
        steps = []
        for d in a.dataset:
            b = bin_means(offsets(d, a.results), bins_h)
            inc = np.diff(b)
            inc = inc[np.isfinite(inc)]
            print("%s: %d bins of %g h, bin-to-bin change RMS %.4f px" % (d, len(b), bins_h, np.sqrt(np.mean(inc ** 2))))
            steps.extend(inc)
        rms = np.sqrt(np.mean(np.array(steps) ** 2))
        print("pooled over %d changes: RMS %.4f px per %g h, a random walk of %.4f px per sqrt(day)" %
              (len(steps), rms, bins_h, rms / np.sqrt(bins_h / 24.0)))
        return
    if len(a.dataset) != 1:
        sys.exit("limb_bias_history: one dataset (or --drift with several)")
    o = offsets(a.dataset[0], a.results)
    print("frames: %d; offset from the true limb: mean %+.4f px, sd %.4f px" %
          (len(o), o[:, 2].mean(), o[:, 2].std()))
    print("| time [h] | frames | limb radius [px] | phase [deg] | point offset [px] | topography excess [px] | offset - excess [px] |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    bins_h = a.bins_h or 12.0
    edges = np.arange(0.0, o[:, 0].max() + bins_h, bins_h)
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (o[:, 0] >= lo) & (o[:, 0] < hi)
        if not m.any():
            continue
        print("| %g-%g | %d | %.1f | %.1f | %+.4f | %+.4f | %+.4f |" % (
            lo, hi, m.sum(), o[m, 1].mean(), o[m, 4].mean(), o[m, 2].mean(),
            np.nanmean(o[m, 3]), np.nanmean(o[m, 2] - o[m, 3])))
    ok = np.isfinite(o[:, 3])
    print("correlation over frames of the offset with the limb radius %.2f, with the topography excess %.2f" %
          (np.corrcoef(o[:, 1], o[:, 2])[0, 1], np.corrcoef(o[ok, 3], o[ok, 2])[0, 1]))


if __name__ == "__main__":
    main()
