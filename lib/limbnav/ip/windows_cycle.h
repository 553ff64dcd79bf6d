// Windows cycle: subpixel limb from small windows read around the coarse
// limb (the reference study, Balossi et al., "windows cycle", for
// non-saturated images).
//
// Placement (PlaceLimbWindows). Position angles theta follow alpha_sun's
// convention (light.h): the limb point at theta is c + R (sin theta,
// -cos theta). The lit half circle is centred on the Sun direction,
// theta in [alpha - 90 deg, alpha + 90 deg]; its ends are the junctions with
// the terminator, so the usable arc is
//     theta in [alpha - (90 deg - m), alpha + (90 deg - m)],  m the margin.
// The arc is sampled every 0.25 deg and cut to its longest contiguous run
// where a W x W window centred on the (distorted) limb point lies inside
// the detector; n = min(n_windows, max_windows) windows are centred on the
// midpoints of n equal sub-arcs of that run (equal arcs), the centre rounded
// to the nearest pixel (row0 = round(v) - W/2, col0 = round(u) - W/2).
// Windows with the same position are merged.
//
// Processing (RunWindowsCycle), per window:
//  1. Rejected if every pixel is saturated (>= saturation_dn), if
//     pixels.size() != size^2, or if max - min < min_window_contrast_dn.
//  2. Laplacian of Gaussian with sigma log_sigma_px, kernel radius
//     ceil(3 sigma), sampled and made zero-sum, borders replicated (on a
//     15 px window a 7 x 7 kernel reaches the border from the 3 outermost
//     rows and columns; candidates are only taken where the Zernike mask
//     fits, N/2 px from the border, which keeps the replicated border out of
//     all but the outermost kernel taps). Zero crossings between 4-neighbours
//     give candidates (the pixel of the pair with the smaller |LoG|), kept
//     if the Sobel gradient magnitude there is at least
//     min_gradient_fraction of the window's largest.
//     (The LoG is evaluated only where a candidate or its partner can lie;
//     internal::CorrelateReplicated, internal::SobelSquaredMagnitude.)
//  3. Zernike refinement (zernike.h) of each candidate, with the coarse
//     circle's curvature when correct_edge_curvature is set; rejected when the
//     refinement fails (mask outside, saturated pixels in the mask, |l| out
//     of range, weak step) or when the edge normal (towards the bright side)
//     differs from the inward radial direction of the coarse circle by more
//     than max_normal_error_rad. Candidates whose refinement ends on the
//     same mask centre are merged (first kept).
// Then the refined points of all windows are fitted by FitLimbCircle
// (RANSAC and the chosen fit; optionally in undistorted pixels).
#ifndef LIMBNAV_IP_WINDOWS_CYCLE_H_
#define LIMBNAV_IP_WINDOWS_CYCLE_H_

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "limbnav/camera/camera_model.h"
#include "limbnav/camera/limb.h"
#include "limbnav/ip/circle_fit.h"
#include "limbnav/ip/limb_status.h"
#include "limbnav/ip/zernike.h"
#include "limbnav/str/str_types.h"

namespace limbnav {

struct WindowsCycleOptions {
  int n_windows = 16;       // windows requested per frame
  int max_windows = 16;     // STR limit on windows per readout
  int window_size_px = 15;  // W (odd)
  // Angular margin m kept away from each limb/terminator junction [rad].
  double junction_margin_rad = 0.2617993877991494;  // 15 deg
  double log_sigma_px = 1.0;                        // LoG scale [px]
  // Zero crossings with a Sobel gradient below this fraction of the
  // window's largest are noise [-].
  double min_gradient_fraction = 0.3;
  // Windows whose max - min is below this hold no edge [DN].
  double min_window_contrast_dn = 50.0;
  // Largest angle between the Zernike edge normal and the inward radial
  // direction of the coarse circle [rad].
  double max_normal_error_rad = 0.5235987755982988;  // 30 deg
  // Correct the Zernike points for the limb's curvature 1 / R_coarse
  // (kGaussian edge model only; zernike.h, ZernikeEdgeRefiner::Refine).
  bool correct_edge_curvature = true;
  // Saturation level of the STR's pixel values [DN]: 12-bit by default.
  double saturation_dn = 4095.0;
  // Subpixel refinement (its saturation_dn is overridden by the one above).
  ZernikeOptions zernike;
  // Final fit on the refined points.
  CircleFitOptions fit;

