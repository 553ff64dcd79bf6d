// Issue 3 acceptance on real frames of the default scenario: both datasets
// are written, a frame is reproducible bit for bit, the nominal set has no
// saturated Moon pixel, the over-exposed saturated region is larger than
// the true disk and more so at short range, and the STR segments files
// hold the thresholded image exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "limbnav/io/csv.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/io/png_io.h"
#include "limbnav/io/star_frames_csv.h"
#include "limbnav/sim/simulate.h"
#include "limbnav/str/segments.h"
#include "limbnav/str/str_io.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

// The first and last frames: the arc's nearest and farthest (44,254 km,
// phase 87 deg, and 71,842 km, phase 43 deg, on the default, receding arc).
const std::vector<int> kFrames = {0, 864};

class RenderedFrames : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(
        std::filesystem::temp_directory_path() /
        ("limbnav_img_" + std::to_string(::getpid())));
    SimulateOptions options;
    options.out_dir = *dir_;
    options.quiet = true;
    options.segments = true;
    options.frames = kFrames;
    RunSimulate(DefaultScenario(), options);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::filesystem::path* dir_;
};
std::filesystem::path* RenderedFrames::dir_ = nullptr;

TEST_F(RenderedFrames, OverexposedDiskIsInflatedMoreWhenMoreOverexposed) {
  const auto truth = ReadFrameTruth(*dir_ / "frames.csv");
  const CsvTable imaging = CsvTable::Load(*dir_ / "images" / "imaging.csv");
  ASSERT_EQ(imaging.num_rows(), 2);
  const Scenario scenario =
      LoadScenarioFile((*dir_ / "scenario.yaml").string());
  std::vector<double> excess_px, overexposure;
  for (int row = 0; row < 2; ++row) {
    const int k = static_cast<int>(imaging.GetInt(row, "frame"));
    EXPECT_EQ(imaging.GetString(row, "render_status"), "ok");
    EXPECT_EQ(imaging.GetInt(row, "nominal_saturated_px"), 0) << k;
    // The saturated region's radius on the lit limb, from the true centre.
    const double radius =
        imaging.GetDouble(row, "overexposed_lit_limb_radius_px");
    excess_px.push_back(radius - truth[k].radius_px);
    // The nominal exposure fills the brightest pixel to fill_fraction of
    // the full well: the over-exposed one fills it this many times over.
    overexposure.push_back(scenario.imaging.nominal_fill_fraction *
                           imaging.GetDouble(row, "overexposed_exposure_s") /
                           imaging.GetDouble(row, "nominal_exposure_s"));
  }
  // At 10 ms the lit Moon is 60-100x the full well: the saturated region
  // reaches beyond the true limb, and the farther the more light there is
  // (the PSF's tail stays above the full well farther out). The factor
  // follows the phase angle more than the range: on the receding default
  // arc the farther frame (phase 43 deg) is the more over-exposed.
  const int more = overexposure[0] > overexposure[1] ? 0 : 1;
  ASSERT_GT(overexposure[more], 1.2 * overexposure[1 - more]);
  EXPECT_GT(overexposure[1 - more], 10.0);
  EXPECT_GT(excess_px[1 - more], 0.0);
  EXPECT_GT(excess_px[more], excess_px[1 - more]);
}

TEST_F(RenderedFrames, SegmentsFileHoldsTheThresholdedImage) {
  const Scenario scenario =
      LoadScenarioFile((*dir_ / "scenario.yaml").string());
  for (const char* set : {"nominal", "overexposed"}) {
    const cv::Mat image = ReadPng16(*dir_ / "images" / set / "0864.png");
    const auto frames =
        ReadSegmentsCsv(*dir_ / "str" / set / "0864.segments.csv");
    ASSERT_EQ(frames.count(864), 1u);
    const SegmentSet& set_read = frames.at(864);
    ASSERT_FALSE(set_read.segments.empty());
    // Every above-threshold pixel is in exactly one segment and no other
    // pixel is (no truncation at this size).
    const cv::Mat mask = SegmentMask(set_read, image.cols, image.rows);
    int mismatches = 0;
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        const bool above =
            image.at<uint16_t>(r, c) > scenario.imaging.segments.threshold_dn;
        mismatches += above != (mask.at<uint8_t>(r, c) != 0);
      }
    }
    EXPECT_EQ(mismatches, 0) << set;
  }
}

TEST_F(RenderedFrames, SpreadGrowsWithExposureTime) {
  const auto dir2 = *dir_ / "sweep";
  SimulateOptions options;
  options.out_dir = dir2;
  options.quiet = true;
  options.frames = {0};  // the nearest frame, the largest disk
  options.exposure_sweep = true;
  RunSimulate(DefaultScenario(), options);
  const CsvTable sweep = CsvTable::Load(dir2 / "images" / "sweep.csv");
  ASSERT_EQ(sweep.num_rows(), 5);  // 10, 20, 50, 100, 200 ms
  for (int row = 1; row < sweep.num_rows(); ++row) {
    EXPECT_GT(sweep.GetDouble(row, "exposure_ms"),
              sweep.GetDouble(row - 1, "exposure_ms"));
    EXPECT_GE(sweep.GetDouble(row, "lit_limb_radius_px"),
              sweep.GetDouble(row - 1, "lit_limb_radius_px"));
  }
  // 20x the photons spreads the saturated limb by several pixels more.
  EXPECT_GT(sweep.GetDouble(4, "lit_limb_radius_px") -
                sweep.GetDouble(0, "lit_limb_radius_px"),
            5.0);
  EXPECT_TRUE(std::filesystem::exists(dir2 / "images" / "overexposed_200ms" /
                                      "0000.png"));
}

