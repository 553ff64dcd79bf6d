#include "limbnav/mc/image_campaign.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <utility>

#include "limbnav/astro/frames.h"
#include "limbnav/io/calibration.h"
#include "limbnav/io/csv.h"
#include "limbnav/io/image_sets.h"
#include "limbnav/mc/run_result.h"
#include "limbnav/opnav/locate.h"
#include "limbnav/pipeline/measurements_io.h"
#include "limbnav/pipeline/process.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/parallel.h"

namespace limbnav {

namespace fs = std::filesystem;

namespace {

std::string FrameFileName(int frame, const char* extension) {
  char name[32];
  std::snprintf(name, sizeof(name), "%04d%s", frame, extension);
  return name;
}

// Appends the bytes of trivially copyable values (content hash input).
template <typename T>
void AppendBytes(const T& value, std::string* out) {
  const char* p = reinterpret_cast<const char*>(&value);
  out->append(p, p + sizeof(T));
}

void AppendCamera(const CameraModel& c, std::string* out) {
  for (double v : {c.fx_px,
                   c.fy_px,
                   c.skew_px,
                   c.cx_px,
                   c.cy_px,
                   c.k1,
                   c.k2,
                   c.k3,
                   c.p1,
                   c.p2}) {
    AppendBytes(v, out);
  }
  AppendBytes(c.width_px, out);
  AppendBytes(c.height_px, out);
}

// The table of source names: canonical name, aliases, the flag.
struct SourceName {
  const char* canonical;
  std::vector<const char*> aliases;
  bool ImageErrorSources::*flag;
};

const std::vector<SourceName>& SourceNames() {
  static const std::vector<SourceName> names = {
      {"attitude", {"attitude_knowledge"}, &ImageErrorSources::attitude},
      {"misalignment", {}, &ImageErrorSources::misalignment},
      {"focal", {"focal_length"}, &ImageErrorSources::focal_length},
      {"centre",
       {"center", "principal_point", "optical_centre"},
       &ImageErrorSources::principal_point},
      {"distortion", {"radial_distortion"}, &ImageErrorSources::distortion},
      {"initial_state", {"initial"}, &ImageErrorSources::initial_state},
      {"image_noise", {"image"}, &ImageErrorSources::image_noise},
  };
  return names;
}

// The statistics the tables and the paragraph print.
std::string Axes(const Eigen::Vector3d& v, const char* format) {
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), format, v.x(), v.y(), v.z());
  return buffer;
}

}  // namespace

// ---------------------------------------------------------------------------
// Error sources.

ImageErrorSources ImageErrorSources::WithOff(const std::string& names) {
  ImageErrorSources sources;
  if (names.empty()) return sources;
  std::stringstream in(names);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    LIMBNAV_REQUIRE(!item.empty(),
                    "sources_off: empty name in '" << names << "'");
    bool found = false;
    for (const SourceName& s : SourceNames()) {
      bool match = item == s.canonical;
      for (const char* alias : s.aliases) match = match || item == alias;
      if (match) {
        sources.*(s.flag) = false;
        found = true;
      }
    }
    LIMBNAV_REQUIRE(found,
                    "sources_off: unknown source '"
                        << item
                        << "' (expected attitude, misalignment, focal, "
                           "centre, distortion, initial_state, image_noise)");
  }
  return sources;
}

std::string ImageErrorSources::OffNames() const {
  std::string out;
  for (const SourceName& s : SourceNames()) {
    if (this->*(s.flag)) continue;
    if (!out.empty()) out += ",";
    out += s.canonical;
  }
  return out;
}

UncertaintyModel ImageErrorSources::Apply(const UncertaintyModel& model) const {
  UncertaintyModel m = model;
  if (!attitude) m.attitude_knowledge_arcsec = 0.0;
  if (!misalignment) m.misalignment_arcsec = 0.0;
  if (!focal_length) m.focal_length_px = 0.0;
  if (!principal_point) m.principal_point_px = 0.0;
  if (!distortion) m.radial_distortion_fraction = 0.0;
  if (!initial_state) {
    m.initial_position_fraction = 0.0;
    m.initial_velocity_fraction = 0.0;
  }
  return m;
}

// ---------------------------------------------------------------------------
// Inputs.

void ImageCampaignInput::Check() const {
  LIMBNAV_REQUIRE(!dataset_dir.empty(),
                  "montecarlo: the dataset directory is required");
  LIMBNAV_REQUIRE(!images.empty() && images.find('/') == std::string::npos,
                  "montecarlo: images must be an image set's folder name, "
                  "got '"
                      << images << "'");
  PipelineForSet(images, pipeline);  // throws when the set needs --pipeline
  LIMBNAV_REQUIRE(
      config == "paper" || config == "default",
      "montecarlo: config must be paper or default, got '" << config << "'");
  LIMBNAV_REQUIRE(
      pipeline.empty() || pipeline == "nominal" || pipeline == "overexposed",
      "montecarlo: pipeline must be nominal or overexposed, got '" << pipeline
                                                                   << "'");
  LIMBNAV_REQUIRE(correct_topography >= -1 && correct_topography <= 1,
                  "montecarlo: correct_topography must be -1, 0 or 1, got "
                      << correct_topography);
}

fs::path ImageCampaignInput::ResultsDir() const {
  return results_dir.empty() ? dataset_dir / "results" / (images + "-" + config)
                             : results_dir;
}

std::string ImageCampaignInput::Pipeline() const {
  return PipelineForSet(images, pipeline);
}