  void Check() const;  // throws limbnav::Error naming the bad field
};

// The coarse limb the windows are placed on (e.g. the segments cycle's fit).
struct CoarseLimb {
  PixelCircle circle;
  bool in_undistorted_pixels = false;  // circle in ideal pixels
};

struct WindowPlan {
  LimbStatus status = LimbStatus::kBadInput;
  std::vector<Window> windows;         // positions and size; pixels left empty
  std::vector<double> limb_angle_rad;  // position angle of each centre
  double arc_begin_rad = 0.0;          // usable arc the windows cover
  double arc_end_rad = 0.0;
};

// Window positions for the next readout. kBadInput for non-finite inputs or
// a non-positive radius; kNoWindows if no window fits on the detector.
WindowPlan PlaceLimbWindows(const CoarseLimb& coarse,
                            double alpha_sun_rad,
                            const CameraModel& camera,
                            const WindowsCycleOptions& options);

struct WindowsCycleResult {
  LimbStatus status = LimbStatus::kBadInput;
  int n_windows = 0;            // windows given
  int n_windows_bad = 0;        // wrong pixel count or size
  int n_windows_saturated = 0;  // every pixel saturated
  int n_windows_no_edge = 0;    // contrast below min_window_contrast_dn
  int n_candidates = 0;         // LoG zero crossings kept
  int n_rejected_zernike = 0;   // refinement failed
  int n_rejected_normal = 0;    // normal not radial
  int n_refined = 0;            // refined points passed to the fit
  // Refined points (distorted image pixels) and the fit's inliers.
  std::vector<Eigen::Vector2d> refined_points_px;
  std::vector<Eigen::Vector2d> limb_points_px;
  RobustCircleFit fit;  // undistorted pixels iff fit.in_undistorted_pixels
};

// Runs the windows cycle on windows read at the positions of a plan (any
// positions are accepted). options.Check() must pass.
WindowsCycleResult RunWindowsCycle(const std::vector<Window>& windows,
                                   const CoarseLimb& coarse,
                                   const CameraModel& camera,
                                   const WindowsCycleOptions& options);

namespace internal {
// Zero-sum sampled LoG kernel of the given sigma, (2 ceil(3 sigma) + 1)^2.
cv::Mat LogKernel(double sigma_px);

// Correlation of a rows x cols image (row-major) with a square odd-sized
// CV_64FC1 kernel centred on each pixel, borders replicated, computed only
// at rows [r0, r1) x columns [c0, c1) of `out` (row-major, rows x cols;
// other entries untouched):
//   out(r, c) = sum_{i, j} K(i, j) f(clamp(r + i - h), clamp(c + j - h)),
// h = kernel size / 2, summed over (i, j) in row-major order from 0 (the
// order of cv::filter2D's direct path).
void CorrelateReplicated(const double* image,
                         int rows,
                         int cols,
                         const cv::Mat& kernel,
                         int r0,
                         int r1,
                         int c0,
                         int c1,
                         double* out);

// Squared gradient magnitude gu^2 + gv^2 of the 3 x 3 Sobel operator
// (gu: [1 2 1]^T x [-1 0 1], gv its transpose; cv::Sobel with ksize 3),
// borders replicated, of a rows x cols 16-bit image (row-major). Integer
// arithmetic: exact.
void SobelSquaredMagnitude(const uint16_t* pixels,
                           int rows,
                           int cols,
                           int64_t* out);
}  // namespace internal

}  // namespace limbnav

#endif  // LIMBNAV_IP_WINDOWS_CYCLE_H_
