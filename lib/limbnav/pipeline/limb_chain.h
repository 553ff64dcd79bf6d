// The limb chain of one frame: from the STR's outputs (or an image, read
// out as the STR would) to the Moon's position in the camera frame with its
// covariance (DESIGN.md "Data flow", the `process` stage; the reference
// study's chain, Balossi et al.).
//
//   1. Light direction alpha_sun from sun_in_cam (attitude knowledge) along
//      the boresight (ip/light.h), used to scan the segments;
//   2. segments (ExtractSegments on the image with the STR's options, or a
//      recorded SegmentSet) -> segments cycle -> coarse circle and
//      pixel-level edge points (ip/segments_cycle.h);
//   3. alpha_sun again, at the coarse circle's line of sight
//      (ComputeLightDirectionAtPixel); the segments cycle is re-run if the
//      scan direction changed or alpha moved by more than realpha_deg (not
//      in the paper configuration: light_at_coarse_los);
//   4a. nominal pipeline: windows placed on the coarse limb
//      (PlaceLimbWindows), read out of the image (ExtractWindows, as the STR
//      would) or taken from a recorded readout, windows cycle -> subpixel
//      points (ip/windows_cycle.h);
//   4b. over-exposed pipeline: the segment points, optionally moved onto the
//      limb by the over-exposure spread model (overexposure_correction.h);
//   5. the points (distorted pixels) are undistorted with the camera the
//      chain is given (CameraModel::PixelToRay) and Christian-Robinson gives
//      moon_in_cam and its first-order covariance (opnav/christian_robinson.h)
//      for points of 1 px noise across the limb (the filter scales it);
//      sigma_px_est, the rms distance of the points from the fitted limb,
//      is reported beside it (and drives the bias-compensated solver);
//   6. the study's baseline: range and direction from a circle fitted to the
//      undistorted points (opnav/circle_baseline.h).
// Nothing here reads truth. Per-frame failures are statuses with a reason.
#ifndef LIMBNAV_PIPELINE_LIMB_CHAIN_H_
#define LIMBNAV_PIPELINE_LIMB_CHAIN_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "limbnav/camera/camera_model.h"
#include "limbnav/camera/limb.h"
#include "limbnav/io/calibration.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/ip/limb_options.h"
#include "limbnav/opnav/christian_robinson.h"
#include "limbnav/pipeline/limb_profile.h"
#include "limbnav/pipeline/limb_topography.h"
#include "limbnav/pipeline/overexposure_correction.h"
#include "limbnav/str/segments.h"
#include "limbnav/str/str_types.h"
#include "limbnav/str/windows.h"

