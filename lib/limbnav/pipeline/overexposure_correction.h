// Correction of the over-exposure spread of the segment limb.
//
// On an over-exposed frame the STR's segments end where the image falls to
// the segment threshold, not at the geometric limb: the PSF, and above all
// the wide halo of the optics, spread the light of a disk that is hundreds
// of full wells bright far beyond its edge (10-30 px at 10 ms in the
// default scenario). The spread grows with the photon count (exposure time,
// 1/d_sun^2, the apparent size of the disk ~ 1/range^2), so it is a bias of
// the segment limb that varies along the arc.
//
// Model (calibration data only, never the frame's truth). For a limb circle
// hypothesis (centre c, radius R, distorted pixels), the expected signal at
// a detector point p [e-] is
//   S(p) = k_d (B * G_sigma)(p) + f_h (B * M)(p) + f_g (B' * G_g)(p)
//          + f_s Phi / N_px (1 + g n.(p - pp) / R_hd),
//   k_d = 1 - f_h - f_g - f_s,
// where B is the Moon's image in e- per pixel,
//   B(q) = I/F(mu0, mu, alpha) E_sun(1 au) (1 au / d_sun)^2 / pi
//          * Omega_px A_ap tau QE t_exp lambda / (h c),  Omega_px = 1/(fx fy)
// with the lunar-Lambert reflectance of McEwen (1991, Icarus 92, 298),
//   I/F = A f(alpha) [2 L mu0 / (mu0 + mu) + (1 - L) mu0],
//   L(alpha) = 1 - 0.019 a + 2.42e-4 a^2 - 1.46e-6 a^3  (a in deg),
// optionally scaled by the phase function f(alpha) that makes the disk
// integral follow the lunar phase curve of Krisciunas and Schaefer (1991,
// PASP 103, 1033, Eq. 9), m(a) - m(0) = 0.026 |a| + 4e-9 a^4; mu0 and mu
// come from an orthographic sphere whose terminator is set by the phase
// angle alpha and the image direction of the Sun (ip/light.h). G_sigma is
// the Gaussian PSF (plus the pixel box), M the Moffat halo (Moffat 1969,
// A&A 3, 455) (beta - 1)/(pi r0^2) (1 + r^2/r0^2)^-beta, normalised over
// halo_support_px and optionally smoothed by a Gaussian of
// halo_smoothing_px to second order: with q = 1 + r^2/r0^2,
//   M_s = M + (s^2 / 2) lap M,
//   lap M = (4 beta / r0^2) M (beta q - beta - 1) / q^2;
// B' the ghost (the scene reflected about the principal point pp, q ->
// pp - m (q - pp)), G_g its Gaussian defocus, and the last term the
// in-field stray light (Phi the scene's total). A pixel is part of a segment
// when its digital number exceeds the threshold:
//   floor((S + D t_exp + noise)/gain + bias + 0.5) > T_dn
//   <=>  S + D t_exp >= (T_dn + 0.5 - bias) gain      (D the dark current).
// The segment edge at position angle theta (ip/light.h convention: the
// point at theta is c + r (sin theta, -cos theta)) is therefore the radius
// r*(theta) where S + D t_exp crosses that level; the predicted outward
// shift is Delta(theta) = r*(theta) - R.
//
// Noise. The segments cycle takes the last pixel of the last run (of at
// least 3 pixels) along an image row, at its outer edge (ip/segments_cycle.h).
// With pixel noise sigma_e at the threshold level (shot noise of the charge,
// read noise, PRNU, ADC quantisation) and the profile's slope g across the
// limb, each pixel near the crossing is above the threshold with probability
// Phi(-g x / sigma_e) (x along the row from the crossing), so the run end is
// biased: noise lets pixels past the crossing in (outwards), while a dip
// ends a run early and only runs of 3 or more count (inwards); for the
// default sensor the net is inwards, -0.02 px at mid-arc to -0.2 px where
// the rows cross the limb obliquely. ExpectedRunEndOffset gives that
// expectation (over a uniform subpixel phase, exact for independent pixels) for
// the row noise sigma_row = sigma_e / (g |u_x|), u the radial direction; the
// radial bias is the row offset times |u_x|. It is added to Delta.
//
// Correction (CorrectOverexposedLimb): with the segment edge points p_i and
// their circle (c_0, R_0), iterate: predict Delta(theta) for the current
// hypothesis (c_k, R_k) at n_angles position angles over the points' arc
// (natural cubic spline between them), move every point radially inwards,
// p_i' = c_k + (|p_i - c_k| - Delta(theta_i)) u(theta_i), and refit the
// circle to the moved points. The fixed point h = F(h), h = (c_u, c_v, R)
// and F the refit, is found by Broyden's method on F(h) - h (its first step
// is the plain fixed-point step); iterations stop when radius and centre
// move by less than tolerance_px. The fixed point is the circle whose predicted
// threshold contour passes through the measured points.
//
// The disk is integrated on a grid of cells of cell_px aligned on the
// hypothesis centre (the edge cells weighted by their covered fraction);
// blocks of 4 x 4 cells farther than 2.5 block sizes from the evaluation
// point count as one source at their centroid, their spread entering the
// kernel's second-order smoothing term (s^2 += the block's per-axis
// variance). The ghost's Gaussian sum skips the blocks whose every cell is
// so far from the evaluation point that all the skipped cells together add
// under ghost_cut_relative (1e-9) of the threshold level to S; on blocks of
// interior cells it factors into one exp per row and one per column. The
// direct term is a 1D convolution across the limb. Crossings
// are found by safeguarded Newton steps on ln S (analytic dS/dr). Not modelled:
// blooming (at 10 ms it spills about one pixel per column end, inside the
// threshold contour; at long exposures it moves the top and bottom of the
// blob and the correction is then biased), the DEM relief of the limb, and
// stars. The prediction is only as good as the calibration: the flux scale
// (albedo, photometric model, radiometry) enters through the threshold
// crossing of a halo falling roughly as 1/r^2 to 1/r^3, so a 10 % flux error
// moves the edge by a few per cent of the shift (docs/process.md gives the
// measured sensitivity).
#ifndef LIMBNAV_PIPELINE_OVEREXPOSURE_CORRECTION_H_
#define LIMBNAV_PIPELINE_OVEREXPOSURE_CORRECTION_H_

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "limbnav/camera/camera_model.h"
#include "limbnav/camera/limb.h"
#include "limbnav/ip/circle_fit.h"

