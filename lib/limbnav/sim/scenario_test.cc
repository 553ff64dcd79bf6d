#include "limbnav/sim/scenario.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>
#include <regex>

#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "bad.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Replaces the first line matching `pattern` in the default scenario.
std::string Edit(const std::string& pattern, const std::string& replacement) {
  return std::regex_replace(DefaultScenarioYaml(),
                            std::regex(pattern),
                            replacement,
                            std::regex_constants::format_first_only);
}

std::string ScenarioPath(const std::string& file) {
  const char* datasets = std::getenv("LIMBNAV_DATASETS");
  return std::string(datasets ? datasets : "datasets") + "/scenarios/" + file;
}

TEST(Scenario, EmbeddedDefaultIsTheShippedFile) {
  EXPECT_EQ(DefaultScenarioYaml(),
            ReadFileToString(ScenarioPath("lumio_3day.yaml")));
}

// The default is the receding arc found by design-arc (docs/scenario.md);
// the approaching arc it replaced and the moon_tracking variant differ from
// it only where their names say.
TEST(Scenario, ShippedVariantsDifferOnlyWhereTheySay) {
  const Scenario def = DefaultScenario();
  EXPECT_EQ(def.name, "lumio_3day");
  EXPECT_EQ(def.epoch_utc, "2024-05-28T08:08:00.000");
  EXPECT_EQ(def.orbit.start_phase, 0.5634);
  EXPECT_EQ(def.attitude.pointing, PointingMode::kRandom);

  Scenario approaching =
      LoadScenarioFile(ScenarioPath("lumio_3day_approaching.yaml"));
  EXPECT_EQ(approaching.name, "lumio_3day_approaching");
  EXPECT_EQ(approaching.epoch_utc, "2025-12-16T06:45:00.000");
  EXPECT_EQ(approaching.orbit.start_phase, 0.2685);
  approaching.name = def.name;
  approaching.epoch_utc = def.epoch_utc;
  approaching.orbit.start_phase = def.orbit.start_phase;
  EXPECT_EQ(ScenarioToYaml(approaching), ScenarioToYaml(def));

  Scenario tracking =
      LoadScenarioFile(ScenarioPath("lumio_3day_tracking.yaml"));
  EXPECT_EQ(tracking.name, "lumio_3day_tracking");
  EXPECT_EQ(tracking.attitude.pointing, PointingMode::kMoonTracking);
  tracking.name = def.name;
  tracking.attitude.pointing = def.attitude.pointing;
  tracking.attitude.tracking_jitter_px = def.attitude.tracking_jitter_px;
  tracking.attitude.roll_start_deg = def.attitude.roll_start_deg;
  tracking.attitude.roll_rate_deg_per_h = def.attitude.roll_rate_deg_per_h;
  EXPECT_EQ(ScenarioToYaml(tracking), ScenarioToYaml(def));
}

TEST(Scenario, PointingKeysRoundTrip) {
  Scenario s = DefaultScenario();
  s.attitude.pointing = PointingMode::kMoonTracking;
  s.attitude.tracking_jitter_px = 2.75;
  s.attitude.roll_start_deg = -12.3456789;
  s.attitude.roll_rate_deg_per_h = 1.0 / 3.0;
  const Scenario back = ParseScenario(ScenarioToYaml(s), "round trip");
  EXPECT_EQ(back.attitude.pointing, PointingMode::kMoonTracking);
  EXPECT_EQ(back.attitude.tracking_jitter_px, 2.75);
  EXPECT_EQ(back.attitude.roll_start_deg, -12.3456789);
  EXPECT_EQ(back.attitude.roll_rate_deg_per_h, 1.0 / 3.0);
  EXPECT_EQ(ScenarioToYaml(back), ScenarioToYaml(s));
  EXPECT_NE(ScenarioToYaml(s).find("  pointing: moon_tracking\n"),
            std::string::npos);
  for (PointingMode mode :
       {PointingMode::kRandom, PointingMode::kMoonTracking}) {
    EXPECT_EQ(ParsePointingMode(PointingModeName(mode)), mode);
  }
}