ImageCampaignData LoadImageCampaignData(const ImageCampaignInput& input) {
  input.Check();
  const fs::path results = input.ResultsDir();
  const fs::path points_dir = results / "limb_points";
  const std::string process_hint =
      "run `limbnav process --dataset " + input.dataset_dir.string() +
      " --images " + input.images + " --config " + input.config + "` first";
  LIMBNAV_REQUIRE(fs::is_directory(points_dir),
                  points_dir.string() << ": missing (the limb points of the "
                                         "process stage); "
                                      << process_hint);
  const fs::path measurements_csv = results / "measurements.csv";
  LIMBNAV_REQUIRE(fs::exists(measurements_csv),
                  measurements_csv.string() << ": missing; " << process_hint);
  ImageCampaignData data;
  data.name = input.images + "-" + input.config;
  const fs::path frames_csv = input.dataset_dir / "frames.csv";
  data.frames = ReadFrameKnowledge(frames_csv);
  LIMBNAV_REQUIRE(!data.frames.empty(), frames_csv.string() << ": no frames");
  LIMBNAV_REQUIRE(FramesCsvHasTruth(frames_csv),
                  frames_csv.string()
                      << ": no truth columns (a Monte Carlo campaign needs "
                         "them for its statistics)");
  data.truth = ReadFrameTruth(frames_csv);
  data.calibration = LoadCalibrationFile(
      CalibrationPathFor(input.dataset_dir, input.calibration_file));
  data.camera = data.calibration.camera;
  for (FrameKnowledge& f : data.frames) {
    f.cam_from_body = data.calibration.cam_from_body;
  }
  ProcessOptions process;
  process.dataset_dir = input.dataset_dir;
  process.set = input.images;
  process.config = input.config;
  process.pipeline = input.Pipeline();
  process.correct_topography = input.correct_topography;
  data.chain = LimbChainOptionsForProcess(process, data.calibration);

  const int n = static_cast<int>(data.frames.size());
  std::map<int, int> index_of_frame;
  for (int k = 0; k < n; ++k) index_of_frame[data.frames[k].frame] = k;
  data.chain_status.assign(n, "missing");
  data.points_px.assign(n, {});
  const std::vector<LimbMeasurementRow> rows =
      ReadLimbMeasurementsCsv(measurements_csv);
  for (const LimbMeasurementRow& row : rows) {
    const auto it = index_of_frame.find(row.frame);
    LIMBNAV_REQUIRE(it != index_of_frame.end(),
                    measurements_csv.string()
                        << ":" << row.line << ": frame " << row.frame
                        << " is not in " << frames_csv.string());
    const int k = it->second;
    data.chain_status[k] = row.status;
    if (!row.ok()) continue;
    const fs::path points_path = points_dir / FrameFileName(row.frame, ".csv");
    LIMBNAV_REQUIRE(fs::exists(points_path),
                    points_path.string()
                        << ": missing (frame " << row.frame
                        << " is ok in measurements.csv); " << process_hint);
    data.points_px[k] = ReadLimbPointsCsv(points_path).uv_px;
    LIMBNAV_REQUIRE(!data.points_px[k].empty(),
                    points_path.string() << ": no points");
    ++data.frames_with_points;
  }

  // Content hash: what the runs read.
  std::string bytes;
  AppendCamera(data.camera, &bytes);
  bytes += CalibrationToYaml(data.calibration);
  for (int k = 0; k < n; ++k) {
    const FrameKnowledge& f = data.frames[k];
    const FrameTruth& t = data.truth[k];
    AppendBytes(f.frame, &bytes);
    AppendBytes(f.t_s, &bytes);
    for (double v : f.body_from_j2000.coeffs()) AppendBytes(v, &bytes);
    for (double v : f.cam_from_body.coeffs()) AppendBytes(v, &bytes);
    for (double v : t.r_sc_j2000_km) AppendBytes(v, &bytes);
    for (double v : t.v_sc_j2000_kms) AppendBytes(v, &bytes);
    for (double v : t.moon_in_cam_km) AppendBytes(v, &bytes);
    bytes += data.chain_status[k];
    bytes += '\n';
    for (const Eigen::Vector2d& p : data.points_px[k]) {
      AppendBytes(p.x(), &bytes);
      AppendBytes(p.y(), &bytes);
    }
  }
  data.content_hash = Fnv1a64(bytes);
  return data;
}

// ---------------------------------------------------------------------------
// One frame.

namespace {

// ReestimateLimbFrame, also giving the chain's whole result.
MeasurementRow ReestimateLimbFrameWithResult(
    const std::vector<Eigen::Vector2d>& points_px,
    const FrameKnowledge& known_frame,
    const CameraModel& camera,
    const LimbChainOptions& chain,
    std::shared_ptr<const LimbExcessProfile> topography_profile,
    LimbFrameResult* result_out);

}  // namespace

MeasurementRow ReestimateLimbFrame(
    const std::vector<Eigen::Vector2d>& points_px,
    const FrameKnowledge& known_frame,
    const CameraModel& camera,
    const LimbChainOptions& chain,
    std::shared_ptr<const LimbExcessProfile> topography_profile,
    std::shared_ptr<const LimbExcessProfile>* searched_profile) {
  LimbFrameResult result;
  MeasurementRow row = ReestimateLimbFrameWithResult(points_px,
                                                     known_frame,
                                                     camera,
                                                     chain,
                                                     std::move(topography_profile),
                                                     &result);
  if (searched_profile != nullptr)
    *searched_profile = result.topography_profile;
  return row;
}