namespace limbnav {

// The instrument and Moon model the correction needs: calibration data of
// the STR (optics, detector, radiometry, segment threshold) and a
// photometric model of the Moon.
struct OverexposureCalibration {
  // Optics.
  double psf_sigma_px = 1.0;    // Gaussian PSF sigma [px]
  double halo_fraction = 0.01;  // energy in the Moffat halo [-]
  double halo_core_px = 6.0;    // Moffat core radius r0 [px]
  double halo_exponent = 1.5;   // Moffat beta [-], > 1
  // Radius over which the halo kernel is normalised to unit energy [px]
  // (0: the whole plane).
  double halo_support_px = 0.0;
  // Gaussian smoothing of the halo kernel [px rms] (0: none), applied to
  // second order: M_b = M + (s^2 / 2) laplacian(M).
  double halo_smoothing_px = 0.0;
  double ghost_fraction = 1e-3;      // energy in the ghost [-]
  double ghost_blur_sigma_px = 8.0;  // ghost defocus [px]
  double ghost_magnification = 1.0;  // ghost magnification m [-], > 0
  double stray_fraction = 1e-3;      // energy in the stray background [-]
  double stray_gradient = 0.5;       // stray gradient g [-], in [0, 1)
  // Detector and STR.
  double gain_e_per_dn = 20.0;      // conversion gain [e-/DN]
  double bias_dn = 100.0;           // ADC offset [DN]
  double dark_current_e_s = 500.0;  // mean dark current [e-/s]
  double read_noise_e = 40.0;       // readout noise [e- rms]
  double prnu_rms = 0.01;           // photo-response non-uniformity [-]
  int threshold_dn = 200;           // segment threshold T_dn [DN]
  // Radiometry.
  double solar_irradiance_1au_w_m2 = 750.0;  // band irradiance at 1 au
  double aperture_diameter_m = 0.020;        // entrance pupil [m]
  double optical_transmission = 0.7;         // tau [-]
  double quantum_efficiency = 0.5;           // QE [-]
  double effective_wavelength_m = 650e-9;    // lambda [m]
  // Moon photometry (lunar-Lambert, McEwen 1991).
  double normal_albedo = 0.12;  // A [-]
  bool phase_function = true;   // apply f(alpha) (Krisciunas-Schaefer)
  // Model the outward bias of the run end due to pixel noise.
  bool model_noise_bias = true;
  // Numerics.
  double cell_px = 2.0;        // disk integration cell [px]
  int n_angles = 13;           // position angles where Delta is computed
  int max_iterations = 8;      // correction iterations
  double tolerance_px = 0.01;  // stop when the radius moves less [px]
  // The ghost sum skips the blocks of cells too far from the evaluation
  // point to add more than this fraction of the threshold level, all
  // skipped cells together (0: no cell skipped) [-].
  double ghost_cut_relative = 1e-9;
  // true: start each crossing search at R plus the shift found at that
  // angle for the previous hypothesis (or at the previous angle): the same
  // roots to the search's 1e-3 px in about 27 % fewer signal evaluations,
  // but the correction then stops at another iteration on some frames (its
  // 0.01 px rule; 3 of the 865 realistic over-exposed frames change status),
  // so it is off until that has its own tolerance study
  // (docs/performance.md). false: at the previous crossing radius, R +
  // 5 sigma for the first hypothesis.
  bool predict_crossing_guess = false;

