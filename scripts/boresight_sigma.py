#!/usr/bin/env python3
"""The 1 sigma of the boresight combination of principal point and
cross-boresight misalignment from a batch's own covariance (batch.json:
the sigmas of cx, cy and the misalignment and their correlations), and
the boresight error against the truth when batch.json has it:

    /usr/bin/python3 scripts/boresight_sigma.py BATCH_DIR [BATCH_DIR ...]

Only the combination (cx - cx_true) / fx [rad] with the misalignment about
camera y (and cy with x) is determined (docs/batch.md, "What limits it");
its variance is a^2 + b^2 + 2 s rho a b with a, b the two sigmas in
arcsec, rho their correlation and s = +-1 the sign of the combination, the
one of the two that is determined (the smaller variance). A report only.
"""
import json
import math
import os
import sys

ARCSEC_PER_RAD = 206264.80624709636


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for run in sys.argv[1:]:
        path = os.path.join(run, "batch.json")
        try:
            with open(path) as f:
                d = json.load(f)
        except (OSError, ValueError) as e:
            sys.exit("boresight_sigma: %s: %s" % (path, e))
        names = d.get("correlation_names") or []
        if "cx_px" not in names or "misalignment_y" not in names:
            sys.exit("boresight_sigma: %s: no covariance of the principal "
                     "point and the misalignment (both must be estimated)" % path)
        cal = d["calibration"]
        mis = d["misalignment_arcsec"]
        out = []
        for pp, axis, focal, mis_axis in (("cx_px", "misalignment_y", "fx_px", 1),
                                          ("cy_px", "misalignment_x", "fy_px", 0)):
            i, j = names.index(pp), names.index(axis)
            a = cal[pp]["sigma"] / cal[focal]["estimate"] * ARCSEC_PER_RAD
            b = mis["sigma"][mis_axis]
            rho = d["correlation"][i][j]
            var = min(a * a + b * b + 2 * rho * a * b, a * a + b * b - 2 * rho * a * b)
            out.append((pp, axis, a, b, rho, math.sqrt(max(var, 0.0))))
        error = mis.get("boresight_error")
        print(run)
        for k, (pp, axis, a, b, rho, s) in enumerate(out):
            line = "  %s with %s: sigmas %.2f and %.2f arcsec, correlation %+.5f -> combination 1 sigma %.2f arcsec" % (
                pp, axis, a, b, rho, s)
            if error is not None:
                line += ", error %+.2f arcsec (%.1f sigma)" % (error[k], abs(error[k]) / s)
            print(line)


if __name__ == "__main__":
    main()
