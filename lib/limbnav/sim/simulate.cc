#include "limbnav/sim/simulate.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "glog/logging.h"
#include "limbnav/astro/frames.h"
#include "limbnav/astro/time.h"
#include "limbnav/camera/calibration_error.h"
#include "limbnav/camera/limb.h"
#include "limbnav/io/calibration.h"
#include "limbnav/io/oem.h"
#include "limbnav/ip/light.h"
#include "limbnav/sim/attitude.h"
#include "limbnav/sim/imaging.h"
#include "limbnav/sim/knowledge.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/parallel.h"
#include "limbnav/util/random.h"
#include "limbnav/util/staging.h"

namespace limbnav {

namespace {

OemMessage TrajectoryOem(const Scenario& scenario,
                         const TruthTrajectory& truth,
                         const std::vector<FrameKnowledge>& records) {
  OemMessage oem;
  oem.object_name = "LIMBNAV-" + scenario.name;
  oem.object_id = scenario.name;
  const bool eclip = scenario.trajectory_frame == "ECLIPJ2000";
  const bool moon = scenario.trajectory_center == "moon";
  oem.ref_frame = eclip ? "ECLIPJ2000" : "EME2000";
  oem.center_name = moon ? "MOON" : "EARTH-MOON BARYCENTER";
  oem.comments = {
      "limbnav truth trajectory of scenario " + scenario.name,
      "halo L" + std::to_string(scenario.orbit.libration_point) +
          " C=" + std::to_string(truth.halo_jacobi) +
          ", ephemeris model: ERFA Moon/Earth/Sun point masses + SRP"};
  const Eigen::Matrix3d& rot =
      eclip ? EclipJ2000FromJ2000() : Eigen::Matrix3d::Identity().eval();
  for (std::size_t k = 0; k < truth.samples.size(); ++k) {
    const TruthSample& s = truth.samples[k];
    Eigen::Vector3d r = s.r_sc_j2000_km, v = s.v_sc_j2000_kms;
    if (moon) {
      r -= s.r_moon_j2000_km;
      v -= s.v_moon_j2000_kms;
    }
    std::string epoch = records[k].epoch_utc;
    if (!epoch.empty() && epoch.back() == 'Z') epoch.pop_back();
    oem.states.push_back({epoch, rot * r, rot * v});
  }
  return oem;
}

}  // namespace

void SimulateOptions::Check() const {
  LIMBNAV_REQUIRE(!out_dir.empty(), "--out: an output directory is required");
  // A dataset and the results under it are never replaced by accident.
  std::error_code ec;
  LIMBNAV_REQUIRE(overwrite || !std::filesystem::exists(out_dir, ec) ||
                      (std::filesystem::is_directory(out_dir, ec) &&
                       std::filesystem::is_empty(out_dir, ec)),
                  out_dir.string()
                      << ": exists; give --overwrite to replace it and "
                         "everything in it (results too), or another --out");
}

SimulatedFrames BuildFrames(const Scenario& scenario,
                            const TruthTrajectory& truth,
                            const SensorCalibration& calibration) {
  const int n = static_cast<int>(truth.samples.size());
  SimulatedFrames frames;
  frames.knowledge.resize(n);
  frames.truth.resize(n);
  std::vector<double> t_s(n);
  for (int k = 0; k < n; ++k) t_s[k] = truth.samples[k].t_s;
  const bool ideal =
      scenario.knowledge.world == "ideal" || scenario.knowledge.exact_attitude;
  const std::vector<Eigen::Vector3d> attitude_errors =
      ideal ? std::vector<Eigen::Vector3d>(n, Eigen::Vector3d::Zero())
            : AttitudeKnowledgeErrors(scenario.knowledge.uncertainty.attitude,
                                      t_s,
                                      scenario.knowledge.seed);
  ParallelFor(n, 0, [&](int k) {
    const TruthSample& s = truth.samples[k];
    const FrameAttitude attitude = FramePointing(scenario, s, k);
    // Truth: the rendering geometry.
    FrameTruth& t = frames.truth[k];
    t.frame = k;
    t.cam_from_j2000 = attitude.cam_from_j2000;
    const Eigen::Matrix3d true_cam_from_j2000 =
        attitude.cam_from_j2000.toRotationMatrix();
    t.r_sc_j2000_km = s.r_sc_j2000_km;
    t.v_sc_j2000_kms = s.v_sc_j2000_kms;
    t.r_moon_j2000_km = s.r_moon_j2000_km;
    t.range_km = s.range_km;
    t.phase_deg = s.phase_deg;
    t.moon_in_cam_km =
        true_cam_from_j2000 * (s.r_moon_j2000_km - s.r_sc_j2000_km);
    const auto circle = TrueLimbCircle(
        scenario.camera, t.moon_in_cam_km, scenario.moon_radius_km);
    CHECK(circle.has_value())
        << "frame " << k << ": pointing keeps the Moon in view";
    t.center_u_px = circle->center_px.x();
    t.center_v_px = circle->center_px.y();
    t.radius_px = circle->radius_px;
    const Eigen::Vector3d true_sun_in_cam =
        (true_cam_from_j2000 * (s.r_sun_j2000_km - s.r_moon_j2000_km))
            .normalized();
    const LightDirection light = ComputeLightDirection(
        true_sun_in_cam, t.moon_in_cam_km, LightOptions{});
    t.alpha_sun_deg = light.status == LimbStatus::kOk
                          ? light.alpha_sun_rad * 180.0 / M_PI
                          : NAN;
    // Knowledge: attitude with its error, the calibrated mounting, and the
    // Sun direction the navigator computes from them and the ephemeris.
    FrameKnowledge& f = frames.knowledge[k];
    f.frame = k;
    f.epoch_utc = TdbSecondsToUtcIso(s.tdb_s);
    f.t_s = s.t_s;
    f.body_from_j2000 =
        (RotationFromVector(attitude_errors[k]) * attitude.body_from_j2000)
            .normalized();
    f.cam_from_body = calibration.cam_from_body;
    const Eigen::Matrix3d known_cam_from_j2000 =
        (f.cam_from_body * f.body_from_j2000).toRotationMatrix();
    f.sun_in_cam =
        (known_cam_from_j2000 * (s.r_sun_j2000_km - s.r_moon_j2000_km))
            .normalized();
  });
  return frames;
}

SimulatedStarFrames BuildStarFrames(const Scenario& scenario,
                                    const SimulatedFrames& frames,
                                    const SensorCalibration& calibration,
                                    const std::vector<int>& selected) {
  SimulatedStarFrames out;
  const StarFrameSpec& spec = scenario.imaging.star_frames;
  if (!spec.enabled()) return out;
  const int n = static_cast<int>(frames.knowledge.size());
  std::vector<int> epochs;
  for (int k = 0; k < n; k += spec.every_n_epochs) {
    if (selected.empty() ||
        std::find(selected.begin(), selected.end(), k) != selected.end()) {
      epochs.push_back(k);
    }
  }
  std::vector<double> t_s;
  for (int k : epochs) t_s.push_back(frames.knowledge[k].t_s);
  const bool ideal =
      scenario.knowledge.world == "ideal" || scenario.knowledge.exact_attitude;
  // A seed of their own: the limb frames' errors stay what they were.
  constexpr uint64_t kStarFrameSalt = 0x73746172ULL;  // "star"
  const std::vector<Eigen::Vector3d> errors =
      ideal
          ? std::vector<Eigen::Vector3d>(epochs.size(), Eigen::Vector3d::Zero())
          : AttitudeKnowledgeErrors(
                scenario.knowledge.uncertainty.attitude,
                t_s,
                DeriveSeed(scenario.knowledge.seed, 0, kStarFrameSalt));
  const Eigen::Quaterniond offset(Eigen::AngleAxisd(
      spec.offset_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  // The Moon must be outside the field: its centre farther from the
  // boresight than the half-diagonal of the field plus its angular radius.
  const CameraModel& camera = scenario.camera;
  const double half_diagonal_rad =
      std::atan(std::hypot(0.5 * camera.width_px / camera.fx_px,
                           0.5 * camera.height_px / camera.fy_px));
  for (std::size_t i = 0; i < epochs.size(); ++i) {
    const int k = epochs[i];
    const FrameTruth& t = frames.truth[k];
    const Eigen::Quaterniond cam_from_j2000 =
        (offset * t.cam_from_j2000).normalized();
    const Eigen::Vector3d moon_in_cam_km =
        cam_from_j2000 * (t.r_moon_j2000_km - t.r_sc_j2000_km);
    const double moon_angle_rad =
        std::acos(std::clamp(moon_in_cam_km.normalized().z(), -1.0, 1.0));
    LIMBNAV_REQUIRE(
        moon_angle_rad >
            half_diagonal_rad +
                std::asin(std::min(
                    1.0, scenario.moon_radius_km / moon_in_cam_km.norm())),
        "imaging.star_frames.offset_deg = "
            << spec.offset_deg << ": the Moon is in star frame " << k
            << "'s field of view (" << moon_angle_rad * 180.0 / M_PI
            << " deg from the boresight); give a larger offset");
    const Eigen::Quaterniond true_body_from_j2000 =
        (scenario.cam_from_body.conjugate() * cam_from_j2000).normalized();
    StarFrameKnowledge f;
    f.frame = k;
    f.epoch_utc = frames.knowledge[k].epoch_utc;
    f.t_s = frames.knowledge[k].t_s;
    f.body_from_j2000 =
        (RotationFromVector(errors[i]) * true_body_from_j2000).normalized();
    f.cam_from_body = calibration.cam_from_body;
    f.exposure_s = spec.exposure_s;
    out.knowledge.push_back(f);
    StarFrameTruth truth;
    truth.frame = k;
    truth.cam_from_j2000 = cam_from_j2000;
    out.truth.push_back(truth);
    StarFrameRender render;
    render.frame = k;
    render.t_s = f.t_s;
    render.cam_from_j2000 = cam_from_j2000.toRotationMatrix();
    render.moon_in_cam_km = moon_in_cam_km;
    out.render.push_back(render);
  }
  return out;
}

SimulateSummary RunSimulate(const Scenario& scenario,
                            const SimulateOptions& options) {
  // First what interrupted runs left beside DIR (a dataset moved aside by
  // an unfinished replacement comes back), then the check that DIR is not
  // replaced by accident.
  RemoveStaleTemporaries(options.out_dir);
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  // Everything that can fail on bad input happens before anything is
  // written under DIR.
  const TruthTrajectory truth = GenerateTruthTrajectory(scenario);
  const SensorCalibration calibration = NavigatorCalibration(scenario);
  SimulatedFrames frames = BuildFrames(scenario, truth, calibration);
  SimulatedStarFrames star_frames =
      options.images
          ? BuildStarFrames(scenario, frames, calibration, options.frames)
          : SimulatedStarFrames{};

  StagingDirectory staging(options.out_dir);
  SimulateSummary summary;
  if (options.images) {
    const auto render_start = std::chrono::steady_clock::now();
    ImagingOptions imaging;
    imaging.frames = options.frames;
    imaging.write_segments = options.segments;
    imaging.threads = options.threads;
    imaging.exposure_sweep = options.exposure_sweep;
    imaging.progress = !options.quiet;
    std::vector<StarFrameImaging> star_rows;
    const auto rows = RenderDatasetImages(scenario,
                                          imaging,
                                          staging.path(),
                                          frames.truth,
                                          &frames.knowledge,
                                          star_frames.render,
                                          &star_rows);
    WriteImagingCsv(staging.path() / "images" / "imaging.csv", rows);
    if (!star_rows.empty()) {
      for (std::size_t i = 0; i < star_rows.size(); ++i) {
        star_frames.truth[i].stars_drawn =
            static_cast<int>(star_rows[i].stars.size());
      }
      WriteStarFramesCsv(staging.path() / "star_frames.csv",
                         star_frames.knowledge,
                         star_frames.truth);
      WriteStarsTruthCsv(
          staging.path() / "images" / "stars" / "stars_truth.csv", star_rows);
      summary.star_frames = static_cast<int>(star_rows.size());
    }
    if (options.exposure_sweep) {
      WriteSweepCsv(staging.path() / "images" / "sweep.csv", rows);
    }
    summary.frames_rendered = static_cast<int>(rows.size());
    summary.render_wall_s = std::chrono::duration<double>(
                                std::chrono::steady_clock::now() - render_start)
                                .count();
  }
  WriteFileAtomic(staging.path() / "scenario.yaml", ScenarioToYaml(scenario));
  WriteCalibrationFile(staging.path() / "calibration.yaml", calibration);
  WriteFramesCsv(staging.path() / "frames.csv", frames.knowledge, frames.truth);
  WriteOem(staging.path() / "trajectory.oem",
           TrajectoryOem(scenario, truth, frames.knowledge));
  staging.Commit();

  summary.frames = static_cast<int>(frames.knowledge.size());
  summary.range_min_km = 1e300;
  summary.range_max_km = 0.0;
  for (const FrameKnowledge& f : frames.knowledge) {
    if (f.status == "ok") ++summary.frames_ok;
  }
  for (const FrameTruth& t : frames.truth) {
    summary.range_min_km = std::min(summary.range_min_km, t.range_km);
    summary.range_max_km = std::max(summary.range_max_km, t.range_km);
  }
  summary.range_first_km = frames.truth.front().range_km;
  summary.range_last_km = frames.truth.back().range_km;
  summary.phase_first_deg = frames.truth.front().phase_deg;
  summary.phase_last_deg = frames.truth.back().phase_deg;
  summary.calibration_source = calibration.source;
  summary.halo_period_days = truth.halo_period_days;
  summary.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return summary;
}

}  // namespace limbnav
