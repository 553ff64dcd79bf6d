#include "limbnav/io/star_frames_csv.h"

#include <cmath>

#include "glog/logging.h"
#include "limbnav/io/csv.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/util/error.h"

namespace limbnav {

namespace {

const std::vector<std::string>& KnowledgeColumns() {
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
                                                   "exposure_s"};
  return columns;
}

const std::vector<std::string>& TruthColumns() {
  static const std::vector<std::string> columns = {"true_q_cam_from_j2000_w",
                                                   "true_q_cam_from_j2000_x",
                                                   "true_q_cam_from_j2000_y",
                                                   "true_q_cam_from_j2000_z",
                                                   "stars_drawn"};
  return columns;
}

}  // namespace

void WriteStarFramesCsv(const std::filesystem::path& path,
                        const std::vector<StarFrameKnowledge>& frames,
                        const std::vector<StarFrameTruth>& truth) {
  const bool with_truth = !truth.empty();
  CHECK(!with_truth || truth.size() == frames.size())
      << "star_frames.csv: one truth row per frame";
  std::vector<std::string> columns = KnowledgeColumns();
  if (with_truth) {
    columns.insert(columns.end(), TruthColumns().begin(), TruthColumns().end());
  }
  CsvWriter writer(path, columns);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const StarFrameKnowledge& f = frames[i];
    std::vector<std::string> cells = {
        std::to_string(f.frame), f.epoch_utc, FormatNumber(f.t_s)};
    AppendQuaternionCells(f.body_from_j2000, &cells);
    AppendQuaternionCells(f.cam_from_body, &cells);
    cells.push_back(FormatNumber(f.exposure_s));
    if (with_truth) {
      AppendQuaternionCells(truth[i].cam_from_j2000, &cells);
      cells.push_back(std::to_string(truth[i].stars_drawn));
    }
    writer.AddRow(cells);
  }
  writer.Commit();
}

std::vector<StarFrameKnowledge> ReadStarFrameKnowledge(
    const std::filesystem::path& path) {
  const CsvTable table = CsvTable::Load(path);
  for (const auto& column : KnowledgeColumns()) {
    table.ColumnIndex(column);  // throws naming the column if missing
  }
  std::vector<StarFrameKnowledge> frames;
  frames.reserve(table.num_rows());
  for (int row = 0; row < table.num_rows(); ++row) {
    StarFrameKnowledge f;
    f.frame = static_cast<int>(table.GetInt(row, "frame"));
    f.epoch_utc = table.GetString(row, "epoch_utc");
    f.t_s = table.GetDouble(row, "t_s");
    f.body_from_j2000 =
        ReadUnitQuaternion(table, row, "q_body_from_j2000", path);
    f.cam_from_body = ReadUnitQuaternion(table, row, "q_cam_from_body", path);
    f.exposure_s = table.GetDouble(row, "exposure_s");
    LIMBNAV_REQUIRE(f.exposure_s > 0.0,
                    path.string() << ":" << table.LineOf(row)
                                  << ": exposure_s must be positive");
    if (!frames.empty()) {
      LIMBNAV_REQUIRE(f.frame > frames.back().frame,
                      path.string() << ":" << table.LineOf(row)
                                    << ": frames must be strictly increasing "
                                       "(duplicate or unsorted)");
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<StarFrameTruth> ReadStarFrameTruth(
    const std::filesystem::path& path) {
  const CsvTable table = CsvTable::Load(path);
  for (const auto& column : TruthColumns()) {
    LIMBNAV_REQUIRE(
        table.HasColumn(column),
        path.string() << ": no truth column " << column << " (recorded data)");
  }
  std::vector<StarFrameTruth> truth;
  for (int row = 0; row < table.num_rows(); ++row) {
    StarFrameTruth t;
    t.frame = static_cast<int>(table.GetInt(row, "frame"));
    t.cam_from_j2000 =
        ReadUnitQuaternion(table, row, "true_q_cam_from_j2000", path);
    t.stars_drawn = static_cast<int>(table.GetInt(row, "stars_drawn"));
    truth.push_back(t);
  }
  return truth;
}

}  // namespace limbnav
