// calibration.yaml (DESIGN.md "File contracts"): everything the navigation
// chain may know of its sensor, and nothing else. Every estimating stage
// (process, filter, montecarlo, batch, calibrate) reads its sensor
// knowledge from one such file (`--calibration FILE`, default
// DIR/calibration.yaml) and never from scenario.yaml, which holds the
// simulator's truth.
//
// Sections (every key is checked; unknown keys are errors; format in
// docs/calibration.md):
//   camera       intrinsics and Brown-Conrady distortion (io/camera_io.h)
//   mounting     cam_from_body_wxyz: the STR mounting as calibrated
//   optics       PSF (a Gaussian of psf_sigma_px: the chain's model) and the
//                over-exposure model's halo, ghost and stray light, as a
//                ground calibration would measure them
//   detector     ADC bits (saturation), gain, bias, dark current, read
//                noise, PRNU, full well
//   radiometry   band solar irradiance, aperture, transmission, QE,
//                effective wavelength (the flux scale)
//   str          the segment threshold and limits, the window size
//   moon         reference radius, photometric law and its parameters, the
//                shape model (lola_dem with its directory, or sphere)
//   limb         the chain's limb-radius bias correction and its 1 sigma
//                (0 and 0 before any in-flight calibration)
//   uncertainty  1 sigma of the values above (the priors of an in-flight
//                calibration, the draws of a Monte Carlo) and the attitude
//                knowledge's error model
// `source` says what produced the file: preflight (limbnav simulate's
// ground calibration with errors), truth (the ideal world: the simulator's
// own values), batch (limbnav calibrate), or manual.
#ifndef LIMBNAV_IO_CALIBRATION_H_
#define LIMBNAV_IO_CALIBRATION_H_

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "limbnav/camera/camera_model.h"