namespace limbnav {

// Checks of a finished estimate: a frame failing one gets the status
// "inconsistent_limb" and no measurement. 0 disables a check.
struct LimbQualityOptions {
  // Smallest half-arc the points must span about the fitted centre [deg]
  // (a short arc leaves the range to the noise, and on over-exposed images
  // it is usually a ghost's or the terminator's edge).
  double min_arc_half_deg = 0.0;
  // Largest rms scatter of the points about the fitted limb [px].
  double max_sigma_px = 0.0;
  // Smallest fraction of the bright core's pixels (from the segments, in
  // both pipelines) inside the fitted limb widened by 2 |mean spread shift| +
  // core_margin_px (the Moon's core and halo are inside its own limb; a
  // ghost's circle leaves them out). The core: the runs whose mean value
  // is at least core_run_fraction of the brightest run's (when the
  // segments carry sums).
  double min_core_inside = 0.0;
  double core_margin_px = 5.0;
  double core_run_fraction = 0.3;
  bool enabled() const {
    return min_arc_half_deg > 0.0 || max_sigma_px > 0.0 ||
           min_core_inside > 0.0;
  }
};

struct LimbChainOptions {
  // Nominal pipeline (segments, then windows) if true; segments only if
  // false (the over-exposed pipeline).
  bool use_windows = true;
  // Thresholds of the limb extraction (ip/limb_options.h).
  LimbExtractionOptions limb = LimbExtractionOptions::DefaultOptions();
  // STR emulation on images: segment threshold and limit, window readout.
  SegmentOptions str_segments;
  WindowOptions str_windows;
  // Keep the windows' pixel values in LimbFrameResult::windows (the STR's
  // readout, e.g. to write it out); by default only their positions.
  bool keep_window_pixels = false;
  // Step 3: alpha_sun again at the coarse circle's line of sight
  // (ComputeLightDirectionAtPixel), used by the windows and the over-exposure
  // model. False: the reference study's light direction, the orthographic
  // projection (s_x, s_y) of the Sun direction along the boresight
  // (ComputeLightDirection; DESIGN.md "The reference study in brief",
  // docs/ip.md "alpha_sun"), for the whole frame.
  bool light_at_coarse_los = true;
  // Re-run the segments cycle when alpha_sun at the coarse line of sight
  // differs from the boresight one by more than this [deg].
  double realpha_deg = 0.5;
  // Segments-only pipeline: keep only the runs whose mean value (sum /
  // length, when the segments carry sums) is at least this fraction of the
  // brightest run's. On over-exposed images the Moon's rows are one run
  // through its saturated core (mean over 1,000 DN at 10 ms), while the
  // ghost, stray light and stars give runs just above the threshold
  // (200-500 DN): without this the left-most or right-most run of a row can
  // be the ghost's, and RANSAC can prefer the ghost's arc. 0: all runs.
  double bright_run_fraction = 0.0;
  // Checks of the estimate (default config, over-exposed pipeline: half-arc
  // >= 20 deg, scatter <= 3 px, >= 80 % of the bright runs inside).
  LimbQualityOptions quality;
  // Correlation length of the points' errors along the limb [px]. Points
  // within it share their model errors (the same window's terrain and
  // photometry, overlapping Zernike masks, a smooth over-exposure spread),
  // so the covariance counts one independent point per cluster of points
  // spanning at most this arc: it is scaled by n_points / n_independent
  // (n_independent clusters, greedy along the position angle). 0: every
  // point independent (the study's assumption).
  double error_correlation_px = 0.0;
  // Christian-Robinson solver and minimum number of points.
  ChristianRobinsonOptions estimator;
  // The Moon as a sphere [km].
  double moon_radius_km = kOpnavMoonRadiusKm;
  // Limb-radius bias of the chain [px]: measured minus true limb radius, as
  // an in-flight calibration estimates it (calibration.yaml
  // limb.radius_bias_px). EstimateFromLimbPoints moves every point by it
  // towards the centre of the points' circle before the estimate; the
  // points it records stay the measured ones. 0: none (a pre-flight file).
  double limb_radius_bias_px = 0.0;
  // Offset of the limb centre along the Sun's direction in the image [px]
  // (calibration.yaml limb.sun_offset_px): every point moves by it against
  // normalize(sun_in_cam.x, sun_in_cam.y) (LimbFrameGeometry::sun_in_cam)
  // before the estimate. 0: none.
  double limb_sun_offset_px = 0.0;
  // Over-exposure spread correction of the segment points (segments-only
  // pipeline).
  bool correct_overexposure = false;
  OverexposureCalibration overexposure;
  // Limb-profile (bright rim) correction of the windows' points
  // (pipeline/limb_profile.h), nominal pipeline only.
  bool correct_limb_profile = false;
  LimbProfileOptions limb_profile;
  // Limb topography correction (pipeline/limb_topography.h) with this
  // shape model of the Moon; applied to frames whose Moon orientation is
  // known (LimbFrameInput::geometry). Null: no correction.
  // MakeLimbChainOptions("default", ...) sets NavigationShapeModel().
  std::shared_ptr<const LunarDem> terrain;
  LimbTopographyOptions topography;

