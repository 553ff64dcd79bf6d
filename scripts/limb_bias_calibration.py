#!/usr/bin/python3
"""A calibration file with the limb chain's systematic errors measured on a
tuning dataset: the pre-flight CALIBRATION with
- limb.radius_bias_px: the mean limb-radius error of the tuning dataset's ok
  frames (TUNING/results/SET-default/evaluation.csv, written by `limbnav
  process --evaluate`: errors against that dataset's own truth);
- limb.sun_offset_px: the mean of the limb-centre error along the Sun's
  image direction (TUNING/frames.csv sun_in_cam x, y);
- their sigmas: the spread of the 12 h bin means (how far each moves along
  the arc, and, with several tuning datasets, from one dataset to the next).
TUNING may be a comma-separated list of tuning datasets: their frames are
pooled, and the spread is that of every dataset's 12 h bin means about the
pooled mean. The result goes to stdout.

  /usr/bin/python3 scripts/limb_bias_calibration.py TUNING[,TUNING...] SET CALIBRATION

Used by scripts/knowledge_results.sh (step calibrated): the tuning dataset
is another replica than the one evaluated with the file.
"""
import csv
import math
import os
import sys


def mean_and_bin_spread(samples):
    """Mean of (dataset, t_s, value) samples and the spread of the 12 h bin
    means of every dataset about it."""
    mean = sum(v for _, _, v in samples) / len(samples)
    bins = {}
    t_end_s = max(t for _, t, _ in samples)
    for d, t, v in samples:  # the arc's last frame (t = 72 h) closes the last bin
        bins.setdefault((d, int(min(t, t_end_s - 1.0) // 43200.0)), []).append(v)
    means = [sum(v) / len(v) for v in bins.values()]
    spread = math.sqrt(sum((m - mean) ** 2 for m in means) / max(1, len(means) - 1))
    return mean, spread, len(means)


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: limb_bias_calibration.py TUNING SET CALIBRATION")
    tunings, set_, calibration = sys.argv[1].split(","), sys.argv[2], sys.argv[3]
    radius, along = [], []
    for d, tuning in enumerate(tunings):
        add_samples(d, tuning, set_, radius, along)
    eval_csv = ",".join(os.path.join(t, "results", f"{set_}-default", "evaluation.csv")
                        for t in tunings)
    if len(radius) < 10:
        sys.exit(f"limb_bias_calibration: {eval_csv}: only {len(radius)} ok frames")
    bias, spread, bins = mean_and_bin_spread(radius)
    sun_offset, sun_spread, _ = mean_and_bin_spread(along)
    write_calibration(calibration, bias, spread, sun_offset, sun_spread,
                      f"{len(radius)} frames of {eval_csv}")
    print(f"limb_bias_calibration: radius bias {bias:+.4f} px, Sun offset {sun_offset:+.4f} px; "
          f"spread of their 12 h means {spread:.4f}, {sun_spread:.4f} px over {bins} bins",
          file=sys.stderr)


def add_samples(d, tuning, set_, radius, along):
    """Appends (d, t_s, error) samples of the tuning dataset's ok frames."""
    eval_csv = os.path.join(tuning, "results", f"{set_}-default", "evaluation.csv")
    with open(os.path.join(tuning, "frames.csv")) as f:
        sun = {r["frame"]: (float(r["sun_in_cam_x"]), float(r["sun_in_cam_y"]))
               for r in csv.DictReader(f)}
    with open(eval_csv) as f:
        ok = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    for r in ok:
        values = (r["estimate_radius_error_px"], r["estimate_center_error_u_px"],
                  r["estimate_center_error_v_px"])
        if "" in values or "nan" in values:
            continue
        t = float(r["t_s"])
        sx, sy = sun[r["frame"]]
        n = math.hypot(sx, sy)
        radius.append((d, t, float(values[0])))
        if n > 1e-9:
            along.append((d, t, (float(values[1]) * sx + float(values[2]) * sy) / n))


def write_calibration(calibration, bias, spread, sun_offset, sun_spread, what):
    """Prints CALIBRATION with its limb section replaced."""
    out = []
    section = None
    replaced = set()
    for line in open(calibration):
        stripped = line.rstrip("\n")
        if stripped and not stripped.startswith((" ", "#")):
            # A top-level mapping ("limb:") opens a section; "source: x" is a key.
            section = stripped[:-1] if stripped.endswith(":") else None
        key = stripped.strip().split(":")[0]
        if section is None and key == "source":
            stripped = "source: manual"
            replaced.add("source")
        elif section is None and key == "comment":
            stripped = ('comment: "pre-flight calibration with the limb chain radius bias and Sun offset measured '
                        f'on tuning datasets ({what})"')
            replaced.add("comment")
        elif section == "limb" and key == "radius_bias_px":
            stripped = f"  radius_bias_px: {bias:.6f}"
            replaced.add(key)
        elif section == "limb" and key == "radius_bias_sigma_px":
            stripped = f"  radius_bias_sigma_px: {spread:.6f}"
            replaced.add(key)
        elif section == "limb" and key in ("sun_offset_px", "sun_offset_sigma_px"):
            continue  # written below, after the radius bias
        out.append(stripped)
        if section == "limb" and key == "radius_bias_sigma_px":
            out.append(f"  sun_offset_px: {sun_offset:.6f}")
            out.append(f"  sun_offset_sigma_px: {sun_spread:.6f}")
    missing = {"source", "comment", "radius_bias_px", "radius_bias_sigma_px"} - replaced
    if missing:
        sys.exit(f"limb_bias_calibration: {calibration}: no {', '.join(sorted(missing))}")
    print("\n".join(out))


if __name__ == "__main__":
    main()
