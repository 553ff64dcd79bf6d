// The limb chain (pipeline/limb_chain.h, ProcessLimbFrame) on arbitrary
// pixel data, with a fixed camera: a 256 x 256 px detector at the AASTR's
// pixel scale (fx = fy = 2903 px, its lens distortion), so that a Moon of
// 70-110 px radius fills part of it, and the chain options of the default
// calibration file (io/calibration.h defaults) for the configuration and
// pipeline the input picks. Whatever the pixels, the chain returns a status
// (never throws, never crashes); an "ok" frame has a finite position and
// covariance.
//
// Input layout (missing bytes read as 0):
//   byte 0        bit 0: over-exposed pipeline; bit 1: paper config;
//                 bit 2: recorded segments instead of an image;
//                 bit 3: recorded windows too (segments mode)
//   bytes 1-3     sun_in_cam, three signed bytes (all zero: a zero vector)
//   image mode:   bytes 4-5 disk centre u, 6-7 v (int16, px), 8 radius [px],
//                 9-10 disk DN, 11 background DN / 2: a filled disk is drawn,
//                 then bytes 12-14 give a patch's column, row and width, and
//                 the rest is its pixel values (uint16, little endian),
//                 written row-major over the image: arbitrary pixel data.
//   segments mode: bytes 4.. are 3-byte segments (row, col_start, length-1),
//                 sorted into readout order with overlaps dropped, as the
//                 segments reader guarantees; with bit 3 the first byte after
//                 them (set by byte 4: number of segments) starts windows of
//                 (row0, col0, size % 20 + 1) with pixels from the rest.
#include <algorithm>
#include <array>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "fuzz/fuzz_util.h"
#include "limbnav/io/calibration.h"
#include "limbnav/pipeline/limb_chain.h"

namespace {

using limbnav::CameraModel;
using limbnav::LimbChainOptions;

struct Reader {
  const uint8_t* data;
  size_t size;
  size_t pos = 0;
  uint8_t U8() { return pos < size ? data[pos++] : 0; }
  uint16_t U16() { return static_cast<uint16_t>(U8() | (U8() << 8)); }
  int16_t I16() { return static_cast<int16_t>(U16()); }
  bool empty() const { return pos >= size; }
};

constexpr int kSizePx = 256;

const CameraModel& Camera() {
  static const CameraModel camera = [] {
    CameraModel c;
    c.width_px = kSizePx;
    c.height_px = kSizePx;
    c.fx_px = c.fy_px = 2903.0;  // 50.7 mm lens, AASTR pixel pitch
    c.cx_px = c.cy_px = 0.5 * (kSizePx - 1);
    c.k1 = -0.12;  // calibration/cameras/aastr_default.yaml
    c.k2 = 0.05;
    c.k3 = -0.02;
    c.Check();
    return c;
  }();
  return camera;
}

const LimbChainOptions& Options(int index) {
  static const auto all = [] {
    limbnav::SensorCalibration calibration;
    calibration.camera = Camera();
    std::array<LimbChainOptions, 4> options;
    const char* configs[2] = {"default", "paper"};
    const char* pipelines[2] = {"nominal", "overexposed"};
    for (int i = 0; i < 4; ++i) {
      options[i] = limbnav::LimbChainOptionsFromCalibration(
          configs[(i >> 1) & 1], pipelines[i & 1], calibration);
      options[i].Check();
    }
    return options;
  }();
  return all[index];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  Reader in{data, size};
  const uint8_t flags = in.U8();
  LimbFrameInput input;
  input.frame = 1;
  const double sx = static_cast<int8_t>(in.U8());
  const double sy = static_cast<int8_t>(in.U8());
  const double sz = static_cast<int8_t>(in.U8());
  input.sun_in_cam = Eigen::Vector3d(sx, sy, sz) / 127.0;
  input.exposure_s = (flags & 1) ? 0.2 : 0.01;
  input.sun_distance_km = 1.496e8;

  cv::Mat image;
  SegmentSet segments;
  std::vector<Window> windows;
  if (!(flags & 4)) {
    const int u = in.I16(), v = in.I16(), radius = in.U8();
    const int disk_dn = in.U16() & 0x0fff, background_dn = 2 * in.U8();
    image = cv::Mat(kSizePx, kSizePx, CV_16UC1, cv::Scalar(background_dn));
    if (radius > 0) {
      cv::circle(image, cv::Point(u, v), radius, cv::Scalar(disk_dn),
                 cv::FILLED);
    }
    const int col0 = in.U8(), row0 = in.U8(), width = in.U8() + 1;
    for (int k = 0; !in.empty(); ++k) {
      const int r = row0 + k / width, c = col0 + k % width;
      const uint16_t value = in.U16();
      if (r >= kSizePx) break;
      if (c < kSizePx) image.at<uint16_t>(r, c) = value;
    }
    input.image = &image;
  } else {
    const int n = in.U8();
    std::vector<Segment> raw;
    for (int i = 0; i < n && !in.empty(); ++i) {
      Segment s;
      s.row = in.U8();
      s.col_start = in.U8();
      s.length = in.U8() + 1;
      raw.push_back(s);
    }
    std::sort(raw.begin(), raw.end(), [](const Segment& a, const Segment& b) {
      return a.row != b.row ? a.row < b.row : a.col_start < b.col_start;
    });
    for (const Segment& s : raw) {
      if (!segments.segments.empty()) {
        const Segment& p = segments.segments.back();
        if (p.row == s.row && p.col_end() >= s.col_start) continue;
      }
      segments.segments.push_back(s);
    }
    segments.segments_found = static_cast<int>(segments.segments.size());
    input.segments = &segments;
    if (flags & 8) {
      while (!in.empty() && windows.size() < 64) {
        Window w;
        w.row0 = in.U8();
        w.col0 = in.U8();
        w.size = in.U8() % 20 + 1;
        w.pixels.resize(static_cast<size_t>(w.size) * w.size);
        for (uint16_t& p : w.pixels) p = in.U16() & 0x0fff;
        windows.push_back(std::move(w));
      }
      input.windows = &windows;
    }
  }

  const int index = (flags & 1) | ((flags >> 1 & 1) << 1);
  const LimbFrameResult result = ProcessLimbFrame(input, Camera(), Options(index));
  if (result.ok()) {
    LIMBNAV_FUZZ_CHECK(result.moon_in_cam_km.allFinite());
    LIMBNAV_FUZZ_CHECK(result.cov_km2.allFinite());
  } else {
    LIMBNAV_FUZZ_CHECK(!result.status.empty());
  }
  return 0;
}
