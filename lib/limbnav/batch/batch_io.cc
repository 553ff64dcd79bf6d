#include "limbnav/batch/batch_io.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "limbnav/astro/frames.h"
#include "limbnav/astro/time.h"
#include "limbnav/io/calibration.h"
#include "limbnav/io/csv.h"
#include "limbnav/io/oem.h"
#include "limbnav/io/star_frames_csv.h"
#include "limbnav/opnav/locate.h"
#include "limbnav/str/str_io.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

namespace fs = std::filesystem;

std::string FrameFileStem(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%04d", frame);
  return name;
}

std::string FrameFileName(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%04d.csv", frame);
  return name;
}

std::string Num(double value) {
  if (!std::isfinite(value)) return "null";
  char text[40];
  std::snprintf(text, sizeof(text), "%.10g", value);
  return text;
}

std::string Vec(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (int i = 0; i < v.size(); ++i) {
    if (i > 0) out += ", ";
    out += Num(v[i]);
  }
  out += "]";
  return out;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  out += "\"";
  return out;
}

}  // namespace

std::vector<BatchFrame> LoadBatchFrames(const fs::path& frames_csv,
                                        const fs::path& limb_points_dir,
                                        const fs::path& measurements_csv,
                                        BatchInputSummary* summary,
                                        bool terrain_offsets) {
  const std::vector<FrameKnowledge> knowledge = ReadFrameKnowledge(frames_csv);
  LIMBNAV_REQUIRE(!knowledge.empty(), frames_csv.string() << ": no frames");
  LIMBNAV_REQUIRE(fs::is_directory(limb_points_dir),
                  limb_points_dir.string()
                      << ": not a directory of limb points (NNNN.csv)");
  std::set<std::string> known_files;
  for (const FrameKnowledge& k : knowledge) {
    known_files.insert(FrameFileName(k.frame));
  }
  for (const auto& entry : fs::directory_iterator(limb_points_dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".csv") continue;
    LIMBNAV_REQUIRE(known_files.count(name) > 0,
                    entry.path().string()
                        << ": limb points of a frame that frames.csv does not "
                           "have");
  }
  std::map<int, double> inflation;
  std::map<int, double> offsets;
  std::map<int, Eigen::Vector3d> chain_estimates;
  bool has_chain_estimates = false;
  LIMBNAV_REQUIRE(!terrain_offsets || !measurements_csv.empty(),
                  "batch: terrain offsets need a measurements.csv");
  if (!measurements_csv.empty()) {
    const CsvTable table = CsvTable::Load(measurements_csv);
    if (terrain_offsets) {
      LIMBNAV_REQUIRE(table.HasColumn("topography_excess_px"),
                      measurements_csv.string()
                          << ": no topography_excess_px column for the "
                             "terrain offsets");
      for (int row = 0; row < table.num_rows(); ++row) {
        const double excess = table.GetDoubleOrNan(row, "topography_excess_px");
        if (std::isfinite(excess)) {
          offsets[static_cast<int>(table.GetInt(row, "frame"))] = excess;
        }
      }
    }
    if (table.HasColumn("moon_in_cam_x_km") &&
        table.HasColumn("moon_in_cam_y_km") &&
        table.HasColumn("moon_in_cam_z_km")) {
      has_chain_estimates = true;
      for (int row = 0; row < table.num_rows(); ++row) {
        chain_estimates[static_cast<int>(table.GetInt(row, "frame"))] =
            Eigen::Vector3d(table.GetDoubleOrNan(row, "moon_in_cam_x_km"),
                            table.GetDoubleOrNan(row, "moon_in_cam_y_km"),
                            table.GetDoubleOrNan(row, "moon_in_cam_z_km"));
      }
    }
    if (table.HasColumn("n_points") && table.HasColumn("n_independent")) {
      for (int row = 0; row < table.num_rows(); ++row) {
        const long n_points = table.GetInt(row, "n_points");
        const long n_independent = table.GetInt(row, "n_independent");
        if (n_points > 0 && n_independent > 0 && n_points >= n_independent) {
          inflation[static_cast<int>(table.GetInt(row, "frame"))] =
              std::sqrt(static_cast<double>(n_points) / n_independent);
        }
      }
    }
  }
  const double tdb0 = UtcIsoToTdbSeconds(knowledge.front().epoch_utc);
  std::vector<BatchFrame> frames;
  BatchInputSummary s;
  s.has_chain_estimates = has_chain_estimates;
  for (const FrameKnowledge& k : knowledge) {
    BatchFrame f;
    f.frame = k.frame;
    f.tdb_s = tdb0 + k.t_s;
    const double from_utc = UtcIsoToTdbSeconds(k.epoch_utc);
    LIMBNAV_REQUIRE(std::abs(from_utc - f.tdb_s) < 5e-3,
                    frames_csv.string() << ": frame " << k.frame
                                        << ": epoch_utc and t_s disagree by "
                                        << (from_utc - f.tdb_s) << " s");
    f.body_from_j2000 = k.body_from_j2000;
    f.sun_in_cam = k.sun_in_cam;
    const auto estimate = chain_estimates.find(k.frame);
    if (estimate != chain_estimates.end()) {
      f.chain_moon_in_cam_km = estimate->second;
    }
    const fs::path points_file = limb_points_dir / FrameFileName(k.frame);
    if (fs::exists(points_file)) {
      const LimbPointsFile points = ReadLimbPointsCsv(points_file);
      LIMBNAV_REQUIRE(points.sigma_px.size() == points.uv_px.size(),
                      points_file.string() << ": a sigma_px column is needed");
      f.points_uv_px = points.uv_px;
      f.sigma_px = points.sigma_px;
      const auto it = inflation.find(k.frame);
      if (it != inflation.end()) f.sigma_inflation = it->second;
      const auto offset = offsets.find(k.frame);
      if (offset != offsets.end()) f.limb_offset_px = offset->second;
    }
    ++s.frames;
    if (f.points_uv_px.size() >= 3) ++s.frames_with_points;
    s.points += static_cast<int>(f.points_uv_px.size());
    if (f.sigma_inflation > 1.0) ++s.frames_inflated;
    if (f.limb_offset_px != 0.0) ++s.frames_offset;
    frames.push_back(std::move(f));
  }
  if (summary != nullptr) *summary = s;
  return frames;
}

