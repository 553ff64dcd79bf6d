#include "limbnav/mc/campaign.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <chrono>
#include <filesystem>
#include <mutex>

#include "limbnav/filter/filter_test_util.h"
#include "limbnav/mc/mc_test_util.h"
#include "limbnav/mc/synthetic_campaign.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

using testing_util::SummaryWithoutWallTime;

namespace fs = std::filesystem;

std::shared_ptr<const SyntheticArc> Arc() {
  static const auto arc =
      std::make_shared<const SyntheticArc>(testing_util::DefaultArc());
  return arc;
}

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("limbnav_mc_" + name + "_" +
                                                    std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

CampaignOptions Options(const fs::path& dir,
                        int runs,
                        const SyntheticCampaignSetup& setup) {
  CampaignOptions o;
  o.out_dir = dir;
  o.runs = runs;
  o.seed = 2025;
  o.config = "synthetic-test";
  o.fingerprint = setup.Describe();
  o.epochs = CampaignEpochsFromFrames(setup.arc->frames);
  o.progress = false;
  return o;
}

SyntheticCampaignSetup Table1Setup() {
  SyntheticCampaignSetup setup;
  setup.arc = Arc();
  setup.truth.dynamics.include_srp = true;  // the filter does not model it
  setup.truth.dynamics.area_to_mass_m2_per_kg = 0.01;
  setup.truth.dynamics.reflectivity_cr = 1.3;
  setup.measurements.apply_camera_errors = true;
  return setup;
}

TEST(Campaign, SameBytesWithOneAndTwoThreads) {
  const auto setup =
      std::make_shared<const SyntheticCampaignSetup>(Table1Setup());
  const RunFunction fn = MakeSyntheticRunFunction(setup);
  const fs::path a = TempDir("threads1"), b = TempDir("threads2");
  CampaignOptions oa = Options(a, 24, *setup);
  oa.threads = 1;
  CampaignOptions ob = Options(b, 24, *setup);
  ob.threads = 2;
  const CampaignSummary sa = RunCampaign(oa, fn);
  const auto t0 = std::chrono::steady_clock::now();
  const CampaignSummary sb = RunCampaign(ob, fn);
  const double s2 =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  ASSERT_TRUE(sa.complete && sb.complete);
  std::printf(
      "24 synthetic runs: %.2f s on 1 thread, %.2f s on 2 (%.1f ms/run)\n",
      sa.wall_s,
      s2,
      1e3 * sa.wall_s / 24);
  EXPECT_EQ(SummaryWithoutWallTime(a), SummaryWithoutWallTime(b));
  EXPECT_EQ(ReadFileToString(a / "epochs.csv"),
            ReadFileToString(b / "epochs.csv"));
  for (int i = 0; i < 24; i += 7) {
    EXPECT_EQ(ReadFileToString(RunResultPath(a, i)),
              ReadFileToString(RunResultPath(b, i)));
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Campaign, ResumeGivesTheSameSummaryAsOneUninterruptedCampaign) {
  const auto setup =
      std::make_shared<const SyntheticCampaignSetup>(Table1Setup());
  const RunFunction fn = MakeSyntheticRunFunction(setup);
  const fs::path whole = TempDir("whole"), parts = TempDir("parts");
  const CampaignSummary s_whole = RunCampaign(Options(whole, 20, *setup), fn);
  ASSERT_TRUE(s_whole.complete);

  // First half, as if the process had been stopped after 10 runs.
  CampaignOptions half = Options(parts, 20, *setup);
  half.max_new_runs = 10;
  const CampaignSummary s1 = RunCampaign(half, fn);
  EXPECT_FALSE(s1.complete);
  EXPECT_EQ(s1.runs_computed, 10);
  EXPECT_FALSE(fs::exists(parts / "summary.json"));
  // The interruption also left a half-written temporary file and a
  // corrupted run file behind.
  WriteFileAtomic(parts / "runs" / "run_00015.bin.tmp-1-0", "partial");
  std::string bytes = ReadFileToString(RunResultPath(parts, 3));
  bytes[bytes.size() / 2] ^= 0x5a;
  WriteFileAtomic(RunResultPath(parts, 3), bytes);

  int calls = 0;
  std::mutex m;
  const RunFunction counting = [&](int i, const Perturbation& p) {
    {
      std::lock_guard<std::mutex> lock(m);
      ++calls;
    }
    return fn(i, p);
  };
  const CampaignSummary s2 = RunCampaign(Options(parts, 20, *setup), counting);
  ASSERT_TRUE(s2.complete);
  EXPECT_EQ(s2.runs_found, 9);
  EXPECT_EQ(s2.runs_redone, 1);
  EXPECT_EQ(s2.runs_computed, 11);
  EXPECT_EQ(calls, 11);  // nothing computed twice except the corrupted run
  EXPECT_FALSE(fs::exists(parts / "runs" / "run_00015.bin.tmp-1-0"));
  EXPECT_EQ(SummaryWithoutWallTime(whole), SummaryWithoutWallTime(parts));
  EXPECT_EQ(ReadFileToString(whole / "epochs.csv"),
            ReadFileToString(parts / "epochs.csv"));

  // A third call finds everything done and runs nothing.
  calls = 0;
  const CampaignSummary s3 = RunCampaign(Options(parts, 20, *setup), counting);
  EXPECT_TRUE(s3.complete);
  EXPECT_EQ(calls, 0);
  fs::remove_all(whole);
  fs::remove_all(parts);
}

TEST(Campaign, RefusesAForeignCampaignDirectory) {
  const auto setup =
      std::make_shared<const SyntheticCampaignSetup>(Table1Setup());
  const RunFunction fn = MakeSyntheticRunFunction(setup);
  const fs::path dir = TempDir("foreign");
  CampaignOptions o = Options(dir, 2, *setup);
  RunCampaign(o, fn);
  o.seed = 7;
  try {
    RunCampaign(o, fn);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("different campaign"),
              std::string::npos);
  }
  o.seed = 2025;
  o.resume = false;
  EXPECT_THROW(RunCampaign(o, fn), Error);
  fs::remove_all(dir);
}

TEST(Campaign, FilterIsConsistentOnItsOwnModel) {
  // The truth realises the filter's own model: a_r and b Gauss-Markov with
  // the filter's parameters, 1 px noise with the stated covariance,
  // 10 arcsec attitude noise (modelled in R), no misalignment (not
  // modelled). ANEES must fall inside its 95% region for 100 runs.
  FilterOptions filter;
  auto setup = std::make_shared<const SyntheticCampaignSetup>(
      ConsistentSyntheticSetup(Arc(), filter));
  const fs::path dir = TempDir("nees");
  CampaignOptions o = Options(dir, 100, *setup);
  o.uncertainty.misalignment_arcsec = 0.0;
  const CampaignSummary s = RunCampaign(o, MakeSyntheticRunFunction(setup));
  ASSERT_TRUE(s.complete);
  const CampaignStatistics& st = s.statistics;
  std::printf(
      "consistent campaign (100 runs, %.1f s): ANEES %.3f in [%.3f, %.3f], "
      "%.0f%% of epochs inside; NIS %.3f in [%.3f, %.3f]; inside 3 sigma "
      "(cam) %.4f %.4f %.4f; 1 sigma cam %.2f %.2f %.2f km, %.3f %.3f %.3f "
      "m/s\n",
      s.wall_s,
      st.anees,
      st.anees_bounds[0],
      st.anees_bounds[1],
      100.0 * st.anees_epochs_inside,
      st.nis_mean,
      st.nis_bounds[0],
      st.nis_bounds[1],
      st.within_3sigma_fraction_cam[0],
      st.within_3sigma_fraction_cam[1],
      st.within_3sigma_fraction_cam[2],
      st.position_1sigma_cam_km[0],
      st.position_1sigma_cam_km[1],
      st.position_1sigma_cam_km[2],
      st.velocity_1sigma_cam_mps[0],
      st.velocity_1sigma_cam_mps[1],
      st.velocity_1sigma_cam_mps[2]);
  EXPECT_EQ(st.runs_used, 100);
  EXPECT_GT(st.anees, st.anees_bounds[0]);
  EXPECT_LT(st.anees, st.anees_bounds[1]);
  EXPECT_GT(st.anees_epochs_inside, 0.8);
  EXPECT_GT(st.nis_mean, st.nis_bounds[0]);
  EXPECT_LT(st.nis_mean, st.nis_bounds[1]);
  EXPECT_TRUE(st.consistent());
  for (int i = 0; i < 3; ++i) EXPECT_GT(st.within_3sigma_fraction_cam[i], 0.98);
  fs::remove_all(dir);
}

TEST(Campaign, ConsistentNeedsBothTheAneesAndTheNis) {
  CampaignStatistics s;
  s.anees_bounds = Eigen::Vector2d(5.7, 6.3);
  s.nis_bounds = Eigen::Vector2d(2.8, 3.2);
  s.anees = 6.0;
  s.nis_mean = 3.0;
  EXPECT_TRUE(s.consistent());
  s.nis_mean = 0.48;  // the ANEES inside, the innovations far too small
  EXPECT_TRUE(s.anees_inside());
  EXPECT_FALSE(s.consistent());
  s.nis_mean = 3.0;
  s.anees = 37.0;
  EXPECT_FALSE(s.consistent());
}

TEST(Campaign, Table1CampaignFigures) {
  // The study's uncertainty model with SRP in the truth and the camera
  // errors' first-order effect: the figures are printed for the report;
  // the test checks only that no run diverges and the result is sane.
  const auto setup =
      std::make_shared<const SyntheticCampaignSetup>(Table1Setup());
  const fs::path dir = TempDir("table1");
  const CampaignSummary s =
      RunCampaign(Options(dir, 50, *setup), MakeSyntheticRunFunction(setup));
  ASSERT_TRUE(s.complete);
  const CampaignStatistics& st = s.statistics;
  std::printf(
      "Table 1 synthetic campaign (50 runs): 1 sigma cam %.2f %.2f %.2f km, "
      "%.3f %.3f %.3f m/s; inside 3 sigma %.3f %.3f %.3f; ANEES %.2f [%.2f, "
      "%.2f]\n",
      st.position_1sigma_cam_km[0],
      st.position_1sigma_cam_km[1],
      st.position_1sigma_cam_km[2],
      st.velocity_1sigma_cam_mps[0],
      st.velocity_1sigma_cam_mps[1],
      st.velocity_1sigma_cam_mps[2],
      st.within_3sigma_fraction_cam[0],
      st.within_3sigma_fraction_cam[1],
      st.within_3sigma_fraction_cam[2],
      st.anees,
      st.anees_bounds[0],
      st.anees_bounds[1]);
  EXPECT_EQ(st.runs_diverged, 0);
  EXPECT_LT(st.position_1sigma_cam_km.maxCoeff(), 200.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace limbnav
