// limbnav run: every stage of the chain on the embedded default scenario
// (DESIGN.md "Data flow"), into --out: simulate (trajectory, frames, both
// image sets, STR segments), process (the limb chain, default
// configuration, both sets) and filter (one EKF run per set).
#include <gflags/gflags.h>

#include <cstdio>

#include "apps/common_flags.h"
#include "limbnav/filter/nav_input.h"
#include "limbnav/pipeline/process.h"
#include "limbnav/sim/simulate.h"
#include "limbnav/util/error.h"

namespace limbnav {

int RunMain() {
  RequireNoPositionalArgs("run");
  const std::string out = FLAGS_out.empty() ? "out/default" : FLAGS_out;
  const Scenario scenario = DefaultScenario();
  SimulateOptions simulate;
  simulate.out_dir = out;
  simulate.quiet = FLAGS_quiet;
  simulate.segments = true;
  const SimulateSummary s = RunSimulate(scenario, simulate);
  std::printf("run: simulate: %d frames in %s (%.1f s)\n",
              s.frames,
              out.c_str(),
              s.wall_s);
  for (const char* set : {"nominal", "overexposed"}) {
    ProcessOptions process;
    process.dataset_dir = out;
    process.set = set;
    process.config = "default";
    process.threads = 0;
    process.quiet = FLAGS_quiet;
    process.overlay_frames = {0, 432, 864};
    const ProcessSummary p = RunProcess(process);
    std::printf("run: process %s: %d of %d frames ok -> %s (%.1f s)\n",
                set,
                p.ok,
                p.frames,
                p.measurements_csv.string().c_str(),
                p.wall_s);
    FilterFilesOptions filter;
    filter.frames_csv = std::filesystem::path(out) / "frames.csv";
    filter.measurements_csv = p.measurements_csv;
    filter.ekf_csv = p.measurements_csv.parent_path() / "ekf.csv";
    // As `limbnav filter --config default`: each measurement's covariance
    // from its points' own scatter, and the chain's radius bias considered.
    filter.covariance_from_points = true;
    filter.filter = FilterOptionsForConfig("default", set);
    filter.filter.edge_sigma_px = 1.0;
    filter.threads = 0;
    const FilterFilesSummary f = RunFilterFiles(filter);
    std::printf("run: filter %s: %s, %d updates, %d gated",
                set,
                FilterStatusName(f.status),
                f.updates,
                f.gated);
    if (f.has_truth) {
      std::printf(", position error rms %.1f km after 12 h",
                  f.position_rms_after_12h_km);
    }
    std::printf(" -> %s\n", filter.ekf_csv.string().c_str());
  }
  return 0;
}

}  // namespace limbnav
