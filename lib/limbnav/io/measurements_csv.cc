#include "limbnav/io/measurements_csv.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

const char* const kAxes[3] = {"x", "y", "z"};
const char* const kCovNames[6] = {"xx", "xy", "xz", "yy", "yz", "zz"};
const int kCovRow[6] = {0, 0, 0, 1, 1, 2};
const int kCovCol[6] = {0, 1, 2, 1, 2, 2};

std::string MoonColumn(int i) {
  return std::string("moon_in_cam_") + kAxes[i] + "_km";
}
std::string CovColumn(int i) {
  return std::string("cov_") + kCovNames[i] + "_km2";
}

}  // namespace

const std::vector<std::string>& MeasurementContractColumns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c = {"frame",
                                  "status",
                                  "n_segments",
                                  "n_edge_points",
                                  "n_inliers",
                                  "n_windows",
                                  "n_refined",
                                  "center_u_px",
                                  "center_v_px",
                                  "radius_px"};
    for (int i = 0; i < 3; ++i) c.push_back(MoonColumn(i));
    for (int i = 0; i < 6; ++i) c.push_back(CovColumn(i));
    c.push_back("time_us");
    return c;
  }();
  return columns;
}

std::vector<std::string> MeasurementContractCells(const MeasurementRow& m) {
  std::vector<std::string> cells = {std::to_string(m.frame),
                                    m.status,
                                    std::to_string(m.n_segments),
                                    std::to_string(m.n_edge_points),
                                    std::to_string(m.n_inliers),
                                    std::to_string(m.n_windows),
                                    std::to_string(m.n_refined),
                                    FormatNumber(m.center_u_px),
                                    FormatNumber(m.center_v_px),
                                    FormatNumber(m.radius_px)};
  for (int i = 0; i < 3; ++i)
    cells.push_back(FormatNumber(m.moon_in_cam_km[i]));
  for (int i = 0; i < 6; ++i) {
    cells.push_back(FormatNumber(m.cov_km2(kCovRow[i], kCovCol[i])));
  }
  cells.push_back(FormatNumber(m.time_us, 1));
  return cells;
}

void RequireMeasurementColumns(const CsvTable& table) {
  table.ColumnIndex("frame");
  table.ColumnIndex("status");
  for (int i = 0; i < 3; ++i) table.ColumnIndex(MoonColumn(i));
  for (int i = 0; i < 6; ++i) table.ColumnIndex(CovColumn(i));
}

MeasurementRow ParseMeasurementRow(const CsvTable& table,
                                   int row,
                                   const std::string& source,
                                   const MeasurementRow* previous) {
  auto optional_int = [&](const char* column) {
    return table.HasColumn(column) ? static_cast<int>(table.GetInt(row, column))
                                   : 0;
  };
  auto optional_double = [&](const char* column) {
    return table.HasColumn(column) ? table.GetDoubleOrNan(row, column)
                                   : std::numeric_limits<double>::quiet_NaN();
  };
  MeasurementRow m;
  m.line = table.LineOf(row);
  m.frame = static_cast<int>(table.GetInt(row, "frame"));
  m.status = table.GetString(row, "status");
  LIMBNAV_REQUIRE(
      !m.status.empty(),
      source << ":" << m.line << ": frame " << m.frame << ": empty status");
  if (previous != nullptr) {
    LIMBNAV_REQUIRE(m.frame > previous->frame,
                    source << ":" << m.line << ": frame " << m.frame
                           << " after frame " << previous->frame << " (line "
                           << previous->line
                           << "): frames must be strictly increasing "
                              "(duplicate or unsorted rows)");
  }
  m.n_segments = optional_int("n_segments");
  m.n_edge_points = optional_int("n_edge_points");
  m.n_inliers = optional_int("n_inliers");
  m.n_windows = optional_int("n_windows");
  m.n_refined = optional_int("n_refined");
  m.center_u_px = optional_double("center_u_px");
  m.center_v_px = optional_double("center_v_px");
  m.radius_px = optional_double("radius_px");
  m.time_us = optional_double("time_us");
  m.sigma_px_est = optional_double("sigma_px_est");
  for (int i = 0; i < 3; ++i) {
    m.moon_in_cam_km[i] = table.GetDoubleOrNan(row, MoonColumn(i));
  }
  for (int i = 0; i < 6; ++i) {
    const double v = table.GetDoubleOrNan(row, CovColumn(i));
    m.cov_km2(kCovRow[i], kCovCol[i]) = v;
    m.cov_km2(kCovCol[i], kCovRow[i]) = v;
  }
  if (m.ok()) {
    LIMBNAV_REQUIRE(m.moon_in_cam_km.allFinite() && m.cov_km2.allFinite(),
                    source << ":" << m.line << ": frame " << m.frame
                           << " has status ok but a NaN or missing value in "
                              "moon_in_cam or cov (row refused)");
    LIMBNAV_REQUIRE(
        Eigen::LLT<Eigen::Matrix3d>(m.cov_km2).info() == Eigen::Success,
        source << ":" << m.line << ": frame " << m.frame
               << ": covariance is not positive definite");
    LIMBNAV_REQUIRE(m.moon_in_cam_km.norm() > 0.0,
                    source << ":" << m.line << ": frame " << m.frame
                           << ": moon_in_cam is zero");
  }
  return m;
}

std::vector<MeasurementRow> ParseMeasurementsCsv(const std::string& text,
                                                 const std::string& source) {
  const CsvTable table = CsvTable::Parse(text, source);
  RequireMeasurementColumns(table);
  std::vector<MeasurementRow> rows;
  rows.reserve(table.num_rows());
  for (int row = 0; row < table.num_rows(); ++row) {
    rows.push_back(ParseMeasurementRow(
        table, row, source, rows.empty() ? nullptr : &rows.back()));
  }
  return rows;
}

std::vector<MeasurementRow> ReadMeasurementsCsv(
    const std::filesystem::path& path) {
  return ParseMeasurementsCsv(ReadFileToString(path), path.string());
}

void WriteMeasurementsCsv(const std::filesystem::path& path,
                          const std::vector<MeasurementRow>& rows) {
  CsvWriter writer(path, MeasurementContractColumns());
  for (const MeasurementRow& m : rows) {
    writer.AddRow(MeasurementContractCells(m));
  }
  writer.Commit();
}

}  // namespace limbnav