namespace {

MeasurementRow ReestimateLimbFrameWithResult(
    const std::vector<Eigen::Vector2d>& points_px,
    const FrameKnowledge& known_frame,
    const CameraModel& camera,
    const LimbChainOptions& chain,
    std::shared_ptr<const LimbExcessProfile> topography_profile,
    LimbFrameResult* result_out) {
  LimbFrameResult& result = *result_out;
  result.frame = known_frame.frame;
  // The frame's geometry (attitude knowledge) orients the topography
  // correction; without a shape model it is not needed.
  LimbFrameGeometry geometry;
  if (chain.terrain != nullptr) {
    geometry = LimbFrameGeometryOf(known_frame);
    geometry.topography_profile = std::move(topography_profile);
  }
  geometry.sun_in_cam = known_frame.sun_in_cam;
  EstimateFromLimbPoints(points_px, camera, chain, &result, geometry);
  MeasurementRow row;
  row.frame = known_frame.frame;
  row.status = result.status;
  row.n_edge_points = static_cast<int>(points_px.size());
  row.n_inliers = result.n_points;
  if (result.has_circle) {
    row.center_u_px = result.circle.center_px.x();
    row.center_v_px = result.circle.center_px.y();
    row.radius_px = result.circle.radius_px;
  }
  row.time_us = result.timing.estimate_us;
  row.sigma_px_est = result.sigma_px_est;
  if (row.status == "ok") {
    if (result.moon_in_cam_km.allFinite() && result.cov_km2.allFinite()) {
      row.moon_in_cam_km = result.moon_in_cam_km;
      row.cov_km2 = result.cov_km2;
    } else {
      row.status = "nonfinite_estimate";
    }
  }
  return row;
}

// The outputs of ReestimationSensitivities, in its order.
ReestimationSensitivities::Outputs RowOutputs(const MeasurementRow& row) {
  ReestimationSensitivities::Outputs y;
  const Eigen::Matrix3d& c = row.cov_km2;
  y << row.moon_in_cam_km, c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2),
      c(2, 2), row.sigma_px_est, row.center_u_px, row.center_v_px,
      row.radius_px;
  return y;
}

void SetRowOutputs(const ReestimationSensitivities::Outputs& y,
                   MeasurementRow* row) {
  row->moon_in_cam_km = y.head<3>();
  Eigen::Matrix3d& c = row->cov_km2;
  c(0, 0) = y(3);
  c(0, 1) = c(1, 0) = y(4);
  c(0, 2) = c(2, 0) = y(5);
  c(1, 1) = y(6);
  c(1, 2) = c(2, 1) = y(7);
  c(2, 2) = y(8);
  row->sigma_px_est = y(9);
  row->center_u_px = y(10);
  row->center_v_px = y(11);
  row->radius_px = y(12);
}

}  // namespace

// ---------------------------------------------------------------------------
// Linearised re-estimation.

ReestimationSensitivities::Params ReestimationSensitivities::CameraErrors(
    const Perturbation& p) {
  Params x;
  x << p.focal_length_error_px, p.principal_point_error_px,
      p.radial_distortion_fraction;
  return x;
}

Perturbation ReestimationSensitivities::WithCameraErrors(const Params& x) {
  Perturbation p;
  p.focal_length_error_px = x(0);
  p.principal_point_error_px = x.segment<2>(1);
  p.radial_distortion_fraction = x.tail<3>();
  return p;
}

ReestimationSensitivities::ReestimationSensitivities(
    const ImageCampaignData& data,
    const std::vector<std::shared_ptr<const LimbExcessProfile>>& profiles,
    int threads) {
  const int n = static_cast<int>(data.frames.size());
  LIMBNAV_REQUIRE(profiles.empty() || static_cast<int>(profiles.size()) == n,
                  "sensitivities: " << profiles.size() << " profiles for "
                                    << n << " frames");
  frames_.resize(n);
  // Steps: Table 1's 1 sigma of each camera error (Balossi et al.): focal
  // length 1 px, optical centre 0.5 px, distortion coefficients 0.1 %.
  Params h;
  h << 1.0, 0.5, 0.5, 1e-3, 1e-3, 1e-3;
  ParallelFor(n, threads, [&](int k) {
    if (data.points_px[k].empty()) return;
    Frame& f = frames_[k];
    const std::shared_ptr<const LimbExcessProfile> profile =
        profiles.empty() ? nullptr : profiles[k];
    auto estimate = [&](const Params& x, LimbFrameResult* result) {
      return ReestimateLimbFrameWithResult(
          data.points_px[k],
          data.frames[k],
          PerturbCamera(data.camera, WithCameraErrors(x)),
          data.chain,
          profile,
          result);
    };
    LimbFrameResult base_result;
    f.base = estimate(Params::Zero(), &base_result);
    if (!f.base.ok()) return;
    f.y0 = RowOutputs(f.base);
    for (int i = 0; i < kParams; ++i) {
      Outputs y[2];
      for (int side = 0; side < 2; ++side) {
        const Params x = (side == 0 ? 1.0 : -1.0) * h(i) * Params::Unit(i);
        LimbFrameResult result;
        const MeasurementRow row = estimate(x, &result);
        if (!row.ok() || row.n_inliers != f.base.n_inliers ||
            result.n_independent != base_result.n_independent) {
          return;  // not smooth here: re-estimated in full
        }
        y[side] = RowOutputs(row);
      }
      f.jacobian.col(i) = (y[0] - y[1]) / (2.0 * h(i));
    }
    f.linear = f.y0.allFinite() && f.jacobian.allFinite();
  });
  for (const Frame& f : frames_) linear_frames_ += f.linear;
}

MeasurementRow ReestimationSensitivities::Row(int k,
                                              const Perturbation& p) const {
  const Frame& f = frames_[k];
  CHECK(f.linear) << "frame index " << k << " has no linear model";
  MeasurementRow row = f.base;
  SetRowOutputs(f.y0 + f.jacobian * CameraErrors(p), &row);
  return row;
}

// ---------------------------------------------------------------------------
// Runs.

bool ImageCampaignSetup::LinearReestimation() const {
  return linear_reestimation &&
         (data->chain.terrain == nullptr || reuse_topography);
}

