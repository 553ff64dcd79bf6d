// The Monte Carlo campaign of the image chain (`limbnav montecarlo`,
// DESIGN.md "Data flow": DIR/results/<set>-<config>/limb_points ->
// .../mc/summary.json, epochs.csv), the study's 500-run campaign (Balossi
// et al., sec. 5, Table 1).
//
// What is shared by all runs (ImageCampaignData, built once, read-only):
// frames.csv with its truth columns, the scenario's camera (the true one),
// the limb points of every frame the process stage solved (distorted
// pixels, limb_points/NNNN.csv), the chain options of the results'
// configuration and pipeline, the filter's epochs (time, nominal attitude)
// and its ephemeris table, and the truth vectors of EvaluateFilterRun.
//
// Run i, with p = DrawPerturbation(Table 1, seed, i) (filter/uncertainty.h):
//   1. camera'  = PerturbCamera(true camera, p)   (focal, centre, k1..k3);
//   2. frames'  = PerturbFrames(frames, p)        (attitude knowledge per
//                 frame, one STR misalignment per run);
//   3. for every frame with limb points, in frame order, on the calling
//      thread (to first order in the camera errors by default, see
//      ReestimationSensitivities below): ReestimateLimbFrame(points, frame', camera', chain) — the
//      points are undistorted again with camera' and Christian-Robinson
//      gives moon_in_cam and its covariance for 1 px (pipeline/limb_chain.h
//      EstimateFromLimbPoints, with the topography correction of the
//      default chain oriented by the attitude knowledge of frames', as the
//      process stage does);
//   4. the filter's epochs take the attitude of frames' and the new
//      measurements, with the covariance as `limbnav filter` takes it: for
//      the default config the re-estimate's covariance (1 px) times its own
//      sigma_px_est^2 (the points' scatter, ScaleByEstimatedSigma), for the
//      paper config the study's fixed edge sigma (1 px nominal, 50 px
//      over-exposed); edge_sigma_px is the factor on either;
//   5. the initial state is drawn around the truth at the first frame with
//      p's Table 1 fractions (DrawInitialState; the only place the filter
//      sees the truth, as in the study), and the EKF runs (RunNavFilter);
//   6. EvaluateFilterRun: errors in the TRUE camera frame and in J2000.
// A run depends on (seed, i) only: the campaign's files are the same bytes
// with any number of threads or MPI processes (mc/campaign.h).
//
// Not redone per run: the limb extraction itself (segments, windows,
// over-exposure spread correction). The points are those of the process
// stage, which used the true camera; the spread model's dependence on the
// focal length (pixel solid angle) and the principal point (ghost) is left
// at the true camera's.
//
// Error-budget switches (ImageErrorSources): each Table 1 source can be
// switched off, which sets its sigma to 0 in the uncertainty model. Every
// group of draws has its own stream, so the sources left on get exactly the
// draws of the full campaign (same seed): the difference between two
// campaigns is that source's contribution.
//   attitude       attitude_knowledge_arcsec = 0 (truth attitude per frame);
//   misalignment   misalignment_arcsec = 0 (true STR mounting);
//   focal          focal_length_px = 0;
//   centre         principal_point_px = 0;
//   distortion     radial_distortion_fraction = 0;
//   initial_state  initial_position_fraction = initial_velocity_fraction
//                  = 0 (the filter starts at the truth, P0 unchanged);
//   image_noise    every re-estimated measurement is replaced by the true
//                  moon_in_cam of frames.csv, keeping its status and its
//                  covariance: the limb chain's own errors (circle-fit and
//                  topography biases, edge noise, and with them the camera
//                  errors, which act only through the chain) are removed,
//                  which isolates the navigation errors of attitude,
//                  mounting and the filter.
// The filter's own model (R, P0, process noise) is never changed: a source
// switched off is removed from the world, not from the filter's beliefs.
// image_noise off reads truth for the measurements: a diagnostic switch for
// error budgets only (DESIGN.md "Conventions": truth for statistics).
#ifndef LIMBNAV_MC_IMAGE_CAMPAIGN_H_
#define LIMBNAV_MC_IMAGE_CAMPAIGN_H_

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "limbnav/camera/camera_model.h"
#include "limbnav/filter/ekf.h"
#include "limbnav/filter/nav_input.h"
#include "limbnav/filter/uncertainty.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/mc/campaign.h"
#include "limbnav/pipeline/limb_chain.h"

namespace limbnav {

// Which error sources act in the runs (all by default). See the header
// comment for what each switch does.
struct ImageErrorSources {
  bool attitude = true;         // attitude knowledge, per frame
  bool misalignment = true;     // STR misalignment, per run
  bool focal_length = true;     // focal length calibration
  bool principal_point = true;  // optical centre calibration
  bool distortion = true;       // radial distortion coefficients
  bool initial_state = true;    // initial position and velocity
  bool image_noise = true;      // the limb chain's measurement errors

