#include "limbnav/filter/nav_input.h"

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "limbnav/astro/frames.h"
#include "limbnav/astro/time.h"
#include "limbnav/io/csv.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

std::string Num(double v) { return FormatNumber(v); }

}  // namespace

Eigen::Matrix3d CamFromEclip(const FrameKnowledge& frame) {
  return (frame.cam_from_body * frame.body_from_j2000)
             .normalized()
             .toRotationMatrix() *
         J2000FromEclipJ2000();
}

std::vector<NavEpoch> BuildNavEpochs(
    const std::vector<FrameKnowledge>& frames,
    const std::vector<MeasurementRow>& measurements,
    const std::string& source) {
  LIMBNAV_REQUIRE(!frames.empty(), "filter input: no frames");
  std::vector<NavEpoch> epochs;
  epochs.reserve(frames.size());
  const double tdb0 = UtcIsoToTdbSeconds(frames.front().epoch_utc);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const FrameKnowledge& f = frames[k];
    LIMBNAV_REQUIRE(std::isfinite(f.t_s),
                    "frames: frame " << f.frame << ": t_s is not finite");
    if (k > 0) {
      LIMBNAV_REQUIRE(f.frame > frames[k - 1].frame,
                      "frames: frame " << f.frame << " follows frame "
                                       << frames[k - 1].frame
                                       << " (duplicate or unsorted frames)");
      LIMBNAV_REQUIRE(f.t_s > frames[k - 1].t_s,
                      "frames: frame " << f.frame << " t_s = " << f.t_s
                                       << " is not after frame "
                                       << frames[k - 1].frame
                                       << " (t_s = " << frames[k - 1].t_s
                                       << "): duplicate or unsorted epochs");
    }
    NavEpoch e;
    e.frame = f.frame;
    e.t_s = f.t_s;
    e.tdb_s = tdb0 + f.t_s;
    e.epoch_utc = f.epoch_utc;
    const double tdb_from_utc = UtcIsoToTdbSeconds(f.epoch_utc);
    LIMBNAV_REQUIRE(std::abs(tdb_from_utc - e.tdb_s) < 5e-3,
                    "frames: frame " << f.frame << ": epoch_utc " << f.epoch_utc
                                     << " disagrees with t_s = " << f.t_s
                                     << " by " << tdb_from_utc - e.tdb_s
                                     << " s");
    e.cam_from_eclip = CamFromEclip(f);
    epochs.push_back(e);
  }
  AttachMeasurements(measurements, source, &epochs);
  return epochs;
}

void AttachMeasurements(const std::vector<MeasurementRow>& measurements,
                        const std::string& source,
                        std::vector<NavEpoch>* epochs_out) {
  std::vector<NavEpoch>& epochs = *epochs_out;
  std::map<int, int> index_of_frame;
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    NavEpoch& e = epochs[k];
    index_of_frame[e.frame] = static_cast<int>(k);
    e.has_measurement = false;
    e.measurement_status = "missing";
    e.moon_in_cam_km.setZero();
    e.moon_cov_km2.setIdentity();
    e.limb_radius_px = std::numeric_limits<double>::quiet_NaN();
  }
  int previous_frame = 0;
  bool first_row = true;
  for (const MeasurementRow& m : measurements) {
    const std::string where =
        m.line > 0 ? source + ":" + std::to_string(m.line) : source;
    LIMBNAV_REQUIRE(first_row || m.frame > previous_frame,
                    where << ": frame " << m.frame << " after frame "
                          << previous_frame
                          << " (duplicate or unsorted measurements)");
    previous_frame = m.frame;
    first_row = false;
    const auto it = index_of_frame.find(m.frame);
    LIMBNAV_REQUIRE(it != index_of_frame.end(),
                    where << ": frame " << m.frame << " is not in frames.csv");
    NavEpoch& e = epochs[it->second];
    e.measurement_status = m.status;
    if (m.status == "ok") {
      LIMBNAV_REQUIRE(
          m.moon_in_cam_km.allFinite() && m.cov_km2.allFinite(),
          where << ": frame " << m.frame << " has status ok but NaN values");
      e.has_measurement = true;
      e.moon_in_cam_km = m.moon_in_cam_km;
      e.moon_cov_km2 = m.cov_km2;
      e.limb_radius_px = m.radius_px;
    }
  }
}