  // Throws limbnav::Error naming the first bad field.
  void Check() const;
};

// What is known of the frame apart from the image: the exposure (STR
// telemetry), the Sun-Moon distance (ephemeris) and the illumination
// geometry (attitude knowledge and the coarse line of sight).
struct OverexposureScene {
  double exposure_s = 0.010;             // integration time [s]
  double sun_distance_km = 149597870.7;  // Sun-Moon distance [km]
  double phase_rad = 0.0;                // Sun-Moon-camera angle [rad]
  double alpha_sun_rad = 0.0;            // image direction of the Sun
};

// Lunar-Lambert radiance factor I/F (see the header comment); 0 where
// mu0 <= 0 or mu <= 0.
double LunarLambertRadianceFactor(double mu0,
                                  double mu,
                                  double phase_rad,
                                  double normal_albedo,
                                  bool phase_function);

// Expected image of the threshold contour around one limb hypothesis.
class LimbSpreadModel {
 public:
  // circle: the limb hypothesis in distorted pixels (R > 0).
  // reference_disk_integration: the former loops, kept to test the
  // default ones against: the disk integrated cell by cell with the general
  // edge-cell formula everywhere (the default takes interior cells two at a
  // time in SSE2 lanes and skips the blocks beyond the circle: the same
  // cells and energies, the blocks' sums in another order), and the ghost's
  // Gaussian one exp per cell (the default factors it by rows and columns
  // on blocks of interior cells: the same terms to rounding).
  LimbSpreadModel(const OverexposureCalibration& calibration,
                  const CameraModel& camera,
                  const OverexposureScene& scene,
                  const PixelCircle& circle,
                  bool reference_disk_integration = false);

  // Expected signal S(p) above bias and dark [e-].
  double ExpectedElectrons(const Eigen::Vector2d& p_px) const;
  // The level S must reach for a pixel to be in a segment [e-].
  double ThresholdElectrons() const { return threshold_e_; }
  // Electrons per pixel of a surface with I/F = 1 [e-].
  double ElectronsPerUnitRadianceFactor() const { return e_per_if_; }
  // Radius r* [px] from the circle's centre where S falls to the threshold
  // along position angle theta (searched from R - 5 sigma outwards);
  // nullopt if the signal is below the threshold already there (dark limb)
  // or still above it at 4 R. `guess_px` (optional) starts the search.
  std::optional<double> CrossingRadius(double theta_rad,
                                       double guess_px = 0.0) const;
  // Same, with the slope of ln S there [1/px] (negative outwards).
  std::optional<double> CrossingRadius(double theta_rad,
                                       double guess_px,
                                       double* dlog_signal_dr) const;
  // Noise of a pixel at the threshold level [e- rms] (see the header).
  double ThresholdNoiseElectrons() const { return threshold_noise_e_; }
  int num_cells() const { return n_cells_; }
  // Signal evaluations made by the crossing searches so far (a counter
  // updated by the const searches: a model is used by one thread).
  long evaluations() const { return evaluations_; }

 private:
  double BrightnessAt(double x, double y) const;  // e-/px at unit-disk (x, y)
  void FillHaloCoefficients();  // halo_coef_ from the blocks
  // Direct (PSF-blurred) image at radius r along the unit vector u.
  double Direct(double r, const Eigen::Vector2d& unit) const;
  // S at c + r u and dS/dr.
  void Evaluate(double r,
                const Eigen::Vector2d& unit,
                double* signal,
                double* derivative) const;

#if defined(__SSE2__)
  // The halo sum of Evaluate for beta = 1.5 (and its r derivative), in
  // SSE2 lanes.
  void HaloSumSse2(double pu,
                   double pv,
                   const Eigen::Vector2d& unit,
                   double* sum,
                   double* dsum) const;
#endif