  // The sources named in `names` (comma separated: attitude, misalignment,
  // focal, centre, distortion, initial_state, image_noise; also focal_length,
  // center, principal_point, initial) switched off. Throws limbnav::Error
  // naming an unknown or empty name.
  static ImageErrorSources WithOff(const std::string& names);
  // The canonical comma-separated names of the sources off ("" if none).
  std::string OffNames() const;
  // The model with the sigmas of the sources off set to 0.
  UncertaintyModel Apply(const UncertaintyModel& model) const;
};

// Where the campaign's inputs are.
struct ImageCampaignInput {
  std::filesystem::path dataset_dir;  // DIR (frames.csv, scenario.yaml)
  // The image set of the results: nominal, overexposed, or a sweep set
  // (overexposed_<E>ms, sim/imaging.h SweepSetName).
  std::string images = "nominal";
  std::string config = "default";  // paper | default
  // Chain pipeline: "" = the set's (nominal -> nominal, any other set ->
  // overexposed, segments only); or nominal | overexposed.
  std::string pipeline;
  // Results directory; empty = DIR/results/<images>-<config>.
  std::filesystem::path results_dir;
  // The calibration file the runs draw around; empty = DIR/calibration.yaml.
  std::filesystem::path calibration_file;
  // Limb topography correction of the re-estimate (pipeline/process.h
  // ProcessOptions::correct_topography): -1 the config's, 0 off, 1 on.
  int correct_topography = -1;

  // Throws limbnav::Error naming the bad field.
  void Check() const;
  std::filesystem::path ResultsDir() const;
  std::string Pipeline() const;
};

// Everything the runs share, read from the files once.
struct ImageCampaignData {
  // frames.csv: the knowledge columns (with the calibration's mounting),
  // and the truth columns (required: statistics only).
  std::vector<FrameKnowledge> frames;
  std::vector<FrameTruth> truth;
  // The calibration file's (the navigator's knowledge, e.g. the pre-flight
  // calibration); every run draws its knowledge around it.
  SensorCalibration calibration;
  CameraModel camera;      // calibration.camera
  LimbChainOptions chain;  // the results' config and pipeline
  // Per frame of `frames`: the status of measurements.csv ("missing" when
  // the frame has no row) and, for the ok frames, their limb points
  // (distorted pixels; empty otherwise).
  std::vector<std::string> chain_status;
  std::vector<std::vector<Eigen::Vector2d>> points_px;
  int frames_with_points = 0;
  // "<images>-<config>" and a hash of the inputs (frames, camera, points)
  // for the campaign fingerprint.
  std::string name;
  uint64_t content_hash = 0;
};

// Reads DIR/frames.csv, the calibration file, <results>/measurements.csv
// and <results>/limb_points/NNNN.csv. Throws limbnav::Error naming the path:
// a missing limb_points directory or measurements.csv (run `limbnav
// process` first), a missing points file of an ok frame, frames without
// truth columns (a campaign needs the truth for its statistics).
ImageCampaignData LoadImageCampaignData(const ImageCampaignInput& input);

// The per-frame re-estimation of a run, the one place where the image
// chain is called: EstimateFromLimbPoints(points_px, camera, chain,
// LimbFrameGeometryOf(known_frame)) (pipeline/limb_chain.h). `known_frame`
// is the frame as the run knows it (perturbed attitude knowledge and
// mounting), which orients the topography correction. Returns the
// measurement row (status, moon_in_cam_km, cov_km2 for 1 px,
// sigma_px_est, counters).
// topography_profile, when set, is the frame's silhouette excess found by
// an earlier estimate from the same points (interpolated instead of
// searched, pipeline/limb_topography.h); searched_profile, when set,
// receives the excess this call searched.
MeasurementRow ReestimateLimbFrame(
    const std::vector<Eigen::Vector2d>& points_px,
    const FrameKnowledge& known_frame,
    const CameraModel& camera,
    const LimbChainOptions& chain,
    std::shared_ptr<const LimbExcessProfile> topography_profile = nullptr,
    std::shared_ptr<const LimbExcessProfile>* searched_profile = nullptr);

// First-order sensitivities of every frame's re-estimate to the run's
// camera errors, the linearised form of step 3 of the header comment.
// What a run changes in a re-estimate: with the topography profile reused
// (or no shape model) the re-estimate of frame k depends on the run only
// through the six camera errors x = (focal length [px], principal point
// u, v [px], relative errors of k1, k2, k3) of PerturbCamera, since the
// interpolated silhouette excess does not depend on the attitude. Each
// output y (moon_in_cam_km, the six terms of cov_km2, sigma_px_est, the
// circle's centre and radius) is then
//   y(x) = y(0) + J x + O(|x|^2),
// with J the central difference (y(+h_i e_i) - y(-h_i e_i)) / (2 h_i) of
// full re-estimations at h = Table 1's 1 sigma (1 px, 0.5 px, 0.1 %); its
// own error is O(h^2) of the third derivative. A frame is linear only when
// the unperturbed and all twelve perturbed re-estimates are "ok" with the
// same number of points and of independent clusters (LimbChainOptions::
// error_correlation_px); any other frame is re-estimated in full in every
// run. docs/mc.md states the difference from full re-estimation measured
// on the default dataset (bench/mc_bench --compare_reestimation).
class ReestimationSensitivities {
 public:
  static constexpr int kParams = 6;
  static constexpr int kOutputs = 13;
  using Params = Eigen::Matrix<double, kParams, 1>;
  using Outputs = Eigen::Matrix<double, kOutputs, 1>;

