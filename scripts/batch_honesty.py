#!/usr/bin/python3
"""Issue 12's honesty check over independently simulated datasets: the
normalised errors (error / sigma, against each dataset's truth) of the batch's
calibration parameters and trajectory, from BATCH/batch.json of each
`limbnav batch` run given. A sigma that is honest gives a standard deviation
of the normalised errors near 1 (the issue's band: 0.7 to 1.4).

  /usr/bin/python3 scripts/batch_honesty.py BATCH_DIR [BATCH_DIR ...]
"""
import json
import math
import os
import sys


def sd(values):
    m = sum(values) / len(values)
    return math.sqrt(sum((v - m) ** 2 for v in values) / max(1, len(values) - 1)), m


def main():
    dirs = sys.argv[1:]
    if len(dirs) < 2:
        sys.exit("usage: batch_honesty.py BATCH_DIR BATCH_DIR [...]")
    z = {}
    rms, nees, used = [], [], 0
    for d in dirs:
        b = json.load(open(os.path.join(d, "batch.json")))
        if not b.get("usable") or not b.get("covariance_ok"):
            print(f"{d}: not usable ({b.get('message')}, {b.get('covariance_message')})")
            continue
        used += 1
        for name, p in b["calibration"].items():
            if p["mode"] == "fixed" or p["sigma"] in (None, 0):
                continue
            z.setdefault(name, []).append(p["error"] / p["sigma"])
        m = b["misalignment_arcsec"]
        for i, axis in enumerate("xyz"):
            z.setdefault(f"misalignment_{axis}", []).append(m["error"][i] / m["sigma"][i])
        rms.append(b["weighted_rms"])
        nees.append(b["position_nees"])
    print(f"{used} of {len(dirs)} batches usable\n")
    print("| parameter | mean normalised error | sd | inside [0.7, 1.4] |")
    print("| --- | --- | --- | --- |")
    for name, v in z.items():
        s, m = sd(v)
        print(f"| {name} | {m:+.2f} | {s:.2f} | {'yes' if 0.7 <= s <= 1.4 else 'no'} |")
    s, m = sd(rms)
    per_axis = [math.sqrt(n / 3.0) for n in nees]
    print(f"\nweighted residual RMS: mean {m:.3f} (sd {s:.3f}); position NEES (3 dof, "
          f"mean over frames) {min(nees):.1f} to {max(nees):.1f}, i.e. an RMS normalised "
          f"position error per axis of {min(per_axis):.2f} to {max(per_axis):.2f} "
          f"(mean {sum(per_axis) / len(per_axis):.2f})")


if __name__ == "__main__":
    main()