  // Throws limbnav::Error naming the first bad field.
  void Check() const;
};

// The named configurations: config "paper" or "default", pipeline
// "nominal" (windows) or "overexposed" (segments only). Paper: the study's
// chain (LimbExtractionOptions::PaperOptions, total least squares, no
// over-exposure correction). Default: LimbExtractionOptions::DefaultOptions,
// the bias-compensated solver, the limb-profile correction of the windows'
// points, the limb topography correction with
// NavigationShapeModel(), and the over-exposure correction on the
// segments-only pipeline (docs/process.md gives the measurements behind
// each choice). The STR, sensor and calibration fields are left at their
// defaults: the dataset driver fills them from the scenario.
LimbChainOptions MakeLimbChainOptions(const std::string& config,
                                      const std::string& pipeline);

// The chain's shape model of the Moon: LDEM_4 from `moon_dir` (default: the
// shipped map, LunarDem::DefaultMoonDir()), loaded once per directory and
// process and shared. Throws limbnav::Error naming the path when it is
// missing or unreadable.
std::shared_ptr<const LunarDem> NavigationShapeModel(
    const std::filesystem::path& moon_dir = {});

// The chain options with the sensor knowledge of a calibration file
// (io/calibration.h) on top of MakeLimbChainOptions(config, pipeline): STR
// segment and window options, saturation, the Zernike edge blur and the
// limb-profile PSF (the calibration's Gaussian sigma), the photometric law
// of the limb-profile model, the Moon's radius, the over-exposure model's
// optics, detector and radiometry, and the shape model of the topography
// correction (the calibration's map, or none for shape "sphere").
LimbChainOptions LimbChainOptionsFromCalibration(
    const std::string& config,
    const std::string& pipeline,
    const SensorCalibration& calibration);

// Moon-fixed from camera at a frame: MoonBodyFromJ2000 (IAU orientation,
// moon/moon_orientation.h) at the frame's epoch_utc, times the transpose
// of cam_from_body * body_from_j2000 (the frame's attitude knowledge).
Eigen::Matrix3d MoonFixedFromCam(const FrameKnowledge& frame);
// The same at a TDB epoch [s past J2000] with a given mounting (the batch's
// calibration file's) and attitude knowledge.
Eigen::Matrix3d MoonFixedFromCam(double tdb_s,
                                 const Eigen::Quaterniond& cam_from_body,
                                 const Eigen::Quaterniond& body_from_j2000);

// What the topography correction needs of a frame.
struct LimbFrameGeometry {
  // Moon-fixed from camera (MoonFixedFromCam: IAU orientation at the epoch
  // and the attitude knowledge); NaN: unknown.
  Eigen::Matrix3d moon_fixed_from_cam = Eigen::Matrix3d::Constant(NAN);
  // The frame's silhouette excess found before (LimbFrameResult::
  // topography_profile of an estimate from the same points): interpolated
  // instead of searched (limb_topography.h). Null: search.
  std::shared_ptr<const LimbExcessProfile> topography_profile;
  // The Sun's direction in the camera frame (knowledge), for the
  // calibrated Sun offset (LimbChainOptions::limb_sun_offset_px); NaN:
  // unknown.
  Eigen::Vector3d sun_in_cam = Eigen::Vector3d::Constant(NAN);
};
// The whole geometry; the Moon orientation needs the epoch and attitude.
LimbFrameGeometry LimbFrameGeometryOf(const FrameKnowledge& frame);

// What the chain gets for one frame. Exactly one of `image` and `segments`
// is set; `windows` (a recorded readout) is used instead of reading the
// image when set.
struct LimbFrameInput {
  int frame = 0;
  Eigen::Vector3d sun_in_cam = Eigen::Vector3d::UnitZ();  // attitude knowledge
  const cv::Mat* image = nullptr;                // CV_16UC1 detector image
  const SegmentSet* segments = nullptr;          // recorded STR segments
  const std::vector<Window>* windows = nullptr;  // recorded STR windows
  double exposure_s = 0.0;                       // for the spread model
  double sun_distance_km = 0.0;                  // Sun-Moon, ephemeris [km]
  // For the topography correction (LimbFrameGeometryOf); unknown by
  // default.
  LimbFrameGeometry geometry;
};

// Where each stage's time went [us] (steady clock, this thread).
struct LimbChainTiming {
  double str_us = 0.0;         // segments and windows read out of the image
  double segments_us = 0.0;    // light direction and segments cycle
  double windows_us = 0.0;     // placement and windows cycle
  double correction_us = 0.0;  // over-exposure correction
  double estimate_us = 0.0;    // rays, Christian-Robinson, baseline
  double total_us = 0.0;       // all of the above
};

struct LimbFrameResult {
  int frame = 0;
  // "ok", a LimbStatusName (ip), a HorizonStatusName (opnav), or
  // "overexposure_failed"; the dataset driver adds "no_input" (nothing for
  // the frame) and "error" (an unexpected exception, kept to its frame).
  std::string status = "bad_input";
  std::string reason;  // human-readable detail, no commas
  bool ok() const { return status == "ok"; }

  // Counters (DESIGN.md measurements.csv).
  int n_segments = 0;
  int n_edge_points = 0;
  int n_inliers = 0;  // inliers of the last circle fit
  int n_windows = 0;
  int n_refined = 0;
  int n_points = 0;       // rays used by Christian-Robinson
  int n_independent = 0;  // clusters of error_correlation_px (= n_points at 0)