  OverexposureCalibration cal_;
  PixelCircle circle_;
  Eigen::Vector2d principal_px_;
  int width_px_ = 0, height_px_ = 0;
  double e_per_if_ = 0.0;
  double threshold_e_ = 0.0;
  double threshold_noise_e_ = 0.0;
  double albedo_f_ = 0.0;  // A f(alpha)
  double weight_l_ = 1.0;  // L(alpha)
  double sin_g_ = 0.0, cos_g_ = 1.0;
  Eigen::Vector2d toward_sun_ = Eigen::Vector2d(0, -1);
  double sigma_eff_px_ = 1.0;
  // Halo kernel constants: normalisation, 1 / r0^2, smoothing c = 2 beta
  // s^2 / r0^2 of the kernel alone.
  double halo_norm_ = 0.0, inv_r0_2_ = 0.0, halo_c_ = 0.0;
  // Cells of the lit disk, grouped by blocks of kBlock x kBlock cells:
  // position [px] and energy [e-] of the first n_cells_ entries.
  std::unique_ptr<double[]> cell_u_, cell_v_, cell_e_;
  int n_cells_ = 0;
  // Blocks: energy, centroid, per-axis second moment [px^2], cell range.
  std::vector<double> block_u_, block_v_, block_e_, block_s2_;
  std::vector<int> block_begin_, block_end_;
  std::vector<double> block_c_;       // far-field smoothing c of a block
  // The blocks' halo coefficients of HaloSumSse2, five runs of one per
  // block: e c b, e c (b+1), -b e, -(b+1) e c b, (b+2) e c (b+1), b = beta.
  std::vector<double> halo_coef_;
  std::vector<double> block_radius_;  // farthest cell from the centroid [px]
  // Blocks of kBlock x kBlock interior lit cells in row order (cells on a
  // grid: the ghost's Gaussian factors by rows and columns).
  std::vector<bool> block_regular_;
  // Ghost: blocks whose cells are all farther than this from the
  // evaluation point (ghost plane) are skipped [px] (constructor comment).
  double ghost_cut_px_ = 0.0;
  double far_distance2_px2_ = 0.0;  // beyond it a block is one source
  double total_e_ = 0.0;
  double stray_base_e_ = 0.0;
  Eigen::Vector2d stray_dir_ = Eigen::Vector2d::Zero();
  double half_diagonal_px_ = 1.0;
  mutable long evaluations_ = 0;
};

// Expected position of the segment edge point (outer edge of the last
// pixel of the last run of >= 3 above-threshold pixels) relative to the
// noiseless threshold crossing, along a row, for independent Gaussian
// noise: a pixel at distance x past the crossing is above the threshold
// with probability Phi(-x / sigma_row_px). Averaged over a uniform
// subpixel phase of the crossing [px]; 0 for sigma_row_px -> 0.
double ExpectedRunEndOffset(double sigma_row_px);

struct OverexposureCorrection {
  bool ok = false;
  std::string reason;  // why not ok
  int iterations = 0;
  bool converged = false;
  // The moved points (distorted pixels), in the order of the input.
  std::vector<Eigen::Vector2d> corrected_points_px;
  PixelCircle circle;  // fit of the moved points (distorted pixels)
  // Predicted shift Delta (noise bias included) at the final hypothesis:
  // mean over the points, smallest and largest [px], and the mean noise
  // part alone.
  double mean_shift_px = 0.0;
  double min_shift_px = 0.0;
  double max_shift_px = 0.0;
  double mean_noise_bias_px = 0.0;
  // Signal evaluations of the crossing searches, all iterations.
  long signal_evaluations = 0;
};

// Moves segment edge points (distorted pixels) onto the limb the model
// predicts (see the header comment). `circle` is their segment circle,
// `method` the fit used for the re-fits (no RANSAC: the points are the
// inliers of the segment fit). Never throws for data problems: ok = false
// with a reason (no crossing at some angle, fit failure, too few points).
OverexposureCorrection CorrectOverexposedLimb(
    const std::vector<Eigen::Vector2d>& edge_points_px,
    const PixelCircle& circle,
    const OverexposureCalibration& calibration,
    const CameraModel& camera,
    const OverexposureScene& scene,
    CircleFitMethod method);

}  // namespace limbnav

#endif  // LIMBNAV_PIPELINE_OVEREXPOSURE_CORRECTION_H_
