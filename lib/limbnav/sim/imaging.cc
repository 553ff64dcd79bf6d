#include "limbnav/sim/imaging.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>

#include "glog/logging.h"
#include "limbnav/astro/ephemeris.h"
#include "limbnav/astro/star_catalog.h"
#include "limbnav/io/csv.h"
#include "limbnav/io/png_io.h"
#include "limbnav/io/yaml_reader.h"
#include "limbnav/moon/moon_orientation.h"
#include "limbnav/sim/scenario.h"
#include "limbnav/str/str_io.h"
#include "limbnav/util/error.h"
#include "limbnav/util/parallel.h"
#include "limbnav/util/progress.h"

namespace limbnav {

namespace {

// Exposure at which the Moon is ray-cast once per frame; both datasets are
// scaled from it (the expected electrons are linear in exposure).
constexpr double kReferenceExposureS = 1.0;

std::string Num(double v) { return FormatNumber(v); }

// A value stored in SI units and written in the file's unit: the shortest
// decimal of file_per_si * stored_si that the reader, which multiplies by
// si_per_file, turns back into stored_si exactly, so that writing a
// scenario read from its own output gives the same text. (17 digits of the
// product are not enough: 9 ms is stored as 1e-3 * 9 = 0.009000000000000001
// s, written as 9.0000000000000018 ms and read back as 0.009000000000000003
// s; fuzz/fuzz_scenario found it.)
std::string NumInUnit(double stored_si, double file_per_si,
                      double si_per_file) {
  const double in_file = file_per_si * stored_si;
  // Plain notation first (20, not 2e+01), then the shortest with an
  // exponent, then 17 digits.
  std::string with_exponent;
  for (int digits = 1; digits <= 17; ++digits) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.*g", digits, in_file);
    if (si_per_file * std::strtod(buffer, nullptr) != stored_si) continue;
    if (std::strchr(buffer, 'e') == nullptr) return buffer;
    if (with_exponent.empty()) with_exponent = buffer;
  }
  return with_exponent.empty() ? FormatNumber(in_file) : with_exponent;
}

}  // namespace

void StarFrameSpec::Check() const {
  LIMBNAV_REQUIRE(every_n_epochs >= 0,
                  "imaging.star_frames.every_n_epochs must be >= 0 (0 = off)");
  LIMBNAV_REQUIRE(exposure_s > 0.0 && exposure_s <= 10.0,
                  "imaging.star_frames.exposure_ms must be in (0, 10000]");
  LIMBNAV_REQUIRE(offset_deg > 0.0 && offset_deg <= 180.0,
                  "imaging.star_frames.offset_deg must be in (0, 180]");
  LIMBNAV_REQUIRE(threshold_dn >= 0 && threshold_dn < 65535,
                  "imaging.star_frames.threshold_dn must be in [0, 65535) "
                  "(0 = derived from the detector)");
}

int StarFrameThresholdDn(const StarFrameSpec& spec,
                         const SensorOptions& sensor) {
  if (spec.threshold_dn > 0) return spec.threshold_dn;
  const double dark_e = sensor.dark_current_e_s * spec.exposure_s;
  const double sigma_e =
      std::sqrt(sensor.read_noise_e * sensor.read_noise_e + dark_e +
                (sensor.dsnu_rms * dark_e) * (sensor.dsnu_rms * dark_e));
  return static_cast<int>(std::ceil(sensor.bias_dn + (dark_e + 6.0 * sigma_e) /
                                                         sensor.gain_e_per_dn));
}

void ImagingSpec::Check() const {
  star_frames.Check();
  moon.Check();
  radiometry.Check();
  sensor.Check();
  overexposure.Check();
  star_field.Check();
  LIMBNAV_REQUIRE(nominal_fill_fraction > 0.0 && nominal_fill_fraction < 1.0,
                  "imaging.nominal_fill_fraction must be in (0, 1)");
  LIMBNAV_REQUIRE(segments.threshold_dn >= 0 && segments.threshold_dn < 65535,
                  "imaging.str.threshold_dn must be in [0, 65535)");
  LIMBNAV_REQUIRE(segments.max_segments >= 0,
                  "imaging.str.max_segments must not be negative");
  LIMBNAV_REQUIRE(segments.min_length >= 1,
                  "imaging.str.min_length must be >= 1");
  for (double ms : exposure_sweep_ms) {
    LIMBNAV_REQUIRE(
        ms > 0.0 && ms <= 10000.0,
        "imaging.exposure_sweep_ms: " << ms << " is not in (0, 10000] ms");
  }
}

