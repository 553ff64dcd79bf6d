#include "limbnav/pipeline/measurements_io.h"

#include <algorithm>
#include <cmath>

#include "limbnav/io/csv.h"
#include "limbnav/util/error.h"

namespace limbnav {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
const char* const kAxes[3] = {"x", "y", "z"};

std::string Num(double v) { return FormatNumber(v); }
std::string Num(double v, int digits) { return FormatNumber(v, digits); }

// Reasons go into one CSV cell: no commas, no line breaks.
std::string CleanReason(std::string text) {
  std::replace(text.begin(), text.end(), ',', ';');
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  return text;
}

}  // namespace

LimbMeasurementRow ToMeasurementRow(const LimbFrameResult& r) {
  LimbMeasurementRow m;
  m.frame = r.frame;
  m.status = r.status;
  m.reason = CleanReason(r.reason);
  m.n_segments = r.n_segments;
  m.n_edge_points = r.n_edge_points;
  m.n_inliers = r.n_inliers;
  m.n_windows = r.n_windows;
  m.n_refined = r.n_refined;
  m.n_points = r.n_points;
  m.n_independent = r.n_independent;
  if (r.has_circle) {
    m.center_u_px = r.circle.center_px.x();
    m.center_v_px = r.circle.center_px.y();
    m.radius_px = r.circle.radius_px;
    m.arc_half_deg = r.arc_half_rad / kDeg;
    m.arc_mid_deg = r.arc_mid_rad / kDeg;
  }
  if (r.has_position && r.ok()) {
    m.moon_in_cam_km = r.moon_in_cam_km;
    m.cov_km2 = r.cov_km2;
  }
  m.sigma_px_est = r.sigma_px_est;
  m.alpha_sun_deg = r.alpha_sun_rad / kDeg;
  m.scan = std::string(ScanDirectionName(r.scan));
  if (r.has_segments_circle) {
    m.seg_center_u_px = r.segments_circle.center_px.x();
    m.seg_center_v_px = r.segments_circle.center_px.y();
    m.seg_radius_px = r.segments_circle.radius_px;
  }
  if (r.corrected) m.correction_shift_px = r.correction_mean_shift_px;
  m.correction_iterations = r.correction_iterations;
  m.profile_shift_px = r.profile_mean_delta_px;
  m.topography_excess_px = r.topography_excess_px;
  if (r.has_baseline) {
    m.baseline_km = r.baseline_moon_in_cam_km;
    m.baseline_range_km = r.baseline_range_km;
  }
  m.time_us = r.timing.total_us;
  m.time_str_us = r.timing.str_us;
  m.time_segments_us = r.timing.segments_us;
  m.time_windows_us = r.timing.windows_us;
  m.time_correction_us = r.timing.correction_us;
  m.time_estimate_us = r.timing.estimate_us;
  return m;
}

const std::vector<std::string>& LimbMeasurementColumns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c = MeasurementContractColumns();
    for (const char* extra : {"reason",
                              "n_points",
                              "n_independent",
                              "sigma_px_est",
                              "alpha_sun_deg",
                              "scan",
                              "arc_half_deg",
                              "arc_mid_deg",
                              "seg_center_u_px",
                              "seg_center_v_px",
                              "seg_radius_px",
                              "correction_shift_px",
                              "correction_iterations",
                              "profile_shift_px",
                              "topography_excess_px",
                              "baseline_x_km",
                              "baseline_y_km",
                              "baseline_z_km",
                              "baseline_range_km",
                              "time_str_us",
                              "time_segments_us",
                              "time_windows_us",
                              "time_correction_us",
                              "time_estimate_us"}) {
      c.push_back(extra);
    }
    return c;
  }();
  return columns;
}

