// limbnav montecarlo: the image chain's Monte Carlo campaign on a processed
// dataset (DIR/results/<set>-<config>/limb_points -> mc/summary.json,
// mc/epochs.csv), its error budget (--sources_off) and the exposure-time
// sweep (--exposure_sweep). See lib/limbnav/mc/image_campaign.h and
// docs/mc.md.
#include <gflags/gflags.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/command.h"
#include "apps/common_flags.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/mc/image_campaign.h"
#include "limbnav/mc/multi_campaign.h"
#include "limbnav/sim/imaging.h"
#include "limbnav/sim/scenario.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/staging.h"
#ifdef LIMBNAV_WITH_MPI
#include "limbnav/mc/mc_mpi.h"
#endif

DECLARE_string(dataset);
DECLARE_string(images);
DECLARE_string(calibration);
DECLARE_string(config);
DECLARE_int32(threads);
DECLARE_double(edge_sigma_px);
DECLARE_bool(exposure_sweep);
DECLARE_int32(correct_topography);

DEFINE_int32(runs, 500, "Monte Carlo runs (the study: 500).");
DEFINE_uint64(seed,
              1,
              "Campaign seed: run i draws its Table 1 perturbation from "
              "(seed, i).");
DEFINE_string(sources_off,
              "",
              "Error budget: Table 1 sources switched off, comma separated: "
              "attitude, misalignment, focal, centre, distortion, "
              "initial_state, image_noise (measurements replaced by the true "
              "moon_in_cam). Default out: mc-no-<sources>.");
DEFINE_string(exposure_sweep_ms,
              "",
              "Exposure-time sweep [ms], e.g. 10,20,50,100,200 (also written "
              "`--exposure_sweep 10,20,50`; `--exposure_sweep` alone uses the "
              "scenario's imaging.overexposed.exposure_sweep_ms): render "
              "images/overexposed_<E>ms if missing, process them with the "
              "over-exposed pipeline, run a campaign on each and write "
              "results/exposure_sweep-<config>.{md,csv}.");
DEFINE_bool(reuse_topography,
            true,
            "Search each frame's lunar silhouette once (unperturbed camera "
            "and attitude) and interpolate it in every run; "
            "--noreuse_topography searches it again in every run.");
DEFINE_bool(linear_reestimation,
            true,
            "Re-estimate each run's frames by their first-order "
            "sensitivities to the camera errors, computed once (docs/mc.md); "
            "--nolinear_reestimation re-estimates every frame in full in "
            "every run.");
DEFINE_string(datasets,
              "",
              "Campaign over independent datasets (e.g. the replicas of "
              "`limbnav simulate --replica N`), comma separated: --runs "
              "knowledge draws on each (its own campaign under "
              "OUT/dataset-<name>, resumable), then the combined "
              "statistics with consistency regions sized to what is "
              "independent into --out (summary.json, report.md; "
              "docs/mc.md). Instead of --dataset.");
DEFINE_double(window_start_h,
              12.0,
              "Start of the statistics window [h] (the study: after 12 h).");

