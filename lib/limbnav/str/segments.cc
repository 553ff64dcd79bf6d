#include "limbnav/str/segments.h"

#include <bit>
#include <cstdint>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "limbnav/util/error.h"

namespace limbnav {
namespace {

// Index of the first pixel of pixels[col, cols) above the threshold, or
// cols; and of the first at or below it. Scalar versions (any pixel type).
template <typename T>
int NextAbove(const T* pixels, int col, int cols, int threshold) {
  while (col < cols && static_cast<int>(pixels[col]) <= threshold) ++col;
  return col;
}
template <typename T>
int NextAtOrBelow(const T* pixels, int col, int cols, int threshold) {
  while (col<cols&& static_cast<int>(pixels[col])> threshold) ++col;
  return col;
}

#if defined(__SSE2__)
// 16-bit pixels, eight at a time: the unsigned saturating difference
// pixel - threshold is non-zero exactly where pixel > threshold. The result
// is the scalar one (same comparison, first index found).
int AboveMask16(const uint16_t* pixels, int col, __m128i threshold) {
  const __m128i v =
      _mm_loadu_si128(reinterpret_cast<const __m128i*>(pixels + col));
  const __m128i at_or_below =
      _mm_cmpeq_epi16(_mm_subs_epu16(v, threshold), _mm_setzero_si128());
  // Two mask bits per pixel; set bits mark pixels above the threshold.
  return ~_mm_movemask_epi8(at_or_below) & 0xFFFF;
}

template <>
int NextAbove<uint16_t>(const uint16_t* pixels,
                        int col,
                        int cols,
                        int threshold) {
  if (threshold >= 65535) return cols;  // no 16-bit value is above
  const __m128i t = _mm_set1_epi16(static_cast<int16_t>(threshold));
  for (; col + 8 <= cols; col += 8) {
    const int above = AboveMask16(pixels, col, t);
    if (above != 0) {
      return col + std::countr_zero(static_cast<unsigned>(above)) / 2;
    }
  }
  while (col < cols && static_cast<int>(pixels[col]) <= threshold) ++col;
  return col;
}

template <>
int NextAtOrBelow<uint16_t>(const uint16_t* pixels,
                            int col,
                            int cols,
                            int threshold) {
  if (threshold >= 65535) return col;  // every value is at or below
  const __m128i t = _mm_set1_epi16(static_cast<int16_t>(threshold));
  for (; col + 8 <= cols; col += 8) {
    const int below = ~AboveMask16(pixels, col, t) & 0xFFFF;
    if (below != 0) {
      return col + std::countr_zero(static_cast<unsigned>(below)) / 2;
    }
  }
  while (col<cols&& static_cast<int>(pixels[col])> threshold) ++col;
  return col;
}
#endif

// Scans one image of pixel type T in readout order. Runs are found with
// the two searches above; a run's sum is accumulated in integers (exact:
// the same value as a sum in doubles, every partial sum being an integer
// below 2^53).
template <typename T>
SegmentSet ScanRuns(const cv::Mat& image, const SegmentOptions& options) {
  SegmentSet result;
  result.threshold_dn = options.threshold_dn;
  const size_t limit = options.max_segments > 0
                           ? static_cast<size_t>(options.max_segments)
                           : std::numeric_limits<size_t>::max();
  const int threshold = options.threshold_dn;
  const int cols = image.cols;
  int found = 0;
  for (int row = 0; row < image.rows; ++row) {
    const T* pixels = image.ptr<T>(row);
    int col = 0;
    while (true) {
      col = NextAbove(pixels, col, cols, threshold);
      if (col >= cols) break;
      const int start = col;
      col = NextAtOrBelow(pixels, col, cols, threshold);
      const int length = col - start;
      if (length < options.min_length) continue;
      ++found;
      if (result.segments.size() < limit) {
        Segment segment;
        segment.row = row;
        segment.col_start = start;
        segment.length = length;
        if (options.with_sum) {
          uint64_t sum = 0;
          for (int c = start; c < col; ++c) sum += pixels[c];
          segment.sum = static_cast<double>(sum);
        }
        result.segments.push_back(segment);
      }
    }
  }
  result.segments_found = found;
  result.truncated = static_cast<size_t>(found) > result.segments.size();
  return result;
}

}  // namespace

void SegmentOptions::Check() const {
  LIMBNAV_REQUIRE(threshold_dn >= 0 && threshold_dn <= 65535,
                  "segments: threshold_dn must be in 0..65535 (got "
                      << threshold_dn << ")");
  LIMBNAV_REQUIRE(max_segments >= 0,
                  "segments: max_segments must be >= 0 (0 = no limit; got "
                      << max_segments << ")");
  LIMBNAV_REQUIRE(
      min_length >= 1,
      "segments: min_length must be >= 1 (got " << min_length << ")");
}

SegmentSet ExtractSegments(const cv::Mat& image,
                           const SegmentOptions& options) {
  options.Check();
  if (image.type() == CV_16UC1) return ScanRuns<uint16_t>(image, options);
  if (image.type() == CV_8UC1) return ScanRuns<uint8_t>(image, options);
  ThrowError("segments: image must be CV_16UC1 or CV_8UC1 (got OpenCV type " +
             std::to_string(image.type()) + ")");
}

cv::Mat SegmentMask(const SegmentSet& segments, int width_px, int height_px) {
  LIMBNAV_REQUIRE(width_px > 0 && height_px > 0,
                  "segments: mask size must be positive (got "
                      << width_px << " x " << height_px << ")");
  cv::Mat mask(height_px, width_px, CV_8UC1, cv::Scalar(0));
  for (size_t i = 0; i < segments.segments.size(); ++i) {
    const Segment& s = segments.segments[i];
    LIMBNAV_REQUIRE(s.length >= 1 && s.row >= 0 && s.row < height_px &&
                        s.col_start >= 0 && s.col_end() < width_px,
                    "segments: segment "
                        << i << " (row " << s.row << ", col_start "
                        << s.col_start << ", length " << s.length
                        << ") does not fit a " << width_px << " x " << height_px
                        << " image");
    uint8_t* row = mask.ptr<uint8_t>(s.row);
    for (int c = s.col_start; c <= s.col_end(); ++c) row[c] = 255;
  }
  return mask;
}

}  // namespace limbnav
