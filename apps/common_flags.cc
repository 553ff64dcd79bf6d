#include "apps/common_flags.h"

#include <cmath>
#include <cstdlib>

#include "apps/command.h"
#include "limbnav/util/error.h"

DEFINE_bool(quiet, false, "No progress output on stderr.");
// Defined with the filter command (apps/filter.cc), shared by montecarlo.
DECLARE_string(covariance_from_points);
DEFINE_string(
    out,
    "",
    "Output: the dataset directory (simulate, run: default out/default) "
    "or result file/directory of the command.");
DEFINE_string(bias_sigma_km,
              "",
              "Filter: steady-state 1 sigma of the image-processing bias b per "
              "camera axis x,y,z [km] (default: the configuration's, "
              "30,30,30 for default, 30,30,150 for paper).");
DEFINE_double(bias_tau_h,
              -1.0,
              "Filter: Gauss-Markov time constant of b [h], > 0; < 0: the "
              "configuration's (0.6 for default, 24 for paper).");
DEFINE_double(acc_sigma_kms2,
              -1.0,
              "Filter: steady-state 1 sigma of the residual acceleration a_r "
              "per axis [km/s^2], >= 0 (0: no a_r process noise); < 0: the "
              "configuration's (1e-10).");
DEFINE_double(consider_radius_bias_px,
              -1.0,
              "Filter: 1 sigma [px] of a limb-radius bias common to all "
              "frames, carried as a consider parameter (not estimated); 0 "
              "off; < 0: the configuration's (for default its measured "
              "radius-bias level, 0.05 nominal and 0.15 over-exposed; 0 for "
              "paper).");
DEFINE_double(consider_sun_offset_px,
              -1.0,
              "Filter: 1 sigma [px] of a limb-centre shift towards the Sun, "
              "common to all frames, carried as a consider parameter; 0 off; "
              "< 0: the configuration's.");
DEFINE_string(estimate_radius_bias,
              "",
              "Filter: estimate the limb-radius bias as a state (\"on\") "
              "instead of considering it (\"off\"), with "
              "--consider_radius_bias_px as its prior 1 sigma; empty: the "
              "configuration's.");
DEFINE_double(radius_bias_tau_h,
              -1.0,
              "Filter: Gauss-Markov time constant of the estimated radius "
              "bias [h]; 0: a random constant; < 0: the configuration's.");
DEFINE_double(acc_tau_h,
              -1.0,
              "Filter: Gauss-Markov time constant of a_r [h], > 0; < 0: the "
              "configuration's (24).");

namespace limbnav {

Scenario ScenarioFromFlag(const std::string& path) {
  return path.empty() ? DefaultScenario() : LoadScenarioFile(path);
}

void RequireDatasetImagesConfig(const std::string& dataset,
                                const std::string& images,
                                const std::string& config) {
  LIMBNAV_REQUIRE(!dataset.empty(),
                  "--dataset: a dataset directory is required");
  LIMBNAV_REQUIRE(!images.empty() && images.find('/') == std::string::npos,
                  "--images: expected an image set's folder name, got '"
                      << images << "'");
  LIMBNAV_REQUIRE(config == "paper" || config == "default",
                  "--config: expected paper or default, got '" << config
                                                               << "'");
}

void RequireNoPositionalArgs(const char* command) {
  LIMBNAV_REQUIRE(PositionalArgs().empty(),
                  "unexpected argument '" << PositionalArgs().front()
                                          << "' (see `limbnav " << command
                                          << " --help`)");
}

int CovarianceFromPointsFlag() {
  const std::string& v = FLAGS_covariance_from_points;
  LIMBNAV_REQUIRE(
      v == "yes" || v == "no" || v == "auto",
      "--covariance_from_points: expected yes, no or auto, got '" << v << "'");
  return v == "auto" ? -1 : (v == "yes" ? 1 : 0);
}

std::vector<double> ParseNumberListFlag(const char* flag,
                                        const std::string& text) {
  std::vector<double> values;
  size_t begin = 0;
  while (begin <= text.size()) {
    size_t end = text.find(',', begin);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(begin, end - begin);
    char* stop = nullptr;
    const double value = std::strtod(item.c_str(), &stop);
    LIMBNAV_REQUIRE(!item.empty() && *stop == '\0' && std::isfinite(value),
                    "--" << flag << ": '" << item << "' is not a number (in '"
                         << text << "')");
    values.push_back(value);
    begin = end + 1;
  }
  return values;
}

FilterOptions FilterOptionsFromFlags(const std::string& config,
                                     const std::string& pipeline) {
  FilterOptions options = FilterOptionsForConfig(config, pipeline);
  // Each tuning flag: NaN is refused; < 0 (the default) keeps the
  // configuration's value.
  auto given = [](const char* flag, double value, bool zero_allowed) {
    LIMBNAV_REQUIRE(std::isfinite(value),
                    "--" << flag << ": expected a number, got " << value);
    if (value < 0.0) return false;
    LIMBNAV_REQUIRE(zero_allowed || value > 0.0,
                    "--" << flag << ": must be > 0 (or < 0 for the "
                         << "configuration's), got " << value);
    return true;
  };
  if (given("consider_radius_bias_px", FLAGS_consider_radius_bias_px, true)) {
    options.consider_radius_bias_px = FLAGS_consider_radius_bias_px;
  }
  if (!FLAGS_estimate_radius_bias.empty()) {
    LIMBNAV_REQUIRE(FLAGS_estimate_radius_bias == "on" ||
                        FLAGS_estimate_radius_bias == "off",
                    "--estimate_radius_bias: expected on or off, got '"
                        << FLAGS_estimate_radius_bias << "'");
    options.estimate_radius_bias = FLAGS_estimate_radius_bias == "on";
  }
  if (given("radius_bias_tau_h", FLAGS_radius_bias_tau_h, true)) {
    options.radius_bias_tau_s = 3600.0 * FLAGS_radius_bias_tau_h;
  }
  if (given("consider_sun_offset_px", FLAGS_consider_sun_offset_px, true)) {
    options.consider_sun_offset_px = FLAGS_consider_sun_offset_px;
  }
  if (!FLAGS_bias_sigma_km.empty()) {
    const std::vector<double> v =
        ParseNumberListFlag("bias_sigma_km", FLAGS_bias_sigma_km);
    LIMBNAV_REQUIRE(v.size() == 3,
                    "--bias_sigma_km: expected three values x,y,z [km], got '"
                        << FLAGS_bias_sigma_km << "'");
    for (double x : v) {
      LIMBNAV_REQUIRE(x >= 0.0,
                      "--bias_sigma_km: sigmas must be >= 0, got '"
                          << FLAGS_bias_sigma_km << "'");
    }
    options.bias_sigma_km = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (given("bias_tau_h", FLAGS_bias_tau_h, false)) {
    options.bias_tau_s = 3600.0 * FLAGS_bias_tau_h;
  }
  if (given("acc_sigma_kms2", FLAGS_acc_sigma_kms2, true)) {
    options.acc_sigma_kms2 = FLAGS_acc_sigma_kms2;
  }
  if (given("acc_tau_h", FLAGS_acc_tau_h, false)) {
    options.acc_tau_s = 3600.0 * FLAGS_acc_tau_h;
  }
  options.Check();
  return options;
}

}  // namespace limbnav
