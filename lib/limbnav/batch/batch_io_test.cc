#include "limbnav/batch/batch_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "limbnav/astro/time.h"
#include "limbnav/io/star_frames_csv.h"
#include "limbnav/str/str_io.h"
#include "limbnav/util/data_paths.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

namespace fs = std::filesystem;

struct Dataset {
  fs::path dir;
  fs::path frames_csv;
  fs::path points;
  fs::path measurements;
};

Dataset MakeDataset(const std::string& name) {
  Dataset d;
  d.dir = fs::temp_directory_path() / ("limbnav_batch_io_" + name);
  fs::remove_all(d.dir);
  fs::create_directories(d.dir / "limb_points");
  d.frames_csv = d.dir / "frames.csv";
  d.points = d.dir / "limb_points";
  d.measurements = d.dir / "measurements.csv";
  std::vector<FrameKnowledge> frames;
  const double tdb0 = UtcIsoToTdbSeconds("2024-05-28T08:08:00.000Z");
  for (int k = 0; k < 3; ++k) {
    FrameKnowledge f;
    f.frame = k;
    f.t_s = 300.0 * k;
    f.epoch_utc = TdbSecondsToUtcIso(tdb0 + f.t_s);
    frames.push_back(f);
  }
  WriteFramesCsv(d.frames_csv, frames);
  const std::string points =
      "u_px,v_px,sigma_px\n500,400,0.1\n510,401,0.1\n520,403,0.1\n";
  WriteFileAtomic(d.points / "0000.csv", points);
  WriteFileAtomic(d.points / "0002.csv", points);
  WriteFileAtomic(d.measurements,
                  "frame,n_points,n_independent,topography_excess_px\n"
                  "0,40,10,-0.03\n2,30,30,nan\n");
  return d;
}

TEST(BatchIo, FramesWithoutPointsAndCorrelationInflation) {
  const Dataset d = MakeDataset("ok");
  BatchInputSummary summary;
  const std::vector<BatchFrame> frames =
      LoadBatchFrames(d.frames_csv, d.points, d.measurements, &summary);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(summary.frames_with_points, 2);
  EXPECT_EQ(summary.points, 6);
  EXPECT_TRUE(frames[1].points_uv_px.empty());
  EXPECT_DOUBLE_EQ(frames[0].sigma_inflation, 2.0);  // sqrt(40 / 10)
  EXPECT_DOUBLE_EQ(frames[2].sigma_inflation, 1.0);
  EXPECT_NEAR(frames[2].tdb_s - frames[0].tdb_s, 600.0, 1e-9);
  EXPECT_DOUBLE_EQ(frames[0].points_uv_px[1].x(), 510.0);
  // Terrain offsets only when asked for, and only where finite.
  EXPECT_EQ(frames[0].limb_offset_px, 0.0);
  const auto with_terrain =
      LoadBatchFrames(d.frames_csv, d.points, d.measurements, nullptr, true);
  EXPECT_DOUBLE_EQ(with_terrain[0].limb_offset_px, -0.03);
  EXPECT_EQ(with_terrain[2].limb_offset_px, 0.0);
  EXPECT_THROW(
      LoadBatchFrames(d.frames_csv, d.points, fs::path(), nullptr, true),
      Error);
  // Without measurements, no inflation.
  const auto plain = LoadBatchFrames(d.frames_csv, d.points, fs::path());
  EXPECT_DOUBLE_EQ(plain[0].sigma_inflation, 1.0);
}