void ImageCampaignSetup::Check() const {
  LIMBNAV_REQUIRE(data != nullptr, "image campaign: no data");
  LIMBNAV_REQUIRE(!data->frames.empty(), "image campaign: no frames");
  LIMBNAV_REQUIRE(data->points_px.size() == data->frames.size() &&
                      data->chain_status.size() == data->frames.size(),
                  "image campaign: " << data->points_px.size()
                                     << " point sets for "
                                     << data->frames.size() << " frames");
  LIMBNAV_REQUIRE(data->truth.size() == data->frames.size(),
                  "image campaign: " << data->truth.size() << " truth rows for "
                                     << data->frames.size() << " frames");
  data->camera.Check();
  data->chain.Check();
  filter.Check();
}

std::string ImageCampaignSetup::Describe() const {
  std::ostringstream os;
  os.precision(17);
  os << "image chain " << data->name << " frames=" << data->frames.size()
     << " with_points=" << data->frames_with_points
     << " inputs_fnv=" << data->content_hash
     << "; chain windows=" << data->chain.use_windows
     << " solver=" << static_cast<int>(data->chain.estimator.solver)
     << " radius=" << data->chain.moon_radius_km
     << " topography=" << (data->chain.terrain != nullptr)
     << "; sources_off=" << sources.OffNames()
     << " covariance_from_points=" << covariance_from_points
     << "; filter acc=" << filter.acc_sigma_kms2 << "/" << filter.acc_tau_s
     << " bias=" << filter.bias_sigma_km.transpose() << "/" << filter.bias_tau_s
     << " edge=" << filter.edge_sigma_px
     << " att=" << filter.attitude_sigma_arcsec
     << " gate=" << filter.gate_enabled << "/" << filter.gate_probability
     << " step=" << filter.max_step_s
     << " p0=" << filter.initial_position_sigma_fraction << "/"
     << filter.initial_velocity_sigma_fraction;
  // Added with the consider parameter; left out when off so that the
  // fingerprints of earlier campaigns still match.
  if (filter.consider_radius_bias_px > 0.0) {
    os << " consider_radius_bias_px=" << filter.consider_radius_bias_px;
  }
  if (filter.consider_sun_offset_px > 0.0) {
    os << " consider_sun_offset_px=" << filter.consider_sun_offset_px;
  }
  if (filter.estimate_radius_bias) {
    os << " estimate_radius_bias tau=" << filter.radius_bias_tau_s;
  }
  // Only where it changes the runs: with a shape model and reuse on (a
  // campaign without reuse computes what the earlier ones did).
  if (data->chain.terrain != nullptr && reuse_topography) {
    os << " reuse_topography=1";
  }
  // Likewise: the runs' re-estimates by first-order sensitivities.
  if (LinearReestimation()) os << " reestimation=linear";
  return os.str();
}

namespace {

// What the runs share besides the data: built once per run function.
struct ImageRunShared {
  std::vector<NavEpoch> base_epochs;  // time and nominal attitude
  std::shared_ptr<const BodyEnvironmentTable> table;
  std::vector<Eigen::Vector3d> r_true_eclip_km;
  std::vector<Eigen::Vector3d> v_true_eclip_kms;
  std::vector<Eigen::Matrix3d> cam_from_eclip_true;
  Eigen::Vector3d moon0_eclip_km = Eigen::Vector3d::Zero();
  int rows_per_run = 0;
  // Per frame: the silhouette excess of the unperturbed re-estimation
  // (ImageCampaignSetup::reuse_topography), or null.
  std::vector<std::shared_ptr<const LimbExcessProfile>> topography_profiles;
  // ImageCampaignSetup::LinearReestimation, or null.
  std::unique_ptr<const ReestimationSensitivities> sensitivities;
};

}  // namespace

