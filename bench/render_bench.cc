// Benchmarks of image synthesis (issues 3 and 15): one 1024 x 1024 frame of
// both datasets (DEM ray cast once, then nominal and over-exposed sensor
// passes, stars, PNG encoding), and the Moon ray cast alone. The whole
// 865-frame set on 2 cores is timed with the CLI (docs/performance.md).
//
// BM_RenderFrameBothDatasets/FRAME/WORLD: 0 the default (realistic) world,
// 1 its ideal world (IdealWorldImaging: the chain's own models), 2 the
// default world without the renderer's per-row roughness cache (every
// noise cell hashed again, with the shared corner hashes of issue 15; the
// images are bit-identical). The code before issue 15 is the frozen main
// binary: compare with callgrind (docs/performance.md).
// BM_MoonRayCast/FRAME/CACHE: MoonRenderer::Render alone, realistic world,
// CACHE 1 with and 0 without the row cache.
//
// Callgrind mode (instruction counts, stable on a loaded machine):
//   valgrind --tool=callgrind --toggle-collect=LimbnavCallgrindMoonRayCast
//       build/bench/render_bench --callgrind=cached     # or uncached
// casts frame 864 once (71 px radius, the cheapest frame); the toggled
// function's inclusive count (callgrind_annotate --inclusive=yes) is the
// count per frame.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <memory>

#include "limbnav/astro/ephemeris.h"
#include "limbnav/moon/moon_orientation.h"
#include "limbnav/sim/imaging.h"
#include "limbnav/sim/knowledge.h"
#include "limbnav/sim/simulate.h"
#include "limbnav/util/data_paths.h"

namespace limbnav {
namespace {

Scenario WithoutRowCache(Scenario s) {
  s.imaging.moon.roughness_cache = false;
  return s;
}

struct Fixture {
  Scenario scenario = DefaultScenario();
  Scenario ideal = [] {
    Scenario s = DefaultScenario();
    s.imaging = IdealWorldImaging(s.imaging);
    return s;
  }();
  Scenario uncached = WithoutRowCache(DefaultScenario());
  TruthTrajectory truth = GenerateTruthTrajectory(scenario);
  SimulatedFrames frames =
      BuildFrames(scenario, truth, NavigatorCalibration(scenario));
};

const Fixture& SharedFixture() {
  static const Fixture* fixture = new Fixture;
  return *fixture;
}

// The scene of a frame as DatasetImager::RenderFrame builds it.
MoonScene SceneOf(const Fixture& f, int frame) {
  const FrameTruth& t = f.frames.truth[frame];
  const double tdb_s = f.scenario.epoch_tdb_s() + f.frames.knowledge[frame].t_s;
  const SolarSystemSnapshot snap = ComputeSolarSystemSnapshot(tdb_s);
  const Eigen::Vector3d sun_from_moon =
      snap.Relative(
              EphemerisBody::kSun, EphemerisBody::kMoon, EphemerisFrame::kJ2000)
          .r_km;
  return MoonScene::FromJ2000(t.cam_from_j2000.toRotationMatrix(),
                              MoonBodyFromJ2000(tdb_s),
                              t.r_moon_j2000_km - t.r_sc_j2000_km,
                              sun_from_moon);
}

// The realistic world's ray caster as DatasetImager sets it up (1 s
// reference exposure, one thread).
std::unique_ptr<MoonRenderer> WorldRenderer(bool row_cache) {
  const Fixture& f = SharedFixture();
  static const std::shared_ptr<const LunarDem> dem =
      std::make_shared<const LunarDem>(LunarDem::LoadLdem4(
          (DatasetsDir() / f.scenario.imaging.dem_dir).string()));
  Radiometry reference = f.scenario.imaging.radiometry;
  reference.exposure_s = 1.0;
  MoonRenderOptions options = f.scenario.imaging.moon;
  options.threads = 1;
  options.roughness_cache = row_cache;
  return std::make_unique<MoonRenderer>(
      f.scenario.camera, reference, options, dem);
}

void BM_RenderFrameBothDatasets(benchmark::State& state) {
  const Fixture& f = SharedFixture();
  const auto dir =
      std::filesystem::temp_directory_path() / "limbnav_render_bench";
  const int frame = static_cast<int>(state.range(0));
  static const DatasetImager* world = new DatasetImager(f.scenario);
  static const DatasetImager* ideal = new DatasetImager(f.ideal);
  static const DatasetImager* uncached = new DatasetImager(f.uncached);
  const DatasetImager* imager = state.range(1) == 0   ? world
                                : state.range(1) == 1 ? ideal
                                                      : uncached;
  for (const char* set : {"nominal", "overexposed"}) {
    std::filesystem::create_directories(dir / "images" / set);
    std::filesystem::create_directories(dir / "str" / set);
  }
  for (auto _ : state) {
    std::string status;
    benchmark::DoNotOptimize(imager->RenderFrame(f.frames.truth[frame],
                                                 f.frames.knowledge[frame].t_s,
                                                 dir,
                                                 /*write_segments=*/true,
                                                 &status));
  }
  std::filesystem::remove_all(dir);
}
// Frame 0: 44,254 km (114 px radius); frame 864: 71,842 km (71 px).
BENCHMARK(BM_RenderFrameBothDatasets)
    ->Args({0, 0})
    ->Args({0, 2})
    ->Args({0, 1})
    ->Args({864, 0})
    ->Args({864, 2})
    ->Args({864, 1})
    ->Unit(benchmark::kMillisecond);

void BM_MoonRayCast(benchmark::State& state) {
  const Fixture& f = SharedFixture();
  const int frame = static_cast<int>(state.range(0));
  static const MoonRenderer* cached = WorldRenderer(true).release();
  static const MoonRenderer* uncached = WorldRenderer(false).release();
  const MoonRenderer* renderer = state.range(1) == 1 ? cached : uncached;
  const MoonScene scene = SceneOf(f, frame);
  cv::Mat electrons;
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderer->Render(scene, &electrons));
  }
}
BENCHMARK(BM_MoonRayCast)
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({864, 1})
    ->Args({864, 0})
    ->Unit(benchmark::kMillisecond);

