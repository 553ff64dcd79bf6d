#include "limbnav/io/calibration.h"

#include <cmath>
#include <sstream>

#include "limbnav/io/camera_io.h"
#include "limbnav/io/csv.h"
#include "limbnav/io/yaml_reader.h"
#include "limbnav/util/data_paths.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {

namespace {

constexpr const char* kFormat = "limbnav-calibration-1";

bool InUnitInterval(double x) { return x >= 0.0 && x <= 1.0; }

std::string Num(double v) { return FormatNumber(v); }

}  // namespace

double AttitudeKnowledgeModel::TotalArcsec() const {
  return std::hypot(white_arcsec, markov_arcsec);
}

void SensorCalibration::Check() const {
  camera.Check();
  const auto require_positive = [](double v, const char* name) {
    LIMBNAV_REQUIRE(std::isfinite(v) && v > 0.0,
                    name << ": must be positive, got " << v);
  };
  const auto require_fraction = [](double v, const char* name) {
    LIMBNAV_REQUIRE(std::isfinite(v) && InUnitInterval(v),
                    name << ": must be in [0, 1], got " << v);
  };
  const auto require_non_negative = [](double v, const char* name) {
    LIMBNAV_REQUIRE(std::isfinite(v) && v >= 0.0,
                    name << ": must be >= 0, got " << v);
  };
  LIMBNAV_REQUIRE(std::abs(cam_from_body.norm() - 1.0) < 1e-6,
                  "mounting.cam_from_body_wxyz: not a unit quaternion");
  LIMBNAV_REQUIRE(optics.psf_model == "gaussian",
                  "optics.psf_model: the chain models only 'gaussian', got '"
                      << optics.psf_model << "'");
  require_positive(optics.psf_sigma_px, "optics.psf_sigma_px");
  require_fraction(optics.halo_fraction, "optics.halo_fraction");
  require_positive(optics.halo_core_px, "optics.halo_core_px");
  LIMBNAV_REQUIRE(
      optics.halo_exponent > 1.0,
      "optics.halo_exponent: must be > 1, got " << optics.halo_exponent);
  require_fraction(optics.ghost_fraction, "optics.ghost_fraction");
  require_positive(optics.ghost_blur_sigma_px, "optics.ghost_blur_sigma_px");
  require_positive(optics.ghost_magnification, "optics.ghost_magnification");
  require_fraction(optics.stray_fraction, "optics.stray_fraction");
  LIMBNAV_REQUIRE(optics.stray_gradient >= 0.0 && optics.stray_gradient < 1.0,
                  "optics.stray_gradient: must be in [0, 1), got "
                      << optics.stray_gradient);
  LIMBNAV_REQUIRE(
      optics.halo_fraction + optics.ghost_fraction + optics.stray_fraction <
          1.0,
      "optics: halo, ghost and stray fractions must sum to < 1");
  LIMBNAV_REQUIRE(detector.bits >= 1 && detector.bits <= 16,
                  "detector.bits: must be in [1, 16], got " << detector.bits);
  require_positive(detector.gain_e_per_dn, "detector.gain_e_per_dn");
  require_non_negative(detector.bias_dn, "detector.bias_dn");
  require_non_negative(detector.dark_current_e_s, "detector.dark_current_e_s");
  require_non_negative(detector.read_noise_e, "detector.read_noise_e");
  require_fraction(detector.prnu_rms, "detector.prnu_rms");
  require_positive(detector.full_well_e, "detector.full_well_e");
  require_positive(radiometry.solar_irradiance_1au_w_m2,
                   "radiometry.solar_irradiance_1au_w_m2");
  require_positive(radiometry.aperture_diameter_m,
                   "radiometry.aperture_diameter_m");
  LIMBNAV_REQUIRE(radiometry.optical_transmission > 0.0 &&
                      radiometry.optical_transmission <= 1.0,
                  "radiometry.optical_transmission: must be in (0, 1]");
  LIMBNAV_REQUIRE(radiometry.quantum_efficiency > 0.0 &&
                      radiometry.quantum_efficiency <= 1.0,
                  "radiometry.quantum_efficiency: must be in (0, 1]");
  require_positive(radiometry.effective_wavelength_nm,
                   "radiometry.effective_wavelength_nm");
  LIMBNAV_REQUIRE(
      str.threshold_dn >= 0 && str.threshold_dn <= 65535,
      "str.threshold_dn: must be in [0, 65535], got " << str.threshold_dn);
  LIMBNAV_REQUIRE(str.threshold_dn < detector.SaturationDn(),
                  "str.threshold_dn: " << str.threshold_dn
                                       << " is not below the saturation "
                                       << detector.SaturationDn() << " DN of a "
                                       << detector.bits << "-bit detector");
  LIMBNAV_REQUIRE(str.max_segments >= 0, "str.max_segments: must be >= 0");
  LIMBNAV_REQUIRE(str.min_length >= 1, "str.min_length: must be >= 1");
  LIMBNAV_REQUIRE(
      str.window_size_px >= 3 && str.window_size_px % 2 == 1,
      "str.window_size_px: must be odd and >= 3, got " << str.window_size_px);
  require_positive(moon.radius_km, "moon.radius_km");
  LIMBNAV_REQUIRE(moon.photometry == "lunar_lambert" ||
                      moon.photometry == "lommel_seeliger" ||
                      moon.photometry == "lambert" || moon.photometry == "flat",
                  "moon.photometry: must be lunar_lambert, lommel_seeliger, "
                  "lambert or flat, got '"
                      << moon.photometry << "'");
  require_positive(moon.normal_albedo, "moon.normal_albedo");
  LIMBNAV_REQUIRE(
      moon.shape == "lola_dem" || moon.shape == "sphere",
      "moon.shape: must be lola_dem or sphere, got '" << moon.shape << "'");
  LIMBNAV_REQUIRE(
      std::isfinite(limb.radius_bias_px) &&
          std::abs(limb.radius_bias_px) < LimbCalibration::kMaxCorrectionPx,
      "limb.radius_bias_px: must be finite and within "
          << LimbCalibration::kMaxCorrectionPx << " px, got "
          << limb.radius_bias_px);
  require_non_negative(limb.radius_bias_sigma_px, "limb.radius_bias_sigma_px");
  LIMBNAV_REQUIRE(
      std::isfinite(limb.sun_offset_px) &&
          std::abs(limb.sun_offset_px) < LimbCalibration::kMaxCorrectionPx,
      "limb.sun_offset_px: must be finite and within "
          << LimbCalibration::kMaxCorrectionPx << " px, got "
          << limb.sun_offset_px);
  require_non_negative(limb.sun_offset_sigma_px, "limb.sun_offset_sigma_px");
  const CalibrationUncertainty& u = uncertainty;
  require_non_negative(u.focal_length_px, "uncertainty.focal_length_px");
  require_non_negative(u.principal_point_px, "uncertainty.principal_point_px");
  require_non_negative(u.distortion_fraction,
                       "uncertainty.distortion_fraction");
  require_non_negative(u.misalignment_arcsec,
                       "uncertainty.misalignment_arcsec");
  require_non_negative(u.psf_sigma_fraction, "uncertainty.psf_sigma_fraction");
  require_non_negative(u.flux_fraction, "uncertainty.flux_fraction");
  require_non_negative(u.halo_ghost_fraction,
                       "uncertainty.halo_ghost_fraction");
  require_non_negative(u.attitude.white_arcsec,
                       "uncertainty.attitude_white_arcsec");
  require_non_negative(u.attitude.markov_arcsec,
                       "uncertainty.attitude_markov_arcsec");
  require_positive(u.attitude.markov_tau_s,
                   "uncertainty.attitude_markov_tau_s");
}