namespace limbnav {

struct OpticsCalibration {
  // PSF model the chain assumes: "gaussian" (the only one it has).
  std::string psf_model = "gaussian";
  double psf_sigma_px = 1.0;  // Gaussian sigma [px]
  // Over-exposure model (pipeline/overexposure_correction.h): Moffat halo
  // energy fraction, core radius [px], exponent; ghost energy fraction,
  // blur [px], magnification about the principal point; stray light energy
  // fraction and gradient.
  double halo_fraction = 0.01;
  double halo_core_px = 6.0;
  double halo_exponent = 1.5;
  double ghost_fraction = 1e-3;
  double ghost_blur_sigma_px = 8.0;
  double ghost_magnification = 1.0;
  double stray_fraction = 1e-3;
  double stray_gradient = 0.5;
};

struct DetectorCalibration {
  int bits = 12;                    // ADC resolution: saturation 2^bits - 1
  double gain_e_per_dn = 20.0;      // conversion gain [e-/DN]
  double bias_dn = 100.0;           // ADC offset [DN]
  double dark_current_e_s = 500.0;  // mean dark current [e-/s]
  double read_noise_e = 40.0;       // readout noise [e- rms]
  double prnu_rms = 0.01;           // photo-response non-uniformity [-]
  double full_well_e = 80000.0;     // full-well capacity [e-]
  int SaturationDn() const { return (1 << bits) - 1; }
};

struct RadiometryCalibration {
  double solar_irradiance_1au_w_m2 = 750.0;  // band irradiance at 1 au
  double aperture_diameter_m = 0.020;        // entrance pupil [m]
  double optical_transmission = 0.7;         // [-]
  double quantum_efficiency = 0.5;           // [-]
  double effective_wavelength_nm = 650.0;    // [nm]
};

struct StrCalibration {
  int threshold_dn = 200;   // a pixel is in a segment if its DN exceeds it
  int max_segments = 2000;  // the STR's segment budget per frame (0: none)
  int min_length = 1;       // shortest run reported [px]
  int window_size_px = 15;  // window side [px]
};

struct MoonModelCalibration {
  double radius_km = 1737.4;  // reference sphere (LOLA mean radius)
  // Photometric law the chain assumes (moon/photometry.h names:
  // lunar_lambert, lommel_seeliger, lambert, flat) and its parameters.
  std::string photometry = "lunar_lambert";
  double normal_albedo = 0.12;
  bool phase_function = true;
  // Shape model: "lola_dem" (the map in shape_dir) or "sphere".
  std::string shape = "lola_dem";
  // Directory of LDEM_4.IMG/.LBL: absolute, or relative to the datasets
  // directory (util/data_paths.h); "moon" = the shipped map.
  std::string shape_dir = "moon";
};

// The limb chain's systematic errors as a calibration measured them, each
// with its 1 sigma, removed from the measured limb points by the chain
// (LimbChainOptions, pipeline/limb_chain.h):
// - radius_bias_px: measured minus true limb radius [px, outwards positive];
// - sun_offset_px: measured minus true limb centre along the Sun's direction
//   in the image, normalize(sun_in_cam.x, sun_in_cam.y) [px, sunwards
//   positive]: a limb profile the chain's photometry does not match moves
//   the lit arc unevenly, which shifts the centre towards or away from the
//   Sun.
struct LimbCalibration {
  // Larger corrections [px] are refused (by the file reader and by
  // LimbChainOptions::Check): they are not a calibration of a limb chain
  // but a wrong file or unit.
  static constexpr double kMaxCorrectionPx = 5.0;
  double radius_bias_px = 0.0;
  double radius_bias_sigma_px = 0.0;
  double sun_offset_px = 0.0;
  double sun_offset_sigma_px = 0.0;
};

// Attitude knowledge error of the spacecraft's attitude solution, per axis:
// a white part and a first-order Gauss-Markov part (docs/calibration.md).
struct AttitudeKnowledgeModel {
  double white_arcsec = 6.0;
  double markov_arcsec = 8.0;
  double markov_tau_s = 1800.0;
  double TotalArcsec() const;  // sqrt(white^2 + markov^2)
};

// 1 sigma of the calibration's values. Camera entries as the reference
// study's Table 1; sensor-model entries as relative errors of a ground
// calibration (docs/calibration.md gives the sources).
struct CalibrationUncertainty {
  double focal_length_px = 1.0;        // fx and fy together [px]
  double principal_point_px = 0.5;     // per axis [px]
  double distortion_fraction = 0.001;  // relative, k1 k2 k3 each
  double misalignment_arcsec = 100.0;  // mounting, per axis
  double psf_sigma_fraction = 0.10;    // relative
  double flux_fraction = 0.05;         // relative (radiometric scale)
  double halo_ghost_fraction = 0.20;   // relative, halo/ghost/stray energies
  AttitudeKnowledgeModel attitude;
};

struct SensorCalibration {
  std::string source = "manual";  // preflight | truth | batch | manual
  std::string comment;            // free text, one line
  CameraModel camera;
  Eigen::Quaterniond cam_from_body = Eigen::Quaterniond::Identity();
  OpticsCalibration optics;
  DetectorCalibration detector;
  RadiometryCalibration radiometry;
  StrCalibration str;
  MoonModelCalibration moon;
  LimbCalibration limb;
  CalibrationUncertainty uncertainty;

  // Throws limbnav::Error naming the first field that is not physical
  // (camera, a negative or zero width, fractions outside their range, ...).
  void Check() const;
  // The shape model's directory: shape_dir if absolute, else under
  // DatasetsDir() (util/data_paths.h).
  std::filesystem::path ShapeDir() const;
};

// Parses a calibration file's text; errors name source, line and field.
SensorCalibration ParseCalibration(const std::string& yaml_text,
                                   const std::string& source);
SensorCalibration LoadCalibrationFile(const std::filesystem::path& path);
// YAML text with every value explicit; ParseCalibration gives it back.
std::string CalibrationToYaml(const SensorCalibration& calibration);
// Writes the file atomically.
void WriteCalibrationFile(const std::filesystem::path& path,
                          const SensorCalibration& calibration);

// The calibration file an estimating stage reads for a dataset: `file` if
// given, else DIR/calibration.yaml. Throws limbnav::Error naming both
// places when neither exists.
std::filesystem::path CalibrationPathFor(const std::filesystem::path& dataset,
                                         const std::filesystem::path& file);

}  // namespace limbnav

#endif  // LIMBNAV_IO_CALIBRATION_H_