RunFunction MakeImageRunFunction(
    std::shared_ptr<const ImageCampaignSetup> setup, int threads) {
  setup->Check();
  const ImageCampaignData& data = *setup->data;
  auto shared = std::make_shared<ImageRunShared>();
  shared->base_epochs = BuildNavEpochs(data.frames, {});
  shared->table =
      BuildNavEnvironmentTable(shared->base_epochs, setup->filter, threads);
  const Eigen::Matrix3d& eclip_from_j2000 = EclipJ2000FromJ2000();
  const int n = static_cast<int>(data.frames.size());
  shared->r_true_eclip_km.resize(n);
  shared->v_true_eclip_kms.resize(n);
  shared->cam_from_eclip_true.resize(n);
  for (int k = 0; k < n; ++k) {
    const FrameTruth& t = data.truth[k];
    shared->r_true_eclip_km[k] = eclip_from_j2000 * t.r_sc_j2000_km;
    shared->v_true_eclip_kms[k] = eclip_from_j2000 * t.v_sc_j2000_kms;
    // Errors are reported in the TRUE camera frame.
    shared->cam_from_eclip_true[k] =
        t.cam_from_j2000.toRotationMatrix() * J2000FromEclipJ2000();
    if (!data.points_px[k].empty() || data.chain_status[k] != "missing") {
      ++shared->rows_per_run;
    }
  }
  shared->moon0_eclip_km =
      eclip_from_j2000 * data.truth.front().r_moon_j2000_km;
  shared->topography_profiles.resize(n);
  if (setup->reuse_topography && data.chain.terrain != nullptr) {
    // The frames as recorded (unperturbed camera and attitude).
    ParallelFor(n, threads, [&](int k) {
      if (data.points_px[k].empty()) return;
      ReestimateLimbFrame(data.points_px[k],
                          data.frames[k],
                          data.camera,
                          data.chain,
                          nullptr,
                          &shared->topography_profiles[k]);
    });
  }
  if (setup->LinearReestimation()) {
    shared->sensitivities = std::make_unique<const ReestimationSensitivities>(
        data, shared->topography_profiles, threads);
  }

  return [setup, shared](int run_index, const Perturbation& p) {
    const ImageCampaignData& d = *setup->data;
    const int num_frames = static_cast<int>(d.frames.size());
    const CameraModel camera = PerturbCamera(d.camera, p);
    const std::vector<FrameKnowledge> known = PerturbFrames(d.frames, p);
    std::vector<MeasurementRow> rows;
    rows.reserve(shared->rows_per_run);
    for (int k = 0; k < num_frames; ++k) {
      if (!d.points_px[k].empty()) {
        const ReestimationSensitivities* linear = shared->sensitivities.get();
        if (linear != nullptr && linear->Linear(k)) {
          rows.push_back(linear->Row(k, p));
        } else {
          rows.push_back(ReestimateLimbFrame(d.points_px[k],
                                             known[k],
                                             camera,
                                             d.chain,
                                             shared->topography_profiles[k]));
        }
        MeasurementRow& row = rows.back();
        if (setup->covariance_from_points && row.status == "ok") {
          // As ScaleByEstimatedSigma (filter/nav_input.h) for the run's own
          // re-estimate; a frame without a scatter estimate is not used.
          const double s = row.sigma_px_est;
          if (std::isfinite(s) && s > 0.0) {
            row.cov_km2 *= s * s;
          } else {
            row.status = "no_sigma_estimate";
          }
        }
        if (!setup->sources.image_noise && row.status == "ok") {
          row.moon_in_cam_km = d.truth[k].moon_in_cam_km;
        }
      } else if (d.chain_status[k] != "missing") {
        MeasurementRow row;
        row.frame = d.frames[k].frame;
        row.status = d.chain_status[k];
        rows.push_back(std::move(row));
      }
    }
    std::vector<NavEpoch> epochs = shared->base_epochs;
    for (int k = 0; k < num_frames; ++k) {
      epochs[k].cam_from_eclip = CamFromEclip(known[k]);
    }
    AttachMeasurements(rows, d.name + " re-estimated", &epochs);
    const NavInitialState init = DrawInitialState(shared->r_true_eclip_km[0],
                                                  shared->v_true_eclip_kms[0],
                                                  shared->moon0_eclip_km,
                                                  p,
                                                  setup->filter);
    const FilterRun run =
        RunNavFilter(epochs, init, setup->filter, shared->table);
    return EvaluateFilterRun(run_index,
                             run,
                             shared->r_true_eclip_km,
                             shared->v_true_eclip_kms,
                             shared->cam_from_eclip_true);
  };
}

// ---------------------------------------------------------------------------
// The command's campaign.

void ImageMonteCarloOptions::Check() const {
  input.Check();
  filter.Check();
  LIMBNAV_REQUIRE(runs >= 1, "montecarlo: runs = " << runs << " must be >= 1");
  LIMBNAV_REQUIRE(std::isfinite(edge_sigma_px),
                  "montecarlo: edge_sigma_px must be finite");
  LIMBNAV_REQUIRE(
      std::isfinite(window_start_h) && window_start_h >= 0.0,
      "montecarlo: window_start_h = " << window_start_h << " must be >= 0");
  LIMBNAV_REQUIRE(
      max_new_runs >= 0,
      "montecarlo: max_new_runs = " << max_new_runs << " must be >= 0");
  LIMBNAV_REQUIRE(covariance_from_points >= -1 && covariance_from_points <= 1,
                  "montecarlo: covariance_from_points = "
                      << covariance_from_points << " must be -1, 0 or 1");
  uncertainty.Check();
}

bool ImageMonteCarloOptions::CovarianceFromPoints() const {
  return covariance_from_points == 1 ||
         (covariance_from_points == -1 && input.config == "default");
}

fs::path ImageMonteCarloOptions::OutDir() const {
  if (!out_dir.empty()) return out_dir;
  std::string name = "mc";
  std::string off = sources.OffNames();
  if (!off.empty()) {
    std::replace(off.begin(), off.end(), ',', '-');
    name += "-no-" + off;
  }
  return input.ResultsDir() / name;
}

PreparedImageCampaign PrepareImageCampaign(
    const ImageMonteCarloOptions& options) {
  options.Check();
  auto data = std::make_shared<const ImageCampaignData>(
      LoadImageCampaignData(options.input));
  auto setup = std::make_shared<ImageCampaignSetup>();
  setup->data = data;
  setup->sources = options.sources;
  setup->covariance_from_points = options.CovarianceFromPoints();
  setup->reuse_topography = options.reuse_topography;
  setup->linear_reestimation = options.linear_reestimation;
  setup->filter = options.filter;
  // The attitude term of R: the calibration's attitude knowledge sigma.
  setup->filter.attitude_sigma_arcsec =
      data->calibration.uncertainty.attitude.TotalArcsec();
  setup->filter.edge_sigma_px =
      options.edge_sigma_px > 0.0
          ? options.edge_sigma_px
          : (setup->covariance_from_points
                 ? 1.0
                 : (options.input.Pipeline() == "overexposed" ? 50.0 : 1.0));
  PreparedImageCampaign out;
  out.setup = setup;
  CampaignOptions& c = out.campaign;
  c.out_dir = options.OutDir();
  c.runs = options.runs;
  c.seed = options.seed;
  c.threads = options.threads;
  UncertaintyModel model = options.uncertainty;
  if (options.uncertainty_from_calibration) {
    const CalibrationUncertainty& u = data->calibration.uncertainty;
    model.focal_length_px = u.focal_length_px;
    model.principal_point_px = u.principal_point_px;
    model.radial_distortion_fraction = u.distortion_fraction;
    model.misalignment_arcsec = u.misalignment_arcsec;
    model.attitude_knowledge_arcsec =
        data->calibration.source == "truth" ? u.attitude.TotalArcsec() : 0.0;
  }
  c.uncertainty = options.sources.Apply(model);
  std::string off = options.sources.OffNames();
  std::replace(off.begin(), off.end(), ',', '-');
  c.config = data->name + (off.empty() ? "" : "-no-" + off);
  c.fingerprint = setup->Describe();
  c.epochs = CampaignEpochsFromFrames(data->frames);
  c.window_start_h = options.window_start_h;
  c.progress = options.progress;
  c.max_new_runs = options.max_new_runs;
  out.run = MakeImageRunFunction(setup, options.threads);
  return out;
}