std::filesystem::path SensorCalibration::ShapeDir() const {
  const std::filesystem::path dir(moon.shape_dir);
  return dir.is_absolute() ? dir : DatasetsDir() / dir;
}

SensorCalibration ParseCalibration(const std::string& yaml_text,
                                   const std::string& source) {
  const YamlNode root = YamlNode::Parse(yaml_text, source);
  SensorCalibration c;
  const std::string format = root.GetString("format");
  LIMBNAV_REQUIRE(format == kFormat,
                  root.Where("format") << ": expected '" << kFormat
                                       << "', got '" << format << "'");
  c.source = root.GetString("source");
  LIMBNAV_REQUIRE(c.source == "preflight" || c.source == "truth" ||
                      c.source == "batch" || c.source == "manual",
                  root.Where("source")
                      << ": must be preflight, truth, batch or manual, got '"
                      << c.source << "'");
  c.comment = root.GetString("comment", "");
  c.camera = CameraFromYaml(root.Child("camera"));
  {
    const YamlNode n = root.Child("mounting");
    c.cam_from_body = n.GetUnitQuaternion("cam_from_body_wxyz");
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = root.Child("optics");
    OpticsCalibration& o = c.optics;
    o.psf_model = n.GetString("psf_model");
    o.psf_sigma_px = n.GetDouble("psf_sigma_px");
    o.halo_fraction = n.GetDouble("halo_fraction");
    o.halo_core_px = n.GetDouble("halo_core_px");
    o.halo_exponent = n.GetDouble("halo_exponent");
    o.ghost_fraction = n.GetDouble("ghost_fraction");
    o.ghost_blur_sigma_px = n.GetDouble("ghost_blur_sigma_px");
    o.ghost_magnification = n.GetDouble("ghost_magnification");
    o.stray_fraction = n.GetDouble("stray_fraction");
    o.stray_gradient = n.GetDouble("stray_gradient");
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = root.Child("detector");
    DetectorCalibration& d = c.detector;
    d.bits = n.GetInt("bits");
    d.gain_e_per_dn = n.GetDouble("gain_e_per_dn");
    d.bias_dn = n.GetDouble("bias_dn");
    d.dark_current_e_s = n.GetDouble("dark_current_e_s");
    d.read_noise_e = n.GetDouble("read_noise_e");
    d.prnu_rms = n.GetDouble("prnu_rms");
    d.full_well_e = n.GetDouble("full_well_e");
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = root.Child("radiometry");
    RadiometryCalibration& r = c.radiometry;
    r.solar_irradiance_1au_w_m2 = n.GetDouble("solar_irradiance_1au_w_m2");
    r.aperture_diameter_m = n.GetDouble("aperture_diameter_m");
    r.optical_transmission = n.GetDouble("optical_transmission");
    r.quantum_efficiency = n.GetDouble("quantum_efficiency");
    r.effective_wavelength_nm = n.GetDouble("effective_wavelength_nm");
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = root.Child("str");
    StrCalibration& s = c.str;
    s.threshold_dn = n.GetInt("threshold_dn");
    s.max_segments = n.GetInt("max_segments");
    s.min_length = n.GetInt("min_length");
    s.window_size_px = n.GetInt("window_size_px");
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = root.Child("moon");
    MoonModelCalibration& m = c.moon;
    m.radius_km = n.GetDouble("radius_km");
    m.photometry = n.GetString("photometry");
    m.normal_albedo = n.GetDouble("normal_albedo");
    m.phase_function = n.GetBool("phase_function");
    m.shape = n.GetString("shape");
    m.shape_dir = n.GetString("shape_dir", "moon");
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = root.Child("limb");
    c.limb.radius_bias_px = n.GetDouble("radius_bias_px");
    c.limb.radius_bias_sigma_px = n.GetDouble("radius_bias_sigma_px");
    // Optional (0): files written before the Sun offset existed still read.
    c.limb.sun_offset_px = n.GetDouble("sun_offset_px", 0.0);
    c.limb.sun_offset_sigma_px = n.GetDouble("sun_offset_sigma_px", 0.0);
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = root.Child("uncertainty");
    CalibrationUncertainty& u = c.uncertainty;
    u.focal_length_px = n.GetDouble("focal_length_px");
    u.principal_point_px = n.GetDouble("principal_point_px");
    u.distortion_fraction = n.GetDouble("distortion_fraction");
    u.misalignment_arcsec = n.GetDouble("misalignment_arcsec");
    u.psf_sigma_fraction = n.GetDouble("psf_sigma_fraction");
    u.flux_fraction = n.GetDouble("flux_fraction");
    u.halo_ghost_fraction = n.GetDouble("halo_ghost_fraction");
    u.attitude.white_arcsec = n.GetDouble("attitude_white_arcsec");
    u.attitude.markov_arcsec = n.GetDouble("attitude_markov_arcsec");
    u.attitude.markov_tau_s = n.GetDouble("attitude_markov_tau_s");
    n.RequireAllKeysUsed();
  }
  root.RequireAllKeysUsed();
  try {
    c.Check();
  } catch (const Error& e) {
    ThrowError(source + ": " + e.what());
  }
  return c;
}

