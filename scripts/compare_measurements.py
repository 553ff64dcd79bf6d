#!/usr/bin/env python3
"""Compares two measurements.csv files of the same dataset, frame by frame.

    compare_measurements.py OLD.csv NEW.csv

For a change that should leave the limb chain's results as they were (a
faster computation of the same model): the frames and their statuses must
match; prints the largest difference of the position (|d moon_in_cam|, km),
of the circle centre (px) and of every other numeric column except the
time_* columns (wall times), and the largest covariance difference relative
to the frame's cov_zz. Exits 1 if the frames or a status differ.
"""
import csv
import math
import sys


def load(path):
    with open(path, newline="") as f:
        return {int(row["frame"]): row for row in csv.DictReader(f)}


def number(text):
    try:
        value = float(text)
    except ValueError:
        return None
    return None if math.isnan(value) else value


def vector(row, names):
    values = [number(row[n]) for n in names]
    return None if any(v is None for v in values) else values


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    old, new = load(sys.argv[1]), load(sys.argv[2])
    if sorted(old) != sorted(new):
        print("the files hold different frames")
        return 1
    frames = sorted(old)
    status = [f for f in frames if old[f]["status"] != new[f]["status"]]
    skip = {"frame", "status", "reason", "scan"}
    columns = [c for c in old[frames[0]] if c not in skip and not c.startswith("time")]
    largest = {}  # column -> (difference, frame)
    presence = {}  # column -> frames where only one file has a value
    for f in frames:
        for c in columns:
            a, b = number(old[f][c]), number(new[f][c])
            if (a is None) != (b is None):
                presence[c] = presence.get(c, 0) + 1
            elif a is not None and abs(a - b) >= largest.get(c, (-1.0, 0))[0]:
                largest[c] = (abs(a - b), f)

    def worst(names):
        best = (0.0, None)
        for f in frames:
            a, b = vector(old[f], names), vector(new[f], names)
            if a is not None and b is not None and math.dist(a, b) > best[0]:
                best = (math.dist(a, b), f)
        return best

    position = worst(["moon_in_cam_%s_km" % k for k in "xyz"])
    centre = worst(["center_u_px", "center_v_px"])
    cov = (0.0, None)
    names = ["cov_%s_km2" % k for k in ("xx", "xy", "xz", "yy", "yz", "zz")]
    for f in frames:
        a, b = vector(old[f], names), vector(new[f], names)
        if a is None or b is None or a[5] == 0.0:
            continue
        relative = max(abs(x - y) for x, y in zip(a, b)) / abs(a[5])
        if relative > cov[0]:
            cov = (relative, f)
    print("%d frames, %d with a different status %s" % (len(frames), len(status), status[:10]))
    print("largest position difference %.3g km (frame %s)" % position)
    print("largest centre difference %.3g px (frame %s)" % centre)
    print("largest covariance difference %.3g of cov_zz (frame %s)" % cov)
    for c in columns:
        if c in largest:
            print("  %-22s %.3g (frame %s)" % (c, largest[c][0], largest[c][1]))
    for c, n in presence.items():
        print("  %-22s present in one file only on %d frames" % (c, n))
    return 1 if status else 0


if __name__ == "__main__":
    sys.exit(main())
