// limbnav calibrate: the batch once per requested calibration group alone
// (the others held at the calibration file's values) and once with all of
// them, a table of estimate, 1 sigma, error against the truth where it
// exists, and entanglement flags, and the calibrated file of the joint run.
// The batch's flags (apps/batch.cc) apply to every run. docs/batch.md.
#include <gflags/gflags.h>

#include <cstdio>
#include <sstream>

#include "apps/batch_setup.h"
#include "apps/command.h"
#include "apps/common_flags.h"
#include "limbnav/eval/batch_evaluation.h"
#include "limbnav/io/csv.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/staging.h"

DEFINE_string(estimate,
              "focal,center,distortion,misalignment,radius_bias",
              "limbnav calibrate: the calibration groups to estimate, comma "
              "separated (focal, center, distortion, tangential, "
              "misalignment, radius_bias); each is run alone, then all "
              "together. 'stars' adds the dataset's star frames to every "
              "run (as batch --stars) and one more joint run without them "
              "(all_without_stars).");

DECLARE_bool(stars);

namespace limbnav {
namespace {

// The mode of a group when estimated: its prior from the calibration file
// when the file gives it a sigma, free otherwise.
BatchParameterMode EstimatedMode(const std::string& group,
                                 const SensorCalibration& c) {
  const CalibrationUncertainty& u = c.uncertainty;
  double sigma = 0.0;
  if (group == "focal") sigma = u.focal_length_px;
  if (group == "center") sigma = u.principal_point_px;
  if (group == "distortion") {
    sigma =
        u.distortion_fraction *
        (std::abs(c.camera.k1) + std::abs(c.camera.k2) + std::abs(c.camera.k3));
  }
  if (group == "misalignment") sigma = u.misalignment_arcsec;
  if (group == "radius_bias") sigma = c.limb.radius_bias_sigma_px;
  return sigma > 0.0 ? BatchParameterMode::kPrior : BatchParameterMode::kFree;
}

void SetGroup(const std::string& group,
              BatchParameterMode mode,
              BatchOptions* o) {
  if (group == "focal") {
    o->focal = mode;
  } else if (group == "center") {
    o->center = mode;
  } else if (group == "distortion") {
    o->distortion = mode;
  } else if (group == "tangential") {
    o->tangential = mode;
  } else if (group == "misalignment") {
    o->misalignment = mode;
  } else if (group == "radius_bias") {
    o->radius_bias = mode;
  } else {
    throw Error("--estimate: unknown group '" + group +
                "' (focal, center, distortion, tangential, misalignment, "
                "radius_bias)");
  }
}

}  // namespace

int CalibrateMain() {
  namespace fs = std::filesystem;
  std::vector<std::string> groups;
  bool stars = false;
  {
    std::stringstream ss(FLAGS_estimate);
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (item == "stars") {
        stars = true;
      } else if (!item.empty()) {
        groups.push_back(item);
      }
    }
  }
  if (stars) FLAGS_stars = true;
  LIMBNAV_REQUIRE(!groups.empty(), "--estimate: no calibration group given");
  {
    BatchOptions check;
    for (const std::string& g : groups) {
      SetGroup(g, BatchParameterMode::kFree, &check);
    }
  }
  const BatchSetup setup = BatchSetupFromFlags("calibrate");
  const fs::path out =
      FLAGS_out.empty() ? setup.results / "calibrate" : fs::path(FLAGS_out);
  RequireReplaceableOutputDir(
      out, {"calibrate.csv", "calibrate.md", "calibration.yaml"});

  struct Run {
    std::string name;
    BatchOptions options;
  };
  std::vector<Run> runs;
  auto base = setup.options;
  for (const char* g : {"focal",
                        "center",
                        "distortion",
                        "tangential",
                        "misalignment",
                        "radius_bias"}) {
    SetGroup(g, BatchParameterMode::kFixed, &base);
  }
  for (const std::string& g : groups) {
    Run run{g, base};
    SetGroup(g, EstimatedMode(g, setup.calibration), &run.options);
    runs.push_back(run);
  }
  if (groups.size() > 1) {
    Run all{"all", base};
    for (const std::string& g : groups) {
      SetGroup(g, EstimatedMode(g, setup.calibration), &all.options);
    }
    runs.push_back(all);
  }
  if (stars) {
    Run without{"all_without_stars", base};
    for (const std::string& g : groups) {
      SetGroup(g, EstimatedMode(g, setup.calibration), &without.options);
    }
    without.options.stars = false;
    runs.push_back(without);
  }