  double alpha_sun_rad = 0.0;
  ScanDirection scan = ScanDirection::kTopToBottom;
  // Segments circle and final circle, distorted pixels (the final circle is
  // a fit of the points used, in distorted pixels whatever the config).
  bool has_segments_circle = false;
  PixelCircle segments_circle;
  bool has_circle = false;
  PixelCircle circle;
  double fit_rms_px = 0.0;
  // Half-width and middle (position angle, ip/light.h) of the arc the
  // points cover about the final circle's centre [rad].
  double arc_half_rad = 0.0;
  double arc_mid_rad = 0.0;

  // Points, distorted pixels: segment edge candidates; windows requested
  // (positions); the points given to Christian-Robinson; the same before
  // the over-exposure correction (equal to points_px when none).
  std::vector<Eigen::Vector2d> edge_points_px;
  std::vector<Window> windows;
  std::vector<Eigen::Vector2d> points_px;
  std::vector<Eigen::Vector2d> raw_points_px;

  // Limb-profile correction (nominal pipeline): points moved, mean shift.
  int profile_corrected = 0;
  double profile_mean_delta_px = NAN;

  // Over-exposure correction.
  bool corrected = false;
  double correction_mean_shift_px = 0.0;
  int correction_iterations = 0;

  // Christian-Robinson.
  bool has_position = false;
  Eigen::Vector3d moon_in_cam_km = Eigen::Vector3d::Constant(NAN);
  Eigen::Matrix3d cov_km2 = Eigen::Matrix3d::Constant(NAN);  // sigma_px = 1
  double sigma_px_est = NAN;     // rms distance across the limb [px]
  double residual_rms_px = NAN;  // same, without the dof correction
  // Topography correction: applied, and the mean terrain silhouette excess
  // over the sphere along the points [px] (NaN when not applied).
  bool topography_corrected = false;
  double topography_excess_px = NAN;
  // The excess of every ray the topography search ran on (null when it did
  // not run), for LimbFrameGeometry::topography_profile.
  std::shared_ptr<const LimbExcessProfile> topography_profile;

  // Baseline (circle in undistorted pixels -> range and direction).
  bool has_baseline = false;
  Eigen::Vector3d baseline_moon_in_cam_km = Eigen::Vector3d::Constant(NAN);
  double baseline_range_km = NAN;

  LimbChainTiming timing;
};

// Runs the chain on one frame (see the header comment). Throws only for
// programming errors (bad options: run options.Check() once before).
LimbFrameResult ProcessLimbFrame(const LimbFrameInput& input,
                                 const CameraModel& camera,
                                 const LimbChainOptions& options);

// Step 5 on its own: Christian-Robinson (and the baseline) from limb points
// in distorted pixels, e.g. a limb_points file re-undistorted with another
// camera. Fills the estimate fields, n_points, sigma_px_est and the arc of
// `result`; sets status "ok", "bad_input" (non-finite point) or the
// estimator's status. With options.terrain and a finite
// geometry.moon_fixed_from_cam, the rays of a first (total least squares)
// estimate are moved onto the sphere's limb (pipeline/limb_topography.h) and
// the estimate is redone from them; the reported circle and the baseline are
// then those of the corrected points (reprojected to distorted pixels),
// while points_px keeps the measured ones.
void EstimateFromLimbPoints(const std::vector<Eigen::Vector2d>& points_px,
                            const CameraModel& camera,
                            const LimbChainOptions& options,
                            LimbFrameResult* result,
                            const LimbFrameGeometry& geometry = {});

// Ray covariances for points whose noise is sigma_across_px across the limb
// and sigma_along_px along it: R = J (sa^2 n n^T + sl^2 t t^T) J^T, with n
// the unit direction from `center_px` to the point, J = d ray / d(u, v)
// (opnav/limb_rays.h). Points whose Jacobian fails get a NaN matrix.
std::vector<Eigen::Matrix3d> LimbRayCovariances(
    const CameraModel& camera,
    const std::vector<Eigen::Vector2d>& points_px,
    const Eigen::Vector2d& center_px,
    double sigma_across_px,
    double sigma_along_px);

}  // namespace limbnav

#endif  // LIMBNAV_PIPELINE_LIMB_CHAIN_H_