ImagingSpec ParseImagingSpec(const YamlNode& node) {
  ImagingSpec s;
  {
    const YamlNode n = node.Child("moon");
    const std::string shape = n.GetString("shape", "lola_dem");
    try {
      s.moon.shape = ParseMoonShapeModel(shape.c_str());
      s.moon.photometry.model = ParseReflectanceModel(
          n.GetString("photometry", "lunar_lambert").c_str());
    } catch (const Error& e) {
      ThrowError(n.Where("shape") + ": " + e.what());
    }
    s.moon.photometry.normal_albedo =
        n.GetPositive("normal_albedo", s.moon.photometry.normal_albedo);
    s.moon.photometry.phase_function =
        n.GetBool("phase_function", s.moon.photometry.phase_function);
    s.moon.boundary_samples_per_axis =
        n.GetInt("boundary_samples_per_axis", s.moon.boundary_samples_per_axis);
    s.moon.cast_shadows = n.GetBool("cast_shadows", s.moon.cast_shadows);
    s.dem_dir = n.GetString("dem_dir", s.dem_dir);
    if (n.Has("hapke")) {
      const YamlNode h = n.Child("hapke");
      HapkeParameters& p = s.moon.photometry.hapke;
      p.single_scattering_albedo =
          h.GetPositive("w", p.single_scattering_albedo);
      p.hg_b = h.GetNonNegative("b", p.hg_b);
      p.hg_c = h.GetDouble("c", p.hg_c);
      p.shoe_amplitude = h.GetNonNegative("shoe_amplitude", p.shoe_amplitude);
      p.shoe_width = h.GetPositive("shoe_width", p.shoe_width);
      p.roughness_deg = h.GetNonNegative("roughness_deg", p.roughness_deg);
      h.RequireAllKeysUsed();
      try {
        p.Check();
      } catch (const Error& e) {
        ThrowError(h.Where("") + ": " + e.what());
      }
    }
    if (n.Has("roughness")) {
      const YamlNode r = n.Child("roughness");
      RoughnessOptions& o = s.moon.roughness;
      o.enabled = r.GetBool("enabled", o.enabled);
      o.rms_height_m = r.GetNonNegative("rms_height_m", o.rms_height_m);
      o.hurst = r.GetPositive("hurst", o.hurst);
      o.min_wavelength_km =
          r.GetPositive("min_wavelength_km", o.min_wavelength_km);
      o.max_wavelength_km =
          r.GetPositive("max_wavelength_km", o.max_wavelength_km);
      o.seed = r.GetUint64("seed", o.seed);
      r.RequireAllKeysUsed();
      try {
        o.Check();
        LIMBNAV_REQUIRE(!o.enabled || s.moon.shape == MoonShapeModel::kLolaDem,
                        "roughness needs shape lola_dem");
      } catch (const Error& e) {
        ThrowError(r.Where("") + ": " + e.what());
      }
    }
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = node.Child("radiometry");
    Radiometry& r = s.radiometry;
    r.solar_irradiance_1au_w_m2 =
        n.GetPositive("solar_irradiance_1au_w_m2", r.solar_irradiance_1au_w_m2);
    r.aperture_diameter_m =
        n.GetPositive("aperture_diameter_m", r.aperture_diameter_m);
    r.optical_transmission =
        n.GetPositive("optical_transmission", r.optical_transmission);
    r.quantum_efficiency =
        n.GetPositive("quantum_efficiency", r.quantum_efficiency);
    r.effective_wavelength_m =
        1e-9 * n.GetPositive("effective_wavelength_nm",
                             1e9 * r.effective_wavelength_m);
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = node.Child("sensor");
    SensorOptions& o = s.sensor;
    if (n.Has("psf")) {
      // imaging.sensor.psf: {model: gaussian | core_wing, ...}.
      if (n.Has("psf_sigma_px") || n.Has("psf_kernel_file")) {
        ThrowError(n.Where("psf") +
                   ": give psf or psf_sigma_px / psf_kernel_file, not both");
      }
      const YamlNode p = n.Child("psf");
      const std::string model = p.GetString("model", "gaussian");
      if (model == "gaussian") {
        o.psf = PsfModel::Gaussian(p.GetPositive("sigma_px", o.psf.sigma_px));
      } else if (model == "core_wing") {
        CoreWingPsf c;
        c.core_sigma_px = p.GetPositive("core_sigma_px", c.core_sigma_px);
        c.wing_fraction = p.GetNonNegative("wing_fraction", c.wing_fraction);
        c.wing_core_px = p.GetPositive("wing_core_px", c.wing_core_px);
        c.wing_exponent = p.GetPositive("wing_exponent", c.wing_exponent);
        c.radius_px = p.GetInt("radius_px", c.radius_px);
        try {
          o.psf = PsfModel::CoreWing(c);
        } catch (const Error& e) {
          ThrowError(p.Where("") + ": " + e.what());
        }
      } else {
        ThrowError(p.Where("model") + ": unknown PSF model '" + model +
                   "' (gaussian, core_wing)");
      }
      p.RequireAllKeysUsed();
    } else {
      const double psf_sigma = n.GetPositive("psf_sigma_px", o.psf.sigma_px);
      const std::string kernel = n.GetString("psf_kernel_file", "");
      o.psf = kernel.empty() ? PsfModel::Gaussian(psf_sigma)
                             : PsfModel::FromFile(DatasetsDir() / kernel);
    }
    o.prnu_rms = n.GetNonNegative("prnu_rms", o.prnu_rms);
    o.dark_current_e_s =
        n.GetNonNegative("dark_current_e_s", o.dark_current_e_s);
    o.dsnu_rms = n.GetNonNegative("dsnu_rms", o.dsnu_rms);
    o.read_noise_e = n.GetNonNegative("read_noise_e", o.read_noise_e);
    o.gain_e_per_dn = n.GetPositive("gain_e_per_dn", o.gain_e_per_dn);
    o.bias_dn = n.GetNonNegative("bias_dn", o.bias_dn);
    o.bits = n.GetInt("bits", o.bits);
    o.full_well_e = n.GetPositive("full_well_e", o.full_well_e);
    o.shot_noise = n.GetBool("shot_noise", o.shot_noise);
    s.sensor_seed = n.GetUint64("pattern_seed", 1);
    s.noise_seed = n.GetUint64("noise_seed", 2);
    n.RequireAllKeysUsed();
    try {
      o.Check();
    } catch (const Error& e) {
      ThrowError(n.Where("") + ": " + e.what());
    }
  }
  s.nominal_fill_fraction = node.Child("nominal").GetPositive(
      "fill_fraction", s.nominal_fill_fraction);
  {
    const YamlNode n = node.Child("overexposed");
    OverexposureOptions& o = s.overexposure;
    o.exposure_s = 1e-3 * n.GetPositive("exposure_ms", 1e3 * o.exposure_s);
    o.halo_fraction = n.GetNonNegative("halo_fraction", o.halo_fraction);
    o.halo_core_px = n.GetPositive("halo_core_px", o.halo_core_px);
    o.halo_exponent = n.GetPositive("halo_exponent", o.halo_exponent);
    o.ghost_fraction = n.GetNonNegative("ghost_fraction", o.ghost_fraction);
    o.ghost_blur_sigma_px =
        n.GetPositive("ghost_blur_sigma_px", o.ghost_blur_sigma_px);
    o.stray_fraction = n.GetNonNegative("stray_fraction", o.stray_fraction);
    o.stray_gradient = n.GetNonNegative("stray_gradient", o.stray_gradient);
    o.blooming = n.GetBool("blooming", o.blooming);
    o.anti_blooming_efficiency = n.GetNonNegative("anti_blooming_efficiency",
                                                  o.anti_blooming_efficiency);
    if (n.Has("exposure_sweep_ms"))
      s.exposure_sweep_ms = n.GetDoubleList("exposure_sweep_ms");
    n.RequireAllKeysUsed();
    try {
      o.Check();
    } catch (const Error& e) {
      ThrowError(n.Where("") + ": " + e.what());
    }
  }
  {
    const YamlNode n = node.Child("stars");
    s.stars = n.GetBool("enabled", s.stars);
    s.star_catalog = n.GetString("catalog", s.star_catalog);
    s.star_field.faintest_vmag =
        n.GetDouble("faintest_vmag", s.star_field.faintest_vmag);
    n.RequireAllKeysUsed();
  }
  if (node.Has("star_frames")) {
    const YamlNode n = node.Child("star_frames");
    StarFrameSpec& f = s.star_frames;
    f.every_n_epochs = n.GetInt("every_n_epochs", f.every_n_epochs);
    f.exposure_s = 1e-3 * n.GetPositive("exposure_ms", 1e3 * f.exposure_s);
    f.offset_deg = n.GetPositive("offset_deg", f.offset_deg);
    f.threshold_dn = n.GetInt("threshold_dn", f.threshold_dn);
    n.RequireAllKeysUsed();
  }
  {
    const YamlNode n = node.Child("str");
    s.segments.threshold_dn = n.GetInt("threshold_dn", s.segments.threshold_dn);
    s.segments.max_segments = n.GetInt("max_segments", s.segments.max_segments);
    s.segments.min_length = n.GetInt("min_length", s.segments.min_length);
    n.RequireAllKeysUsed();
  }
  node.RequireAllKeysUsed();
  try {
    s.Check();
  } catch (const Error& e) {
    ThrowError(node.Where("") + ": " + e.what());
  }
  return s;
}

