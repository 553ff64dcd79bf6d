#include "limbnav/io/frames_csv.h"

#include <cmath>

#include "glog/logging.h"
#include "limbnav/io/csv.h"
#include "limbnav/util/error.h"

namespace limbnav {

namespace {

const std::vector<std::string>& KnowledgeColumnsList() {
  static const std::vector<std::string> columns = {"frame",
                                                   "epoch_utc",
                                                   "t_s",
                                                   "q_body_from_j2000_w",
                                                   "q_body_from_j2000_x",
                                                   "q_body_from_j2000_y",
                                                   "q_body_from_j2000_z",
                                                   "q_cam_from_body_w",
                                                   "q_cam_from_body_x",
                                                   "q_cam_from_body_y",
                                                   "q_cam_from_body_z",
                                                   "sun_in_cam_x",
                                                   "sun_in_cam_y",
                                                   "sun_in_cam_z",
                                                   "status"};
  return columns;
}

const std::vector<std::string>& TruthColumnsList() {
  static const std::vector<std::string> columns = {"r_sc_j2000_x_km",
                                                   "r_sc_j2000_y_km",
                                                   "r_sc_j2000_z_km",
                                                   "v_sc_j2000_x_kms",
                                                   "v_sc_j2000_y_kms",
                                                   "v_sc_j2000_z_kms",
                                                   "r_moon_j2000_x_km",
                                                   "r_moon_j2000_y_km",
                                                   "r_moon_j2000_z_km",
                                                   "range_km",
                                                   "phase_deg",
                                                   "moon_in_cam_x_km",
                                                   "moon_in_cam_y_km",
                                                   "moon_in_cam_z_km",
                                                   "center_u_px",
                                                   "center_v_px",
                                                   "radius_px",
                                                   "alpha_sun_deg",
                                                   "true_q_cam_from_j2000_w",
                                                   "true_q_cam_from_j2000_x",
                                                   "true_q_cam_from_j2000_y",
                                                   "true_q_cam_from_j2000_z"};
  return columns;
}

void AppendVector(const Eigen::Vector3d& v, std::vector<std::string>* cells) {
  for (int i = 0; i < 3; ++i) cells->push_back(FormatNumber(v[i]));
}

Eigen::Vector3d Vec(const CsvTable& table,
                    int row,
                    const std::string& prefix,
                    const std::string& suffix) {
  return Eigen::Vector3d(table.GetDouble(row, prefix + "_x" + suffix),
                         table.GetDouble(row, prefix + "_y" + suffix),
                         table.GetDouble(row, prefix + "_z" + suffix));
}

bool HasAllTruthColumns(const CsvTable& table) {
  for (const auto& column : TruthColumnsList()) {
    if (!table.HasColumn(column)) return false;
  }
  return true;
}

}  // namespace

const std::vector<std::string>& FrameKnowledgeColumns() {
  return KnowledgeColumnsList();
}
const std::vector<std::string>& FrameTruthColumns() {
  return TruthColumnsList();
}

void WriteFramesCsv(const std::filesystem::path& path,
                    const std::vector<FrameKnowledge>& frames,
                    const std::vector<FrameTruth>& truth) {
  const bool with_truth = !truth.empty();
  CHECK(!with_truth || truth.size() == frames.size())
      << "frames.csv: one truth row per frame";
  std::vector<std::string> columns = KnowledgeColumnsList();
  if (with_truth) {
    columns.insert(
        columns.end(), TruthColumnsList().begin(), TruthColumnsList().end());
  }
  CsvWriter writer(path, columns);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const FrameKnowledge& f = frames[k];
    std::vector<std::string> cells = {
        std::to_string(f.frame), f.epoch_utc, FormatNumber(f.t_s)};
    AppendQuaternionCells(f.body_from_j2000, &cells);
    AppendQuaternionCells(f.cam_from_body, &cells);
    AppendVector(f.sun_in_cam, &cells);
    cells.push_back(f.status);
    if (with_truth) {
      const FrameTruth& t = truth[k];
      CHECK_EQ(t.frame, f.frame) << "frames.csv: truth rows out of order";
      AppendVector(t.r_sc_j2000_km, &cells);
      AppendVector(t.v_sc_j2000_kms, &cells);
      AppendVector(t.r_moon_j2000_km, &cells);
      cells.push_back(FormatNumber(t.range_km));
      cells.push_back(FormatNumber(t.phase_deg));
      AppendVector(t.moon_in_cam_km, &cells);
      cells.push_back(FormatNumber(t.center_u_px));
      cells.push_back(FormatNumber(t.center_v_px));
      cells.push_back(FormatNumber(t.radius_px));
      cells.push_back(FormatNumber(t.alpha_sun_deg));
      AppendQuaternionCells(t.cam_from_j2000, &cells);
    }
    writer.AddRow(cells);
  }
  writer.Commit();
}