// Set-up done once per dataset: DEM and catalogue loading, corner rays,
// sensor fixed patterns, halo kernel spectrum.
void BM_ImagerSetup(benchmark::State& state) {
  const Fixture& f = SharedFixture();
  for (auto _ : state) {
    const DatasetImager imager(f.scenario);
    benchmark::DoNotOptimize(&imager);
  }
}
BENCHMARK(BM_ImagerSetup)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace limbnav

// Named, unmangled and not inlined, for --toggle-collect.
extern "C" __attribute__((noinline)) double LimbnavCallgrindMoonRayCast(
    const limbnav::MoonRenderer& renderer,
    const std::vector<limbnav::MoonScene>& scenes) {
  double total = 0.0;
  cv::Mat electrons;
  for (const limbnav::MoonScene& scene : scenes) {
    total += renderer.Render(scene, &electrons).total_electrons;
  }
  return total;
}

int main(int argc, char** argv) {
  const char* prefix = "--callgrind=";
  if (argc == 2 && std::strncmp(argv[1], prefix, std::strlen(prefix)) == 0) {
    const std::string mode = argv[1] + std::strlen(prefix);
    if (mode != "cached" && mode != "uncached") {
      std::fprintf(stderr, "--callgrind: expected cached or uncached\n");
      return 2;
    }
    const auto renderer = limbnav::WorldRenderer(mode == "cached");
    const limbnav::Fixture& f = limbnav::SharedFixture();
    const std::vector<limbnav::MoonScene> scenes = {limbnav::SceneOf(f, 864)};
    const double total = LimbnavCallgrindMoonRayCast(*renderer, scenes);
    std::printf("callgrind %s: frame 864, total %.17g e-\n",
                mode.c_str(),
                total);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
