// Image synthesis for a scenario (issue 3): per frame, the Moon is ray-cast
// once (render/moon_renderer.h) at a reference exposure, then two datasets
// are made from it:
//   nominal      exposure chosen so the brightest Moon pixel fills
//                `nominal_fill_fraction` of the full well (no saturated Moon
//                pixel; the reference study's "correctly exposed" images);
//   overexposed  the STR's real exposure (10 ms default, up to 200 ms) with
//                full-well clipping, blooming, wide PSF halo, stray light and
//                a ghost (render/overexposure.h).
// Both go through the PSF, get the stars drawn (Yale BSC5, occulted by the
// Moon) and the detector model (render/sensor.h), and are written as 16-bit
// PNGs; the STR segments of each are written per frame (str/str_io.h).
#ifndef LIMBNAV_SIM_IMAGING_H_
#define LIMBNAV_SIM_IMAGING_H_

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "limbnav/astro/star_catalog.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/io/image_sets.h"
#include "limbnav/render/moon_renderer.h"
#include "limbnav/render/overexposure.h"
#include "limbnav/render/radiometry.h"
#include "limbnav/render/sensor.h"
#include "limbnav/render/star_field.h"
#include "limbnav/str/segments.h"
#include "limbnav/util/data_paths.h"

namespace limbnav {

struct Scenario;
class YamlNode;

// Star frames (docs/datasets.md, "Star frames"): every every_n_epochs-th
// epoch (frame numbers k with k % every_n_epochs == 0) an extra exposure
// of exposure_s with the STR pointed away from the Moon: the frame's true
// camera attitude rotated by offset_deg about the camera's x axis. It is
// rendered with the stars, the PSF and the detector of the nominal set (no
// Moon, no over-exposure optics) and written to images/stars/NNNN.png and
// str/stars/NNNN.segments.csv; star_frames.csv holds its epoch and its own
// attitude knowledge. Off by default (every_n_epochs = 0), so a scenario
// without the key makes the datasets it made before.
struct StarFrameSpec {
  int every_n_epochs = 0;    // 0 = no star frames
  double exposure_s = 0.2;   // [s]
  double offset_deg = 40.0;  // pointing offset from the limb frame [deg]
  // The STR's segment threshold in star frames [DN]; 0 = derived from the
  // detector (StarFrameThresholdDn): the Moon frames' 200 DN would keep
  // only the few brightest stars at 200 ms.
  int threshold_dn = 0;
  bool enabled() const { return every_n_epochs > 0; }
  void Check() const;
};

struct ImagingSpec {
  MoonRenderOptions moon;  // shape (LOLA DEM by default), photometry, sampling
  Radiometry radiometry;   // optics; exposure set per dataset
  SensorOptions sensor;    // detector
  uint64_t sensor_seed = 1;  // fixed patterns (PRNU, DSNU): one physical sensor
  uint64_t noise_seed = 2;   // temporal noise: frame i, dataset d
  double nominal_fill_fraction = 0.8;  // brightest Moon pixel / full well
  OverexposureOptions overexposure;    // exposure_s = the STR's exposure
  bool stars = true;
  std::string star_catalog = "stars/bsc5.dat";  // relative to datasets dir
  StarFieldOptions star_field;
  std::string dem_dir = "moon";  // relative to datasets dir
  // STR segments: threshold 200 DN (bias 100 DN + 50 sigma of the 2 DN
  // read noise), at most 2000 segments per frame.
  SegmentOptions segments = [] {
    SegmentOptions o;
    o.threshold_dn = 200;
    o.max_segments = 2000;
    return o;
  }();
  std::vector<double> exposure_sweep_ms;  // for the exposure-time study
  StarFrameSpec star_frames;

