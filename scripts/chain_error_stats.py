#!/usr/bin/python3
"""Statistics of the image chain's position error along the arc.

Compares the ok rows of DIR/results/<set>/measurements.csv with the truth
columns of DIR/frames.csv and prints, per camera axis:
  - the mean and standard deviation of the error [km] and the mean reported
    sigma (the covariance times sigma_px_est^2, as the filter takes it);
  - the boresight error as a fraction of the range (a range scale);
  - the autocorrelation of the error, mean removed, at lags in frames;
  - the error across the line of sight, split into the component towards
    the Sun (projected on the sky) and the one perpendicular to it;
  - the mean error over consecutive 12 h blocks (144 frames), and the
    boresight error as the limb-radius error that would cause it,
    -err_z * radius_px / range (frames.csv's true radius and range).
These are the figures behind the filter tuning of docs/filter.md.

Usage: /usr/bin/python3 scripts/chain_error_stats.py DIR [SET]
SET defaults to nominal-default. Needs numpy (Debian's python3-numpy).
"""
import csv
import sys

import numpy as np

LAGS = [1, 2, 3, 6, 12, 24, 48, 96, 192]
BLOCK_FRAMES = 144  # 12 h of 300 s frames


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    dataset = sys.argv[1]
    result_set = sys.argv[2] if len(sys.argv) == 3 else "nominal-default"
    meas_path = f"{dataset}/results/{result_set}/measurements.csv"
    frames_path = f"{dataset}/frames.csv"
    try:
        meas = read_rows(meas_path)
        frames = {int(r["frame"]): r for r in read_rows(frames_path)}
    except OSError as e:
        sys.exit(f"chain_error_stats: {e}")
    axes = "xyz"
    if not frames or "moon_in_cam_x_km" not in next(iter(frames.values())):
        sys.exit(f"chain_error_stats: {frames_path} has no truth columns")
    err_km, sigma_km, range_km, radius_px, sun_km = [], [], [], [], []
    for r in meas:
        if r["status"] != "ok":
            continue
        truth = frames.get(int(r["frame"]))
        if truth is None:
            sys.exit(f"chain_error_stats: frame {r['frame']} of {meas_path} "
                     f"is not in {frames_path}")
        est = np.array([float(r[f"moon_in_cam_{a}_km"]) for a in axes])
        tru = np.array([float(truth[f"moon_in_cam_{a}_km"]) for a in axes])
        scale = float(r.get("sigma_px_est") or "nan")
        if not np.isfinite(scale):
            scale = 1.0
        var = [float(r[f"cov_{a}{a}_km2"]) * scale * scale for a in axes]
        err_km.append(est - tru)
        sigma_km.append(np.sqrt(var))
        range_km.append(np.linalg.norm(tru))
        radius_px.append(float(truth["radius_px"]))
        # The error across the line of sight, along the Sun's direction
        # projected on the sky and perpendicular to it.
        los = tru / np.linalg.norm(tru)
        sun = np.array([float(truth[f"sun_in_cam_{a}"]) for a in axes])
        sun_sky = sun - sun.dot(los) * los
        sun_sky /= np.linalg.norm(sun_sky)
        across = np.cross(los, sun_sky)
        sun_km.append([(est - tru).dot(sun_sky), (est - tru).dot(across)])
    if len(err_km) < 2 * max(LAGS):
        sys.exit(f"chain_error_stats: only {len(err_km)} ok rows in {meas_path}")
    e = np.array(err_km)
    s = np.array(sigma_km)
    rho = np.array(range_km)
    r_px = np.array(radius_px)
    print(f"{meas_path}: {len(e)} ok frames")
    for i, a in enumerate(axes):
        print(f"  {a}: error mean {e[:, i].mean():+.2f} km, std "
              f"{e[:, i].std():.2f} km, reported sigma (mean) "
              f"{s[:, i].mean():.2f} km, rms(error / sigma) "
              f"{np.sqrt(np.mean((e[:, i] / s[:, i]) ** 2)):.2f}")
    frac = e[:, 2] / rho
    print(f"  boresight error / range: mean {frac.mean():.2e}, std "
          f"{frac.std():.2e}")
    print("  autocorrelation, mean removed, at lags " +
          " ".join(str(l) for l in LAGS) + " frames:")
    for i, a in enumerate(axes):
        x = e[:, i] - e[:, i].mean()
        x = x / x.std()
        acf = [np.mean(x[:-lag] * x[lag:]) for lag in LAGS]
        print(f"    {a}: " + " ".join(f"{v:+.2f}" for v in acf))
    print("  mean error per 12 h block [km]:")
    for i, a in enumerate(axes):
        blocks = [e[k:k + BLOCK_FRAMES, i].mean()
                  for k in range(0, len(e), BLOCK_FRAMES)]
        print(f"    {a}: " + " ".join(f"{v:+.1f}" for v in blocks))
    sk = np.array(sun_km)
    print("  error across the line of sight [km]: towards the Sun "
          f"{sk[:, 0].mean():+.2f} +- {sk[:, 0].std():.2f}, perpendicular "
          f"{sk[:, 1].mean():+.2f} +- {sk[:, 1].std():.2f}")
    blocks = [sk[k:k + BLOCK_FRAMES, 0].mean()
              for k in range(0, len(sk), BLOCK_FRAMES)]
    print("    towards the Sun, per 12 h block: " +
          " ".join(f"{v:+.2f}" for v in blocks))
    dr = -e[:, 2] * r_px / rho
    blocks = [dr[k:k + BLOCK_FRAMES].mean()
              for k in range(0, len(dr), BLOCK_FRAMES)]
    print(f"  radius-equivalent of the boresight error [px]: mean "
          f"{dr.mean():+.4f}, per 12 h block " +
          " ".join(f"{v:+.4f}" for v in blocks))


if __name__ == "__main__":
    main()
