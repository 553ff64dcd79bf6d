#include "limbnav/pipeline/process.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <numeric>
#include <sstream>

#include "limbnav/astro/ephemeris.h"
#include "limbnav/astro/time.h"
#include "limbnav/camera/limb.h"
#include "limbnav/io/calibration.h"
#include "limbnav/io/csv.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/io/png_io.h"
#include "limbnav/opnav/locate.h"
#include "limbnav/pipeline/measurements_io.h"
#include "limbnav/pipeline/overlay.h"
#include "limbnav/str/str_io.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/parallel.h"
#include "limbnav/util/progress.h"

namespace limbnav {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::string FrameName(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%04d", frame);
  return name;
}

HorizonSolver ParseSolver(const std::string& name) {
  if (name == "tls") return HorizonSolver::kTotalLeastSquares;
  if (name == "ols") return HorizonSolver::kOrdinaryLeastSquares;
  if (name == "bcls" || name == "bias_compensated") {
    return HorizonSolver::kBiasCompensatedLeastSquares;
  }
  ThrowError(
      "process: solver must be tls, ols or bias_compensated (also "
      "written bcls), got '" +
      name + "'");
}

struct DatasetContext {
  SensorCalibration calibration;  // the chain's knowledge of its sensor
  std::vector<FrameKnowledge> frames;
  std::map<int, double> exposure_s;  // per frame, from imaging.csv
};

DatasetContext LoadDataset(const ProcessOptions& options) {
  DatasetContext ctx;
  ctx.calibration = LoadCalibrationFile(
      CalibrationPathFor(options.dataset_dir, options.calibration_file));
  ctx.frames = ReadFrameKnowledge(options.dataset_dir / "frames.csv");
  const fs::path imaging_csv = options.dataset_dir / "images" / "imaging.csv";
  const std::string column = options.set + "_exposure_s";
  if (fs::exists(imaging_csv)) {
    const CsvTable table = CsvTable::Load(imaging_csv);
    if (table.HasColumn(column)) {
      for (int row = 0; row < table.num_rows(); ++row) {
        ctx.exposure_s[static_cast<int>(table.GetInt(row, "frame"))] =
            table.GetDoubleOrNan(row, column);
      }
    }
  }
  return ctx;
}

// Recorded STR data: a multi-frame file, or a directory of per-frame files.
struct RecordedStr {
  bool is_dir = false;
  fs::path path;
  SegmentFrames segment_frames;
  WindowFrames window_frames;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

void ProcessOptions::Check() const {
  LIMBNAV_REQUIRE(!dataset_dir.empty(),
                  "process: the dataset directory is "
                  "required");
  LIMBNAV_REQUIRE(!set.empty() && set.find('/') == std::string::npos &&
                      set != "." && set != "..",
                  "process: the image set must be a folder name under "
                  "DIR/images, got '"
                      << set << "'");
  PipelineForSet(set, pipeline);  // throws when the set needs the pipeline
  LIMBNAV_REQUIRE(
      config == "paper" || config == "default",
      "process: config must be paper or default, got '" << config << "'");
  LIMBNAV_REQUIRE(
      pipeline.empty() || pipeline == "nominal" || pipeline == "overexposed",
      "process: pipeline must be nominal or overexposed, got '" << pipeline
                                                                << "'");
  if (!solver.empty()) ParseSolver(solver);  // the spellings it accepts
  LIMBNAV_REQUIRE(correct_overexposure >= -1 && correct_overexposure <= 1,
                  "process: correct_overexposure must be -1, 0 or 1");
  LIMBNAV_REQUIRE(correct_topography >= -1 && correct_topography <= 1,
                  "process: correct_topography must be -1, 0 or 1");
  LIMBNAV_REQUIRE(correct_limb_profile >= -1 && correct_limb_profile <= 1,
                  "process: correct_limb_profile must be -1, 0 or 1");
  LIMBNAV_REQUIRE(std::isfinite(window_junction_margin_deg) &&
                      window_junction_margin_deg < 90.0,
                  "process: window_junction_margin_deg must be < 90 (or < 0 "
                  "for the config's), got "
                      << window_junction_margin_deg);
  LIMBNAV_REQUIRE(!(!limb_points.empty() && !segments.empty()),
                  "process: give recorded segments or limb points, not both");
  LIMBNAV_REQUIRE(windows.empty() || !segments.empty(),
                  "process: a windows file needs recorded segments");
  LIMBNAV_REQUIRE(threads >= 0, "process: threads must be >= 0");
  LIMBNAV_REQUIRE(std::isfinite(exposure_s) && exposure_s >= 0.0,
                  "process: exposure must be >= 0 s, got " << exposure_s);
  for (int f : frames) {
    LIMBNAV_REQUIRE(f >= 0, "process: frame numbers must be >= 0, got " << f);
  }
}

std::string PipelineForSet(const std::string& set,
                           const std::string& pipeline) {
  if (!pipeline.empty()) return pipeline;
  if (set == "nominal") return "nominal";
  if (set.rfind("overexposed", 0) == 0) return "overexposed";
  ThrowError("process: image set '" + set +
             "': give the pipeline (nominal: segments then windows, "
             "overexposed: segments only)");
}

LimbChainOptions LimbChainOptionsForProcess(
    const ProcessOptions& options, const SensorCalibration& calibration) {
  LimbChainOptions chain = LimbChainOptionsFromCalibration(
      options.config,
      PipelineForSet(options.set, options.pipeline),
      calibration);
  if (!options.solver.empty()) {
    chain.estimator.solver = ParseSolver(options.solver);
  }
  if (options.correct_overexposure >= 0) {
    chain.correct_overexposure = options.correct_overexposure == 1;
  }
  if (options.correct_limb_profile >= 0) {
    chain.correct_limb_profile = options.correct_limb_profile == 1;
  }
  if (options.window_junction_margin_deg >= 0.0) {
    chain.limb.windows.junction_margin_rad =
        options.window_junction_margin_deg * M_PI / 180.0;
  }
  if (options.correct_topography == 0) {
    chain.terrain = nullptr;
  } else if (options.correct_topography == 1 && chain.terrain == nullptr) {
    LIMBNAV_REQUIRE(calibration.moon.shape == "lola_dem",
                    "process: the topography correction needs a shape map, "
                    "and the calibration's moon.shape is '"
                        << calibration.moon.shape << "'");
    chain.terrain = NavigationShapeModel(calibration.ShapeDir());
  }
  chain.Check();
  return chain;
}

std::string ProcessSummary::Format() const {
  std::ostringstream os;
  os << "process: " << ok << " of " << frames << " frames ok -> "
     << measurements_csv.string() << "\n  statuses:";
  for (const auto& [status, count] : statuses)
    os << " " << status << " " << count;
  char line[256];
  std::snprintf(line,
                sizeof(line),
                "\n  chain time per ok frame: median %.0f us, mean %.0f us, "
                "max %.0f us (STR emulation %.0f, segments %.0f, windows %.0f, "
                "correction %.0f, estimate %.0f; PNG decoding %.0f, not "
                "included); wall %.1f s\n",
                time_median_us,
                time_mean_us,
                time_max_us,
                str_mean_us,
                segments_mean_us,
                windows_mean_us,
                correction_mean_us,
                estimate_mean_us,
                decode_mean_us,
                wall_s);
  os << line;
  return os.str();
}

ProcessSummary RunProcess(const ProcessOptions& options) {
  options.Check();
  const Clock::time_point wall_start = Clock::now();
  const DatasetContext ctx = LoadDataset(options);
  LimbChainOptions chain = LimbChainOptionsForProcess(options, ctx.calibration);
  chain.keep_window_pixels = options.write_str_outputs;
  const CameraModel& camera = ctx.calibration.camera;
  const fs::path out_dir = options.out_dir.empty()
                               ? options.dataset_dir / "results" /
                                     (options.set + "-" + options.config)
                               : options.out_dir;

  // Input mode.
  enum class Mode { kImages, kSegments, kPoints } mode = Mode::kImages;
  RecordedStr recorded;
  if (!options.segments.empty()) {
    mode = Mode::kSegments;
    recorded.path = options.segments;
    recorded.is_dir = fs::is_directory(options.segments);
    if (!recorded.is_dir) {
      recorded.segment_frames = ReadSegmentsCsv(options.segments);
      if (!options.windows.empty()) {
        LIMBNAV_REQUIRE(!fs::is_directory(options.windows),
                        options.windows.string()
                            << ": with a segments file the windows must be a "
                               "file too");
        recorded.window_frames = ReadWindowsCsv(options.windows);
      }
    } else {
      LIMBNAV_REQUIRE(
          options.windows.empty() || fs::is_directory(options.windows),
          options.windows.string()
              << ": with a segments directory the windows must "
                 "be a directory too");
    }
  } else if (!options.limb_points.empty()) {
    mode = Mode::kPoints;
    LIMBNAV_REQUIRE(fs::is_directory(options.limb_points),
                    options.limb_points.string()
                        << ": limb points must be a directory of NNNN.csv");
  }
  const fs::path image_dir = options.dataset_dir / "images" / options.set;

  auto has_input = [&](int frame) {
    switch (mode) {
      case Mode::kImages:
        return fs::exists(image_dir / (FrameName(frame) + ".png"));
      case Mode::kSegments:
        return recorded.is_dir ? fs::exists(recorded.path / (FrameName(frame) +
                                                             ".segments.csv"))
                               : recorded.segment_frames.count(frame) > 0;
      case Mode::kPoints:
        return fs::exists(options.limb_points / (FrameName(frame) + ".csv"));
    }
    return false;
  };

  // Frames to process.
  std::map<int, const FrameKnowledge*> by_frame;
  for (const FrameKnowledge& f : ctx.frames) by_frame[f.frame] = &f;
  std::vector<int> frames;
  if (!options.frames.empty()) {
    frames = options.frames;
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  } else {
    for (const FrameKnowledge& f : ctx.frames) {
      if (has_input(f.frame)) frames.push_back(f.frame);
    }
  }
  const std::vector<int> overlay_frames = [&] {
    std::vector<int> v = options.overlay_frames;
    std::sort(v.begin(), v.end());
    return v;
  }();

  // The images must be the calibration's detector: checked once on the
  // first frame, so that a wrong calibration file stops the run at once.
  if (mode == Mode::kImages) {
    for (int frame : frames) {
      const fs::path path = image_dir / (FrameName(frame) + ".png");
      if (!fs::exists(path)) continue;
      const cv::Mat first = ReadPng16(path);
      LIMBNAV_REQUIRE(
          first.cols == camera.width_px && first.rows == camera.height_px,
          path.string() << ": " << first.cols << " x " << first.rows
                        << " px, but the calibration's camera is "
                        << camera.width_px << " x " << camera.height_px
                        << " px (wrong --calibration?)");
      break;
    }
  }

  // Nothing to process is bad input, refused before anything is written.
  LIMBNAV_REQUIRE(std::any_of(frames.begin(), frames.end(), has_input),
                  (mode == Mode::kImages     ? image_dir
                   : mode == Mode::kSegments ? recorded.path
                                             : options.limb_points)
                          .string()
                      << ": no input for any of the "
                      << (options.frames.empty() ? ctx.frames.size()
                                                 : options.frames.size())
                      << (options.frames.empty() ? " frames of frames.csv"
                                                 : " frames of --frames")
                      << " (expected "
                      << (mode == Mode::kImages     ? "NNNN.png"
                          : mode == Mode::kSegments ? "NNNN.segments.csv"
                                                    : "NNNN.csv")
                      << "); nothing to process");
  const int n = static_cast<int>(frames.size());
  std::vector<LimbFrameResult> results(n);
  std::vector<double> decode_us(n, 0.0);
  Progress progress(n, "frames", !options.quiet);
  std::mutex overlay_mutex;
  ParallelFor(n, options.threads, [&](int i) {
    const int frame = frames[i];
    LimbFrameResult& result = results[i];
    result.frame = frame;
    const auto record_it = by_frame.find(frame);
    if (record_it == by_frame.end()) {
      result.status = "bad_input";
      result.reason = "frame not in frames.csv";
      progress.Advance();
      return;
    }
    FrameKnowledge record = *record_it->second;
    // The calibration's mounting, not the one frames.csv was written with.
    record.cam_from_body = ctx.calibration.cam_from_body;
    if (!has_input(frame)) {
      result.status = "no_input";
      result.reason = "no image or STR record for the frame";
      progress.Advance();
      return;
    }
    LimbFrameInput input;
    input.frame = frame;
    input.sun_in_cam = record.sun_in_cam;
    input.geometry.sun_in_cam = record.sun_in_cam;
    if (chain.terrain != nullptr) {
      try {
        input.geometry = LimbFrameGeometryOf(record);
      } catch (const Error& e) {
        result.status = "bad_input";
        result.reason = std::string("epoch: ") + e.what();
        progress.Advance();
        return;
      }
    }
    const auto exposure = ctx.exposure_s.find(frame);
    input.exposure_s =
        exposure != ctx.exposure_s.end() && std::isfinite(exposure->second)
            ? exposure->second
            : options.exposure_s;
    if (chain.correct_overexposure && !chain.use_windows) {
      if (!(input.exposure_s > 0.0)) {
        result.status = "bad_input";
        result.reason =
            "no exposure time for the over-exposure correction (images/"
            "imaging.csv column " +
            options.set + "_exposure_s)";
        progress.Advance();
        return;
      }
      try {
        const double tdb = UtcIsoToTdbSeconds(record.epoch_utc);
        input.sun_distance_km = ComputeEphemerisState(tdb,
                                                      EphemerisBody::kSun,
                                                      EphemerisBody::kMoon,
                                                      EphemerisFrame::kJ2000)
                                    .r_km.norm();
      } catch (const Error& e) {
        result.status = "bad_input";
        result.reason = std::string("epoch: ") + e.what();
        progress.Advance();
        return;
      }
    }
    cv::Mat image;
    std::string image_size_error;
    SegmentSet segments;
    std::vector<Window> windows;
    try {
      switch (mode) {
        case Mode::kImages: {
          const Clock::time_point t0 = Clock::now();
          image = ReadPng16(image_dir / (FrameName(frame) + ".png"));
          if (image.cols != camera.width_px || image.rows != camera.height_px) {
            image_size_error =
                (image_dir / (FrameName(frame) + ".png")).string() + ": " +
                std::to_string(image.cols) + " x " +
                std::to_string(image.rows) +
                " px, but the calibration's camera is " +
                std::to_string(camera.width_px) + " x " +
                std::to_string(camera.height_px) + " px";
          }
          decode_us[i] =
              std::chrono::duration<double, std::micro>(Clock::now() - t0)
                  .count();
          input.image = &image;
          break;
        }
        case Mode::kSegments: {
          if (recorded.is_dir) {
            const SegmentFrames s = ReadSegmentsCsv(
                recorded.path / (FrameName(frame) + ".segments.csv"));
            const auto it = s.find(frame);
            segments = it != s.end() ? it->second : SegmentSet{};
            if (!options.windows.empty()) {
              const fs::path wpath =
                  options.windows / (FrameName(frame) + ".windows.csv");
              if (fs::exists(wpath)) {
                const WindowFrames w = ReadWindowsCsv(wpath);
                const auto wit = w.find(frame);
                if (wit != w.end()) windows = wit->second;
                input.windows = &windows;
              }
            }
          } else {
            segments = recorded.segment_frames.at(frame);
            const auto wit = recorded.window_frames.find(frame);
            if (wit != recorded.window_frames.end()) {
              windows = wit->second;
              input.windows = &windows;
            }
          }
          input.segments = &segments;
          break;
        }
        case Mode::kPoints: {
          const LimbPointsFile points = ReadLimbPointsCsv(
              options.limb_points / (FrameName(frame) + ".csv"));
          EstimateFromLimbPoints(
              points.uv_px, camera, chain, &result, input.geometry);
          result.frame = frame;
          result.raw_points_px = result.points_px;
          progress.Advance();
          return;
        }
      }
    } catch (const Error& e) {
      result.status = "bad_input";
      result.reason = e.what();
      progress.Advance();
      return;
    }
    try {
      if (!image_size_error.empty()) {
        result.status = "bad_input";
        result.reason = image_size_error;
        progress.Advance();
        return;
      }
      result = ProcessLimbFrame(input, camera, chain);
    } catch (const Error& e) {
      // Not expected (the chain reports data problems as statuses); kept
      // to one frame rather than ending the run.
      result = LimbFrameResult();
      result.frame = frame;
      result.status = "error";
      result.reason = e.what();
      progress.Advance();
      return;
    }
    if (mode == Mode::kImages && options.write_str_outputs) {
      const SegmentSet readout = ExtractSegments(image, chain.str_segments);
      WriteSegmentsCsv(out_dir / "str" / (FrameName(frame) + ".segments.csv"),
                       SegmentFrames{{frame, readout}},
                       chain.str_segments.with_sum);
      if (!result.windows.empty()) {
        WriteWindowsCsv(out_dir / "str" / (FrameName(frame) + ".windows.csv"),
                        WindowFrames{{frame, result.windows}});
      }
      for (Window& w : result.windows) w.pixels.clear();
    }
    if (mode == Mode::kImages &&
        std::binary_search(
            overlay_frames.begin(), overlay_frames.end(), frame)) {
      // Report picture, drawn after the estimate; the reference limb comes
      // from the caller (e.g. the truth of a simulation).
      const std::vector<Eigen::Vector2d> reference_limb =
          options.overlay_reference_limb ? options.overlay_reference_limb(frame)
                                         : std::vector<Eigen::Vector2d>{};
      const cv::Mat picture =
          DrawLimbOverlay(image, result, reference_limb, LimbOverlayOptions{});
      std::lock_guard<std::mutex> lock(overlay_mutex);
      WriteOverlayPng(out_dir / "overlays" / (FrameName(frame) + ".png"),
                      picture);
    }
    progress.Advance();
  });
  progress.Finish();

  // Outputs.
  std::vector<LimbMeasurementRow> rows;
  rows.reserve(n);
  for (const LimbFrameResult& r : results) rows.push_back(ToMeasurementRow(r));
  const fs::path measurements = out_dir / "measurements.csv";
  fs::create_directories(out_dir);
  WriteLimbMeasurementsCsv(measurements, rows);
  if (options.write_limb_points) {
    for (const LimbFrameResult& r : results) {
      const fs::path path =
          out_dir / "limb_points" / (FrameName(r.frame) + ".csv");
      if (!r.ok() || r.points_px.empty()) {
        // A file from an earlier run would outlive the frame's new status.
        fs::remove(path);
        continue;
      }
      WriteLimbPointsCsv(path, r);
    }
  }

  ProcessSummary summary;
  summary.out_dir = out_dir;
  summary.measurements_csv = measurements;
  summary.frames = n;
  std::vector<double> times;
  for (int i = 0; i < n; ++i) {
    const LimbFrameResult& r = results[i];
    ++summary.statuses[r.status];
    summary.decode_mean_us += decode_us[i] / std::max(1, n);
    if (!r.ok()) continue;
    ++summary.ok;
    times.push_back(r.timing.total_us);
    summary.str_mean_us += r.timing.str_us;
    summary.segments_mean_us += r.timing.segments_us;
    summary.windows_mean_us += r.timing.windows_us;
    summary.correction_mean_us += r.timing.correction_us;
    summary.estimate_mean_us += r.timing.estimate_us;
  }
  if (summary.ok > 0) {
    const double k = 1.0 / summary.ok;
    summary.str_mean_us *= k;
    summary.segments_mean_us *= k;
    summary.windows_mean_us *= k;
    summary.correction_mean_us *= k;
    summary.estimate_mean_us *= k;
    summary.time_median_us = Median(times);
    summary.time_mean_us = std::accumulate(times.begin(), times.end(), 0.0) * k;
    summary.time_max_us = *std::max_element(times.begin(), times.end());
  }
  summary.wall_s =
      std::chrono::duration<double>(Clock::now() - wall_start).count();
  return summary;
}

}  // namespace limbnav
