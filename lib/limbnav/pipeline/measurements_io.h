// Files of the process stage (DESIGN.md "File contracts"):
//
// measurements.csv, one row per processed frame, the contract columns
//   frame, status, n_segments, n_edge_points, n_inliers, n_windows,
//   n_refined, center_u_px, center_v_px, radius_px,
//   moon_in_cam_{x,y,z}_km, cov_{xx,xy,xz,yy,yz,zz}_km2, time_us
// and then
//   reason          why the frame failed (or a warning), no commas
//   n_points        rays given to Christian-Robinson
//   n_independent   clusters of correlated points (limb_chain.h
//                   error_correlation_px); the covariance is scaled by
//                   n_points / n_independent
//   sigma_px_est    rms distance of the points from the fitted limb,
//                   corrected for the 3 estimated parameters [px]
//   alpha_sun_deg, scan, arc_half_deg, arc_mid_deg (ip/light.h angles)
//   seg_center_u_px, seg_center_v_px, seg_radius_px  the segments circle
//   correction_shift_px, correction_iterations       over-exposure model
//   profile_shift_px      mean limb-profile (bright rim) shift of the
//                         windows' points (limb_profile.h) [px]
//   topography_excess_px  mean terrain silhouette excess over the sphere
//                         along the points (limb_topography.h) [px]
//   baseline_{x,y,z}_km, baseline_range_km           circle baseline
//   time_{str,segments,windows,correction,estimate}_us
// Circles are in distorted pixels; the covariance is for 1 px of noise
// across the limb (scale by sigma_px^2). Numbers that do not exist for a
// frame are written "nan". time_us is the whole chain without the PNG
// decoding (STR emulation included: time_str_us).
//
// limb_points/NNNN.csv, the points the estimate used, one per line:
//   u_px, v_px, sigma_px, raw_u_px, raw_v_px
// (distorted pixels; raw = before the over-exposure correction; sigma_px =
// the frame's sigma_px_est) — readable by opnav's ReadLimbPointsCsv.
#ifndef LIMBNAV_PIPELINE_MEASUREMENTS_IO_H_
#define LIMBNAV_PIPELINE_MEASUREMENTS_IO_H_

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "limbnav/io/measurements_csv.h"
#include "limbnav/pipeline/limb_chain.h"

namespace limbnav {

// One row of the process stage's measurements.csv: the contract part
// (io/measurements_csv.h, which sigma_px_est belongs to) and the
// diagnostics.
struct LimbMeasurementRow : MeasurementRow {
  std::string reason;
  int n_points = 0, n_independent = 0;
  double alpha_sun_deg = NAN;
  std::string scan;
  double arc_half_deg = NAN, arc_mid_deg = NAN;
  double seg_center_u_px = NAN, seg_center_v_px = NAN, seg_radius_px = NAN;
  double correction_shift_px = NAN;
  int correction_iterations = 0;
  double profile_shift_px = NAN;      // mean limb-profile shift
  double topography_excess_px = NAN;  // mean terrain silhouette excess
  Eigen::Vector3d baseline_km = Eigen::Vector3d::Constant(NAN);
  double baseline_range_km = NAN;
  double time_str_us = NAN, time_segments_us = NAN, time_windows_us = NAN,
         time_correction_us = NAN, time_estimate_us = NAN;
};

LimbMeasurementRow ToMeasurementRow(const LimbFrameResult& result);

// Column names in file order.
const std::vector<std::string>& LimbMeasurementColumns();
// Writes atomically; rows in the order given (ascending frames expected).
void WriteLimbMeasurementsCsv(const std::filesystem::path& path,
                              const std::vector<LimbMeasurementRow>& rows);
// Reads a measurements.csv (this writer's or any with the contract
// columns and center_u_px, center_v_px, radius_px; the extra ones are
// optional), with the rules of io/measurements_csv.h. Errors name file,
// line, column.
std::vector<LimbMeasurementRow> ReadLimbMeasurementsCsv(
    const std::filesystem::path& path);

// limb_points/NNNN.csv of one frame (see the header comment).
void WriteLimbPointsCsv(const std::filesystem::path& path,
                        const LimbFrameResult& result);

}  // namespace limbnav

#endif  // LIMBNAV_PIPELINE_MEASUREMENTS_IO_H_