  // The directory as one unit (as batch/): written in a staging directory
  // that replaces `out` when complete.
  StagingDirectory staging(out);
  CsvWriter table(staging.path() / "calibrate.csv",
                  {"run",
                   "parameter",
                   "mode",
                   "initial",
                   "estimate",
                   "sigma",
                   "truth",
                   "error",
                   "converged",
                   "weighted_rms",
                   "flags"});
  std::string md =
      "| run | parameter | estimate | 1 sigma | error | flags |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  BatchResult last;
  for (const Run& run : runs) {
    const BatchResult r = SolveBatch(
        setup.frames, setup.calibration, run.options, setup.star_frames);
    const BatchTruthReport truth =
        EvaluateBatchAgainstTruth(setup.frames_csv,
                                  setup.dir / "scenario.yaml",
                                  setup.frames,
                                  setup.calibration,
                                  r);
    std::printf(
        "calibrate: %-17s %s, %d iterations, weighted rms %.3f, %d stars\n",
        run.name.c_str(),
        r.converged ? "converged" : "NOT converged",
        r.iterations,
        r.weighted_rms,
        r.stars_used);
    auto flags_for = [&](const std::string& name) {
      std::string flags;
      for (const std::string& w : r.correlation_warnings) {
        if (w.find(name) != std::string::npos) {
          if (!flags.empty()) flags += "; ";
          flags += w;
        }
      }
      if (!r.covariance_ok) flags = r.covariance_message;
      for (char& c : flags) {
        if (c == ',') c = ' ';
      }
      return flags;
    };
    auto add = [&](const std::string& name,
                   const std::string& mode,
                   double initial,
                   double estimate,
                   double sigma,
                   double t) {
      const double error = std::isfinite(t) ? estimate - t : NAN;
      const std::string flags = flags_for(name);
      table.AddRow({run.name,
                    name,
                    mode,
                    FormatNumber(initial),
                    FormatNumber(estimate),
                    FormatNumber(sigma),
                    FormatNumber(t),
                    FormatNumber(error),
                    r.converged ? "1" : "0",
                    FormatNumber(r.weighted_rms),
                    flags});
      char line[512];
      std::snprintf(line,
                    sizeof(line),
                    "| %s | %s | %.6g | %.3g | %s | %s |\n",
                    run.name.c_str(),
                    name.c_str(),
                    estimate,
                    sigma,
                    std::isfinite(error) ? FormatNumber(error, 4).c_str() : "-",
                    flags.c_str());
      md += line;
    };
    for (size_t i = 0; i < r.calibration.size(); ++i) {
      const BatchParameterEstimate& p = r.calibration[i];
      if (p.mode == BatchParameterMode::kFixed) continue;
      add(p.name,
          BatchParameterModeName(p.mode),
          p.initial,
          p.estimate,
          p.sigma,
          truth.has_truth ? truth.calibration_truth[i] : NAN);
    }
    if (run.options.misalignment != BatchParameterMode::kFixed) {
      const char* axes[3] = {
          "misalignment_x", "misalignment_y", "misalignment_z"};
      for (int j = 0; j < 3; ++j) {
        // The change from the initial mounting [arcsec]; its error is the
        // mounting's error against the truth on that axis.
        add(axes[j],
            BatchParameterModeName(run.options.misalignment),
            0.0,
            r.misalignment_change_arcsec[j],
            r.misalignment_sigma_arcsec[j],
            truth.has_truth ? r.misalignment_change_arcsec[j] -
                                  truth.misalignment_error_arcsec[j]
                            : NAN);
      }
    }
    // The calibration file is the joint run's with everything asked for
    // (stars included when asked), not the comparison run without them.
    if (run.name != "all_without_stars") last = r;
  }
  table.Commit();
  WriteFileAtomic(staging.path() / "calibrate.md", md);
  const bool good = last.converged && last.covariance_ok;
  if (good) {
    WriteCalibrationFile(staging.path() / "calibration.yaml", last.calibrated);
  }
  staging.Commit();
  std::printf("calibrate: %s -> %s\n",
              good ? "calibration.yaml written" : "no calibration file",
              out.string().c_str());
  if (!good) {
    std::fprintf(
        stderr,
        "limbnav calibrate: the joint run %s; no calibration file "
        "written\n",
        !last.converged ? "did not converge" : last.covariance_message.c_str());
    return kExitNoEstimate;
  }
  return 0;
}

}  // namespace limbnav