SensorCalibration LoadCalibrationFile(const std::filesystem::path& path) {
  return ParseCalibration(ReadFileToString(path), path.string());
}

std::string CalibrationToYaml(const SensorCalibration& c) {
  std::ostringstream os;
  os << "# limbnav calibration: what the navigation chain knows of its "
        "sensor (docs/calibration.md).\n"
     << "format: " << kFormat << "\n"
     << "source: " << c.source << "\n";
  if (!c.comment.empty()) {
    std::string comment = c.comment;  // one line, no double quotes
    for (char& ch : comment) {
      if (ch == '"' || ch == '\n' || ch == '\r') ch = '\'';
    }
    os << "comment: \"" << comment << "\"\n";
  }
  os << "camera:\n" << CameraToYaml(c.camera, 2);
  const Eigen::Quaterniond q = c.cam_from_body.w() < 0.0
                                   ? Eigen::Quaterniond(-c.cam_from_body.w(),
                                                        -c.cam_from_body.x(),
                                                        -c.cam_from_body.y(),
                                                        -c.cam_from_body.z())
                                   : c.cam_from_body;
  os << "mounting:\n  cam_from_body_wxyz: [" << Num(q.w()) << ", " << Num(q.x())
     << ", " << Num(q.y()) << ", " << Num(q.z()) << "]\n";
  const OpticsCalibration& o = c.optics;
  os << "optics:\n"
     << "  psf_model: " << o.psf_model << "\n"
     << "  psf_sigma_px: " << Num(o.psf_sigma_px) << "\n"
     << "  halo_fraction: " << Num(o.halo_fraction) << "\n"
     << "  halo_core_px: " << Num(o.halo_core_px) << "\n"
     << "  halo_exponent: " << Num(o.halo_exponent) << "\n"
     << "  ghost_fraction: " << Num(o.ghost_fraction) << "\n"
     << "  ghost_blur_sigma_px: " << Num(o.ghost_blur_sigma_px) << "\n"
     << "  ghost_magnification: " << Num(o.ghost_magnification) << "\n"
     << "  stray_fraction: " << Num(o.stray_fraction) << "\n"
     << "  stray_gradient: " << Num(o.stray_gradient) << "\n";
  const DetectorCalibration& d = c.detector;
  os << "detector:\n"
     << "  bits: " << d.bits << "\n"
     << "  gain_e_per_dn: " << Num(d.gain_e_per_dn) << "\n"
     << "  bias_dn: " << Num(d.bias_dn) << "\n"
     << "  dark_current_e_s: " << Num(d.dark_current_e_s) << "\n"
     << "  read_noise_e: " << Num(d.read_noise_e) << "\n"
     << "  prnu_rms: " << Num(d.prnu_rms) << "\n"
     << "  full_well_e: " << Num(d.full_well_e) << "\n";
  const RadiometryCalibration& r = c.radiometry;
  os << "radiometry:\n"
     << "  solar_irradiance_1au_w_m2: " << Num(r.solar_irradiance_1au_w_m2)
     << "\n"
     << "  aperture_diameter_m: " << Num(r.aperture_diameter_m) << "\n"
     << "  optical_transmission: " << Num(r.optical_transmission) << "\n"
     << "  quantum_efficiency: " << Num(r.quantum_efficiency) << "\n"
     << "  effective_wavelength_nm: " << Num(r.effective_wavelength_nm) << "\n";
  os << "str:\n"
     << "  threshold_dn: " << c.str.threshold_dn << "\n"
     << "  max_segments: " << c.str.max_segments << "\n"
     << "  min_length: " << c.str.min_length << "\n"
     << "  window_size_px: " << c.str.window_size_px << "\n";
  const MoonModelCalibration& m = c.moon;
  os << "moon:\n"
     << "  radius_km: " << Num(m.radius_km) << "\n"
     << "  photometry: " << m.photometry << "\n"
     << "  normal_albedo: " << Num(m.normal_albedo) << "\n"
     << "  phase_function: " << (m.phase_function ? "true" : "false") << "\n"
     << "  shape: " << m.shape << "\n"
     << "  shape_dir: " << m.shape_dir << "\n";
  os << "limb:\n"
     << "  radius_bias_px: " << Num(c.limb.radius_bias_px) << "\n"
     << "  radius_bias_sigma_px: " << Num(c.limb.radius_bias_sigma_px) << "\n"
     << "  sun_offset_px: " << Num(c.limb.sun_offset_px) << "\n"
     << "  sun_offset_sigma_px: " << Num(c.limb.sun_offset_sigma_px) << "\n";
  const CalibrationUncertainty& u = c.uncertainty;
  os << "uncertainty:\n"
     << "  focal_length_px: " << Num(u.focal_length_px) << "\n"
     << "  principal_point_px: " << Num(u.principal_point_px) << "\n"
     << "  distortion_fraction: " << Num(u.distortion_fraction) << "\n"
     << "  misalignment_arcsec: " << Num(u.misalignment_arcsec) << "\n"
     << "  psf_sigma_fraction: " << Num(u.psf_sigma_fraction) << "\n"
     << "  flux_fraction: " << Num(u.flux_fraction) << "\n"
     << "  halo_ghost_fraction: " << Num(u.halo_ghost_fraction) << "\n"
     << "  attitude_white_arcsec: " << Num(u.attitude.white_arcsec) << "\n"
     << "  attitude_markov_arcsec: " << Num(u.attitude.markov_arcsec) << "\n"
     << "  attitude_markov_tau_s: " << Num(u.attitude.markov_tau_s) << "\n";
  return os.str();
}

void WriteCalibrationFile(const std::filesystem::path& path,
                          const SensorCalibration& calibration) {
  calibration.Check();
  WriteFileAtomic(path, CalibrationToYaml(calibration));
}

std::filesystem::path CalibrationPathFor(const std::filesystem::path& dataset,
                                         const std::filesystem::path& file) {
  if (!file.empty()) {
    LIMBNAV_REQUIRE(std::filesystem::exists(file),
                    file.string() << ": calibration file not found");
    return file;
  }
  const std::filesystem::path in_dataset = dataset / "calibration.yaml";
  LIMBNAV_REQUIRE(std::filesystem::exists(in_dataset),
                  in_dataset.string()
                      << ": missing; give the sensor's calibration with "
                         "--calibration FILE (docs/calibration.md)");
  return in_dataset;
}

}  // namespace limbnav
