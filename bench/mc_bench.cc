// Benchmarks of the image-chain Monte Carlo (lib/limbnav/mc/image_campaign.h)
// on a processed dataset: the per-run re-estimation of every frame's limb
// points, one 865-step filter run on those measurements, one whole run, and
// a 500-run campaign on 2 threads (the goal: under 60 s on the
// shared 2-core machine). Results: docs/mc.md, docs/performance.md.
//
// Environment:
//   LIMBNAV_BENCH_DATASET  a dataset directory processed by `limbnav
//                          process` (e.g. /tmp/full2); without it the
//                          benchmarks are skipped with a message;
//   LIMBNAV_BENCH_SET      <images>-<config> (default nominal-default);
//   LIMBNAV_BENCH_RUNS     runs of the campaign benchmark (default 500).
// mc_bench --compare_reestimation=N compares the linearised re-estimation
// with the full one on runs 0..N-1 instead of benchmarking.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "limbnav/filter/nav_input.h"
#include "limbnav/mc/image_campaign.h"

namespace limbnav {
namespace {

namespace fs = std::filesystem;

std::string Env(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}

ImageMonteCarloOptions BenchOptions() {
  ImageMonteCarloOptions o;
  o.input.dataset_dir = Env("LIMBNAV_BENCH_DATASET", "");
  const std::string set = Env("LIMBNAV_BENCH_SET", "nominal-default");
  const std::size_t dash = set.rfind('-');
  o.input.images = set.substr(0, dash);
  o.input.config = dash == std::string::npos ? "default" : set.substr(dash + 1);
  o.runs = std::atoi(Env("LIMBNAV_BENCH_RUNS", "500").c_str());
  // As `limbnav montecarlo`: the configuration's filter tuning.
  o.filter = FilterOptionsForConfig(o.input.config, o.input.Pipeline());
  o.threads = 2;
  o.progress = false;
  o.out_dir = fs::temp_directory_path() /
              ("limbnav_mc_bench_" + std::to_string(::getpid()));
  return o;
}

// The prepared campaign, loaded once; null (with the reason) when there is
// no dataset.
const PreparedImageCampaign* Prepared(std::string* why) {
  static std::string reason;
  static const std::unique_ptr<PreparedImageCampaign> prepared =
      []() -> std::unique_ptr<PreparedImageCampaign> {
    const ImageMonteCarloOptions o = BenchOptions();
    if (o.input.dataset_dir.empty() || !fs::is_directory(o.input.dataset_dir)) {
      reason =
          "set LIMBNAV_BENCH_DATASET to a processed dataset (e.g. "
          "/tmp/full2 after `limbnav process`)";
      return nullptr;
    }
    try {
      return std::make_unique<PreparedImageCampaign>(PrepareImageCampaign(o));
    } catch (const std::exception& e) {
      reason = e.what();
      return nullptr;
    }
  }();
  *why = reason;
  return prepared.get();
}

// The same campaign with the runs' re-estimates done in full (what each
// run did before the first-order sensitivities), for old-vs-new figures.
const PreparedImageCampaign* PreparedFull() {
  static const std::unique_ptr<PreparedImageCampaign> full =
      []() -> std::unique_ptr<PreparedImageCampaign> {
    std::string why;
    const PreparedImageCampaign* linear = Prepared(&why);
    if (linear == nullptr) return nullptr;
    auto out = std::make_unique<PreparedImageCampaign>(*linear);
    auto setup = std::make_shared<ImageCampaignSetup>(*linear->setup);
    setup->linear_reestimation = false;
    out->setup = setup;
    out->campaign.fingerprint = setup->Describe();
    out->run = MakeImageRunFunction(setup, 2);
    return out;
  }();
  return full.get();
}

// Prepared(), or null after marking the benchmark skipped with the reason.
const PreparedImageCampaign* PreparedOrSkip(benchmark::State& state) {
  std::string why;
  const PreparedImageCampaign* prepared = Prepared(&why);
  if (prepared == nullptr) state.SkipWithError(why.c_str());
  return prepared;
}

// The re-estimation of one run: every frame's limb points through the
// perturbed camera (run 0's draw). Arg 0: the silhouette searched for every
// frame, as the campaign did before; arg 1: each frame's silhouette
// profile, searched once beforehand with the unperturbed geometry (outside
// the timing), reused, as the campaign does by default.
void BM_ReestimateAllFrames(benchmark::State& state) {
  const PreparedImageCampaign* prepared = PreparedOrSkip(state);
  if (prepared == nullptr) return;
  const ImageCampaignData& data = *prepared->setup->data;
  const Perturbation p = DrawPerturbation(
      prepared->campaign.uncertainty, prepared->campaign.seed, 0);
  const CameraModel camera = PerturbCamera(data.camera, p);
  const std::vector<FrameKnowledge> known = PerturbFrames(data.frames, p);
  std::vector<std::shared_ptr<const LimbExcessProfile>> profiles(
      data.frames.size());
  if (state.range(0) == 1) {
    for (std::size_t k = 0; k < data.frames.size(); ++k) {
      if (data.points_px[k].empty()) continue;
      ReestimateLimbFrame(data.points_px[k],
                          data.frames[k],
                          data.camera,
                          data.chain,
                          nullptr,
                          &profiles[k]);
    }
  }
  int points = 0;
  for (const auto& v : data.points_px) points += static_cast<int>(v.size());
  for (auto _ : state) {
    int ok = 0;
    for (std::size_t k = 0; k < data.frames.size(); ++k) {
      if (data.points_px[k].empty()) continue;
      const MeasurementRow row = ReestimateLimbFrame(
          data.points_px[k], known[k], camera, data.chain, profiles[k]);
      ok += row.status == "ok";
    }
    benchmark::DoNotOptimize(ok);
  }
  state.counters["frames"] = data.frames_with_points;
  state.counters["us_per_frame"] =
      benchmark::Counter(data.frames_with_points,
                         benchmark::Counter::kIsIterationInvariantRate |
                             benchmark::Counter::kInvert);
  state.counters["points"] = points;
}
BENCHMARK(BM_ReestimateAllFrames)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

// One filter run over all epochs on the image chain's measurements (the
// re-estimate with the true camera, truth-free start as `limbnav filter`).
void BM_FilterRunOnImageMeasurements(benchmark::State& state) {
  const PreparedImageCampaign* prepared = PreparedOrSkip(state);
  if (prepared == nullptr) return;
  const ImageCampaignData& data = *prepared->setup->data;
  const FilterOptions& filter = prepared->setup->filter;
  std::vector<MeasurementRow> rows;
  for (std::size_t k = 0; k < data.frames.size(); ++k) {
    if (data.points_px[k].empty()) continue;
    rows.push_back(ReestimateLimbFrame(
        data.points_px[k], data.frames[k], data.camera, data.chain));
  }
  const std::vector<NavEpoch> epochs = BuildNavEpochs(data.frames, rows);
  const auto table = BuildNavEnvironmentTable(epochs, filter, 2);
  const NavInitialState init = InitialStateFromFirstMeasurement(epochs, filter);
  for (auto _ : state) {
    const FilterRun run = RunNavFilter(epochs, init, filter, table);
    benchmark::DoNotOptimize(run.num_updates);
  }
  state.counters["epochs"] = static_cast<double>(epochs.size());
}
BENCHMARK(BM_FilterRunOnImageMeasurements)->Unit(benchmark::kMillisecond);

// The first-order sensitivities of every frame's re-estimate (12 full
// re-estimations a frame, 2 threads), built once per campaign; the frames'
// silhouette profiles are searched beforehand, outside the timing.
void BM_BuildSensitivities2Threads(benchmark::State& state) {
  const PreparedImageCampaign* prepared = PreparedOrSkip(state);
  if (prepared == nullptr) return;
  const ImageCampaignData& data = *prepared->setup->data;
  std::vector<std::shared_ptr<const LimbExcessProfile>> profiles(
      data.frames.size());
  if (prepared->setup->reuse_topography && data.chain.terrain != nullptr) {
    for (std::size_t k = 0; k < data.frames.size(); ++k) {
      if (data.points_px[k].empty()) continue;
      ReestimateLimbFrame(data.points_px[k],
                          data.frames[k],
                          data.camera,
                          data.chain,
                          nullptr,
                          &profiles[k]);
    }
  }
  int linear = 0;
  for (auto _ : state) {
    const ReestimationSensitivities s(data, profiles, 2);
    linear = s.linear_frames();
  }
  state.counters["linear_frames"] = linear;
  state.counters["frames"] = data.frames_with_points;
}
BENCHMARK(BM_BuildSensitivities2Threads)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One whole run of the campaign (perturbation, re-estimation, epochs,
// filter, evaluation), single thread. Arg 0: re-estimation in full; arg 1:
// by the first-order sensitivities (the default).
void BM_ImageRun(benchmark::State& state) {
  const PreparedImageCampaign* prepared =
      state.range(0) == 1 ? PreparedOrSkip(state) : PreparedFull();
  if (prepared == nullptr) {
    state.SkipWithError("no dataset (LIMBNAV_BENCH_DATASET)");
    return;
  }
  int i = 0;
  for (auto _ : state) {
    const Perturbation p = DrawPerturbation(
        prepared->campaign.uncertainty, prepared->campaign.seed, i);
    const RunResult r = prepared->run(i++, p);
    benchmark::DoNotOptimize(r.num_updates);
  }
}
BENCHMARK(BM_ImageRun)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The campaign (LIMBNAV_BENCH_RUNS runs, 500 by default) on 2 threads, from
// an empty directory, statistics and files included; one iteration. Arg 0:
// re-estimation in full; arg 1: by the sensitivities (their construction is
// BM_BuildSensitivities2Threads, not included here).
void BM_Campaign2Threads(benchmark::State& state) {
  const PreparedImageCampaign* prepared =
      state.range(0) == 1 ? PreparedOrSkip(state) : PreparedFull();
  if (prepared == nullptr) {
    state.SkipWithError("no dataset (LIMBNAV_BENCH_DATASET)");
    return;
  }
  CampaignOptions options = prepared->campaign;
  options.threads = 2;
  for (auto _ : state) {
    fs::remove_all(options.out_dir);
    const auto start = std::chrono::steady_clock::now();
    const CampaignSummary s = RunCampaign(options, prepared->run);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    state.SetIterationTime(wall_s);
    state.counters["runs"] = s.runs_total;
    state.counters["runs_per_s"] = s.runs_total / wall_s;
    benchmark::DoNotOptimize(s.statistics.anees);
  }
  fs::remove_all(options.out_dir);
}
BENCHMARK(BM_Campaign2Threads)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kSecond)
    ->UseManualTime()
    ->Iterations(1);

// --compare_reestimation=N: runs 0..N-1 of the campaign, every frame's
// re-estimate by the sensitivities against the full re-estimation with the
// run's perturbed camera and attitude, and each run's filter errors with
// either. Prints the largest differences; no benchmark.
int CompareReestimation(int runs) {
  std::string why;
  const PreparedImageCampaign* linear = Prepared(&why);
  const PreparedImageCampaign* full = PreparedFull();
  if (linear == nullptr || full == nullptr) {
    std::fprintf(stderr, "mc_bench: %s\n", why.c_str());
    return 2;
  }
  const ImageCampaignSetup& setup = *linear->setup;
  const ImageCampaignData& data = *setup.data;
  if (!setup.LinearReestimation()) {
    std::fprintf(stderr, "mc_bench: this campaign does not linearise\n");
    return 2;
  }
  const int n = static_cast<int>(data.frames.size());
  std::vector<std::shared_ptr<const LimbExcessProfile>> profiles(n);
  if (setup.reuse_topography && data.chain.terrain != nullptr) {
    for (int k = 0; k < n; ++k) {
      if (data.points_px[k].empty()) continue;
      ReestimateLimbFrame(data.points_px[k],
                          data.frames[k],
                          data.camera,
                          data.chain,
                          nullptr,
                          &profiles[k]);
    }
  }
  const ReestimationSensitivities sens(data, profiles, 2);
  double max_km = 0.0, max_sigma = 0.0, max_move_km = 0.0;
  double max_cov_rel = 0.0, max_s_rel = 0.0, max_radius_px = 0.0;
  int worst_frame = -1, worst_run = -1, compared = 0, status_differs = 0;
  // Filter runs: a measurement near the filter's gate can be accepted with
  // one re-estimate and rejected with the other, which changes the run from
  // there on; those runs are counted apart.
  double max_run_km = 0.0, max_run_sigma = 0.0;
  double max_gate_km = 0.0, max_gate_sigma = 0.0;
  int gating_differs = 0;
  Eigen::Array3d sum2_linear = Eigen::Array3d::Zero();
  Eigen::Array3d sum2_full = Eigen::Array3d::Zero();
  int pooled = 0;
  for (int i = 0; i < runs; ++i) {
    const Perturbation p =
        DrawPerturbation(linear->campaign.uncertainty, linear->campaign.seed, i);
    const CameraModel camera = PerturbCamera(data.camera, p);
    const std::vector<FrameKnowledge> known = PerturbFrames(data.frames, p);
    for (int k = 0; k < n; ++k) {
      if (data.points_px[k].empty() || !sens.Linear(k)) continue;
      const MeasurementRow a = sens.Row(k, p);
      const MeasurementRow b = ReestimateLimbFrame(
          data.points_px[k], known[k], camera, data.chain, profiles[k]);
      if (!b.ok()) {
        ++status_differs;
        continue;
      }
      ++compared;
      // The measurement's 1 sigma as the filter takes it (step 4).
      const double scale = setup.covariance_from_points
                               ? b.sigma_px_est
                               : setup.filter.edge_sigma_px;
      const MeasurementRow base = sens.Row(k, Perturbation());
      for (int axis = 0; axis < 3; ++axis) {
        const double d = std::abs(a.moon_in_cam_km(axis) - b.moon_in_cam_km(axis));
        const double sigma = scale * std::sqrt(b.cov_km2(axis, axis));
        max_move_km = std::max(
            max_move_km,
            std::abs(b.moon_in_cam_km(axis) - base.moon_in_cam_km(axis)));
        if (d > max_km) max_km = d;
        if (d / sigma > max_sigma) {
          max_sigma = d / sigma;
          worst_frame = data.frames[k].frame;
          worst_run = i;
        }
        max_cov_rel = std::max(
            max_cov_rel,
            std::abs(a.cov_km2(axis, axis) / b.cov_km2(axis, axis) - 1.0));
      }
      max_s_rel =
          std::max(max_s_rel, std::abs(a.sigma_px_est / b.sigma_px_est - 1.0));
      max_radius_px = std::max(max_radius_px, std::abs(a.radius_px - b.radius_px));
    }
    const RunResult ra = linear->run(i, p);
    const RunResult rb = full->run(i, p);
    if (ra.epochs.size() != rb.epochs.size()) {
      std::fprintf(stderr, "mc_bench: run %d: epoch counts differ\n", i);
      return 1;
    }
    bool same_gating = ra.num_gated == rb.num_gated;
    for (std::size_t e = 0; e < ra.epochs.size(); ++e) {
      same_gating = same_gating && ra.epochs[e].gated == rb.epochs[e].gated;
    }
    gating_differs += !same_gating;
    double& km = same_gating ? max_run_km : max_gate_km;
    double& sig = same_gating ? max_run_sigma : max_gate_sigma;
    for (std::size_t e = 0; e < ra.epochs.size(); ++e) {
      if (!ra.epochs[e].has_estimate || !rb.epochs[e].has_estimate) continue;
      sum2_linear += ra.epochs[e].pos_err_cam_km.array().square();
      sum2_full += rb.epochs[e].pos_err_cam_km.array().square();
      ++pooled;
      for (int axis = 0; axis < 3; ++axis) {
        const double d = std::abs(ra.epochs[e].pos_err_cam_km(axis) -
                                  rb.epochs[e].pos_err_cam_km(axis));
        km = std::max(km, d);
        sig = std::max(sig, d / rb.epochs[e].pos_sigma_cam_km(axis));
      }
    }
  }
  std::printf(
      "compare_reestimation %s: %d runs, %d linear frames of %d with points, "
      "%d (run, frame) pairs compared, %d where the full re-estimate failed\n"
      "measurements: max |linear - full| moon_in_cam %.3g km = %.3g sigma "
      "(run %d, frame %d); the perturbations moved it by up to %.3g km\n"
      "  cov diagonal max relative difference %.3g, sigma_px_est %.3g, "
      "radius %.3g px\n"
      "filter runs with the same gate decisions (%d): max |linear - full| "
      "position error (camera axes) %.3g km = %.3g of the filter's 1 sigma\n"
      "filter runs where a gate decision differs (%d): %.3g km = %.3g "
      "sigma\n"
      "position RMS over all epochs and runs (camera x, y, z): linear %.4f "
      "%.4f %.4f km, full %.4f %.4f %.4f km\n",
      data.name.c_str(), runs, sens.linear_frames(), data.frames_with_points,
      compared, status_differs, max_km, max_sigma, worst_run, worst_frame,
      max_move_km, max_cov_rel, max_s_rel, max_radius_px,
      runs - gating_differs, max_run_km, max_run_sigma, gating_differs,
      max_gate_km, max_gate_sigma, std::sqrt(sum2_linear(0) / pooled),
      std::sqrt(sum2_linear(1) / pooled), std::sqrt(sum2_linear(2) / pooled),
      std::sqrt(sum2_full(0) / pooled), std::sqrt(sum2_full(1) / pooled),
      std::sqrt(sum2_full(2) / pooled));
  return 0;
}

}  // namespace
}  // namespace limbnav

int main(int argc, char** argv) {
  const char* prefix = "--compare_reestimation=";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], prefix, std::strlen(prefix)) == 0) {
      const int runs = std::atoi(argv[i] + std::strlen(prefix));
      if (runs < 1) {
        std::fprintf(stderr,
                     "mc_bench: --compare_reestimation needs a number of "
                     "runs >= 1, got '%s'\n",
                     argv[i] + std::strlen(prefix));
        return 2;
      }
      return limbnav::CompareReestimation(runs);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