std::string ImagingSpecToYaml(const ImagingSpec& s) {
  std::ostringstream os;
  os << "imaging:\n";
  os << "  moon:\n";
  os << "    shape: " << MoonShapeModelName(s.moon.shape) << "\n";
  os << "    dem_dir: " << s.dem_dir << "\n";
  os << "    photometry: " << ReflectanceModelName(s.moon.photometry.model)
     << "\n";
  os << "    normal_albedo: " << Num(s.moon.photometry.normal_albedo) << "\n";
  os << "    phase_function: "
     << (s.moon.photometry.phase_function ? "true" : "false") << "\n";
  os << "    boundary_samples_per_axis: " << s.moon.boundary_samples_per_axis
     << "\n";
  os << "    cast_shadows: " << (s.moon.cast_shadows ? "true" : "false")
     << "\n";
  if (s.moon.photometry.model == ReflectanceModel::kHapke) {
    const HapkeParameters& h = s.moon.photometry.hapke;
    os << "    hapke:\n";
    os << "      w: " << Num(h.single_scattering_albedo) << "\n";
    os << "      b: " << Num(h.hg_b) << "\n";
    os << "      c: " << Num(h.hg_c) << "\n";
    os << "      shoe_amplitude: " << Num(h.shoe_amplitude) << "\n";
    os << "      shoe_width: " << Num(h.shoe_width) << "\n";
    os << "      roughness_deg: " << Num(h.roughness_deg) << "\n";
  }
  if (s.moon.roughness.enabled) {
    const RoughnessOptions& r = s.moon.roughness;
    os << "    roughness:\n";
    os << "      enabled: true\n";
    os << "      rms_height_m: " << Num(r.rms_height_m) << "\n";
    os << "      hurst: " << Num(r.hurst) << "\n";
    os << "      min_wavelength_km: " << Num(r.min_wavelength_km) << "\n";
    os << "      max_wavelength_km: " << Num(r.max_wavelength_km) << "\n";
    os << "      seed: " << r.seed << "\n";
  }
  const Radiometry& r = s.radiometry;
  os << "  radiometry:\n";
  os << "    solar_irradiance_1au_w_m2: " << Num(r.solar_irradiance_1au_w_m2)
     << "\n";
  os << "    aperture_diameter_m: " << Num(r.aperture_diameter_m) << "\n";
  os << "    optical_transmission: " << Num(r.optical_transmission) << "\n";
  os << "    quantum_efficiency: " << Num(r.quantum_efficiency) << "\n";
  os << "    effective_wavelength_nm: "
     << NumInUnit(r.effective_wavelength_m, 1e9, 1e-9) << "\n";
  const SensorOptions& o = s.sensor;
  os << "  sensor:\n";
  if (o.psf.is_core_wing) {
    const CoreWingPsf& c = o.psf.core_wing;
    os << "    psf:\n";
    os << "      model: core_wing\n";
    os << "      core_sigma_px: " << Num(c.core_sigma_px) << "\n";
    os << "      wing_fraction: " << Num(c.wing_fraction) << "\n";
    os << "      wing_core_px: " << Num(c.wing_core_px) << "\n";
    os << "      wing_exponent: " << Num(c.wing_exponent) << "\n";
    os << "      radius_px: " << c.radius_px << "\n";
  } else {
    os << "    psf_sigma_px: " << Num(o.psf.sigma_px) << "\n";
  }
  os << "    prnu_rms: " << Num(o.prnu_rms) << "\n";
  os << "    dark_current_e_s: " << Num(o.dark_current_e_s) << "\n";
  os << "    dsnu_rms: " << Num(o.dsnu_rms) << "\n";
  os << "    read_noise_e: " << Num(o.read_noise_e) << "\n";
  os << "    gain_e_per_dn: " << Num(o.gain_e_per_dn) << "\n";
  os << "    bias_dn: " << Num(o.bias_dn) << "\n";
  os << "    bits: " << o.bits << "\n";
  os << "    full_well_e: " << Num(o.full_well_e) << "\n";
  os << "    shot_noise: " << (o.shot_noise ? "true" : "false") << "\n";
  os << "    pattern_seed: " << s.sensor_seed << "\n";
  os << "    noise_seed: " << s.noise_seed << "\n";
  os << "  nominal:\n";
  os << "    fill_fraction: " << Num(s.nominal_fill_fraction) << "\n";
  const OverexposureOptions& x = s.overexposure;
  os << "  overexposed:\n";
  os << "    exposure_ms: " << NumInUnit(x.exposure_s, 1e3, 1e-3) << "\n";
  os << "    halo_fraction: " << Num(x.halo_fraction) << "\n";
  os << "    halo_core_px: " << Num(x.halo_core_px) << "\n";
  os << "    halo_exponent: " << Num(x.halo_exponent) << "\n";
  os << "    ghost_fraction: " << Num(x.ghost_fraction) << "\n";
  os << "    ghost_blur_sigma_px: " << Num(x.ghost_blur_sigma_px) << "\n";
  os << "    stray_fraction: " << Num(x.stray_fraction) << "\n";
  os << "    stray_gradient: " << Num(x.stray_gradient) << "\n";
  os << "    blooming: " << (x.blooming ? "true" : "false") << "\n";
  os << "    anti_blooming_efficiency: " << Num(x.anti_blooming_efficiency)
     << "\n";
  os << "    exposure_sweep_ms: [";
  for (std::size_t i = 0; i < s.exposure_sweep_ms.size(); ++i) {
    os << (i ? ", " : "") << Num(s.exposure_sweep_ms[i]);
  }
  os << "]\n";
  os << "  stars:\n";
  os << "    enabled: " << (s.stars ? "true" : "false") << "\n";
  os << "    catalog: " << s.star_catalog << "\n";
  os << "    faintest_vmag: " << Num(s.star_field.faintest_vmag) << "\n";
  // Written only when on, so that scenario.yaml of a dataset without star
  // frames is what it was before they existed.
  if (s.star_frames.enabled()) {
    os << "  star_frames:\n";
    os << "    every_n_epochs: " << s.star_frames.every_n_epochs << "\n";
    os << "    exposure_ms: " << NumInUnit(s.star_frames.exposure_s, 1e3, 1e-3)
       << "\n";
    os << "    offset_deg: " << Num(s.star_frames.offset_deg) << "\n";
    os << "    threshold_dn: " << s.star_frames.threshold_dn << "\n";
  }
  os << "  str:\n";
  os << "    threshold_dn: " << s.segments.threshold_dn << "\n";
  os << "    max_segments: " << s.segments.max_segments << "\n";
  os << "    min_length: " << s.segments.min_length << "\n";
  return os.str();
}