// The knowledge that corrections of the points need before the solve:
// frames.csv's Sun direction on every frame, measurements.csv's estimate
// where it has one (NaN elsewhere, and none without the columns).
TEST(BatchIo, ChainEstimatesAndSunDirectionsAreCarried) {
  const Dataset d = MakeDataset("estimates");
  std::vector<FrameKnowledge> frames = ReadFrameKnowledge(d.frames_csv);
  frames[2].sun_in_cam = Eigen::Vector3d(0.6, -0.8, 0.0);
  WriteFramesCsv(d.frames_csv, frames);
  WriteFileAtomic(d.measurements,
                  "frame,moon_in_cam_x_km,moon_in_cam_y_km,moon_in_cam_z_km\n"
                  "0,100,-200,50000\n2,nan,nan,nan\n");
  BatchInputSummary summary;
  const std::vector<BatchFrame> loaded =
      LoadBatchFrames(d.frames_csv, d.points, d.measurements, &summary);
  EXPECT_TRUE(summary.has_chain_estimates);
  EXPECT_EQ(loaded[0].chain_moon_in_cam_km, Eigen::Vector3d(100, -200, 50000));
  EXPECT_FALSE(loaded[1].chain_moon_in_cam_km.allFinite());
  EXPECT_FALSE(loaded[2].chain_moon_in_cam_km.allFinite());
  EXPECT_EQ(loaded[2].sun_in_cam, Eigen::Vector3d(0.6, -0.8, 0.0));
  const auto plain =
      LoadBatchFrames(d.frames_csv, d.points, fs::path(), &summary);
  EXPECT_FALSE(summary.has_chain_estimates);
  EXPECT_FALSE(plain[0].chain_moon_in_cam_km.allFinite());
}

TEST(BatchIo, PointsOfAnUnknownFrameAreRefused) {
  const Dataset d = MakeDataset("unknown");
  WriteFileAtomic(d.points / "0007.csv", "u_px,v_px,sigma_px\n1,2,0.1\n");
  try {
    LoadBatchFrames(d.frames_csv, d.points, fs::path());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0007.csv"), std::string::npos);
  }
}

TEST(BatchIo, MissingPointsDirectoryIsRefused) {
  const Dataset d = MakeDataset("nodir");
  EXPECT_THROW(LoadBatchFrames(d.frames_csv, d.dir / "nope", fs::path()),
               Error);
}

TEST(BatchIo, JsonHasTheContractFields) {
  BatchResult r;
  r.converged = true;
  r.calibration.push_back({"fx_px", 1.0, 2.0, 0.5, BatchParameterMode::kPrior});
  BatchTruthReport truth;
  truth.has_truth = true;
  truth.calibration_truth = {2.5};
  const std::string json = BatchJson(r, BatchOptions{}, truth);
  for (const char* field : {"\"converged\": true",
                            "\"iterations\"",
                            "\"weighted_rms\"",
                            "\"fx_px\": {\"mode\": \"prior\", \"initial\": 1,"
                            " \"estimate\": 2, \"sigma\": 0.5, \"truth\": 2.5,"
                            " \"initial_error\": -1.5, \"error\": -0.5}",
                            "\"misalignment_arcsec\"",
                            "\"correlation_warnings\"",
                            "\"position_rms_cam_km\"",
                            "\"velocity_rms_cam_mps\"",
                            "\"stars_used\": 0",
                            "\"wall_s\""}) {
    EXPECT_NE(json.find(field), std::string::npos) << field << "\n" << json;
  }
}

TEST(BatchIo, JsonCountsTheStars) {
  BatchResult r;
  r.stars_used = 42;
  r.star_frames_used = 3;
  const std::string json = BatchJson(r, BatchOptions{}, BatchTruthReport{});
  EXPECT_NE(json.find("\"stars_used\": 42"), std::string::npos) << json;
  EXPECT_NE(json.find("\"star_frames_used\": 3"), std::string::npos);
}

TEST(BatchIo, JsonRecordsThePointCorrections) {
  BatchOptions options;
  EXPECT_NE(BatchJson(BatchResult{}, options, BatchTruthReport{})
                .find("\"points_terrain_corrected\": false"),
            std::string::npos);
  options.points_sun_offset_px = 0.1849;
  options.points_terrain_corrected = true;
  const std::string json =
      BatchJson(BatchResult{}, options, BatchTruthReport{});
  EXPECT_NE(json.find("\"points_sun_offset_px\": 0.1849"), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"points_terrain_corrected\": true"), std::string::npos)
      << json;
}

