#!/usr/bin/python3
"""The segment centroid's error on emulated stars (no renderer involved).

    star_centroid_emulation.py DATASET_DIR

Every star of DATASET_DIR/images/stars/stars_truth.csv (its true position
and electrons, 30 px or more inside the detector) is drawn again here, alone
in a window: the default scenario's core-wing PSF (core sigma 0.9 px, 4%
Moffat wing, core 2.5 px, exponent 2.5, 41 x 41 kernel with 16 x 16
sub-samples, as render/sensor.cc builds it) placed by bilinear splatting
(render/star_field.cc DrawKernel), a uniform dark signal of 100 e-, shot
noise and 40 e- read noise, 20 e-/DN, bias 100 DN, the star frames'
120 DN threshold; then the segments and the centroid of
lib/limbnav/batch/star_measurement.h (rows weighted by the segment sums
above the background, columns by segment midpoints). Prints the rms error
and the slope of the error against the position with the focal-length
equivalent, as scripts/star_centroid_eval.py does for the rendered frames.
Seeded: the same output every run.
"""
import csv
import sys

import numpy as np
from scipy.special import erf


def main():
    rng = np.random.default_rng(2)
    rows = list(csv.DictReader(open(sys.argv[1] + "/images/stars/stars_truth.csv")))
    R = 20
    n = 2 * R + 1
    s = 0.9 * np.sqrt(2.0)
    i = np.arange(-R, R + 1)
    c1 = 0.5 * (erf((i + 0.5) / s) - erf((i - 0.5) / s))
    core = np.outer(c1, c1)
    sub = (np.arange(16) + 0.5) / 16 - 0.5
    X = (i[:, None] + sub[None, :]).ravel()
    W = (1 + (X[None, :] ** 2 + X[:, None] ** 2) / 6.25) ** -2.5
    wing = W.reshape(n, 16, n, 16).sum(axis=(1, 3))
    K = 0.96 * core / core.sum() + 0.04 * wing / wing.sum()
    gain, dark_e, threshold, bias = 20.0, 100.0, 120, 100.0
    res = []
    for r in rows:
        u0, v0, e = float(r["u_px"]), float(r["v_px"]), float(r["electrons"])
        if not (30 < u0 < 994 and 30 < v0 < 994):
            continue
        iu, iv = int(np.floor(u0)), int(np.floor(v0))
        fu, fv = u0 - iu, v0 - iv
        img = np.zeros((n + 1, n + 1))
        for dv, du, w in ((0, 0, (1 - fu) * (1 - fv)), (0, 1, fu * (1 - fv)),
                          (1, 0, (1 - fu) * fv), (1, 1, fu * fv)):
            img[dv:dv + n, du:du + n] += e * w * K
        # img[a, b] is pixel (row iv - R + a, column iu - R + b).
        charge = img + dark_e
        charge = charge + rng.normal(0, 1, img.shape) * np.sqrt(charge)
        charge = charge + rng.normal(0, 40.0, img.shape)
        dn = np.floor(bias + charge / gain + 0.5)
        wsum = wu = wv = 0.0
        npx = 0
        for a, row in enumerate(dn):
            above = row > threshold
            c = 0
            while c < len(row):
                if above[c]:
                    c0 = c
                    while c < len(row) and above[c]:
                        c += 1
                    L = c - c0
                    sm = row[c0:c].sum() - L * (bias + dark_e / gain)
                    wsum += sm
                    wu += sm * (iu - R + c0 + 0.5 * (L - 1))
                    wv += sm * (iv - R + a)
                    npx += L
                else:
                    c += 1
        if npx >= 3 and wsum > 0:
            res.append((u0, v0, wu / wsum - u0, wv / wsum - v0))
    a = np.array(res)
    print("emulated segment centroids: %d stars, rms error u %.3f v %.3f px"
          % (len(a), a[:, 2].std(), a[:, 3].std()))
    for axis, x, err in (("u", a[:, 0], a[:, 2]), ("v", a[:, 1], a[:, 3])):
        A = np.vstack([np.ones_like(x), x - 511.5]).T
        c, *_ = np.linalg.lstsq(A, err, rcond=None)
        sg = (err - A @ c).std() / ((x - 511.5).std() * np.sqrt(len(x)))
        print("  %s error slope %+.2e +- %.1e per px: focal-length equivalent "
              "%+.4f +- %.4f px" % (axis, c[1], sg, c[1] * 2903, sg * 2903))


if __name__ == "__main__":
    main()
