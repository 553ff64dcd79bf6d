// limbnav simulate: scenario -> dataset directory (trajectory, frames,
// images and STR outputs). See lib/limbnav/sim/simulate.h.
#include "limbnav/sim/simulate.h"

#include <gflags/gflags.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "apps/common_flags.h"
#include "limbnav/util/error.h"

DEFINE_string(scenario,
              "",
              "Scenario YAML file (default: the embedded "
              "datasets/scenarios/lumio_3day.yaml).");

DEFINE_bool(render,
            true,
            "Render the images (images/nominal, images/overexposed); "
            "--norender writes only the trajectory and frames.");
DEFINE_bool(str,
            false,
            "Also write the STR segments of every rendered frame "
            "(str/<set>/NNNN.segments.csv).");
DEFINE_string(
    frames,
    "",
    "Frames to render (simulate) or process, e.g. 0,100,864 (default: all).");
DEFINE_double(exposure_ms,
              0.0,
              "Exposure of the overexposed dataset [ms] (default: the "
              "scenario's imaging.overexposed.exposure_ms).");
DEFINE_int32(threads, 0, "Worker threads (0 = all cores).");
DEFINE_string(world,
              "",
              "realistic: the navigator gets a pre-flight calibration with "
              "errors and attitude knowledge with errors, and the renderer "
              "uses models the chain does not (docs/calibration.md); ideal: "
              "exact knowledge and the chain's own models (a bound, and the "
              "regression world). Default: the scenario's knowledge.world.");
DEFINE_string(ideal,
              "",
              "Parts of the realistic world switched back to ideal, for an "
              "error budget (comma separated): photometry, roughness, psf "
              "(the renderer's models -> the chain's), sensor_model, camera, "
              "attitude (the navigator's knowledge -> exact); all = "
              "--world ideal.");
DEFINE_int32(replica,
             0,
             "Simulate replica N of the scenario: an independent dataset of "
             "the same arc and sensor, its pointing, detector noise, "
             "roughness and knowledge seeds derived from (seed, N) "
             "(sim/scenario.h ReplicaScenario); 0 = the scenario itself.");
DEFINE_uint64(knowledge_seed,
              0,
              "Seed of the pre-flight calibration draw and the attitude "
              "knowledge errors (default: the scenario's knowledge.seed).");
DEFINE_bool(overwrite,
            false,
            "Replace an existing --out directory and everything in it "
            "(without it an existing, non-empty --out is refused).");
DEFINE_bool(exposure_sweep,
            false,
            "Also render an over-exposed set per exposure of the scenario's "
            "imaging.overexposed.exposure_sweep_ms (images/overexposed_<ms>ms, "
            "images/sweep.csv).");

DEFINE_int32(star_frames,
             -1,
             "Star frames (docs/datasets.md): an extra exposure with the STR "
             "pointed away from the Moon at every N-th epoch "
             "(images/stars, str/stars, star_frames.csv); 0 = none; default: "
             "the scenario's imaging.star_frames.every_n_epochs (0).");
DEFINE_double(star_exposure_ms,
              0.0,
              "Exposure of the star frames [ms] (default: the scenario's "
              "imaging.star_frames.exposure_ms, 200).");

namespace limbnav {

std::vector<int> ParseFrameList(const std::string& text) {
  std::vector<int> frames;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long value = std::strtol(item.c_str(), &end, 10);
    LIMBNAV_REQUIRE(!item.empty() && *end == '\0' && value >= 0,
                    "--frames: '" << item << "' is not a frame number");
    frames.push_back(static_cast<int>(value));
  }
  return frames;
}

int SimulateMain() {
  RequireNoPositionalArgs("simulate");
  Scenario scenario = ScenarioFromFlag(FLAGS_scenario);
  if (FLAGS_exposure_ms != 0.0) {
    LIMBNAV_REQUIRE(
        FLAGS_exposure_ms > 0.0 && FLAGS_exposure_ms <= 10000.0,
        "--exposure_ms: must be in (0, 10000], got " << FLAGS_exposure_ms);
    scenario.imaging.overexposure.exposure_s = 1e-3 * FLAGS_exposure_ms;
  }
  LIMBNAV_REQUIRE(
      FLAGS_world.empty() || FLAGS_world == "realistic" ||
          FLAGS_world == "ideal",
      "--world: expected realistic or ideal, got '" << FLAGS_world << "'");
  LIMBNAV_REQUIRE(FLAGS_replica >= 0,
                  "--replica: must be >= 0, got " << FLAGS_replica);
  scenario = ReplicaScenario(scenario, FLAGS_replica);
  if (FLAGS_world == "ideal") scenario = WithIdealWorld(scenario);
  if (FLAGS_world == "realistic") scenario.knowledge.world = "realistic";
  if (FLAGS_knowledge_seed != 0) scenario.knowledge.seed = FLAGS_knowledge_seed;
  if (!FLAGS_ideal.empty()) {
    scenario = WithIdealParts(scenario, IdealParts::Parse(FLAGS_ideal));
  }
  if (FLAGS_star_frames >= 0) {
    scenario.imaging.star_frames.every_n_epochs = FLAGS_star_frames;
  }
  if (FLAGS_star_exposure_ms != 0.0) {
    LIMBNAV_REQUIRE(
        FLAGS_star_exposure_ms > 0.0 && FLAGS_star_exposure_ms <= 10000.0,
        "--star_exposure_ms: must be in (0, 10000], got "
            << FLAGS_star_exposure_ms);
    scenario.imaging.star_frames.exposure_s = 1e-3 * FLAGS_star_exposure_ms;
  }
  LIMBNAV_REQUIRE(FLAGS_star_frames >= -1,
                  "--star_frames: must be >= 0, got " << FLAGS_star_frames);
  SimulateOptions options;
  options.out_dir = FLAGS_out;
  options.quiet = FLAGS_quiet;
  options.images = FLAGS_render;
  options.segments = FLAGS_str;
  options.frames = ParseFrameList(FLAGS_frames);
  options.threads = FLAGS_threads;
  options.exposure_sweep = FLAGS_exposure_sweep;
  options.overwrite = FLAGS_overwrite;
  options.Check();
  const SimulateSummary s = RunSimulate(scenario, options);
  std::printf(
      "simulate: %d frames (%d ok) in %s\n"
      "  range %.1f -> %.1f km (min %.1f, max %.1f), phase %.1f -> %.1f deg, "
      "halo period %.3f d, %.1f s (%d frames rendered in %.1f s)\n"
      "  %s world: calibration.yaml is the %s calibration\n",
      s.frames,
      s.frames_ok,
      FLAGS_out.c_str(),
      s.range_first_km,
      s.range_last_km,
      s.range_min_km,
      s.range_max_km,
      s.phase_first_deg,
      s.phase_last_deg,
      s.halo_period_days,
      s.wall_s,
      s.frames_rendered,
      s.render_wall_s,
      scenario.knowledge.world.c_str(),
      s.calibration_source == "truth" ? "exact (truth)" : "pre-flight");
  if (s.star_frames > 0) {
    std::printf("  %d star frames (images/stars, star_frames.csv)\n",
                s.star_frames);
  }
  return 0;
}

}  // namespace limbnav