  // Re-estimates every frame with points 13 times (on `threads` threads).
  // profiles: per frame, the silhouette profile the runs reuse, or null
  // (size of data.frames, or empty for none).
  ReestimationSensitivities(
      const ImageCampaignData& data,
      const std::vector<std::shared_ptr<const LimbExcessProfile>>& profiles,
      int threads);

  // The camera errors of a perturbation.
  static Params CameraErrors(const Perturbation& p);
  // The perturbation with only those camera errors.
  static Perturbation WithCameraErrors(const Params& x);

  // Whether frame k (index into data.frames) has a linear model.
  bool Linear(int k) const { return frames_[k].linear; }
  int linear_frames() const { return linear_frames_; }
  // The unperturbed re-estimate of a linear frame with y(0) + J x.
  MeasurementRow Row(int k, const Perturbation& p) const;
  // The Jacobian of frame k (rows: the outputs above, in that order).
  const Eigen::Matrix<double, kOutputs, kParams>& Jacobian(int k) const {
    return frames_[k].jacobian;
  }

 private:
  struct Frame {
    bool linear = false;
    MeasurementRow base;
    Outputs y0 = Outputs::Zero();
    Eigen::Matrix<double, kOutputs, kParams> jacobian =
        Eigen::Matrix<double, kOutputs, kParams>::Zero();
  };
  std::vector<Frame> frames_;
  int linear_frames_ = 0;
};

struct ImageCampaignSetup {
  std::shared_ptr<const ImageCampaignData> data;
  FilterOptions filter;       // edge_sigma_px set for the image set
  ImageErrorSources sources;  // only image_noise is read by the runs (the
                              // others act through the uncertainty model)
  // Scale each re-estimated covariance by its sigma_px_est^2 (see step 4).
  bool covariance_from_points = false;
  // Search each frame's silhouette once, with the unperturbed camera and
  // attitude, and interpolate it in every run (LimbExcessProfile) instead
  // of searching again per run.
  bool reuse_topography = true;
  // Re-estimate each run's frames by the first-order sensitivities of
  // ReestimationSensitivities (built once) instead of in full. Used only
  // where it is valid: with reuse_topography or without a shape model.
  bool linear_reestimation = true;

  // Whether the runs use ReestimationSensitivities.
  bool LinearReestimation() const;
  // Throws limbnav::Error naming the field.
  void Check() const;
  // For CampaignOptions::fingerprint.
  std::string Describe() const;
};

// The RunFunction of the header comment. Builds the shared epochs and the
// ephemeris table (on `threads` threads) once.
RunFunction MakeImageRunFunction(
    std::shared_ptr<const ImageCampaignSetup> setup, int threads = 1);

// The `limbnav montecarlo` campaign on one results directory.
struct ImageMonteCarloOptions {
  ImageCampaignInput input;
  // DIR2; empty = <results>/mc, or <results>/mc-no-<source>-<source>...
  // when sources are switched off.
  std::filesystem::path out_dir;
  int runs = 500;
  uint64_t seed = 1;
  int threads = 0;  // <= 0: all hardware threads
  // Measurement covariance from the points' own scatter (step 4): -1 auto
  // (yes for config default, no for paper, as `limbnav filter`), 0 no,
  // 1 yes.
  int covariance_from_points = -1;
  // Factor of the filter's covariance [px]; <= 0: 1 with
  // covariance_from_points, else 1 for the nominal pipeline and 50 for the
  // over-exposed one (the study's values, as `limbnav filter`).
  double edge_sigma_px = 0.0;
  ImageErrorSources sources;
  // The knowledge draws of the runs (before the switches). With
  // uncertainty_from_calibration (the default), its camera, mounting and
  // attitude entries are replaced by the calibration file's stated
  // uncertainty: each run draws its camera and mounting around the file's;
  // attitude draws around frames.csv's knowledge only when the file is the
  // truth (an ideal-world dataset), since a realistic dataset's attitude
  // knowledge already carries its errors. The initial-state fractions are
  // the study's Table 1.
  UncertaintyModel uncertainty;
  bool uncertainty_from_calibration = true;
  bool reuse_topography = true;  // ImageCampaignSetup::reuse_topography
  // ImageCampaignSetup::linear_reestimation
  bool linear_reestimation = true;
  // The filter's tuning (process noise, gate, ...); edge_sigma_px is set
  // from the field above.
  FilterOptions filter;
  double window_start_h = 12.0;
  bool progress = true;
  int max_new_runs = 0;  // see CampaignOptions

