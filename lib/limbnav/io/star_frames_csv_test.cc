#include "limbnav/io/star_frames_csv.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "limbnav/util/error.h"

namespace limbnav {
namespace {

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("limbnav_star_frames_" + name + std::to_string(::getpid()) + ".csv");
}

StarFrameKnowledge MakeFrame(int i) {
  StarFrameKnowledge f;
  f.frame = 12 * i;
  f.epoch_utc = "2024-03-01T01:0" + std::to_string(i) + ":00.000Z";
  f.t_s = 3600.0 * i;
  f.body_from_j2000 = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.4 * i + 0.2, Eigen::Vector3d(3, -1, 2).normalized()));
  f.cam_from_body = Eigen::Quaterniond(-0.5, 0.5, 0.5, 0.5);  // w < 0
  f.exposure_s = 0.2;
  return f;
}

TEST(StarFramesCsv, RoundTripKeepsKnowledgeAndTruthApart) {
  const auto path = TempPath("rt");
  std::vector<StarFrameKnowledge> frames = {MakeFrame(0), MakeFrame(1)};
  std::vector<StarFrameTruth> truth(2);
  truth[0].frame = 0;
  truth[0].cam_from_j2000 = Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);
  truth[0].stars_drawn = 57;
  truth[1].frame = 12;
  truth[1].stars_drawn = 3;
  WriteStarFramesCsv(path, frames, truth);
  const auto read = ReadStarFrameKnowledge(path);
  ASSERT_EQ(read.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(read[i].frame, frames[i].frame);
    EXPECT_EQ(read[i].epoch_utc, frames[i].epoch_utc);
    EXPECT_DOUBLE_EQ(read[i].t_s, frames[i].t_s);
    EXPECT_DOUBLE_EQ(read[i].exposure_s, 0.2);
    // The same rotation (the file stores w >= 0).
    EXPECT_LT(
        read[i].body_from_j2000.angularDistance(frames[i].body_from_j2000),
        1e-12);
    EXPECT_LT(read[i].cam_from_body.angularDistance(frames[i].cam_from_body),
              1e-12);
  }
  const auto read_truth = ReadStarFrameTruth(path);
  ASSERT_EQ(read_truth.size(), 2u);
  EXPECT_EQ(read_truth[0].stars_drawn, 57);
  EXPECT_EQ(read_truth[1].frame, 12);
  EXPECT_LT(
      read_truth[0].cam_from_j2000.angularDistance(truth[0].cam_from_j2000),
      1e-12);
  // Without truth: the knowledge reads, the truth reader refuses.
  WriteStarFramesCsv(path, frames);
  EXPECT_EQ(ReadStarFrameKnowledge(path).size(), 2u);
  EXPECT_THROW(ReadStarFrameTruth(path), Error);
  std::filesystem::remove(path);
}

TEST(StarFramesCsv, BadInputNamesTheProblem) {
  const auto path = TempPath("bad");
  WriteStarFramesCsv(path, {MakeFrame(1), MakeFrame(0)});
  try {
    ReadStarFrameKnowledge(path);
    ADD_FAILURE() << "unsorted frames accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("strictly increasing"),
              std::string::npos)
        << e.what();
  }
  {
    std::ofstream out(path);
    out << "frame,epoch_utc,t_s\n0,x,0\n";
  }
  EXPECT_THROW(ReadStarFrameKnowledge(path), Error);
  std::vector<StarFrameKnowledge> zero = {MakeFrame(0)};
  zero[0].exposure_s = 0.0;
  WriteStarFramesCsv(path, zero);
  try {
    ReadStarFrameKnowledge(path);
    ADD_FAILURE() << "zero exposure accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exposure_s"), std::string::npos);
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace limbnav
