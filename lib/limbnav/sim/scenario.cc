#include "limbnav/sim/scenario.h"

#include <cmath>
#include <sstream>

#include "limbnav/astro/time.h"
#include "limbnav/io/camera_io.h"
#include "limbnav/io/csv.h"
#include "limbnav/io/yaml_reader.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/random.h"

namespace limbnav {

namespace internal {
extern const char* const kDefaultScenarioYaml;  // generated at build time
}  // namespace internal

int Scenario::num_frames() const {
  return static_cast<int>(std::floor(duration_s / step_s + 1e-9)) + 1;
}

double Scenario::epoch_tdb_s() const { return UtcIsoToTdbSeconds(epoch_utc); }

const std::string& DefaultScenarioYaml() {
  static const std::string text = internal::kDefaultScenarioYaml;
  return text;
}

const char* PointingModeName(PointingMode mode) {
  switch (mode) {
    case PointingMode::kRandom:
      return "random";
    case PointingMode::kMoonTracking:
      return "moon_tracking";
  }
  return "?";
}

PointingMode ParsePointingMode(const std::string& name) {
  for (PointingMode mode :
       {PointingMode::kRandom, PointingMode::kMoonTracking}) {
    if (name == PointingModeName(mode)) return mode;
  }
  ThrowError("unknown pointing '" + name +
             "' (supported: random, moon_tracking)");
}

namespace {

// The first field of `a` out of its range, and what is wrong with it (an
// empty field if every value is valid). Shared by AttitudeSpec::Check and
// the parser, which names the file and line.
struct FieldProblem {
  std::string field;
  std::string problem;
};

FieldProblem FirstAttitudeProblem(const AttitudeSpec& a) {
  const auto bad = [](const char* field, const std::string& what, double v) {
    return FieldProblem{field, what + ", got " + FormatNumber(v)};
  };
  if (!(a.fov_margin_px >= 0.0)) {
    return bad("fov_margin_px", "must not be negative", a.fov_margin_px);
  }
  if (!(a.tracking_jitter_px >= 0.0 && a.tracking_jitter_px <= 100.0)) {
    return bad(
        "tracking_jitter_px", "must be in [0, 100] px", a.tracking_jitter_px);
  }
  if (!(std::abs(a.roll_start_deg) <= 360.0)) {
    return bad(
        "roll_start_deg", "must be in [-360, 360] deg", a.roll_start_deg);
  }
  if (!(std::abs(a.roll_rate_deg_per_h) <= 360.0)) {
    return bad("roll_rate_deg_per_h",
               "must be in [-360, 360] deg/h (a slow roll)",
               a.roll_rate_deg_per_h);
  }
  return {};
}

OrbitSpec ParseOrbit(const YamlNode& node) {
  OrbitSpec orbit;
  orbit.model = node.GetString("model");
  LIMBNAV_REQUIRE(orbit.model == "cr3bp_halo",
                  node.Where("model")
                      << ": unknown orbit model '" << orbit.model
                      << "' (supported: cr3bp_halo)");
  const std::string point = node.GetString("libration_point");
  LIMBNAV_REQUIRE(point == "L1" || point == "L2",
                  node.Where("libration_point")
                      << ": unknown libration point '" << point
                      << "' (supported: L1, L2)");
  orbit.libration_point = point == "L1" ? 1 : 2;
  const std::string family = node.GetString("family");
  LIMBNAV_REQUIRE(family == "northern" || family == "southern",
                  node.Where("family") << ": unknown halo family '" << family
                                       << "' (supported: northern, southern)");
  orbit.northern = family == "northern";
  orbit.jacobi_constant = node.GetDouble("jacobi_constant");
  LIMBNAV_REQUIRE(orbit.jacobi_constant > 2.9 && orbit.jacobi_constant < 3.2,
                  node.Where("jacobi_constant")
                      << ": " << orbit.jacobi_constant
                      << " is outside the Earth-Moon L1/L2 halo families "
                         "(2.9 < C < 3.2)");
  orbit.start_phase = node.GetDouble("start_phase");
  LIMBNAV_REQUIRE(orbit.start_phase >= 0.0 && orbit.start_phase < 1.0,
                  node.Where("start_phase")
                      << ": must be in [0, 1), got " << orbit.start_phase);
  node.RequireAllKeysUsed();
  return orbit;
}

TruthDynamicsSpec ParseDynamics(const YamlNode& node) {
  TruthDynamicsSpec d;
  d.moon = node.GetBool("moon", d.moon);
  d.earth = node.GetBool("earth", d.earth);
  d.sun = node.GetBool("sun", d.sun);
  d.srp = node.GetBool("srp", d.srp);
  d.srp_area_to_mass_m2_per_kg = node.GetNonNegative(
      "srp_area_to_mass_m2_per_kg", d.srp_area_to_mass_m2_per_kg);
  d.srp_reflectivity =
      node.GetNonNegative("srp_reflectivity", d.srp_reflectivity);
  LIMBNAV_REQUIRE(d.srp_reflectivity <= 2.0,
                  node.Where("srp_reflectivity") << ": Cr must be in [0, 2]");
  d.rel_tol = node.GetPositive("rel_tol", d.rel_tol);
  d.abs_tol = node.GetPositive("abs_tol", d.abs_tol);
  node.RequireAllKeysUsed();
  return d;
}

AttitudeSpec ParseAttitude(const YamlNode& node) {
  AttitudeSpec a;
  a.seed = node.GetUint64("seed");
  a.fov_margin_px = node.GetNonNegative("fov_margin_px", a.fov_margin_px);
  const std::string pointing =
      node.GetString("pointing", PointingModeName(a.pointing));
  try {
    a.pointing = ParsePointingMode(pointing);
  } catch (const Error& e) {
    ThrowError(node.Where("pointing") + ": " + e.what());
  }
  a.tracking_jitter_px =
      node.GetDouble("tracking_jitter_px", a.tracking_jitter_px);
  a.roll_start_deg = node.GetDouble("roll_start_deg", a.roll_start_deg);
  a.roll_rate_deg_per_h =
      node.GetDouble("roll_rate_deg_per_h", a.roll_rate_deg_per_h);
  node.RequireAllKeysUsed();
  const FieldProblem problem = FirstAttitudeProblem(a);
  LIMBNAV_REQUIRE(problem.field.empty(),
                  node.Where(problem.field) << ": " << problem.problem);
  return a;
}

KnowledgeSpec ParseKnowledge(const YamlNode& node) {
  KnowledgeSpec k;
  k.world = node.GetString("world", k.world);
  LIMBNAV_REQUIRE(k.world == "realistic" || k.world == "ideal",
                  node.Where("world") << ": must be realistic or ideal, got '"
                                      << k.world << "'");
  k.seed = node.GetUint64("seed", k.seed);
  CalibrationUncertainty& u = k.uncertainty;
  u.focal_length_px = node.GetNonNegative("focal_length_px", u.focal_length_px);
  u.principal_point_px =
      node.GetNonNegative("principal_point_px", u.principal_point_px);
  u.distortion_fraction =
      node.GetNonNegative("distortion_fraction", u.distortion_fraction);
  u.misalignment_arcsec =
      node.GetNonNegative("misalignment_arcsec", u.misalignment_arcsec);
  u.psf_sigma_fraction =
      node.GetNonNegative("psf_sigma_fraction", u.psf_sigma_fraction);
  u.flux_fraction = node.GetNonNegative("flux_fraction", u.flux_fraction);
  u.halo_ghost_fraction =
      node.GetNonNegative("halo_ghost_fraction", u.halo_ghost_fraction);
  u.attitude.white_arcsec =
      node.GetNonNegative("attitude_white_arcsec", u.attitude.white_arcsec);
  u.attitude.markov_arcsec =
      node.GetNonNegative("attitude_markov_arcsec", u.attitude.markov_arcsec);
  u.attitude.markov_tau_s =
      node.GetPositive("attitude_markov_tau_s", u.attitude.markov_tau_s);
  k.exact_camera = node.GetBool("exact_camera", k.exact_camera);
  k.exact_sensor_model =
      node.GetBool("exact_sensor_model", k.exact_sensor_model);
  k.exact_attitude = node.GetBool("exact_attitude", k.exact_attitude);
  node.RequireAllKeysUsed();
  return k;
}

Eigen::Quaterniond ParseMounting(const YamlNode& node) {
  const Eigen::Quaterniond quat = node.GetUnitQuaternion("cam_from_body_wxyz");
  node.RequireAllKeysUsed();
  return quat;
}

}  // namespace

void AttitudeSpec::Check() const {
  const FieldProblem problem = FirstAttitudeProblem(*this);
  LIMBNAV_REQUIRE(problem.field.empty(),
                  "attitude." << problem.field << ": " << problem.problem);
}

Scenario ParseScenario(const std::string& yaml_text,
                       const std::string& source) {
  const YamlNode root = YamlNode::Parse(yaml_text, source);
  Scenario s;
  s.name = root.GetString("name");
  s.epoch_utc = root.GetString("epoch_utc");
  try {
    UtcIsoToTdbSeconds(s.epoch_utc);
  } catch (const Error& e) {
    ThrowError(root.Where("epoch_utc") + ": " + e.what());
  }
  s.duration_s = root.GetPositive("duration_s");
  s.step_s = root.GetPositive("step_s");
  LIMBNAV_REQUIRE(s.step_s <= s.duration_s,
                  root.Where("step_s") << ": longer than duration_s");
  LIMBNAV_REQUIRE(s.duration_s / s.step_s < 1e6,
                  root.Where("step_s") << ": more than a million frames");
  s.moon_radius_km = root.GetPositive("moon_radius_km", s.moon_radius_km);
  s.trajectory_frame = root.GetString("trajectory_frame", s.trajectory_frame);
  LIMBNAV_REQUIRE(
      s.trajectory_frame == "J2000" || s.trajectory_frame == "ECLIPJ2000",
      root.Where("trajectory_frame")
          << ": unknown frame '" << s.trajectory_frame
          << "' (supported: J2000, ECLIPJ2000)");
  s.trajectory_center =
      root.GetString("trajectory_center", s.trajectory_center);
  LIMBNAV_REQUIRE(s.trajectory_center == "moon" || s.trajectory_center == "emb",
                  root.Where("trajectory_center")
                      << ": unknown centre '" << s.trajectory_center
                      << "' (supported: moon, emb)");
  s.orbit = ParseOrbit(root.Child("orbit"));
  s.dynamics = ParseDynamics(root.Child("dynamics"));
  s.attitude = ParseAttitude(root.Child("attitude"));
  const YamlNode camera = root.Child("camera");
  s.focal_length_mm = camera.GetPositive("focal_length_mm", s.focal_length_mm);
  s.camera = CameraFromYaml(camera);
  s.cam_from_body = ParseMounting(root.Child("mounting"));
  if (root.Has("imaging")) s.imaging = ParseImagingSpec(root.Child("imaging"));
  if (root.Has("knowledge")) {
    s.knowledge = ParseKnowledge(root.Child("knowledge"));
  }
  root.RequireAllKeysUsed();
  return s;
}

Scenario LoadScenarioFile(const std::string& path) {
  return ParseScenario(ReadFileToString(path), path);
}

Scenario DefaultScenario() {
  return ParseScenario(DefaultScenarioYaml(), "<embedded default scenario>");
}

std::string ScenarioToYaml(const Scenario& s) {
  std::ostringstream os;
  const auto num = [](double v) { return FormatNumber(v); };
  const auto flag = [](bool b) { return b ? "true" : "false"; };
  os << "# limbnav scenario, every value explicit (written by limbnav)\n";
  os << "name: " << s.name << "\n";
  os << "epoch_utc: \"" << s.epoch_utc << "\"\n";
  os << "duration_s: " << num(s.duration_s) << "\n";
  os << "step_s: " << num(s.step_s) << "\n";
  os << "moon_radius_km: " << num(s.moon_radius_km) << "\n";
  os << "trajectory_frame: " << s.trajectory_frame << "\n";
  os << "trajectory_center: " << s.trajectory_center << "\n";
  os << "orbit:\n";
  os << "  model: " << s.orbit.model << "\n";
  os << "  libration_point: L" << s.orbit.libration_point << "\n";
  os << "  family: " << (s.orbit.northern ? "northern" : "southern") << "\n";
  os << "  jacobi_constant: " << num(s.orbit.jacobi_constant) << "\n";
  os << "  start_phase: " << num(s.orbit.start_phase) << "\n";
  os << "dynamics:\n";
  os << "  moon: " << flag(s.dynamics.moon) << "\n";
  os << "  earth: " << flag(s.dynamics.earth) << "\n";
  os << "  sun: " << flag(s.dynamics.sun) << "\n";
  os << "  srp: " << flag(s.dynamics.srp) << "\n";
  os << "  srp_area_to_mass_m2_per_kg: "
     << num(s.dynamics.srp_area_to_mass_m2_per_kg) << "\n";
  os << "  srp_reflectivity: " << num(s.dynamics.srp_reflectivity) << "\n";
  os << "  rel_tol: " << num(s.dynamics.rel_tol) << "\n";
  os << "  abs_tol: " << num(s.dynamics.abs_tol) << "\n";
  os << "attitude:\n";
  os << "  seed: " << s.attitude.seed << "\n";
  os << "  fov_margin_px: " << num(s.attitude.fov_margin_px) << "\n";
  os << "  pointing: " << PointingModeName(s.attitude.pointing) << "\n";
  os << "  tracking_jitter_px: " << num(s.attitude.tracking_jitter_px) << "\n";
  os << "  roll_start_deg: " << num(s.attitude.roll_start_deg) << "\n";
  os << "  roll_rate_deg_per_h: " << num(s.attitude.roll_rate_deg_per_h)
     << "\n";
  os << "camera:\n";
  os << "  focal_length_mm: " << num(s.focal_length_mm) << "\n";
  os << CameraToYaml(s.camera, 2);
  os << "mounting:\n";
  os << "  cam_from_body_wxyz: [" << num(s.cam_from_body.w()) << ", "
     << num(s.cam_from_body.x()) << ", " << num(s.cam_from_body.y()) << ", "
     << num(s.cam_from_body.z()) << "]\n";
  os << ImagingSpecToYaml(s.imaging);
  const KnowledgeSpec& k = s.knowledge;
  const CalibrationUncertainty& u = k.uncertainty;
  os << "knowledge:\n";
  os << "  world: " << k.world << "\n";
  os << "  seed: " << k.seed << "\n";
  os << "  focal_length_px: " << num(u.focal_length_px) << "\n";
  os << "  principal_point_px: " << num(u.principal_point_px) << "\n";
  os << "  distortion_fraction: " << num(u.distortion_fraction) << "\n";
  os << "  misalignment_arcsec: " << num(u.misalignment_arcsec) << "\n";
  os << "  psf_sigma_fraction: " << num(u.psf_sigma_fraction) << "\n";
  os << "  flux_fraction: " << num(u.flux_fraction) << "\n";
  os << "  halo_ghost_fraction: " << num(u.halo_ghost_fraction) << "\n";
  os << "  attitude_white_arcsec: " << num(u.attitude.white_arcsec) << "\n";
  os << "  attitude_markov_arcsec: " << num(u.attitude.markov_arcsec) << "\n";
  os << "  attitude_markov_tau_s: " << num(u.attitude.markov_tau_s) << "\n";
  os << "  exact_camera: " << flag(k.exact_camera) << "\n";
  os << "  exact_sensor_model: " << flag(k.exact_sensor_model) << "\n";
  os << "  exact_attitude: " << flag(k.exact_attitude) << "\n";
  return os.str();
}

namespace {
struct PartName {
  const char* name;
  bool IdealParts::*flag;
};
constexpr PartName kPartNames[] = {{"photometry", &IdealParts::photometry},
                                   {"roughness", &IdealParts::roughness},
                                   {"psf", &IdealParts::psf},
                                   {"sensor_model", &IdealParts::sensor_model},
                                   {"camera", &IdealParts::camera},
                                   {"attitude", &IdealParts::attitude}};
}  // namespace

IdealParts IdealParts::Parse(const std::string& list) {
  IdealParts parts;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "all") {
      parts = All();
      continue;
    }
    bool known = false;
    for (const PartName& p : kPartNames) {
      if (item == p.name) {
        parts.*(p.flag) = true;
        known = true;
      }
    }
    LIMBNAV_REQUIRE(known,
                    "ideal parts: unknown part '"
                        << item
                        << "' (photometry, roughness, psf, sensor_model, "
                           "camera, attitude, all)");
  }
  return parts;
}