namespace limbnav {

namespace {
std::string FrameName(int frame, const char* suffix) {
  char name[32];
  std::snprintf(name, sizeof(name), "%04d%s", frame, suffix);
  return name;
}
}  // namespace

namespace {

bool LooksLikeNumberList(const std::string& text) {
  return !text.empty() &&
         text.find_first_not_of("0123456789.,") == std::string::npos;
}

// True when this process was started by mpirun (OpenMPI, or a PMI
// launcher).
[[maybe_unused]] bool LaunchedByMpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr ||
         std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

}  // namespace

int MonteCarloMain() {
  // `--exposure_sweep 10,50`: the bool flag leaves the list positional.
  std::string sweep_list = FLAGS_exposure_sweep_ms;
  const std::vector<std::string>& positional = PositionalArgs();
  if (FLAGS_exposure_sweep && sweep_list.empty() && positional.size() == 1 &&
      LooksLikeNumberList(positional.front())) {
    sweep_list = positional.front();
  } else {
    RequireNoPositionalArgs("montecarlo");
  }
  const bool sweep = FLAGS_exposure_sweep || !sweep_list.empty();
  LIMBNAV_REQUIRE(FLAGS_runs >= 1, "--runs: must be >= 1, got " << FLAGS_runs);
  std::vector<std::string> datasets;
  if (!FLAGS_datasets.empty()) {
    LIMBNAV_REQUIRE(FLAGS_dataset.empty(),
                    "--datasets: give --dataset or --datasets, not both");
    LIMBNAV_REQUIRE(!sweep, "--datasets: not with --exposure_sweep");
    LIMBNAV_REQUIRE(!FLAGS_out.empty(),
                    "--out: the combined campaign's directory is required "
                    "with --datasets");
    std::stringstream in(FLAGS_datasets);
    std::string item;
    while (std::getline(in, item, ',')) {
      LIMBNAV_REQUIRE(!item.empty(), "--datasets: an empty name in the list");
      datasets.push_back(item);
    }
    LIMBNAV_REQUIRE(datasets.size() >= 2,
                    "--datasets: give at least two datasets");
  } else {
    LIMBNAV_REQUIRE(!FLAGS_dataset.empty(),
                    "--dataset: a dataset directory is required");
  }
  LIMBNAV_REQUIRE(FLAGS_threads >= 0,
                  "--threads: must be >= 0, got " << FLAGS_threads);
  LIMBNAV_REQUIRE(!(sweep && !FLAGS_out.empty()),
                  "--out: not used with --exposure_sweep (each exposure "
                  "writes DIR/results/overexposed_<E>ms-<config>/mc)");

  ImageMonteCarloOptions options;
  options.input.dataset_dir =
      datasets.empty() ? FLAGS_dataset : datasets.front();
  options.input.images = FLAGS_images;
  options.input.config = FLAGS_config;
  options.input.correct_topography = FLAGS_correct_topography;
  options.input.calibration_file = FLAGS_calibration;
  options.out_dir = datasets.empty() ? FLAGS_out : "";
  options.runs = FLAGS_runs;
  options.seed = FLAGS_seed;
  options.threads = FLAGS_threads;
  options.edge_sigma_px = FLAGS_edge_sigma_px;
  options.covariance_from_points = CovarianceFromPointsFlag();
  // The sweep's sets are all over-exposed.
  options.filter = FilterOptionsFromFlags(
      FLAGS_config, sweep ? "overexposed" : options.input.Pipeline());
  options.reuse_topography = FLAGS_reuse_topography;
  options.linear_reestimation = FLAGS_linear_reestimation;
  options.sources = ImageErrorSources::WithOff(FLAGS_sources_off);
  options.window_start_h = FLAGS_window_start_h;
  options.progress = !FLAGS_quiet;

  std::function<CampaignSummary(const CampaignOptions&, const RunFunction&)>
      runner = RunCampaign;
  bool print = true;
#ifdef LIMBNAV_WITH_MPI
  std::unique_ptr<MpiSession> mpi;
  if (LaunchedByMpirun()) {
    LIMBNAV_REQUIRE(!sweep,
                    "--exposure_sweep: not available under mpirun (run the "
                    "sweep without it; each campaign then uses --threads)");
    mpi = std::make_unique<MpiSession>(nullptr, nullptr);
    runner = RunCampaignMpi;
    print = mpi->rank() == 0;
    options.progress = options.progress && print;
  }
#endif

  if (!datasets.empty()) {
    std::vector<std::filesystem::path> dirs;
    std::vector<std::string> names;
    std::vector<CampaignEpoch> epochs;
    for (const std::string& dataset : datasets) {
      ImageMonteCarloOptions one = options;
      one.input.dataset_dir = dataset;
      // Each dataset's own campaign lives beside the combined one, so that
      // campaigns with other filter settings over the same datasets do not
      // meet in DIR/results/<set>-<config>/mc.
      one.out_dir =
          std::filesystem::path(FLAGS_out) /
          ("dataset-" + std::filesystem::path(dataset).filename().string());
      one.Check();
      const PreparedImageCampaign prepared = PrepareImageCampaign(one);
      if (epochs.empty()) {
        epochs = prepared.campaign.epochs;
      } else {
        LIMBNAV_REQUIRE(epochs.size() == prepared.campaign.epochs.size(),
                        dataset << ": " << prepared.campaign.epochs.size()
                                << " epochs, the first dataset "
                                << epochs.size()
                                << " (the datasets must share the arc)");
      }
      const CampaignSummary summary = runner(prepared.campaign, prepared.run);
      if (print) {
        std::cout << dataset << ": "
                  << FormatImageCampaignSummary(summary, prepared.campaign);
      }
      LIMBNAV_REQUIRE(summary.complete,
                      prepared.campaign.out_dir.string()
                          << ": campaign incomplete");
      dirs.push_back(prepared.campaign.out_dir);
      names.push_back(std::filesystem::path(dataset).filename().string());
    }
    if (print) {
      const MultiCampaignStatistics combined =
          CombineCampaigns(dirs, names, epochs, options.window_start_h);
      WriteMultiCampaignReport(
          FLAGS_out,
          combined,
          "Campaign over " + std::to_string(datasets.size()) + " datasets: " +
              options.input.images + "-" + options.input.config);
      std::cout << ReadFileToString(std::filesystem::path(FLAGS_out) /
                                    "report.md");
    }
    return 0;
  }

  if (!sweep) {
    options.Check();
    const PreparedImageCampaign prepared = PrepareImageCampaign(options);
    const CampaignSummary summary = runner(prepared.campaign, prepared.run);
    if (print) {
      std::cout << FormatImageCampaignSummary(summary, prepared.campaign);
    }
    return 0;
  }

  ExposureSweepOptions sweep_options;
  sweep_options.campaign = options;
  if (!sweep_list.empty()) {
    sweep_options.exposures_ms =
        ParseNumberListFlag("exposure_sweep", sweep_list);
    for (double e : sweep_options.exposures_ms) {
      LIMBNAV_REQUIRE(e > 0.0,
                      "--exposure_sweep: " << e
                                           << " is not an exposure "
                                              "in ms (must be > 0)");
    }
  } else {
    const std::string scenario = FLAGS_dataset + "/scenario.yaml";
    sweep_options.exposures_ms =
        LoadScenarioFile(scenario).imaging.exposure_sweep_ms;
    LIMBNAV_REQUIRE(!sweep_options.exposures_ms.empty(),
                    scenario << ": imaging.overexposed.exposure_sweep_ms is "
                                "empty; give the exposures "
                                "(--exposure_sweep 10,20,50)");
  }
  // The simulator renders the missing sets (mc does not link sim): the
  // dataset's scenario (its truth) and the rendering geometry of frames.csv.
  sweep_options.render = [&](const std::vector<double>& exposures_ms,
                             const std::filesystem::path& staging) {
    // Interrupted, the half-rendered sets go (the sweep removes a left-over
    // staging directory itself when it starts again).
    const RemoveOnInterrupt remove_on_interrupt(staging);
    const std::filesystem::path dir(FLAGS_dataset);
    Scenario scenario = LoadScenarioFile((dir / "scenario.yaml").string());
    scenario.imaging.exposure_sweep_ms = exposures_ms;
    std::vector<FrameKnowledge> frames = ReadFrameKnowledge(dir / "frames.csv");
    const std::vector<FrameTruth> truth = ReadFrameTruth(dir / "frames.csv");
    ImagingOptions imaging;
    for (int k = 0; k < static_cast<int>(frames.size()); ++k) {
      if (!std::filesystem::is_directory(dir / "images" / "overexposed") ||
          std::filesystem::exists(dir / "images" / "overexposed" /
                                  FrameName(frames[k].frame, ".png"))) {
        imaging.frames.push_back(k);
      }
    }
    imaging.write_segments = false;
    imaging.threads = options.threads;
    imaging.exposure_sweep = true;
    imaging.progress = options.progress;
    RenderDatasetImages(scenario, imaging, staging, truth, &frames);
  };
  sweep_options.runner = runner;
  sweep_options.on_campaign = [](double exposure_ms,
                                 const CampaignSummary& summary,
                                 const CampaignOptions& campaign) {
    std::cout << "exposure " << exposure_ms
              << " ms: " << FormatImageCampaignSummary(summary, campaign);
  };
  const ExposureSweepSummary s = RunExposureSweep(sweep_options);
  std::cout << "exposure sweep: " << s.rows.size() << " exposures -> "
            << s.table_md.string() << ", " << s.table_csv.string() << "\n";
  return 0;
}

}  // namespace limbnav