TEST_F(RenderedFrames, FrameIsReproducibleBitForBit) {
  const auto dir2 = *dir_ / "again";
  SimulateOptions options;
  options.out_dir = dir2;
  options.quiet = true;
  options.frames = {0};  // the nearest frame, the largest disk
  options.threads = 1;
  RunSimulate(DefaultScenario(), options);
  for (const char* set : {"nominal", "overexposed"}) {
    EXPECT_EQ(ReadFileToString(dir2 / "images" / set / "0000.png"),
              ReadFileToString(*dir_ / "images" / set / "0000.png"))
        << set;
  }
}

// Star frames (imaging.star_frames) add files and change none: the limb
// frames' images, segments and frames.csv are byte-identical to the
// dataset made without them, and the star frame holds the catalogue stars
// with the Moon out of view and its own attitude knowledge error.
TEST_F(RenderedFrames, StarFramesAddFilesAndChangeNone) {
  const auto dir2 = *dir_ / "stars";
  Scenario scenario = DefaultScenario();
  scenario.imaging.star_frames.every_n_epochs = 12;
  SimulateOptions options;
  options.out_dir = dir2;
  options.quiet = true;
  options.segments = true;
  options.frames = {0, 864};  // star frames at epochs 0 and 864 (12 * 72)
  RunSimulate(scenario, options);
  for (const char* set : {"nominal", "overexposed"}) {
    for (const char* name : {"0000", "0864"}) {
      const std::string png = std::string(name) + ".png";
      const std::string csv = std::string(name) + ".segments.csv";
      EXPECT_EQ(ReadFileToString(dir2 / "images" / set / png),
                ReadFileToString(*dir_ / "images" / set / png))
          << set << " " << name;
      EXPECT_EQ(ReadFileToString(dir2 / "str" / set / csv),
                ReadFileToString(*dir_ / "str" / set / csv))
          << set << " " << name;
    }
  }
  EXPECT_EQ(ReadFileToString(dir2 / "frames.csv"),
            ReadFileToString(*dir_ / "frames.csv"));
  const auto knowledge = ReadStarFrameKnowledge(dir2 / "star_frames.csv");
  const auto truth = ReadStarFrameTruth(dir2 / "star_frames.csv");
  ASSERT_EQ(knowledge.size(), 2u);
  EXPECT_EQ(knowledge[0].frame, 0);
  EXPECT_EQ(knowledge[1].frame, 864);
  const double arcsec = M_PI / 180.0 / 3600.0;
  const double total_arcsec =
      scenario.knowledge.uncertainty.attitude.TotalArcsec();
  const auto limb_truth = ReadFrameTruth(dir2 / "frames.csv");
  for (int i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(knowledge[i].exposure_s, 0.2);
    // Knowledge = truth with an error of the attitude model's size (the
    // true mounting is the scenario's).
    const Eigen::Quaterniond true_body =
        scenario.cam_from_body.conjugate() * truth[i].cam_from_j2000;
    const double error =
        knowledge[i].body_from_j2000.angularDistance(true_body);
    EXPECT_GT(error, 0.0);
    EXPECT_LT(error, 6.0 * total_arcsec * arcsec);
    // The pointing is the limb frame's rotated by 40 deg.
    EXPECT_NEAR(truth[i].cam_from_j2000.angularDistance(
                    limb_truth[knowledge[i].frame].cam_from_j2000),
                40.0 * M_PI / 180.0,
                1e-9);
    const std::string name = i == 0 ? "0000" : "0864";
    const cv::Mat image =
        ReadPng16(dir2 / "images" / "stars" / (name + ".png"));
    // No Moon: nothing saturated beyond a few bright stars' cores.
    int saturated = 0;
    for (int r = 0; r < image.rows; ++r)
      for (int c = 0; c < image.cols; ++c)
        saturated +=
            image.at<uint16_t>(r, c) >= scenario.imaging.sensor.MaxDn();
    EXPECT_LT(saturated, 200);
    EXPECT_GT(truth[i].stars_drawn, 10);
    const auto segments =
        ReadSegmentsCsv(dir2 / "str" / "stars" / (name + ".segments.csv"));
    ASSERT_EQ(segments.count(knowledge[i].frame), 1u);
    EXPECT_GT(segments.at(knowledge[i].frame).segments.size(), 10u);
  }
  const CsvTable stars =
      CsvTable::Load(dir2 / "images" / "stars" / "stars_truth.csv");
  EXPECT_EQ(stars.num_rows(), truth[0].stars_drawn + truth[1].stars_drawn);
}

}  // namespace
}  // namespace limbnav