IdealParts IdealParts::All() {
  IdealParts parts;
  for (const PartName& p : kPartNames) parts.*(p.flag) = true;
  return parts;
}

std::string IdealParts::Names() const {
  std::string names;
  for (const PartName& p : kPartNames) {
    if (!(this->*(p.flag))) continue;
    if (!names.empty()) names.push_back(',');
    names.append(p.name);
  }
  return names;
}

Scenario WithIdealParts(const Scenario& scenario, const IdealParts& parts) {
  Scenario s = scenario;
  const ImagingSpec ideal = IdealWorldImaging(scenario.imaging);
  if (parts.photometry) s.imaging.moon.photometry = ideal.moon.photometry;
  if (parts.roughness) s.imaging.moon.roughness = ideal.moon.roughness;
  if (parts.psf) s.imaging.sensor.psf = ideal.sensor.psf;
  s.knowledge.exact_camera = s.knowledge.exact_camera || parts.camera;
  s.knowledge.exact_sensor_model =
      s.knowledge.exact_sensor_model || parts.sensor_model;
  s.knowledge.exact_attitude = s.knowledge.exact_attitude || parts.attitude;
  return s;
}

Scenario ReplicaScenario(const Scenario& scenario, int index) {
  LIMBNAV_REQUIRE(index >= 0, "replica: index must be >= 0, got " << index);
  if (index == 0) return scenario;
  Scenario s = scenario;
  const uint64_t i = static_cast<uint64_t>(index);
  // Salts: one per seed, so the derived seeds are independent streams.
  s.attitude.seed = DeriveSeed(scenario.attitude.seed, i, 0x706f696eULL);
  s.imaging.noise_seed =
      DeriveSeed(scenario.imaging.noise_seed, i, 0x6e6f6973ULL);
  s.imaging.moon.roughness.seed =
      DeriveSeed(scenario.imaging.moon.roughness.seed, i, 0x726f7567ULL);
  s.knowledge.seed = DeriveSeed(scenario.knowledge.seed, i, 0x6b6e6f77ULL);
  s.name = scenario.name + "_r" + std::to_string(index);
  return s;
}

Scenario WithIdealWorld(const Scenario& scenario) {
  Scenario s = WithIdealParts(scenario, IdealParts::All());
  s.knowledge.world = "ideal";
  return s;
}

}  // namespace limbnav
