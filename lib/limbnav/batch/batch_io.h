// The batch's files: a dataset's frames.csv (knowledge columns only),
// limb_points/NNNN.csv and measurements.csv (for the points' correlation)
// in; batch.json, trajectory.csv, trajectory.oem, calibration.yaml and
// ceres_report.txt out (DESIGN.md "File contracts"; docs/batch.md).
//
// Input rules (limbnav::Error naming file and frame otherwise):
// - epochs: tdb_k = UtcIsoToTdbSeconds(epoch_utc of the first frame) + t_s_k
//   (the filter's rule, filter/nav_input.h);
// - a frame of frames.csv without a limb_points file is a frame without
//   points (the dynamics bridge it); a points file whose frame is not in
//   frames.csv is refused;
// - with a measurements.csv that has n_points and n_independent, the
//   frame's sigmas are inflated by sqrt(n_points / n_independent) (the
//   chain's count of independent clusters of correlated window points,
//   pipeline/limb_chain.h error_correlation_px);
// - with a measurements.csv that has moon_in_cam_{x,y,z}_km, each frame
//   carries the chain's estimate (BatchFrame::chain_moon_in_cam_km), and
//   every frame frames.csv's sun_in_cam, for corrections of the points
//   before the solve;
// - with terrain_offsets and a topography_excess_px column, each frame's
//   points get that known outward offset (the chain's mean terrain
//   silhouette excess along them; the limb_points files are written before
//   the topography correction, docs/process.md).
#ifndef LIMBNAV_BATCH_BATCH_IO_H_
#define LIMBNAV_BATCH_BATCH_IO_H_

#include <filesystem>
#include <string>
#include <vector>

#include "limbnav/astro/star_catalog.h"
#include "limbnav/batch/batch.h"
#include "limbnav/batch/star_measurement.h"
#include "limbnav/io/frames_csv.h"

namespace limbnav {

struct BatchInputSummary {
  int frames = 0;
  int frames_with_points = 0;
  int points = 0;
  int frames_inflated = 0;  // frames with sigma_inflation > 1
  int frames_offset = 0;    // frames with a terrain offset
  // measurements.csv had the chain's estimates (moon_in_cam_{x,y,z}_km).
  bool has_chain_estimates = false;
};

// measurements_csv may be empty (no inflation).
std::vector<BatchFrame> LoadBatchFrames(
    const std::filesystem::path& frames_csv,
    const std::filesystem::path& limb_points_dir,
    const std::filesystem::path& measurements_csv,
    BatchInputSummary* summary = nullptr,
    bool terrain_offsets = false);

// Star frames of a dataset for the batch (docs/batch.md, "Star frames"):
// star_frames.csv's knowledge columns, each frame's segments from
// segments_dir/NNNN.segments.csv, centroids and identification
// (star_measurement.h) with the calibration file's camera, mounting and
// detector bias, and the catalogue (propagated by the caller to the arc's
// epoch). A frame without a segments file is an error naming it.
struct StarInputSummary {
  int frames = 0;      // rows of star_frames.csv
  int centroids = 0;   // blobs found
  int identified = 0;  // stars identified (all frames)
};
std::vector<BatchStarFrame> LoadBatchStarFrames(
    const std::filesystem::path& star_frames_csv,
    const std::filesystem::path& segments_dir,
    const SensorCalibration& calibration,
    const StarCatalog& catalog,
    const StarIdentificationOptions& identification,
    StarInputSummary* summary = nullptr);

// What an evaluation against the truth adds to batch.json (filled by
// eval/batch_evaluation.h, never by the batch; has_truth false for
// recorded data).
struct BatchTruthReport {
  bool has_truth = false;
  // Per calibration entry of BatchResult::calibration (same order): the
  // true value (NaN where the truth does not define it).
  std::vector<double> calibration_truth;
  Eigen::Vector3d misalignment_initial_error_arcsec = Eigen::Vector3d::Zero();
  Eigen::Vector3d misalignment_error_arcsec = Eigen::Vector3d::Zero();
  // Rms over frames of the errors in the true camera frame.
  Eigen::Vector3d position_rms_cam_km = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_rms_cam_mps = Eigen::Vector3d::Zero();
  // Rms of the batch's own 1 sigma over the same frames, camera frame.
  Eigen::Vector3d position_sigma_rms_cam_km = Eigen::Vector3d::Zero();
  // Mean over frames of e^T P^-1 e (position, 3 dof).
  double position_nees = 0.0;
  // Principal-point / misalignment combination: the error of the
  // boresight direction (the pixel where the body frame's +Z... see
  // docs/batch.md) [arcsec], both cross-boresight axes.
  Eigen::Vector2d boresight_error_arcsec = Eigen::Vector2d::Zero();
  double roll_error_arcsec = 0.0;
};

// batch.json text.
std::string BatchJson(const BatchResult& result,
                      const BatchOptions& options,
                      const BatchTruthReport& truth);

// Writes DIR/batch.json, trajectory.csv, trajectory.oem, ceres_report.txt
// and, when write_calibration, calibration.yaml; every file atomically.
void WriteBatchOutputs(const std::filesystem::path& out_dir,
                       const BatchResult& result,
                       const BatchOptions& options,
                       const BatchTruthReport& truth,
                       const std::vector<FrameKnowledge>& frames,
                       bool write_calibration);

}  // namespace limbnav

#endif  // LIMBNAV_BATCH_BATCH_IO_H_