  void Check() const;
};

ImagingSpec ParseImagingSpec(const YamlNode& node);
std::string ImagingSpecToYaml(const ImagingSpec& spec);

// The same spec with the renderer's models set back to those the
// navigation chain assumes (the "ideal world"): lunar-Lambert photometry
// (the spec's normal_albedo and phase_function), no sub-post roughness, and
// the Gaussian PSF of sigma 1.0 px. Everything else (geometry, radiometry,
// detector, seeds) is kept, so the ideal world of the default scenario
// renders the images of the scenario before the world got its own models.
ImagingSpec IdealWorldImaging(const ImagingSpec& spec);

// Per frame and dataset, what the images hold (written to
// DIR/images/imaging.csv): for the over-exposure table and diagnostics.
// One exposure of the exposure-time sweep (images/overexposed_<ms>ms).
struct SweepImaging {
  double exposure_ms = 0.0;
  int saturated_px = 0;
  double lit_limb_radius_px = 0.0;  // as overexposed_lit_limb_radius_px
};

struct FrameImaging {
  int frame = 0;
  std::string render_status;  // MoonRenderStatusName
  double nominal_exposure_s = 0.0;
  double overexposed_exposure_s = 0.0;
  int stars_drawn = 0;
  int nominal_saturated_px = 0;
  int overexposed_saturated_px = 0;
  // sqrt(area / pi) of the over-exposed frame's saturated region [px].
  double overexposed_saturated_radius_px = 0.0;
  // Radius of the saturated region on the lit limb: the outermost saturated
  // pixel along rays from the TRUE centre within +-45 deg of the Sun
  // direction in the image, median over the rays [px]. A truth-derived
  // diagnostic (the chain never reads imaging.csv).
  double overexposed_lit_limb_radius_px = 0.0;
  int nominal_segments = 0;
  int overexposed_segments = 0;
  bool nominal_segments_truncated = false;
  bool overexposed_segments_truncated = false;
  double render_ms = 0.0;
  std::vector<SweepImaging> sweep;  // with ImagingOptions::exposure_sweep
};

// One star frame to render: its number and the true rendering attitude.
// The star frames' threshold when StarFrameSpec::threshold_dn is 0: the
// mean background (bias plus the mean dark signal of the exposure) plus 6
// sigma of the background noise (read noise, dark-current shot noise and
// DSNU), rounded up: 120 DN for the default detector at 200 ms (100 DN +
// 5 DN of dark + 6 x 2.6 DN). At 6 sigma a 1024 x 1024 frame has ~1e-3
// noise pixels above it.
int StarFrameThresholdDn(const StarFrameSpec& spec,
                         const SensorOptions& sensor);

struct StarFrameRender {
  int frame = 0;
  double t_s = 0.0;
  Eigen::Matrix3d cam_from_j2000 = Eigen::Matrix3d::Identity();
  // The Moon (hidden stars behind it, if it were in view) [km, true cam].
  Eigen::Vector3d moon_in_cam_km = Eigen::Vector3d::Zero();
};

// What a star frame holds (truth: for star_frames.csv's truth columns and
// images/stars/stars_truth.csv).
struct StarFrameImaging {
  int frame = 0;
  std::vector<StarImage> stars;  // drawn, with their true pixel positions
  int segments = 0;
  bool segments_truncated = false;
};

struct ImagingOptions {
  std::vector<int> frames;  // empty = all
  bool write_segments = true;
  int threads = 0;  // 0 = all cores
  // Also render an over-exposed set per imaging.exposure_sweep_ms value.
  bool exposure_sweep = false;
  bool progress = true;
};

// Renders one dataset's frames: everything that does not change between
// frames (DEM, catalogue, corner rays, sensor fixed patterns, halo kernel)
// is built once. RenderFrame is const and thread-safe.
class DatasetImager {
 public:
  // sweep: also prepare the exposure-time sweep's over-exposed sets.
  DatasetImager(const Scenario& scenario, bool sweep = false);
  // Writes dir/images/{nominal,overexposed}/NNNN.png (and the segments) of
  // the frame whose truth is `truth` at t_s after the scenario epoch;
  // *status becomes the render status when the Moon is not in the image.
  FrameImaging RenderFrame(const FrameTruth& truth,
                           double t_s,
                           const std::filesystem::path& dir,
                           bool write_segments,
                           std::string* status) const;
  // Writes dir/images/stars/NNNN.png (and str/stars/NNNN.segments.csv) of
  // a star frame: stars through the PSF at spec.star_frames.exposure_s,
  // the detector model with the noise seed of set "stars".
  StarFrameImaging RenderStarFrame(const StarFrameRender& frame,
                                   const std::filesystem::path& dir,
                                   bool write_segments) const;

 private:
  ImagingSpec spec_;
  CameraModel camera_;
  double epoch_tdb_s_;
  StarCatalog catalog_;
  std::unique_ptr<MoonRenderer> renderer_;
  SensorModel sensor_;
  OverexposureModel overexposure_;
  int saturated_dn_;
  std::vector<std::pair<double, std::unique_ptr<OverexposureModel>>> sweep_;
};

// Renders the frames (truth: the rendering geometry, one per frame of
// `records`) into dir/images/{nominal,overexposed}/NNNN.png and
// dir/str/{nominal,overexposed}/NNNN.segments.csv. Updates each frame's
// status in `records` when the Moon is not in the image.
std::vector<FrameImaging> RenderDatasetImages(
    const Scenario& scenario,
    const ImagingOptions& options,
    const std::filesystem::path& dir,
    const std::vector<FrameTruth>& truth,
    std::vector<FrameKnowledge>* records,
    const std::vector<StarFrameRender>& star_frames = {},
    std::vector<StarFrameImaging>* star_rows = nullptr);

// images/stars/stars_truth.csv (truth): frame, hr, vmag, u_px, v_px,
// electrons of every star drawn in a star frame.
void WriteStarsTruthCsv(const std::filesystem::path& path,
                        const std::vector<StarFrameImaging>& rows);

void WriteImagingCsv(const std::filesystem::path& path,
                     const std::vector<FrameImaging>& rows);
// images/sweep.csv: frame, exposure_ms, saturated_px, lit_limb_radius_px.
void WriteSweepCsv(const std::filesystem::path& path,
                   const std::vector<FrameImaging>& rows);

}  // namespace limbnav

#endif  // LIMBNAV_SIM_IMAGING_H_