std::string BatchJson(const BatchResult& r,
                      const BatchOptions& options,
                      const BatchTruthReport& truth) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"converged\": " << (r.converged ? "true" : "false") << ",\n";
  o << "  \"usable\": " << (r.usable ? "true" : "false") << ",\n";
  o << "  \"message\": " << Quote(r.message) << ",\n";
  o << "  \"iterations\": " << r.iterations << ",\n";
  o << "  \"initial_cost\": " << Num(r.initial_cost) << ",\n";
  o << "  \"final_cost\": " << Num(r.final_cost) << ",\n";
  o << "  \"weighted_rms\": " << Num(r.weighted_rms) << ",\n";
  o << "  \"weighted_rms_points\": " << Num(r.weighted_rms_points) << ",\n";
  o << "  \"residual_rms_px\": " << Num(r.residual_rms_px) << ",\n";
  o << "  \"frames\": " << r.n_frames << ",\n";
  o << "  \"frames_with_points\": " << r.n_frames_with_points << ",\n";
  o << "  \"points\": " << r.n_points << ",\n";
  o << "  \"downweighted_points\": " << r.n_downweighted << ",\n";
  o << "  \"huber_sigma\": " << Num(options.huber_sigma) << ",\n";
  o << "  \"rejected_points\": " << r.n_rejected << ",\n";
  o << "  \"reject_sigma\": " << Num(options.reject_sigma) << ",\n";
  o << "  \"trajectory_model\": "
    << Quote(!options.dynamics
                 ? "per_frame"
                 : (options.multiple_shooting ? "multiple_shooting"
                                              : "single_shooting"))
    << ",\n";
  o << "  \"attitude_nuisance\": "
    << (options.attitude_nuisance ? "true" : "false") << ",\n";
  o << "  \"radius_bias_segment_h\": "
    << Num(options.radius_bias_segment_s / 3600.0) << ",\n";
  o << "  \"radius_bias_drift_px\": " << Num(options.radius_bias_drift_px)
    << ",\n";
  o << "  \"points_sun_offset_px\": " << Num(options.points_sun_offset_px)
    << ",\n";
  o << "  \"points_terrain_corrected\": "
    << (options.points_terrain_corrected ? "true" : "false") << ",\n";
  o << "  \"covariance_ok\": " << (r.covariance_ok ? "true" : "false") << ",\n";
  o << "  \"covariance_message\": " << Quote(r.covariance_message) << ",\n";
  o << "  \"calibration\": {\n";
  for (size_t i = 0; i < r.calibration.size(); ++i) {
    const BatchParameterEstimate& p = r.calibration[i];
    o << "    " << Quote(p.name)
      << ": {\"mode\": " << Quote(BatchParameterModeName(p.mode))
      << ", \"initial\": " << Num(p.initial)
      << ", \"estimate\": " << Num(p.estimate)
      << ", \"sigma\": " << Num(p.sigma);
    if (truth.has_truth && i < truth.calibration_truth.size()) {
      const double t = truth.calibration_truth[i];
      o << ", \"truth\": " << Num(t)
        << ", \"initial_error\": " << Num(p.initial - t)
        << ", \"error\": " << Num(p.estimate - t);
    }
    o << "}" << (i + 1 < r.calibration.size() ? "," : "") << "\n";
  }
  o << "  },\n";
  o << "  \"misalignment_arcsec\": {\"change\": "
    << Vec(r.misalignment_change_arcsec)
    << ", \"sigma\": " << Vec(r.misalignment_sigma_arcsec);
  if (truth.has_truth) {
    o << ", \"initial_error\": " << Vec(truth.misalignment_initial_error_arcsec)
      << ", \"error\": " << Vec(truth.misalignment_error_arcsec)
      << ", \"boresight_error\": " << Vec(truth.boresight_error_arcsec)
      << ", \"roll_error\": " << Num(truth.roll_error_arcsec);
  }
  o << "},\n";
  o << "  \"correlation_names\": [";
  for (size_t i = 0; i < r.correlation_names.size(); ++i) {
    o << (i > 0 ? ", " : "") << Quote(r.correlation_names[i]);
  }
  o << "],\n  \"correlation\": [";
  for (int i = 0; i < r.correlation.rows(); ++i) {
    o << (i > 0 ? ",\n    " : "\n    ")
      << Vec(r.correlation.row(i).transpose());
  }
  o << "],\n  \"correlation_warnings\": [";
  for (size_t i = 0; i < r.correlation_warnings.size(); ++i) {
    o << (i > 0 ? ",\n    " : "\n    ") << Quote(r.correlation_warnings[i]);
  }
  o << "],\n";
  // A drifting radius bias: its segments (t0 [h after the first frame],
  // estimate and sigma [px], points).
  if (!r.radius_bias_segments.empty()) {
    o << "  \"radius_bias_segments\": [";
    for (size_t j = 0; j < r.radius_bias_segments.size(); ++j) {
      const BatchResult::RadiusBiasSegment& g = r.radius_bias_segments[j];
      o << (j > 0 ? ",\n    " : "\n    ") << "{\"t0_h\": " << Num(g.t0_s / 3600.0)
        << ", \"estimate_px\": " << Num(g.estimate_px)
        << ", \"sigma_px\": " << Num(g.sigma_px)
        << ", \"n_points\": " << g.n_points << "}";
    }
    o << "],\n";
  }
  // Rms over frames of the batch's own position 1 sigma, camera axes.
  Eigen::Vector3d sigma_sq = Eigen::Vector3d::Zero();
  int counted = 0;
  for (const BatchStateEstimate& s : r.trajectory) {
    if (!s.cov_rv.allFinite()) continue;
    const Eigen::Matrix3d P = s.cam_from_eclip *
                              s.cov_rv.topLeftCorner<3, 3>() *
                              s.cam_from_eclip.transpose();
    sigma_sq += P.diagonal();
    ++counted;
  }
  const Eigen::Vector3d sigma_rms =
      counted > 0 ? Eigen::Vector3d((sigma_sq / counted).cwiseSqrt())
                  : Eigen::Vector3d::Constant(NAN);
  o << "  \"position_sigma_rms_cam_km\": " << Vec(sigma_rms) << ",\n";
  if (truth.has_truth) {
    o << "  \"position_rms_cam_km\": " << Vec(truth.position_rms_cam_km)
      << ",\n";
    o << "  \"velocity_rms_cam_mps\": " << Vec(truth.velocity_rms_cam_mps)
      << ",\n";
    o << "  \"position_nees\": " << Num(truth.position_nees) << ",\n";
  }
  o << "  \"stars_used\": " << r.stars_used << ",\n";
  o << "  \"star_frames_used\": " << r.star_frames_used << ",\n";
  o << "  \"star_sigma_px\": " << Num(options.star_sigma_px) << ",\n";
  o << "  \"star_weighted_rms\": " << Num(r.star_weighted_rms) << ",\n";
  o << "  \"star_residual_rms_px\": " << Num(r.star_residual_rms_px) << ",\n";
  o << "  \"wall_s\": " << Num(r.wall_s) << "\n";
  o << "}\n";
  return o.str();
}