TEST(Scenario, BadPointingNamesTheField) {
  const std::string margin = "  fov_margin_px: 10 ";
  EXPECT_NE(ErrorOf(Edit("pointing: random", "pointing: nadir"))
                .find("attitude.pointing: unknown pointing 'nadir' "
                      "(supported: random, moon_tracking)"),
            std::string::npos)
      << ErrorOf(Edit("pointing: random", "pointing: nadir"));
  EXPECT_NE(ErrorOf(Edit(margin, margin + "\n  tracking_jitter_px: -1\n"))
                .find("attitude.tracking_jitter_px: must be in [0, 100] px, "
                      "got -1"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Edit(margin, margin + "\n  roll_rate_deg_per_h: 1000\n"))
                .find("attitude.roll_rate_deg_per_h: must be in [-360, 360]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Edit(margin, margin + "\n  roll_start_deg: abc\n"))
                .find("attitude.roll_start_deg: expected a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Edit(margin, margin + "\n  roll_rate: 5\n"))
                .find("attitude.roll_rate: unknown key"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(Edit("pointing: random", "pointing: nadir"))
                .rfind("bad.yaml:", 0),
            0u);
  AttitudeSpec a;
  a.tracking_jitter_px = 150.0;
  try {
    a.Check();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("attitude.tracking_jitter_px"),
              std::string::npos)
        << e.what();
  }
}

TEST(Scenario, DefaultHas865Frames) {
  const Scenario s = DefaultScenario();
  EXPECT_EQ(s.num_frames(), 865);
  EXPECT_EQ(s.orbit.libration_point, 2);
  EXPECT_DOUBLE_EQ(s.orbit.jacobi_constant, 3.09);
  EXPECT_NEAR(s.camera.fx_px, 2903.7, 0.05);
}

TEST(Scenario, YamlRoundTripIsExact) {
  const Scenario s = DefaultScenario();
  const Scenario back = ParseScenario(ScenarioToYaml(s), "round trip");
  EXPECT_EQ(ScenarioToYaml(back), ScenarioToYaml(s));
  EXPECT_EQ(back.camera.fx_px, s.camera.fx_px);
  EXPECT_EQ(back.cam_from_body.coeffs(), s.cam_from_body.coeffs());
  EXPECT_EQ(back.attitude.seed, s.attitude.seed);
  EXPECT_EQ(back.epoch_utc, s.epoch_utc);
}

// Values the file holds in other units than the scenario (exposures in
// ms, the wavelength in nm) come back exactly, so writing a scenario read
// from its own output gives the same text: 9 ms did not (stored as 1e-3 *
// 9 s, written as 9.0000000000000018, read back 2 ulp off; fuzz/ found it,
// tests/fuzz_regressions/scenario/exposure_9ms_round_trip.yaml).
TEST(Scenario, UnitConvertedValuesRoundTripExactly) {
  std::string yaml = ScenarioToYaml(DefaultScenario());
  for (const char* ms : {"9", "20", "200", "0.7", "13.3", "123.456"}) {
    std::string text = yaml;
    const std::string key = "    exposure_ms: ";
    const size_t at = text.find(key);
    ASSERT_NE(at, std::string::npos);
    text.replace(at + key.size(), text.find('\n', at) - at - key.size(), ms);
    const Scenario read = ParseScenario(text, "edited");
    const std::string written = ScenarioToYaml(read);
    EXPECT_EQ(ScenarioToYaml(ParseScenario(written, "written")), written) << ms;
    // The shortest form that reads back: the number as the user wrote it.
    EXPECT_NE(written.find(key + ms + "\n"), std::string::npos) << ms;
  }
}

TEST(Scenario, BadInputNamesTheField) {
  EXPECT_NE(ErrorOf(Edit("duration_s: [0-9]+", "duration_s: -5"))
                .find("duration_s: must be positive, got -5"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Edit("jacobi_constant: [0-9.]+", "jacobi_constant: abc"))
                .find("orbit.jacobi_constant: expected a number, got 'abc'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Edit("step_s: 300\n", "")).find("step_s: missing"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(Edit("trajectory_frame: J2000", "trajectory_frame: GALACTIC"))
          .find("unknown frame 'GALACTIC'"),
      std::string::npos);
  EXPECT_NE(ErrorOf(Edit("libration_point: L2", "libration_point: L7"))
                .find("unknown libration point 'L7'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Edit("epoch_utc: \"[^\"]*\"", "epoch_utc: \"yesterday\""))
                .find("epoch_utc"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Edit("  srp: true", "  srp: true\n  sprp: 1"))
                .find("dynamics.sprp: unknown key"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(Edit("fov_deg: 20.0", "fov_deg: 190")).find("camera.fov_deg"),
      std::string::npos);
  // Every message starts with the file and the line.
  EXPECT_EQ(ErrorOf(Edit("duration_s: [0-9]+", "duration_s: -5"))
                .rfind("bad.yaml:", 0),
            0u);
}

}  // namespace
}  // namespace limbnav