namespace {

Eigen::Vector3d WindowRms(const CampaignStatistics& stats,
                          const AxisStatistics EpochStatistics::*group,
                          double scale) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double count = 0.0;
  for (const EpochStatistics& e : stats.epochs) {
    if (e.t_s < stats.window_start_h * 3600.0 || e.runs == 0) continue;
    const AxisStatistics& a = e.*group;
    const double n = e.runs;
    sum += n * a.mean.cwiseAbs2() + (n - 1.0) * a.sigma.cwiseAbs2();
    count += n;
  }
  if (count == 0.0) return Eigen::Vector3d::Zero();
  return scale * (sum / count).cwiseSqrt();
}

}  // namespace

Eigen::Vector3d WindowRmsPositionCamKm(const CampaignStatistics& stats) {
  return WindowRms(stats, &EpochStatistics::pos_cam_km, 1.0);
}

Eigen::Vector3d WindowRmsVelocityCamMps(const CampaignStatistics& stats) {
  return WindowRms(stats, &EpochStatistics::vel_cam_kms, 1000.0);
}

std::string FormatImageCampaignSummary(const CampaignSummary& summary,
                                       const CampaignOptions& options) {
  std::ostringstream os;
  char line[512];
  if (!summary.complete) {
    std::snprintf(line,
                  sizeof(line),
                  "montecarlo %s: %d of %d runs done (%d computed now), "
                  "incomplete; run the command again to resume -> %s\n",
                  options.config.c_str(),
                  summary.runs_found + summary.runs_computed,
                  summary.runs_total,
                  summary.runs_computed,
                  options.out_dir.string().c_str());
    return line;
  }
  const CampaignStatistics& s = summary.statistics;
  // Why the first diverged run diverged (its run file keeps the message).
  std::string diverged;
  if (s.runs_diverged > 0 && !s.diverged_runs.empty()) {
    const int i = s.diverged_runs.front();
    const auto run = DeserializeRunResult(
        ReadFileToString(RunResultPath(options.out_dir, i)),
        Fnv1a64(options.FingerprintText()));
    if (run)
      diverged = "  run " + std::to_string(i) + ": " + run->message + "\n";
  }
  if (s.runs_used == 0) {
    std::snprintf(line,
                  sizeof(line),
                  "montecarlo %s: all %d runs diverged, no statistics -> %s\n",
                  options.config.c_str(),
                  s.runs,
                  (options.out_dir / "summary.json").string().c_str());
    return line + diverged;
  }
  std::snprintf(line,
                sizeof(line),
                "montecarlo %s: %d runs (%d used, %d diverged; %d found, %d "
                "computed) over t >= %.0f h (%d epochs):\n",
                options.config.c_str(),
                s.runs,
                s.runs_used,
                s.runs_diverged,
                summary.runs_found,
                summary.runs_computed,
                s.window_start_h,
                s.window_epochs);
  os << line;
  os << "  1 sigma, camera axes x y z: position "
     << Axes(s.position_1sigma_cam_km, "%.2f %.2f %.2f") << " km, velocity "
     << Axes(s.velocity_1sigma_cam_mps, "%.3f %.3f %.3f")
     << " m/s;\n  mean position error "
     << Axes(s.position_mean_error_cam_km, "%.2f %.2f %.2f")
     << " km; RMS error (all runs and epochs) position "
     << Axes(WindowRmsPositionCamKm(s), "%.2f %.2f %.2f") << " km, velocity "
     << Axes(WindowRmsVelocityCamMps(s), "%.3f %.3f %.3f") << " m/s;\n";
  std::snprintf(line,
                sizeof(line),
                "  ANEES %.3f (95%% region [%.3f, %.3f], %.0f%% of epochs "
                "inside), NIS %.3f ([%.3f, %.3f]): %s; ",
                s.anees,
                s.anees_bounds.x(),
                s.anees_bounds.y(),
                100.0 * s.anees_epochs_inside,
                s.nis_mean,
                s.nis_bounds.x(),
                s.nis_bounds.y(),
                s.consistent() ? "consistent" : "not consistent");
  os << line << "inside 3 sigma "
     << Axes(s.within_3sigma_fraction_cam, "%.3f %.3f %.3f");
  std::snprintf(line,
                sizeof(line),
                "; wall %.1f s -> %s\n",
                summary.wall_s,
                (options.out_dir / "summary.json").string().c_str());
  os << line << diverged;
  return os.str();
}

// ---------------------------------------------------------------------------
// Exposure sweep.

void ExposureSweepOptions::Check() const {
  ImageMonteCarloOptions c = campaign;
  c.input.images = "overexposed";
  c.input.pipeline.clear();
  c.input.results_dir.clear();
  c.Check();
  LIMBNAV_REQUIRE(!exposures_ms.empty(), "exposure sweep: no exposures given");
  std::set<std::string> names;
  for (double ms : exposures_ms) {
    LIMBNAV_REQUIRE(
        std::isfinite(ms) && ms > 0.0 && ms <= 10000.0,
        "exposure sweep: exposure " << ms << " ms is not in (0, 10000]");
    LIMBNAV_REQUIRE(names.insert(SweepSetName(ms)).second,
                    "exposure sweep: exposure " << ms << " ms given twice");
  }
}