// A star frame whose segments hold one synthetic star where the catalogue
// puts an isolated star: it is found and identified, with that star's
// direction; a star frame without its segments file is refused by name.
TEST(BatchIo, StarFramesAreMeasuredAndIdentified) {
  const fs::path dir = fs::temp_directory_path() / "limbnav_batch_io_stars";
  fs::remove_all(dir);
  fs::create_directories(dir / "str" / "stars");
  const StarCatalog catalog =
      ReadBsc5Catalog(DatasetsDir() / "stars" / "bsc5.dat");
  SensorCalibration calibration;
  calibration.camera = CameraModel::FromFov(1024, 1024, 20.0 * M_PI / 180.0);
  calibration.cam_from_body = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.0, 1.0, 0.0)));
  StarFrameKnowledge k;
  k.frame = 24;
  k.epoch_utc = "2024-05-28T10:08:00.000Z";
  k.body_from_j2000 = Eigen::Quaterniond(
      Eigen::AngleAxisd(2.0, Eigen::Vector3d(1.0, 0.5, -0.2).normalized()));
  k.cam_from_body = calibration.cam_from_body;
  k.exposure_s = 0.2;
  WriteStarFramesCsv(dir / "star_frames.csv", {k});
  const Eigen::Matrix3d cam_from_j2000 =
      (calibration.cam_from_body * k.body_from_j2000).toRotationMatrix();
  const auto predicted =
      PredictStars(catalog, cam_from_j2000, calibration.camera, 20.0);
  int chosen = -1;
  for (size_t i = 0; i < predicted.size() && chosen < 0; ++i) {
    if (!calibration.camera.InDetector(predicted[i].second, 30.0)) continue;
    bool alone = true;
    for (size_t j = 0; j < predicted.size(); ++j) {
      if (j != i && (predicted[j].second - predicted[i].second).norm() < 20.0)
        alone = false;
    }
    if (alone) chosen = static_cast<int>(i);
  }
  ASSERT_GE(chosen, 0);
  // A 3 x 3 star at the nearest pixel of the prediction, 500 DN above the
  // background (bias 100 DN + 500 e-/s x 0.2 s / 20 e-/DN).
  const int uc = static_cast<int>(std::lround(predicted[chosen].second.x()));
  const int vc = static_cast<int>(std::lround(predicted[chosen].second.y()));
  SegmentSet set;
  for (int r = vc - 1; r <= vc + 1; ++r) {
    set.segments.push_back({r, uc - 1, 3, 3 * (105.0 + 500.0)});
  }
  WriteSegmentsCsv(dir / "str" / "stars" / "0024.segments.csv",
                   SegmentFrames{{24, set}},
                   true);
  StarInputSummary summary;
  const auto frames = LoadBatchStarFrames(dir / "star_frames.csv",
                                          dir / "str" / "stars",
                                          calibration,
                                          catalog,
                                          StarIdentificationOptions{},
                                          &summary);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(summary.frames, 1);
  EXPECT_EQ(summary.centroids, 1);
  EXPECT_EQ(summary.identified, 1);
  ASSERT_EQ(frames[0].uv_px.size(), 1u);
  EXPECT_NEAR(frames[0].uv_px[0].x(), uc, 1e-12);
  EXPECT_NEAR(frames[0].uv_px[0].y(), vc, 1e-12);
  EXPECT_LT((frames[0].dir_j2000[0] -
             catalog.stars[predicted[chosen].first].dir_j2000)
                .norm(),
            1e-15);
  fs::remove(dir / "str" / "stars" / "0024.segments.csv");
  try {
    LoadBatchStarFrames(dir / "star_frames.csv",
                        dir / "str" / "stars",
                        calibration,
                        catalog,
                        StarIdentificationOptions{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0024.segments.csv"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace limbnav