void WriteBatchOutputs(const fs::path& out_dir,
                       const BatchResult& result,
                       const BatchOptions& options,
                       const BatchTruthReport& truth,
                       const std::vector<FrameKnowledge>& frames,
                       bool write_calibration) {
  fs::create_directories(out_dir);
  WriteFileAtomic(out_dir / "batch.json", BatchJson(result, options, truth));
  WriteFileAtomic(out_dir / "ceres_report.txt", result.full_report);
  std::map<int, const FrameKnowledge*> by_frame;
  for (const FrameKnowledge& f : frames) by_frame[f.frame] = &f;
  const Eigen::Matrix3d j2000_from_eclip = J2000FromEclipJ2000();
  {
    CsvWriter csv(out_dir / "trajectory.csv",
                  {"frame",
                   "epoch_utc",
                   "n_points",
                   "rms_px",
                   "r_j2000_x_km",
                   "r_j2000_y_km",
                   "r_j2000_z_km",
                   "v_j2000_x_kms",
                   "v_j2000_y_kms",
                   "v_j2000_z_kms",
                   "sigma_r_cam_x_km",
                   "sigma_r_cam_y_km",
                   "sigma_r_cam_z_km",
                   "sigma_v_j2000_x_kms",
                   "sigma_v_j2000_y_kms",
                   "sigma_v_j2000_z_kms",
                   "dtheta_x_arcsec",
                   "dtheta_y_arcsec",
                   "dtheta_z_arcsec"});
    for (const BatchStateEstimate& s : result.trajectory) {
      const Eigen::Vector3d r = j2000_from_eclip * s.x.head<3>();
      const Eigen::Vector3d v = j2000_from_eclip * s.x.segment<3>(3);
      const Eigen::Matrix3d P_cam = s.cam_from_eclip *
                                    s.cov_rv.topLeftCorner<3, 3>() *
                                    s.cam_from_eclip.transpose();
      const Eigen::Matrix3d P_v = j2000_from_eclip *
                                  s.cov_rv.bottomRightCorner<3, 3>() *
                                  j2000_from_eclip.transpose();
      const auto it = by_frame.find(s.frame);
      std::vector<std::string> row = {
          std::to_string(s.frame),
          it != by_frame.end() ? it->second->epoch_utc : "",
          std::to_string(s.n_points),
          FormatNumber(s.rms_px)};
      for (int i = 0; i < 3; ++i) row.push_back(FormatNumber(r[i], 12));
      for (int i = 0; i < 3; ++i) row.push_back(FormatNumber(v[i], 12));
      for (int i = 0; i < 3; ++i) {
        row.push_back(FormatNumber(std::sqrt(P_cam(i, i))));
      }
      for (int i = 0; i < 3; ++i) {
        row.push_back(FormatNumber(std::sqrt(P_v(i, i))));
      }
      for (int i = 0; i < 3; ++i) {
        row.push_back(FormatNumber(s.dtheta_rad[i] * 180.0 / M_PI * 3600.0));
      }
      csv.AddRow(row);
    }
    csv.Commit();
  }
  {
    OemMessage oem;
    oem.center_name = "EARTH-MOON BARYCENTER";
    oem.comments.push_back("limbnav batch: smoothed trajectory");
    for (const BatchStateEstimate& s : result.trajectory) {
      const auto it = by_frame.find(s.frame);
      if (it == by_frame.end()) continue;
      OemState state;
      state.epoch = it->second->epoch_utc;
      if (!state.epoch.empty() && state.epoch.back() == 'Z') {
        state.epoch.pop_back();
      }
      state.r_km = j2000_from_eclip * s.x.head<3>();
      state.v_kms = j2000_from_eclip * s.x.segment<3>(3);
      oem.states.push_back(state);
    }
    WriteOem(out_dir / "trajectory.oem", oem);
  }
  if (write_calibration) {
    WriteCalibrationFile(out_dir / "calibration.yaml", result.calibrated);
  }
}