void WriteLimbMeasurementsCsv(const std::filesystem::path& path,
                              const std::vector<LimbMeasurementRow>& rows) {
  CsvWriter writer(path, LimbMeasurementColumns());
  for (const LimbMeasurementRow& m : rows) {
    std::vector<std::string> cells = MeasurementContractCells(m);
    cells.push_back(CleanReason(m.reason));
    cells.push_back(std::to_string(m.n_points));
    cells.push_back(std::to_string(m.n_independent));
    cells.push_back(Num(m.sigma_px_est));
    cells.push_back(Num(m.alpha_sun_deg));
    cells.push_back(m.scan);
    cells.push_back(Num(m.arc_half_deg));
    cells.push_back(Num(m.arc_mid_deg));
    cells.push_back(Num(m.seg_center_u_px));
    cells.push_back(Num(m.seg_center_v_px));
    cells.push_back(Num(m.seg_radius_px));
    cells.push_back(Num(m.correction_shift_px));
    cells.push_back(std::to_string(m.correction_iterations));
    cells.push_back(Num(m.profile_shift_px));
    cells.push_back(Num(m.topography_excess_px));
    for (int i = 0; i < 3; ++i) cells.push_back(Num(m.baseline_km[i]));
    cells.push_back(Num(m.baseline_range_km));
    cells.push_back(Num(m.time_str_us, 1));
    cells.push_back(Num(m.time_segments_us, 1));
    cells.push_back(Num(m.time_windows_us, 1));
    cells.push_back(Num(m.time_correction_us, 1));
    cells.push_back(Num(m.time_estimate_us, 1));
    writer.AddRow(cells);
  }
  writer.Commit();
}

std::vector<LimbMeasurementRow> ReadLimbMeasurementsCsv(
    const std::filesystem::path& path) {
  const CsvTable table = CsvTable::Load(path);
  RequireMeasurementColumns(table);
  for (const char* required : {"center_u_px", "center_v_px", "radius_px"}) {
    table.ColumnIndex(required);
  }
  auto opt_int = [&](int row, const char* column) {
    return table.HasColumn(column) ? static_cast<int>(table.GetInt(row, column))
                                   : 0;
  };
  auto opt_double = [&](int row, const char* column) {
    return table.HasColumn(column) ? table.GetDoubleOrNan(row, column) : NAN;
  };
  auto opt_string = [&](int row, const char* column) {
    return table.HasColumn(column) ? table.GetString(row, column)
                                   : std::string();
  };
  std::vector<LimbMeasurementRow> rows;
  rows.reserve(table.num_rows());
  for (int row = 0; row < table.num_rows(); ++row) {
    LimbMeasurementRow m;
    static_cast<MeasurementRow&>(m) = ParseMeasurementRow(
        table, row, path.string(), rows.empty() ? nullptr : &rows.back());
    m.reason = opt_string(row, "reason");
    m.n_points = opt_int(row, "n_points");
    m.n_independent = opt_int(row, "n_independent");
    for (int i = 0; i < 3; ++i) {
      m.baseline_km[i] = opt_double(
          row, (std::string("baseline_") + kAxes[i] + "_km").c_str());
    }
    m.alpha_sun_deg = opt_double(row, "alpha_sun_deg");
    m.scan = opt_string(row, "scan");
    m.arc_half_deg = opt_double(row, "arc_half_deg");
    m.arc_mid_deg = opt_double(row, "arc_mid_deg");
    m.seg_center_u_px = opt_double(row, "seg_center_u_px");
    m.seg_center_v_px = opt_double(row, "seg_center_v_px");
    m.seg_radius_px = opt_double(row, "seg_radius_px");
    m.correction_shift_px = opt_double(row, "correction_shift_px");
    m.correction_iterations = opt_int(row, "correction_iterations");
    m.profile_shift_px = opt_double(row, "profile_shift_px");
    m.topography_excess_px = opt_double(row, "topography_excess_px");
    m.baseline_range_km = opt_double(row, "baseline_range_km");
    m.time_str_us = opt_double(row, "time_str_us");
    m.time_segments_us = opt_double(row, "time_segments_us");
    m.time_windows_us = opt_double(row, "time_windows_us");
    m.time_correction_us = opt_double(row, "time_correction_us");
    m.time_estimate_us = opt_double(row, "time_estimate_us");
    rows.push_back(m);
  }
  return rows;
}

void WriteLimbPointsCsv(const std::filesystem::path& path,
                        const LimbFrameResult& result) {
  CsvWriter writer(path, {"u_px", "v_px", "sigma_px", "raw_u_px", "raw_v_px"});
  const bool have_raw = result.raw_points_px.size() == result.points_px.size();
  const double sigma =
      std::isfinite(result.sigma_px_est) && result.sigma_px_est > 0.0
          ? result.sigma_px_est
          : 1.0;
  for (std::size_t i = 0; i < result.points_px.size(); ++i) {
    const Eigen::Vector2d& p = result.points_px[i];
    const Eigen::Vector2d& q = have_raw ? result.raw_points_px[i] : p;
    writer.AddRow({Num(p.x(), 6),
                   Num(p.y(), 6),
                   Num(sigma, 6),
                   Num(q.x(), 6),
                   Num(q.y(), 6)});
  }
  writer.Commit();
}

}  // namespace limbnav
