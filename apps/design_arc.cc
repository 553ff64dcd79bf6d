// limbnav design-arc: find the epoch and halo start phase that give a
// scenario the wanted range span and phase angles (lib/limbnav/sim/
// design_arc.h). Prints the candidates, best first, and the two YAML lines
// to put in the scenario.
#include "limbnav/sim/design_arc.h"

#include <gflags/gflags.h>

#include <cstdio>

#include "apps/common_flags.h"
#include "limbnav/util/error.h"

DEFINE_string(design_scenario,
              "",
              "Scenario whose orbit, duration and cadence are kept (default: "
              "the embedded one).");
DEFINE_string(from, "2024-01-01T00:00:00", "First epoch tried (UTC).");
DEFINE_double(days, 1100.0, "Span of epochs tried [days].");
DEFINE_double(epoch_step_hours, 1.0, "Epoch grid step [h].");
DEFINE_double(phase_step, 0.002, "Start-phase grid step [fraction of period].");
DEFINE_string(range_km, "44426,71609", "Wanted range first,last [km].");
DEFINE_string(phase_deg, "90,40", "Wanted phase angle first,last [deg].");
DEFINE_int32(candidates, 40, "Candidates re-run with the full truth.");

namespace limbnav {

namespace {
std::pair<double, double> ParsePair(const std::string& flag,
                                    const std::string& text) {
  double a = 0, b = 0;
  char tail = 0;
  LIMBNAV_REQUIRE(
      std::sscanf(text.c_str(), "%lf,%lf%c", &a, &b, &tail) == 2,
      "--" << flag << ": expected two numbers 'a,b', got '" << text << "'");
  return {a, b};
}
}  // namespace

int DesignArcMain() {
  RequireNoPositionalArgs("design-arc");
  const Scenario base = ScenarioFromFlag(FLAGS_design_scenario);
  ArcTargets targets;
  std::tie(targets.range_first_km, targets.range_last_km) =
      ParsePair("range_km", FLAGS_range_km);
  std::tie(targets.phase_first_deg, targets.phase_last_deg) =
      ParsePair("phase_deg", FLAGS_phase_deg);
  ArcSearch search;
  search.from_utc = FLAGS_from;
  search.days = FLAGS_days;
  search.epoch_step_hours = FLAGS_epoch_step_hours;
  search.phase_step = FLAGS_phase_step;
  search.verify = FLAGS_candidates;
  search.progress = !FLAGS_quiet;
  if (!FLAGS_quiet) {
    std::fprintf(stderr,
                 "design-arc: %.0f days from %s in %.3g h steps, start "
                 "phases in steps of %.3g, %d candidates verified on the full "
                 "truth (about 5 min of CPU with the defaults)\n",
                 search.days,
                 search.from_utc.c_str(),
                 search.epoch_step_hours,
                 search.phase_step,
                 search.verify);
  }
  const auto candidates = DesignArc(base, targets, search);
  std::printf("%-26s %8s %10s %10s %10s %10s %8s %8s %8s\n",
              "epoch_utc",
              "phase",
              "r0_km",
              "r1_km",
              "rmin_km",
              "rmax_km",
              "ph0_deg",
              "ph1_deg",
              "score");
  for (const auto& c : candidates) {
    std::printf("%-26s %8.6f %10.1f %10.1f %10.1f %10.1f %8.2f %8.2f %8.3f\n",
                c.epoch_utc.c_str(),
                c.start_phase,
                c.range_first_km,
                c.range_last_km,
                c.range_min_km,
                c.range_max_km,
                c.phase_first_deg,
                c.phase_last_deg,
                c.score);
  }
  if (!candidates.empty()) {
    std::printf("\nbest:\nepoch_utc: \"%s\"\n  start_phase: %.6f\n",
                candidates.front().epoch_utc.c_str(),
                candidates.front().start_phase);
  }
  return 0;
}

}  // namespace limbnav