ImagingSpec IdealWorldImaging(const ImagingSpec& spec) {
  ImagingSpec ideal = spec;
  ideal.moon.photometry.model = ReflectanceModel::kLunarLambert;
  ideal.moon.photometry.hapke = HapkeParameters{};
  ideal.moon.roughness = RoughnessOptions{};
  ideal.sensor.psf = PsfModel::Gaussian(1.0);
  return ideal;
}

namespace {

int CountAtLeast(const cv::Mat& dn, int level) {
  int count = 0;
  for (int r = 0; r < dn.rows; ++r) {
    const uint16_t* row = dn.ptr<uint16_t>(r);
    for (int c = 0; c < dn.cols; ++c) count += row[c] >= level;
  }
  return count;
}

// See FrameImaging::overexposed_lit_limb_radius_px.
double LitLimbRadiusPx(const cv::Mat& dn,
                       int level,
                       const Eigen::Vector2d& center,
                       double alpha_sun_rad,
                       double radius_px) {
  std::vector<double> radii;
  for (int a = -45; a <= 45; ++a) {
    const double angle = alpha_sun_rad + a * M_PI / 180.0;
    // TowardSunInImage convention (ip/light.h): t = (sin a, -cos a).
    const Eigen::Vector2d dir(std::sin(angle), -std::cos(angle));
    double outermost = 0.0;
    for (double r = 0.0; r < 3.0 * radius_px + 50.0; r += 0.25) {
      const Eigen::Vector2d p = center + r * dir;
      const int u = static_cast<int>(std::lround(p.x()));
      const int v = static_cast<int>(std::lround(p.y()));
      if (u < 0 || v < 0 || u >= dn.cols || v >= dn.rows) break;
      if (dn.at<uint16_t>(v, u) >= level) outermost = r;
    }
    radii.push_back(outermost);
  }
  std::nth_element(
      radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  return radii[radii.size() / 2];
}

std::string FrameName(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%04d", frame);
  return name;
}

}  // namespace

DatasetImager::DatasetImager(const Scenario& scenario, bool sweep)
    : spec_(scenario.imaging),
      camera_(scenario.camera),
      epoch_tdb_s_(scenario.epoch_tdb_s()),
      sensor_(scenario.imaging.sensor,
              scenario.camera.width_px,
              scenario.camera.height_px,
              scenario.imaging.sensor_seed),
      overexposure_(scenario.imaging.overexposure, scenario.camera),
      saturated_dn_(scenario.imaging.sensor.MaxDn()) {
  std::shared_ptr<const LunarDem> dem;
  if (spec_.moon.shape == MoonShapeModel::kLolaDem) {
    dem = std::make_shared<const LunarDem>(
        LunarDem::LoadLdem4((DatasetsDir() / spec_.dem_dir).string()));
  }
  if (spec_.stars) {
    // Proper motion applied to the scenario epoch.
    catalog_ =
        ReadBsc5Catalog(DatasetsDir() / spec_.star_catalog, epoch_tdb_s_);
  }
  Radiometry reference = spec_.radiometry;
  reference.exposure_s = kReferenceExposureS;
  MoonRenderOptions moon_options = spec_.moon;
  moon_options.threads = 1;  // frames run in parallel instead
  renderer_ =
      std::make_unique<MoonRenderer>(camera_, reference, moon_options, dem);
  if (sweep) {
    for (double exposure_ms : spec_.exposure_sweep_ms) {
      OverexposureOptions options = spec_.overexposure;
      options.exposure_s = 1e-3 * exposure_ms;
      sweep_.emplace_back(
          exposure_ms, std::make_unique<OverexposureModel>(options, camera_));
    }
  }
}

FrameImaging DatasetImager::RenderFrame(const FrameTruth& t,
                                        double t_s,
                                        const std::filesystem::path& dir,
                                        bool write_segments,
                                        std::string* status) const {
  const int k = t.frame;
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Matrix3d cam_from_j2000 = t.cam_from_j2000.toRotationMatrix();
  const double tdb_s = epoch_tdb_s_ + t_s;  // TDB seconds past J2000
  const SolarSystemSnapshot snap = ComputeSolarSystemSnapshot(tdb_s);
  const Eigen::Vector3d sun_from_moon =
      snap.Relative(
              EphemerisBody::kSun, EphemerisBody::kMoon, EphemerisFrame::kJ2000)
          .r_km;
  const MoonScene scene =
      MoonScene::FromJ2000(cam_from_j2000,
                           MoonBodyFromJ2000(tdb_s),
                           t.r_moon_j2000_km - t.r_sc_j2000_km,
                           sun_from_moon);
  cv::Mat reference_e;
  const MoonRenderSummary render = renderer_->Render(scene, &reference_e);
  FrameImaging row;
  row.frame = k;
  row.render_status = MoonRenderStatusName(render.status);
  if (render.status != MoonRenderStatus::kOk) *status = row.render_status;

  const auto occluder =
      SphereOccluder(t.moon_in_cam_km, renderer_->BoundingRadiusKm());
  const auto make = [&](double exposure_s,
                        const OverexposureModel* over,
                        const std::string& set,
                        cv::Mat* dn) {
    cv::Mat optical = reference_e * (exposure_s / kReferenceExposureS);
    sensor_.ConvolvePsf(&optical);
    if (spec_.stars) {
      Radiometry r = spec_.radiometry;
      r.exposure_s = exposure_s;
      const auto drawn = RenderStarField(catalog_,
                                         cam_from_j2000,
                                         camera_,
                                         r,
                                         spec_.sensor.psf,
                                         spec_.star_field,
                                         occluder,
                                         &optical);
      row.stars_drawn = static_cast<int>(drawn.size());
    }
    const uint64_t seed = SensorFrameSeed(spec_.noise_seed, k, set);
    if (over) {
      over->Expose(sensor_, optical, seed, dn);
    } else {
      sensor_.Expose(optical, exposure_s, seed, dn);
    }
  };
  row.nominal_exposure_s = render.status == MoonRenderStatus::kOk
                               ? NominalExposureS(reference_e,
                                                  kReferenceExposureS,
                                                  spec_.sensor,
                                                  spec_.nominal_fill_fraction)
                               : spec_.overexposure.exposure_s;
  row.overexposed_exposure_s = spec_.overexposure.exposure_s;
  const std::string name = FrameName(k);
  // Writes one image set's PNG and segments; returns what imaging.csv and
  // sweep.csv report of it.
  struct SetStats {
    int saturated_px = 0;
    double lit_limb_radius_px = 0.0;
    int segments = 0;
    bool truncated = false;
  };
  const auto write_set = [&](const std::string& set, const cv::Mat& dn) {
    WritePng16(dir / "images" / set / (name + ".png"), dn);
    SetStats stats;
    stats.saturated_px = CountAtLeast(dn, saturated_dn_);
    if (std::isfinite(t.alpha_sun_deg)) {
      stats.lit_limb_radius_px =
          LitLimbRadiusPx(dn,
                          saturated_dn_,
                          Eigen::Vector2d(t.center_u_px, t.center_v_px),
                          t.alpha_sun_deg * M_PI / 180.0,
                          t.radius_px);
    }
    if (write_segments) {
      const SegmentSet segments = ExtractSegments(dn, spec_.segments);
      WriteSegmentsCsv(dir / "str" / set / (name + ".segments.csv"),
                       SegmentFrames{{k, segments}},
                       spec_.segments.with_sum);
      stats.segments = static_cast<int>(segments.segments.size());
      stats.truncated = segments.truncated;
    }
    return stats;
  };
  cv::Mat dn;
  make(row.nominal_exposure_s, nullptr, "nominal", &dn);
  const SetStats nominal = write_set("nominal", dn);
  row.nominal_saturated_px = nominal.saturated_px;
  row.nominal_segments = nominal.segments;
  row.nominal_segments_truncated = nominal.truncated;
  make(row.overexposed_exposure_s, &overexposure_, "overexposed", &dn);
  const SetStats over = write_set("overexposed", dn);
  row.overexposed_saturated_px = over.saturated_px;
  row.overexposed_saturated_radius_px = std::sqrt(over.saturated_px / M_PI);
  row.overexposed_lit_limb_radius_px = over.lit_limb_radius_px;
  row.overexposed_segments = over.segments;
  row.overexposed_segments_truncated = over.truncated;
  // The exposure-time sweep: more over-exposed sets of the same frame.
  for (const auto& [exposure_ms, model] : sweep_) {
    const std::string set = SweepSetName(exposure_ms);
    make(1e-3 * exposure_ms, model.get(), set, &dn);
    const SetStats stats = write_set(set, dn);
    row.sweep.push_back(
        {exposure_ms, stats.saturated_px, stats.lit_limb_radius_px});
  }
  row.render_ms = std::chrono::duration<double, std::milli>(
                      std::chrono::steady_clock::now() - start)
                      .count();
  return row;
}

StarFrameImaging DatasetImager::RenderStarFrame(
    const StarFrameRender& f,
    const std::filesystem::path& dir,
    bool write_segments) const {
  StarFrameImaging row;
  row.frame = f.frame;
  const double exposure_s = spec_.star_frames.exposure_s;
  cv::Mat optical =
      cv::Mat::zeros(camera_.height_px, camera_.width_px, CV_64FC1);
  Radiometry r = spec_.radiometry;
  r.exposure_s = exposure_s;
  // The Moon is outside the field (simulate checks it); its sphere still
  // hides what is behind it.
  row.stars = RenderStarField(
      catalog_,
      f.cam_from_j2000,
      camera_,
      r,
      spec_.sensor.psf,
      spec_.star_field,
      SphereOccluder(f.moon_in_cam_km, renderer_->BoundingRadiusKm()),
      &optical);
  cv::Mat dn;
  sensor_.Expose(optical,
                 exposure_s,
                 SensorFrameSeed(spec_.noise_seed, f.frame, "stars"),
                 &dn);
  const std::string name = FrameName(f.frame);
  WritePng16(dir / "images" / "stars" / (name + ".png"), dn);
  if (write_segments) {
    SegmentOptions star_segments = spec_.segments;
    star_segments.threshold_dn =
        StarFrameThresholdDn(spec_.star_frames, spec_.sensor);
    const SegmentSet segments = ExtractSegments(dn, star_segments);
    WriteSegmentsCsv(dir / "str" / "stars" / (name + ".segments.csv"),
                     SegmentFrames{{f.frame, segments}},
                     spec_.segments.with_sum);
    row.segments = static_cast<int>(segments.segments.size());
    row.segments_truncated = segments.truncated;
  }
  return row;
}

void WriteStarsTruthCsv(const std::filesystem::path& path,
                        const std::vector<StarFrameImaging>& rows) {
  CsvWriter writer(path, {"frame", "hr", "vmag", "u_px", "v_px", "electrons"});
  for (const StarFrameImaging& r : rows) {
    for (const StarImage& s : r.stars) {
      writer.AddRow({std::to_string(r.frame),
                     std::to_string(s.hr),
                     Num(s.vmag),
                     Num(s.uv_px.x()),
                     Num(s.uv_px.y()),
                     Num(s.electrons)});
    }
  }
  writer.Commit();
}

std::vector<FrameImaging> RenderDatasetImages(
    const Scenario& scenario,
    const ImagingOptions& options,
    const std::filesystem::path& dir,
    const std::vector<FrameTruth>& truth,
    std::vector<FrameKnowledge>* records,
    const std::vector<StarFrameRender>& star_frames,
    std::vector<StarFrameImaging>* star_rows) {
  CHECK_EQ(truth.size(), records->size());
  CHECK(star_frames.empty() || star_rows != nullptr);
  std::vector<int> frames = options.frames;
  if (frames.empty()) {
    for (int k = 0; k < static_cast<int>(records->size()); ++k)
      frames.push_back(k);
  }
  for (int k : frames) {
    LIMBNAV_REQUIRE(
        k >= 0 && k < static_cast<int>(records->size()),
        "--frames: frame " << k << " is not in 0.." << records->size() - 1);
  }
  const DatasetImager imager(scenario, options.exposure_sweep);
  std::vector<std::string> sets = {"nominal", "overexposed"};
  if (options.exposure_sweep) {
    for (double ms : scenario.imaging.exposure_sweep_ms)
      sets.push_back(SweepSetName(ms));
  }
  for (const std::string& set : sets) {
    std::filesystem::create_directories(dir / "images" / set);
    if (options.write_segments)
      std::filesystem::create_directories(dir / "str" / set);
  }
  std::vector<FrameImaging> rows(frames.size());
  Progress progress(
      static_cast<int>(frames.size()), "frames", options.progress);
  ParallelFor(static_cast<int>(frames.size()), options.threads, [&](int i) {
    FrameKnowledge& record = (*records)[frames[i]];
    rows[i] = imager.RenderFrame(truth[frames[i]],
                                 record.t_s,
                                 dir,
                                 options.write_segments,
                                 &record.status);
    progress.Advance();
  });
  progress.Finish();
  if (!star_frames.empty()) {
    std::filesystem::create_directories(dir / "images" / "stars");
    if (options.write_segments)
      std::filesystem::create_directories(dir / "str" / "stars");
    star_rows->assign(star_frames.size(), StarFrameImaging{});
    Progress star_progress(
        static_cast<int>(star_frames.size()), "star frames", options.progress);
    ParallelFor(
        static_cast<int>(star_frames.size()), options.threads, [&](int i) {
          (*star_rows)[i] = imager.RenderStarFrame(
              star_frames[i], dir, options.write_segments);
          star_progress.Advance();
        });
    star_progress.Finish();
  }
  return rows;
}

void WriteSweepCsv(const std::filesystem::path& path,
                   const std::vector<FrameImaging>& rows) {
  CsvWriter writer(
      path, {"frame", "exposure_ms", "saturated_px", "lit_limb_radius_px"});
  for (const FrameImaging& r : rows) {
    for (const SweepImaging& e : r.sweep) {
      writer.AddRow({std::to_string(r.frame),
                     Num(e.exposure_ms),
                     std::to_string(e.saturated_px),
                     FormatNumber(e.lit_limb_radius_px, 3)});
    }
  }
  writer.Commit();
}

void WriteImagingCsv(const std::filesystem::path& path,
                     const std::vector<FrameImaging>& rows) {
  CsvWriter writer(path,
                   {"frame",
                    "render_status",
                    "nominal_exposure_s",
                    "overexposed_exposure_s",
                    "stars_drawn",
                    "nominal_saturated_px",
                    "overexposed_saturated_px",
                    "overexposed_saturated_radius_px",
                    "overexposed_lit_limb_radius_px",
                    "nominal_segments",
                    "overexposed_segments",
                    "nominal_segments_truncated",
                    "overexposed_segments_truncated",
                    "render_ms"});
  for (const FrameImaging& r : rows) {
    writer.AddRow({std::to_string(r.frame),
                   r.render_status,
                   Num(r.nominal_exposure_s),
                   Num(r.overexposed_exposure_s),
                   std::to_string(r.stars_drawn),
                   std::to_string(r.nominal_saturated_px),
                   std::to_string(r.overexposed_saturated_px),
                   FormatNumber(r.overexposed_saturated_radius_px, 3),
                   FormatNumber(r.overexposed_lit_limb_radius_px, 3),
                   std::to_string(r.nominal_segments),
                   std::to_string(r.overexposed_segments),
                   r.nominal_segments_truncated ? "1" : "0",
                   r.overexposed_segments_truncated ? "1" : "0",
                   FormatNumber(r.render_ms, 1)});
  }
  writer.Commit();
}

}  // namespace limbnav