std::vector<BatchStarFrame> LoadBatchStarFrames(
    const fs::path& star_frames_csv,
    const fs::path& segments_dir,
    const SensorCalibration& calibration,
    const StarCatalog& catalog,
    const StarIdentificationOptions& identification,
    StarInputSummary* summary) {
  const std::vector<StarFrameKnowledge> knowledge =
      ReadStarFrameKnowledge(star_frames_csv);
  StarCentroidOptions centroid;
  centroid.width_px = calibration.camera.width_px;
  centroid.height_px = calibration.camera.height_px;
  const Eigen::Matrix3d cam_from_body =
      calibration.cam_from_body.normalized().toRotationMatrix();
  StarInputSummary s;
  s.frames = static_cast<int>(knowledge.size());
  std::vector<BatchStarFrame> out;
  for (const StarFrameKnowledge& k : knowledge) {
    const fs::path file =
        segments_dir / (FrameFileStem(k.frame) + ".segments.csv");
    LIMBNAV_REQUIRE(fs::exists(file),
                    star_frames_csv.string()
                        << ": star frame " << k.frame
                        << " has no segments file " << file.string());
    const SegmentFrames segments = ReadSegmentsCsv(file);
    BatchStarFrame f;
    f.frame = k.frame;
    f.body_from_j2000 = k.body_from_j2000;
    // The background the segment sums stand on: bias and mean dark signal.
    const DetectorCalibration& d = calibration.detector;
    centroid.background_dn =
        d.bias_dn + d.dark_current_e_s * k.exposure_s / d.gain_e_per_dn;
    const auto it = segments.find(k.frame);
    if (it != segments.end()) {
      const std::vector<StarCentroid> centroids =
          StarCentroids(it->second, centroid);
      s.centroids += static_cast<int>(centroids.size());
      const Eigen::Matrix3d cam_from_j2000 =
          cam_from_body * k.body_from_j2000.toRotationMatrix();
      for (const StarMatch& m : IdentifyStars(centroids,
                                              catalog,
                                              cam_from_j2000,
                                              calibration.camera,
                                              identification)) {
        f.uv_px.push_back(m.uv_px);
        f.dir_j2000.push_back(m.dir_j2000);
      }
    }
    s.identified += static_cast<int>(f.uv_px.size());
    out.push_back(std::move(f));
  }
  if (summary != nullptr) *summary = s;
  return out;
}

}  // namespace limbnav