namespace {

// Frames the sweep renders: those of images/overexposed, else all.
std::vector<int> SweepFrameIndices(const fs::path& dir,
                                   const std::vector<FrameKnowledge>& frames) {
  const fs::path reference = dir / "images" / "overexposed";
  std::vector<int> indices;
  for (int k = 0; k < static_cast<int>(frames.size()); ++k) {
    if (!fs::is_directory(reference) ||
        fs::exists(reference / FrameFileName(frames[k].frame, ".png"))) {
      indices.push_back(k);
    }
  }
  return indices;
}

bool SweepImagesComplete(const fs::path& set_dir,
                         const std::vector<FrameKnowledge>& frames,
                         const std::vector<int>& indices) {
  if (!fs::is_directory(set_dir)) return false;
  for (int k : indices) {
    if (!fs::exists(set_dir / FrameFileName(frames[k].frame, ".png")))
      return false;
  }
  return true;
}

bool ProcessComplete(const fs::path& results) {
  const fs::path measurements = results / "measurements.csv";
  if (!fs::exists(measurements)) return false;
  for (const LimbMeasurementRow& row : ReadLimbMeasurementsCsv(measurements)) {
    if (row.ok() &&
        !fs::exists(results / "limb_points" / FrameFileName(row.frame, ".csv")))
      return false;
  }
  return true;
}

// The process stage on a sweep set: images/<set> with the set's exposure
// (the sweep's own, as the STR's telemetry would give it).
void ProcessSweepSet(const fs::path& dir,
                     double exposure_ms,
                     const ImageMonteCarloOptions& campaign,
                     const fs::path& results) {
  ProcessOptions process;
  process.dataset_dir = dir;
  process.set = SweepSetName(exposure_ms);
  process.config = campaign.input.config;
  process.pipeline = "overexposed";
  process.calibration_file = campaign.input.calibration_file;
  process.exposure_s = 1e-3 * exposure_ms;
  process.out_dir = results;
  process.correct_topography = campaign.input.correct_topography;
  process.threads = campaign.threads;
  process.quiet = !campaign.progress;
  RunProcess(process);
}

void WriteSweepTables(const ExposureSweepOptions& options,
                      const ExposureSweepSummary& summary) {
  const ImageMonteCarloOptions& c = options.campaign;
  CsvWriter csv(summary.table_csv,
                {"exposure_ms",
                 "frames",
                 "frames_ok",
                 "runs",
                 "runs_used",
                 "runs_diverged",
                 "pos_1sigma_cam_x_km",
                 "pos_1sigma_cam_y_km",
                 "pos_1sigma_cam_z_km",
                 "vel_1sigma_cam_x_mps",
                 "vel_1sigma_cam_y_mps",
                 "vel_1sigma_cam_z_mps",
                 "pos_mean_err_cam_x_km",
                 "pos_mean_err_cam_y_km",
                 "pos_mean_err_cam_z_km",
                 "pos_rms_cam_x_km",
                 "pos_rms_cam_y_km",
                 "pos_rms_cam_z_km",
                 "vel_rms_cam_x_mps",
                 "vel_rms_cam_y_mps",
                 "vel_rms_cam_z_mps",
                 "anees",
                 "anees_lo",
                 "anees_hi",
                 "within_3sigma_cam_x",
                 "within_3sigma_cam_y",
                 "within_3sigma_cam_z"});
  std::ostringstream md;
  md << "# Exposure-time sweep, config " << c.input.config << "\n\n"
     << "Over-exposed pipeline on images/overexposed_<E>ms; per exposure a "
     << c.runs << "-run image-chain campaign (seed " << c.seed
     << ", window t >= " << FormatNumber(c.window_start_h, 1) << " h"
     << (summary.rows.front().covariance_from_points
             ? ", covariance from the points' scatter times " +
                   FormatNumber(summary.rows.front().edge_sigma_px, 1)
             : ", edge sigma " +
                   FormatNumber(summary.rows.front().edge_sigma_px, 1) + " px")
     << (c.sources.OffNames().empty()
             ? ""
             : ", sources off: " + c.sources.OffNames())
     << "). 1 sigma in camera axes x / y / z.\n\n"
     << "| exposure (ms) | frames ok | position 1 sigma (km) | velocity 1 "
        "sigma (m/s) | mean position error (km) | RMS position error (km) | "
        "ANEES [95% region] | inside 3 sigma |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ExposureSweepRow& r : summary.rows) {
    const CampaignStatistics& s = r.statistics;
    std::vector<std::string> cells = {FormatNumber(r.exposure_ms),
                                      std::to_string(r.frames),
                                      std::to_string(r.frames_ok),
                                      std::to_string(s.runs),
                                      std::to_string(s.runs_used),
                                      std::to_string(s.runs_diverged)};
    for (int i = 0; i < 3; ++i)
      cells.push_back(FormatNumber(s.position_1sigma_cam_km[i], 4));
    for (int i = 0; i < 3; ++i)
      cells.push_back(FormatNumber(s.velocity_1sigma_cam_mps[i], 5));
    for (int i = 0; i < 3; ++i)
      cells.push_back(FormatNumber(s.position_mean_error_cam_km[i], 4));
    const Eigen::Vector3d rms_pos = WindowRmsPositionCamKm(s);
    const Eigen::Vector3d rms_vel = WindowRmsVelocityCamMps(s);
    for (int i = 0; i < 3; ++i) cells.push_back(FormatNumber(rms_pos[i], 4));
    for (int i = 0; i < 3; ++i) cells.push_back(FormatNumber(rms_vel[i], 5));
    cells.push_back(FormatNumber(s.anees, 4));
    cells.push_back(FormatNumber(s.anees_bounds.x(), 4));
    cells.push_back(FormatNumber(s.anees_bounds.y(), 4));
    for (int i = 0; i < 3; ++i)
      cells.push_back(FormatNumber(s.within_3sigma_fraction_cam[i], 4));
    csv.AddRow(cells);
    char line[512];
    std::snprintf(line,
                  sizeof(line),
                  "| %s | %d / %d | %.1f / %.1f / %.1f | %.3f / %.3f / %.3f "
                  "| %.1f / %.1f / %.1f | %.1f / %.1f / %.1f | %.2f [%.2f, "
                  "%.2f] | %.3f / %.3f / %.3f |\n",
                  FormatNumber(r.exposure_ms).c_str(),
                  r.frames_ok,
                  r.frames,
                  s.position_1sigma_cam_km.x(),
                  s.position_1sigma_cam_km.y(),
                  s.position_1sigma_cam_km.z(),
                  s.velocity_1sigma_cam_mps.x(),
                  s.velocity_1sigma_cam_mps.y(),
                  s.velocity_1sigma_cam_mps.z(),
                  s.position_mean_error_cam_km.x(),
                  s.position_mean_error_cam_km.y(),
                  s.position_mean_error_cam_km.z(),
                  rms_pos.x(),
                  rms_pos.y(),
                  rms_pos.z(),
                  s.anees,
                  s.anees_bounds.x(),
                  s.anees_bounds.y(),
                  s.within_3sigma_fraction_cam.x(),
                  s.within_3sigma_fraction_cam.y(),
                  s.within_3sigma_fraction_cam.z());
    md << line;
  }
  csv.Commit();
  WriteFileAtomic(summary.table_md, md.str());
}

}  // namespace

