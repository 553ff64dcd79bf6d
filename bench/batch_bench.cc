// Benchmark of the batch estimator (issue 12): the full 3-day arc, 865
// frames every 300 s, with calibration (fx, fy, cx, cy, k1..k3,
// misalignment with their priors, radius bias free) and the attitude
// nuisance, on the synthetic arc of batch/synthetic.h with the size of the
// realistic dataset's nominal limb points (about 134 points per frame,
// 0.07 px noise, 6 arcsec attitude knowledge error). The second benchmark
// adds star frames as `simulate --star_frames 8` makes them (one every 8th
// epoch: 109, BSC5 stars to V = 6 at random attitudes, centroids with
// 0.135 px of noise, the measured rms of docs/batch.md "Star frames"). Run
// from the repository root (or with LIMBNAV_DATASETS) for the catalogue.
// Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include "limbnav/astro/star_catalog.h"
#include "limbnav/batch/batch.h"
#include "limbnav/batch/synthetic.h"
#include "limbnav/util/data_paths.h"

namespace limbnav {
namespace {

void RunFullArc(benchmark::State& state, bool with_stars) {
  SyntheticArcOptions o;
  o.frames = 865;
  o.points_per_frame = static_cast<int>(state.range(0));
  o.noise_px = 0.07;
  o.attitude_white_arcsec = 6.0;
  o.radius_bias_px = -0.08;
  const Eigen::Quaterniond mounting(
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), mounting);
  SensorCalibration preflight;
  preflight.camera = arc.camera;
  preflight.camera.fx_px += 0.7;
  preflight.camera.fy_px += 0.7;
  preflight.camera.cx_px -= 0.4;
  preflight.cam_from_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(5e-4, Eigen::Vector3d::UnitX())) *
      mounting;
  preflight.uncertainty.attitude.white_arcsec = 6.0;
  preflight.uncertainty.attitude.markov_arcsec = 0.0;
  std::vector<BatchStarFrame> stars;
  if (with_stars) {
    const StarCatalog catalog =
        ReadBsc5Catalog(DatasetsDir() / "stars" / "bsc5.dat");
    stars =
        SyntheticStarFrames(catalog, arc.camera, mounting, 109, 8, 0.135, 11);
  }
  BatchOptions options;
  for (auto _ : state) {
    const BatchResult r = SolveBatch(arc.frames, preflight, options, stars);
    benchmark::DoNotOptimize(r.final_cost);
    state.counters["iterations"] = r.iterations;
    state.counters["points"] = r.n_points;
    state.counters["stars"] = r.stars_used;
    state.counters["converged"] = r.converged ? 1 : 0;
  }
}

void BM_BatchFullArcWithCalibration(benchmark::State& state) {
  RunFullArc(state, false);
}
void BM_BatchFullArcWithCalibrationAndStars(benchmark::State& state) {
  RunFullArc(state, true);
}
BENCHMARK(BM_BatchFullArcWithCalibration)
    ->Arg(134)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK(BM_BatchFullArcWithCalibrationAndStars)
    ->Arg(134)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
}  // namespace limbnav

BENCHMARK_MAIN();