  // Throws limbnav::Error naming the field.
  void Check() const;
  std::filesystem::path OutDir() const;
  bool CovarianceFromPoints() const;
};

// The campaign options and the run function, ready for RunCampaign or
// RunCampaignMpi.
struct PreparedImageCampaign {
  CampaignOptions campaign;
  RunFunction run;
  std::shared_ptr<const ImageCampaignSetup> setup;
};
PreparedImageCampaign PrepareImageCampaign(
    const ImageMonteCarloOptions& options);

// Total RMS error per camera axis over the statistics window, pooled over
// all (run, epoch) pairs: sqrt(sum_k [N_k m_k^2 + (N_k - 1) s_k^2] /
// sum_k N_k) from the per-epoch mean m_k and 1 sigma s_k of the N_k runs.
// Unlike the 1 sigma across runs it includes the error common to all runs
// (the image chain's error on the one set of images). Position [km],
// velocity [m/s]; zero when no run has an estimate.
Eigen::Vector3d WindowRmsPositionCamKm(const CampaignStatistics& stats);
Eigen::Vector3d WindowRmsVelocityCamMps(const CampaignStatistics& stats);

// A paragraph for the CLI: runs used, 1 sigma in camera axes (position km,
// velocity m/s), the mean position error (the chain's systematic part,
// common to all runs), the total RMS error, ANEES and its region, fraction
// inside 3 sigma, wall time.
std::string FormatImageCampaignSummary(const CampaignSummary& summary,
                                       const CampaignOptions& options);

// The exposure-time sweep: for each exposure E [ms], the over-exposed set
// images/overexposed_<E>ms (rendered with the sim API of `limbnav simulate
// --exposure_sweep` when missing), the process stage with the over-exposed
// pipeline into results/overexposed_<E>ms-<config>/, a campaign into its
// mc/, then results/exposure_sweep-<config>.{md,csv}. Stages whose
// complete outputs exist are skipped (images: a PNG per frame of
// images/overexposed; process: measurements.csv and the limb points of
// every ok row; campaign: resumed).
struct ExposureSweepOptions {
  // Campaign settings; input.dataset_dir and input.config are used,
  // input.images / pipeline / results_dir and out_dir are set per exposure.
  ImageMonteCarloOptions campaign;
  std::vector<double> exposures_ms;
  // Renders the missing sweep sets (exposures [ms]) of the dataset into
  // staging/images/overexposed_<E>ms/ (the simulator's job: the caller
  // supplies it, e.g. apps/montecarlo.cc with sim's RenderDatasetImages).
  // Required when a set is missing.
  std::function<void(const std::vector<double>& exposures_ms,
                     const std::filesystem::path& staging)>
      render;
  // Runs a campaign (RunCampaign by default; e.g. RunCampaignMpi).
  std::function<CampaignSummary(const CampaignOptions&, const RunFunction&)>
      runner;
  // Called after each exposure's campaign (e.g. to print it).
  std::function<void(
      double exposure_ms, const CampaignSummary&, const CampaignOptions&)>
      on_campaign;

  // Throws limbnav::Error naming the field.
  void Check() const;
};

struct ExposureSweepRow {
  double exposure_ms = 0.0;
  int frames = 0;          // rows of measurements.csv
  int frames_ok = 0;       // ok rows
  bool rendered = false;   // images rendered by this call
  bool processed = false;  // process stage run by this call
  // The measurement covariance of the campaign (ImageMonteCarloOptions).
  bool covariance_from_points = false;
  double edge_sigma_px = 0.0;
  CampaignStatistics statistics;
};

struct ExposureSweepSummary {
  std::vector<ExposureSweepRow> rows;
  std::filesystem::path table_md;
  std::filesystem::path table_csv;
};

ExposureSweepSummary RunExposureSweep(const ExposureSweepOptions& options);

}  // namespace limbnav

#endif  // LIMBNAV_MC_IMAGE_CAMPAIGN_H_