std::vector<FrameKnowledge> ReadFrameKnowledge(
    const std::filesystem::path& path) {
  const CsvTable table = CsvTable::Load(path);
  for (const auto& column : KnowledgeColumnsList()) {
    if (column != "status") table.ColumnIndex(column);  // throws if missing
  }
  std::vector<FrameKnowledge> frames;
  frames.reserve(table.num_rows());
  for (int row = 0; row < table.num_rows(); ++row) {
    FrameKnowledge f;
    f.frame = static_cast<int>(table.GetInt(row, "frame"));
    f.epoch_utc = table.GetString(row, "epoch_utc");
    f.t_s = table.GetDouble(row, "t_s");
    f.body_from_j2000 =
        ReadUnitQuaternion(table, row, "q_body_from_j2000", path);
    f.cam_from_body = ReadUnitQuaternion(table, row, "q_cam_from_body", path);
    f.sun_in_cam = Vec(table, row, "sun_in_cam", "");
    if (table.HasColumn("status")) f.status = table.GetString(row, "status");
    if (!frames.empty()) {
      LIMBNAV_REQUIRE(
          f.frame > frames.back().frame && f.t_s > frames.back().t_s,
          path.string() << ":" << table.LineOf(row)
                        << ": frames must be strictly increasing "
                           "in frame and t_s (duplicate or unsorted)");
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

bool FramesCsvHasTruth(const std::filesystem::path& path) {
  return HasAllTruthColumns(CsvTable::Load(path));
}

std::vector<FrameTruth> ReadFrameTruth(const std::filesystem::path& path) {
  const CsvTable table = CsvTable::Load(path);
  LIMBNAV_REQUIRE(HasAllTruthColumns(table),
                  path.string() << ": no truth columns (recorded data): "
                                   "nothing to evaluate against");
  std::vector<FrameTruth> truth;
  truth.reserve(table.num_rows());
  for (int row = 0; row < table.num_rows(); ++row) {
    FrameTruth t;
    t.frame = static_cast<int>(table.GetInt(row, "frame"));
    t.r_sc_j2000_km = Vec(table, row, "r_sc_j2000", "_km");
    t.v_sc_j2000_kms = Vec(table, row, "v_sc_j2000", "_kms");
    t.r_moon_j2000_km = Vec(table, row, "r_moon_j2000", "_km");
    t.range_km = table.GetDouble(row, "range_km");
    t.phase_deg = table.GetDouble(row, "phase_deg");
    t.moon_in_cam_km = Vec(table, row, "moon_in_cam", "_km");
    t.center_u_px = table.GetDoubleOrNan(row, "center_u_px");
    t.center_v_px = table.GetDoubleOrNan(row, "center_v_px");
    t.radius_px = table.GetDoubleOrNan(row, "radius_px");
    t.alpha_sun_deg = table.GetDoubleOrNan(row, "alpha_sun_deg");
    t.cam_from_j2000 =
        ReadUnitQuaternion(table, row, "true_q_cam_from_j2000", path);
    truth.push_back(t);
  }
  return truth;
}

void AppendQuaternionCells(const Eigen::Quaterniond& q,
                           std::vector<std::string>* cells) {
  const Eigen::Quaterniond c =
      q.w() < 0.0 ? Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
  for (double value : {c.w(), c.x(), c.y(), c.z()}) {
    cells->push_back(FormatNumber(value));
  }
}

Eigen::Quaterniond ReadUnitQuaternion(const CsvTable& table,
                                      int row,
                                      const std::string& prefix,
                                      const std::filesystem::path& path) {
  const Eigen::Quaterniond q(table.GetDouble(row, prefix + "_w"),
                             table.GetDouble(row, prefix + "_x"),
                             table.GetDouble(row, prefix + "_y"),
                             table.GetDouble(row, prefix + "_z"));
  LIMBNAV_REQUIRE(std::abs(q.norm() - 1.0) < 1e-6,
                  path.string() << ":" << table.LineOf(row) << ": " << prefix
                                << " is not a unit quaternion");
  return q.normalized();
}

}  // namespace limbnav