void WriteEkfCsv(const std::filesystem::path& path,
                 const std::vector<NavEpoch>& epochs,
                 const FilterRun& run) {
  LIMBNAV_REQUIRE(epochs.size() == run.epochs.size(),
                  "ekf.csv: " << epochs.size() << " epochs but "
                              << run.epochs.size() << " estimates");
  const char* ax[3] = {"x", "y", "z"};
  std::vector<std::string> columns = {"frame",
                                      "t_s",
                                      "epoch_utc",
                                      "status",
                                      "measurement_status",
                                      "gated",
                                      "nis"};
  for (const char* a : ax)
    columns.push_back(std::string("innovation_") + a + "_km");
  auto add3 = [&](const std::string& prefix, const std::string& suffix) {
    for (const char* a : ax) columns.push_back(prefix + a + suffix);
  };
  add3("r_sc_j2000_", "_km");
  add3("v_sc_j2000_", "_kms");
  add3("a_r_j2000_", "_kms2");
  add3("b_cam_", "_km");
  add3("sigma_r_j2000_", "_km");
  add3("sigma_v_j2000_", "_kms");
  add3("sigma_a_r_j2000_", "_kms2");
  add3("sigma_b_cam_", "_km");
  const char* rv[6] = {"rx", "ry", "rz", "vx", "vy", "vz"};
  for (int i = 0; i < 6; ++i) {
    for (int j = i; j < 6; ++j) {
      columns.push_back(std::string("cov_j2000_") + rv[i] + "_" + rv[j]);
    }
  }
  // The estimated radius bias (FilterOptions::estimate_radius_bias) adds
  // two columns at the end; without it the file is as before.
  bool has_radius_bias = false;
  for (const NavEpochEstimate& est : run.epochs) {
    has_radius_bias = has_radius_bias || std::isfinite(est.radius_bias_px);
  }
  if (has_radius_bias) {
    columns.push_back("radius_bias_px");
    columns.push_back("sigma_radius_bias_px");
  }
  CsvWriter writer(path, columns);
  const Eigen::Matrix3d& M = J2000FromEclipJ2000();
  Eigen::Matrix<double, 12, 12> T = Eigen::Matrix<double, 12, 12>::Identity();
  T.block<3, 3>(kNavPos, kNavPos) = M;
  T.block<3, 3>(kNavVel, kNavVel) = M;
  T.block<3, 3>(kNavAcc, kNavAcc) = M;
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    const NavEpoch& e = epochs[k];
    const NavEpochEstimate& est = run.epochs[k];
    std::vector<std::string> cells = {std::to_string(e.frame),
                                      Num(e.t_s),
                                      e.epoch_utc,
                                      NavEpochStatusName(est.status),
                                      e.measurement_status,
                                      est.gated() ? "1" : "0"};
    const bool has_innovation = std::isfinite(est.nis);
    cells.push_back(has_innovation ? Num(est.nis) : "");
    for (int i = 0; i < 3; ++i) {
      cells.push_back(has_innovation ? Num(est.innovation_km[i]) : "");
    }
    if (est.has_estimate()) {
      const NavVector x = T * est.x;
      const NavMatrix P = T * est.P * T.transpose();
      for (int i = 0; i < 12; ++i) cells.push_back(Num(x[i]));
      for (int i = 0; i < 12; ++i) cells.push_back(Num(std::sqrt(P(i, i))));
      for (int i = 0; i < 6; ++i) {
        for (int j = i; j < 6; ++j) cells.push_back(Num(P(i, j)));
      }
      if (has_radius_bias) {
        cells.push_back(Num(est.radius_bias_px));
        cells.push_back(Num(est.radius_bias_sigma_px));
      }
    } else {
      cells.resize(columns.size(), "");
    }
    writer.AddRow(cells);
  }
  writer.Commit();
}

void ScaleByEstimatedSigma(const std::string& source,
                           std::vector<MeasurementRow>* rows) {
  for (MeasurementRow& m : *rows) {
    if (m.status != "ok") continue;
    LIMBNAV_REQUIRE(std::isfinite(m.sigma_px_est) && m.sigma_px_est > 0.0,
                    source << ":" << m.line << ": frame " << m.frame
                           << ": sigma_px_est is missing or not positive, "
                              "so the covariance cannot be scaled by the "
                              "points' own scatter (give an edge sigma "
                              "instead)");
    m.cov_km2 *= m.sigma_px_est * m.sigma_px_est;
  }
}

void FilterFilesOptions::Check() const {
  LIMBNAV_REQUIRE(!frames_csv.empty(), "filter: frames_csv is not set");
  LIMBNAV_REQUIRE(!measurements_csv.empty(),
                  "filter: measurements_csv is not set");
  LIMBNAV_REQUIRE(!ekf_csv.empty(), "filter: ekf_csv is not set");
  filter.Check();
}

FilterFilesSummary RunFilterFiles(const FilterFilesOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  std::vector<FrameKnowledge> frames = ReadFrameKnowledge(options.frames_csv);
  if (options.cam_from_body) {
    for (FrameKnowledge& f : frames) f.cam_from_body = *options.cam_from_body;
  }
  std::vector<MeasurementRow> rows =
      ReadMeasurementsCsv(options.measurements_csv);
  if (options.covariance_from_points) {
    ScaleByEstimatedSigma(options.measurements_csv.string(), &rows);
  }
  const std::vector<NavEpoch> epochs =
      BuildNavEpochs(frames, rows, options.measurements_csv.string());
  std::optional<Eigen::Vector3d> v_guess;
  if (options.initial_velocity_j2000_kms) {
    v_guess = EclipJ2000FromJ2000() * *options.initial_velocity_j2000_kms;
  }
  const NavInitialState init =
      InitialStateFromFirstMeasurement(epochs, options.filter, v_guess);
  const auto table =
      BuildNavEnvironmentTable(epochs, options.filter, options.threads);
  const FilterRun run = RunNavFilter(epochs, init, options.filter, table);
  WriteEkfCsv(options.ekf_csv, epochs, run);

  FilterFilesSummary s;
  s.status = run.status;
  s.message = run.message;
  s.epochs = static_cast<int>(epochs.size());
  for (const NavEpoch& e : epochs) s.measurements += e.has_measurement ? 1 : 0;
  s.updates = run.num_updates;
  s.gated = run.num_gated;
  s.epochs_in = epochs;
  s.run = run;
  s.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return s;
}

void ApplyCalibration(const SensorCalibration& calibration,
                      FilterFilesOptions* options) {
  options->cam_from_body = calibration.cam_from_body;
  options->filter.attitude_sigma_arcsec =
      calibration.uncertainty.attitude.TotalArcsec();
}

}  // namespace limbnav
