// The library side of the future `limbnav locate` command: the body's
// position from a file of limb points.
//
// Points file (CSV, comma separated, one header line; columns found by
// name, more columns may be added and are ignored):
//   u_px,v_px[,sigma_px]
// u_px, v_px: distorted pixel coordinates of limb points (DESIGN.md pixel
// convention: column, row, top-left pixel centre at (0, 0)); sigma_px
// (optional): the 1-sigma noise of each coordinate of that point [px],
// finite and > 0. Empty lines are skipped. NaN, inf, non-numbers, missing
// or extra fields give limbnav::Error naming the file, line and field.
//
// Locate undistorts the points with the camera (CameraModel::PixelToRay),
// builds the ray covariances from sigma_px (limb_rays.h) and runs
// EstimateChristianRobinson for the body (the Moon as a 1737.4 km sphere by
// default). Points whose undistortion fails are dropped and counted.
// residual_rms_px is the rms over points of e_i / |g_i^T J_i|, the distance
// in pixels across the limb from each point to the fitted limb (first
// order; J_i = d ray/d(u, v)).
#ifndef LIMBNAV_OPNAV_LOCATE_H_
#define LIMBNAV_OPNAV_LOCATE_H_

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "limbnav/camera/camera_model.h"
#include "limbnav/opnav/christian_robinson.h"

namespace limbnav {

struct LimbPointsFile {
  std::vector<Eigen::Vector2d> uv_px;  // distorted pixels
  std::vector<double> sigma_px;        // per point, or empty if no column
};

// Resource limits: a limb in a 1024 x 1024 px image has a few thousand
// points; files beyond these are refused (an Error naming the file) rather
// than read into unbounded memory.
constexpr int kMaxLimbPoints = 1000000;
constexpr long kMaxLimbPointsFileBytes = 64L << 20;  // 64 MiB

// source_name is used in error messages (normally the file path). More than
// kMaxLimbPoints points are refused.
LimbPointsFile ParseLimbPointsCsv(const std::string& text,
                                  const std::string& source_name);
// Reads at most kMaxLimbPointsFileBytes (a larger file is refused without
// being read whole; regular files, pipes alike).
LimbPointsFile ReadLimbPointsCsv(const std::filesystem::path& path);

struct LocateOptions {
  // The camera that took the points (intrinsics and distortion).
  CameraModel camera = CameraModel::FromFov(1024, 1024, 20.0 * M_PI / 180.0);
  // The body (default: the Moon as a sphere of 1737.4 km).
  HorizonBody body = HorizonBody::Sphere(kOpnavMoonRadiusKm);
  // Pixel noise of every point when the file has no sigma_px column [px];
  // 1 px is a conservative figure for integer edge pixels (quantisation
  // alone is 1/sqrt(12) = 0.29 px).
  double default_sigma_px = 1.0;
  // Estimator settings.
  ChristianRobinsonOptions estimator;

  // Throws limbnav::Error naming the field if a value is invalid.
  void Check() const;
};

struct LocateResult {
  HorizonStatus status = HorizonStatus::kTooFewPoints;
  Eigen::Vector3d moon_in_cam_km = Eigen::Vector3d::Zero();       // [km]
  Eigen::Matrix3d cov_moon_in_cam_km2 = Eigen::Matrix3d::Zero();  // [km^2]
  double range_km = 0.0;                 // |moon_in_cam_km| [km]
  int n_points = 0;                      // points given
  int n_used = 0;                        // points given to the estimator
  int n_undistort_failed = 0;            // points dropped (undistortion failed)
  double residual_rms_px = 0.0;          // see header comment [px]
  double normalized_residual_rms = 0.0;  // rms of e_i / sigma_i [-]

  bool ok() const { return status == HorizonStatus::kOk; }
  // One JSON object: status, counts, moon_in_cam_km[3],
  // cov_moon_in_cam_km2[3][3], sigma_km[3], range_km, residual_rms_px,
  // normalized_residual_rms. Non-finite numbers are written as null.
  std::string ToJson() const;
};

LocateResult Locate(const LimbPointsFile& points, const LocateOptions& options);
// ReadLimbPointsCsv + Locate.
LocateResult LocateFile(const std::filesystem::path& points_path,
                        const LocateOptions& options);

}  // namespace limbnav

#endif  // LIMBNAV_OPNAV_LOCATE_H_
