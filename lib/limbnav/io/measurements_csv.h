// measurements.csv, the file between the image chain and the filter
// (DESIGN.md "File contracts"): one row per processed frame with the
// contract columns
//   frame, status, n_segments, n_edge_points, n_inliers, n_windows,
//   n_refined, center_u_px, center_v_px, radius_px,
//   moon_in_cam_{x,y,z}_km, cov_{xx,xy,xz,yy,yz,zz}_km2, time_us
// in that order, then any extra columns. Circles are in distorted pixels;
// the covariance is for 1 px of edge noise (scale by sigma_px^2); numbers
// that do not exist for a frame are "nan". The process stage writes about
// twenty extra diagnostic columns (pipeline/measurements_io.h); of those,
// the reader here keeps sigma_px_est, which the filter can use.
//
// Reading rules (limbnav::Error naming file, line and frame):
// - the columns frame, status, moon_in_cam_* and cov_* are required, the
//   other contract columns optional;
// - frames must be strictly increasing (duplicate or unsorted rows are
//   refused);
// - a row with status "ok" must have a finite, non-zero moon_in_cam and a
//   finite, symmetric positive definite covariance; other statuses are
//   frames without a measurement and may hold NaN.
#ifndef LIMBNAV_IO_MEASUREMENTS_CSV_H_
#define LIMBNAV_IO_MEASUREMENTS_CSV_H_

#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "limbnav/io/csv.h"

namespace limbnav {

// The contract part of one row (plus the optional sigma_px_est).
struct MeasurementRow {
  int frame = 0;
  std::string status;  // "ok" or the reason there is no measurement
  int n_segments = 0;
  int n_edge_points = 0;
  int n_inliers = 0;
  int n_windows = 0;
  int n_refined = 0;
  double center_u_px = std::numeric_limits<double>::quiet_NaN();
  double center_v_px = std::numeric_limits<double>::quiet_NaN();
  double radius_px = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d moon_in_cam_km =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // For sigma_px = 1 [km^2].
  Eigen::Matrix3d cov_km2 =
      Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double time_us = std::numeric_limits<double>::quiet_NaN();
  // The points' own scatter across the limb [px] (an extra column of the
  // process stage; NaN when absent).
  double sigma_px_est = std::numeric_limits<double>::quiet_NaN();
  int line = 0;  // line in the file (0 when not read from a file)

  bool ok() const { return status == "ok"; }
};

// The contract columns, in file order.
const std::vector<std::string>& MeasurementContractColumns();
// The contract cells of a row, in the order of MeasurementContractColumns.
std::vector<std::string> MeasurementContractCells(const MeasurementRow& m);

// Throws limbnav::Error naming the first required column `table` lacks.
void RequireMeasurementColumns(const CsvTable& table);
// The contract part of table row `row` (and sigma_px_est), checked by the
// rules of the header comment; `previous` is the row before (null for the
// first), for the order check; `source` names the file in messages.
MeasurementRow ParseMeasurementRow(const CsvTable& table,
                                   int row,
                                   const std::string& source,
                                   const MeasurementRow* previous);

std::vector<MeasurementRow> ParseMeasurementsCsv(const std::string& text,
                                                 const std::string& source);
std::vector<MeasurementRow> ReadMeasurementsCsv(
    const std::filesystem::path& path);
// The contract columns only, atomically.
void WriteMeasurementsCsv(const std::filesystem::path& path,
                          const std::vector<MeasurementRow>& rows);

}  // namespace limbnav

#endif  // LIMBNAV_IO_MEASUREMENTS_CSV_H_