ExposureSweepSummary RunExposureSweep(const ExposureSweepOptions& options) {
  options.Check();
  const ImageMonteCarloOptions& base = options.campaign;
  const fs::path dir = base.input.dataset_dir;
  const std::vector<FrameKnowledge> frames =
      ReadFrameKnowledge(dir / "frames.csv");
  const std::vector<int> indices = SweepFrameIndices(dir, frames);
  LIMBNAV_REQUIRE(!indices.empty(),
                  (dir / "frames.csv").string() << ": no frames to render");

  ExposureSweepSummary summary;
  summary.rows.resize(options.exposures_ms.size());

  // 1. Images: every missing exposure in one rendering pass (the sim API of
  // `limbnav simulate --exposure_sweep`: the same sets, the same noise
  // streams), in a staging directory moved into DIR/images when complete.
  std::vector<double> missing;
  for (std::size_t i = 0; i < options.exposures_ms.size(); ++i) {
    const double ms = options.exposures_ms[i];
    summary.rows[i].exposure_ms = ms;
    if (!SweepImagesComplete(
            dir / "images" / SweepSetName(ms), frames, indices)) {
      missing.push_back(ms);
      summary.rows[i].rendered = true;
    }
  }
  if (!missing.empty()) {
    LIMBNAV_REQUIRE(options.render != nullptr,
                    "exposure sweep: " << missing.size()
                                       << " image sets are missing and no "
                                          "renderer was given");
    const fs::path staging = dir / ".montecarlo-sweep-render";
    fs::remove_all(staging);
    options.render(missing, staging);
    for (double ms : missing) {
      const fs::path target = dir / "images" / SweepSetName(ms);
      fs::remove_all(target);
      fs::rename(staging / "images" / SweepSetName(ms), target);
    }
    fs::remove_all(staging);
  }

  // 2. Process stage and 3. campaign, per exposure.
  const std::function<CampaignSummary(const CampaignOptions&,
                                      const RunFunction&)>
      runner = options.runner ? options.runner : RunCampaign;
  for (ExposureSweepRow& row : summary.rows) {
    const std::string set = SweepSetName(row.exposure_ms);
    ImageMonteCarloOptions c = base;
    c.input.images = set;
    c.input.pipeline = "overexposed";
    c.input.results_dir = dir / "results" / (set + "-" + base.input.config);
    c.out_dir.clear();
    const fs::path results = c.input.ResultsDir();
    if (!ProcessComplete(results)) {
      ProcessSweepSet(dir, row.exposure_ms, c, results);
      row.processed = true;
    }
    for (const LimbMeasurementRow& m :
         ReadLimbMeasurementsCsv(results / "measurements.csv")) {
      ++row.frames;
      if (m.ok()) ++row.frames_ok;
    }
    const PreparedImageCampaign prepared = PrepareImageCampaign(c);
    row.covariance_from_points = prepared.setup->covariance_from_points;
    row.edge_sigma_px = prepared.setup->filter.edge_sigma_px;
    const CampaignSummary s = runner(prepared.campaign, prepared.run);
    if (options.on_campaign)
      options.on_campaign(row.exposure_ms, s, prepared.campaign);
    LIMBNAV_REQUIRE(s.complete,
                    prepared.campaign.out_dir.string()
                        << ": campaign incomplete ("
                        << s.runs_found + s.runs_computed << " of "
                        << s.runs_total << " runs)");
    row.statistics = s.statistics;
  }

  // 4. Tables.
  std::string suffix = base.sources.OffNames();
  std::replace(suffix.begin(), suffix.end(), ',', '-');
  const std::string stem = "exposure_sweep-" + base.input.config +
                           (suffix.empty() ? "" : "-no-" + suffix);
  summary.table_md = dir / "results" / (stem + ".md");
  summary.table_csv = dir / "results" / (stem + ".csv");
  WriteSweepTables(options, summary);
  return summary;
}

}  // namespace limbnav
