// limbnav run: every stage of the chain on the embedded default scenario
// (DESIGN.md "Data flow"), into --out: simulate (trajectory, frames, both
// image sets, STR segments), process (the limb chain, default
// configuration, both sets) and filter (one EKF run per set). It ends with
// a summary of what ran (stages, their wall time, headline figures, where
// the outputs are) on the terminal and in OUT/summary.md, the file to open
// first.
#include <gflags/gflags.h>

#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "apps/common_flags.h"
#include "limbnav/eval/filter_evaluation.h"
#include "limbnav/filter/nav_input.h"
#include "limbnav/io/calibration.h"
#include "limbnav/pipeline/process.h"
#include "limbnav/sim/simulate.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/progress.h"

DECLARE_bool(overwrite);

namespace limbnav {

namespace {

struct StageRow {
  std::string stage;
  double wall_s = 0.0;
  std::string result;
};

std::string Format(const char* format, ...)
    __attribute__((format(printf, 1, 2)));
std::string Format(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

// The summary as Markdown (OUT/summary.md); the terminal gets the table
// part as plain text.
std::string SummaryMarkdown(const std::string& out,
                            const std::vector<StageRow>& rows,
                            double total_s) {
  std::ostringstream md;
  md << "# limbnav run: summary\n\n"
     << "The whole chain on the embedded default scenario "
        "(datasets/scenarios/lumio_3day.yaml): simulate the star tracker's "
        "images along the arc, extract the Moon's limb and estimate its "
        "position in each frame (process), then filter the trajectory "
        "(EKF). Total wall time "
     << Format("%.0f s", total_s) << ".\n\n"
     << "| stage | wall time | result |\n| --- | --- | --- |\n";
  for (const StageRow& r : rows) {
    md << "| " << r.stage << " | " << Format("%.1f s", r.wall_s) << " | "
       << r.result << " |\n";
  }
  md << "\nPosition errors are against the simulator's truth (frames.csv "
        "truth columns), which no estimating stage reads.\n\n"
     << "## Where things are\n\n"
     << "| path | what |\n| --- | --- |\n"
     << "| `frames.csv` | per frame: epoch, attitude knowledge, Sun direction "
        "and the truth columns (docs/datasets.md) |\n"
     << "| `images/nominal/`, `images/overexposed/` | the rendered 16-bit "
        "images, NNNN.png |\n"
     << "| `str/<set>/` | the STR segments of each frame |\n"
     << "| `results/<set>-default/measurements.csv` | the limb chain's "
        "estimate per frame (docs/process.md) |\n"
     << "| `results/<set>-default/overlays/` | frames 0, 432 and 864 with "
        "the extracted limb drawn (green: points used, white: true limb) |\n"
     << "| `results/<set>-default/ekf.csv` | the filter's state and sigmas "
        "per epoch (docs/filter.md) |\n"
     << "| `trajectory.oem`, `scenario.yaml` | the truth trajectory (CCSDS "
        "OEM) and the scenario with every value explicit |\n\n"
     << "Next: `limbnav montecarlo --dataset " << out
     << " --images nominal --runs 500` for the campaign statistics "
        "(docs/mc.md); docs/results.md compares the figures with the "
        "reference study.\n";
  return md.str();
}

}  // namespace

int RunMain() {
  RequireNoPositionalArgs("run");
  const auto start = std::chrono::steady_clock::now();
  const std::string out = FLAGS_out.empty() ? "out/default" : FLAGS_out;
  std::vector<StageRow> rows;

  const Scenario scenario = DefaultScenario();
  SimulateOptions simulate;
  simulate.out_dir = out;
  simulate.quiet = FLAGS_quiet;
  simulate.segments = true;
  simulate.overwrite = FLAGS_overwrite;
  simulate.Check();  // before the stage names are printed
  std::printf("run: simulate: the default scenario into %s\n", out.c_str());
  SetProgressStage("run: simulate");
  const SimulateSummary s = RunSimulate(scenario, simulate);
  std::printf("run: simulate: %d frames in %s (%.1f s)\n",
              s.frames,
              out.c_str(),
              s.wall_s);
  rows.push_back({"simulate",
                  s.wall_s,
                  Format("%d frames over %.1f days, range %.0f-%.0f km, "
                         "phase %.0f-%.0f deg",
                         s.frames,
                         scenario.duration_s / 86400.0,
                         s.range_min_km,
                         s.range_max_km,
                         s.phase_first_deg,
                         s.phase_last_deg)});
  for (const char* set : {"nominal", "overexposed"}) {
    ProcessOptions process;
    process.dataset_dir = out;
    process.set = set;
    process.config = "default";
    process.threads = 0;
    process.quiet = FLAGS_quiet;
    process.overlay_frames = {0, 432, 864};
    std::printf("run: process %s: the limb chain on images/%s\n", set, set);
    SetProgressStage(std::string("run: process ") + set);
    const ProcessSummary p = RunProcess(process);
    std::printf("run: process %s: %d of %d frames ok -> %s (%.1f s)\n",
                set,
                p.ok,
                p.frames,
                p.measurements_csv.string().c_str(),
                p.wall_s);
    rows.push_back({std::string("process ") + set,
                    p.wall_s,
                    Format("%d of %d frames ok, chain median %.1f ms a frame",
                           p.ok,
                           p.frames,
                           1e-3 * p.time_median_us)});
    FilterFilesOptions filter;
    filter.frames_csv = std::filesystem::path(out) / "frames.csv";
    filter.measurements_csv = p.measurements_csv;
    filter.ekf_csv = p.measurements_csv.parent_path() / "ekf.csv";
    // As `limbnav filter --config default`: each measurement's covariance
    // from its points' own scatter, and the chain's radius bias considered.
    filter.covariance_from_points = true;
    filter.filter = FilterOptionsForConfig("default", set);
    filter.filter.edge_sigma_px = 1.0;
    ApplyCalibration(
        LoadCalibrationFile(std::filesystem::path(out) / "calibration.yaml"),
        &filter);
    filter.threads = 0;
    SetProgressStage(std::string("run: filter ") + set);
    const FilterFilesSummary f = RunFilterFiles(filter);
    std::printf("run: filter %s: %s, %d updates, %d gated",
                set,
                FilterStatusName(f.status),
                f.updates,
                f.gated);
    std::string result = Format("%s, %d updates, %d gated",
                                FilterStatusName(f.status),
                                f.updates,
                                f.gated);
    const FilterTruthSummary truth =
        EvaluateFilterAgainstTruth(filter.frames_csv, f);
    if (truth.has_truth) {
      std::printf(", position error rms %.1f km after 12 h",
                  truth.position_rms_after_12h_km);
      result += Format(
          ", position error RMS %.1f km after 12 h, %.1f km "
          "at the end",
          truth.position_rms_after_12h_km,
          truth.final_position_error_km);
    }
    std::printf(" -> %s\n", filter.ekf_csv.string().c_str());
    rows.push_back({std::string("filter ") + set, f.wall_s, result});
  }

  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  const std::filesystem::path summary_md =
      std::filesystem::path(out) / "summary.md";
  WriteFileAtomic(summary_md, SummaryMarkdown(out, rows, total_s));

  std::printf("\nrun: done in %.0f s; outputs in %s\n", total_s, out.c_str());
  std::printf("  %-20s %9s  %s\n", "stage", "wall", "result");
  for (const StageRow& r : rows) {
    std::printf(
        "  %-20s %7.1f s  %s\n", r.stage.c_str(), r.wall_s, r.result.c_str());
  }
  std::printf(
      "  open first: %s (this table, where every output is, what "
      "to run next)\n",
      summary_md.string().c_str());
  return 0;
}

}  // namespace limbnav
