#include "limbnav/str/segments.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

// Random background noise plus Gaussian star-like blobs and a bright disc
// with a ragged edge, so rows hold zero, one and several runs.
cv::Mat StarField(uint64_t seed, int width, int height, int n_blobs) {
  Rng rng(seed);
  cv::Mat image(height, width, CV_16UC1);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      image.at<uint16_t>(r, c) =
          static_cast<uint16_t>(100 + 40.0 * Uniform01(&rng));
    }
  }
  for (int b = 0; b < n_blobs; ++b) {
    const double u0 = width * Uniform01(&rng);
    const double v0 = height * Uniform01(&rng);
    const double sigma = 0.6 + 2.0 * Uniform01(&rng);
    const double peak = 200.0 + 3000.0 * Uniform01(&rng);
    for (int r = 0; r < height; ++r) {
      for (int c = 0; c < width; ++c) {
        const double d2 = (c - u0) * (c - u0) + (r - v0) * (r - v0);
        if (d2 > 36.0 * sigma * sigma) continue;
        const double value = image.at<uint16_t>(r, c) +
                             peak * std::exp(-0.5 * d2 / (sigma * sigma));
        image.at<uint16_t>(r, c) =
            static_cast<uint16_t>(std::min(value, 65535.0));
      }
    }
  }
  return image;
}

// Independent reference: the thresholded image by OpenCV.
cv::Mat ThresholdReference(const cv::Mat& image, int threshold) {
  cv::Mat mask;
  cv::compare(image, cv::Scalar(threshold), mask, cv::CMP_GT);
  return mask;
}

TEST(ExtractSegments, RebuildsThresholdedMaskExactly) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const cv::Mat image = StarField(seed, 97, 73, 25);
    SegmentOptions options;
    options.threshold_dn = 160;
    const SegmentSet set = ExtractSegments(image, options);
    EXPECT_FALSE(set.truncated);
    EXPECT_EQ(set.segments_found, static_cast<int>(set.segments.size()));
    const cv::Mat rebuilt = SegmentMask(set, image.cols, image.rows);
    const cv::Mat reference = ThresholdReference(image, options.threshold_dn);
    EXPECT_EQ(cv::countNonZero(rebuilt != reference), 0) << "seed " << seed;
    EXPECT_GT(cv::countNonZero(reference), 0);
  }
}

TEST(ExtractSegments, SeveralRunsPerRowAndSums) {
  cv::Mat image(3, 12, CV_16UC1, cv::Scalar(5));
  // Row 1: runs [1,2], [5,5], [8,11] (the last touches the right border).
  const int values[12] = {5, 20, 30, 5, 5, 40, 5, 5, 11, 12, 13, 14};
  for (int c = 0; c < 12; ++c) image.at<uint16_t>(1, c) = values[c];
  image.at<uint16_t>(2, 0) = 99;  // a run on the left border
  SegmentOptions options;
  options.threshold_dn = 10;  // strictly above: 11 counts, 10 would not
  const SegmentSet set = ExtractSegments(image, options);
  ASSERT_EQ(set.segments.size(), 4u);
  EXPECT_EQ(set.segments[0].row, 1);
  EXPECT_EQ(set.segments[0].col_start, 1);
  EXPECT_EQ(set.segments[0].length, 2);
  EXPECT_EQ(set.segments[0].sum, 50.0);
  EXPECT_EQ(set.segments[1].col_start, 5);
  EXPECT_EQ(set.segments[1].length, 1);
  EXPECT_EQ(set.segments[2].col_start, 8);
  EXPECT_EQ(set.segments[2].col_end(), 11);
  EXPECT_EQ(set.segments[2].sum, 11.0 + 12 + 13 + 14);
  EXPECT_EQ(set.segments[3].row, 2);
  EXPECT_EQ(set.segments[3].col_start, 0);
  options.with_sum = false;
  EXPECT_EQ(ExtractSegments(image, options).segments[0].sum, 0.0);
  // A pixel equal to the threshold is not above it.
  image.at<uint16_t>(1, 8) = 10;
  EXPECT_EQ(ExtractSegments(image, options).segments[2].col_start, 9);
}

TEST(ExtractSegments, MaxSegmentsKeepsReadoutOrderAndReportsTotal) {
  const cv::Mat image = StarField(11, 80, 60, 30);
  SegmentOptions options;
  options.threshold_dn = 160;
  const SegmentSet all = ExtractSegments(image, options);
  ASSERT_GT(all.segments.size(), 20u);
  options.max_segments = 20;
  const SegmentSet cut = ExtractSegments(image, options);
  EXPECT_TRUE(cut.truncated);
  ASSERT_EQ(cut.segments.size(), 20u);
  EXPECT_EQ(cut.segments_found, static_cast<int>(all.segments.size()));
  for (size_t i = 0; i < cut.segments.size(); ++i) {
    EXPECT_EQ(cut.segments[i].row, all.segments[i].row);
    EXPECT_EQ(cut.segments[i].col_start, all.segments[i].col_start);
    EXPECT_EQ(cut.segments[i].length, all.segments[i].length);
    if (i > 0) {  // row-major, left to right
      const Segment& a = cut.segments[i - 1];
      const Segment& b = cut.segments[i];
      EXPECT_TRUE(b.row > a.row ||
                  (b.row == a.row && b.col_start > a.col_end()));
    }
  }
  // Exactly at the limit: not truncated.
  options.max_segments = static_cast<int>(all.segments.size());
  EXPECT_FALSE(ExtractSegments(image, options).truncated);
}

TEST(ExtractSegments, MinLengthDropsShortRuns) {
  const cv::Mat image = StarField(3, 64, 64, 20);
  SegmentOptions options;
  options.threshold_dn = 160;
  const SegmentSet all = ExtractSegments(image, options);
  options.min_length = 3;
  const SegmentSet longer = ExtractSegments(image, options);
  size_t expected = 0;
  for (const Segment& s : all.segments) expected += s.length >= 3 ? 1 : 0;
  EXPECT_EQ(longer.segments.size(), expected);
  EXPECT_LT(longer.segments.size(), all.segments.size());
  for (const Segment& s : longer.segments) EXPECT_GE(s.length, 3);
}

// Independent reference for the block scan: a plain pixel-by-pixel run
// finder over the image, in double sums.
std::vector<Segment> NaiveRuns(const cv::Mat& image, int threshold) {
  std::vector<Segment> runs;
  for (int r = 0; r < image.rows; ++r) {
    int start = -1;
    double sum = 0.0;
    for (int c = 0; c <= image.cols; ++c) {
      const bool above = c < image.cols && image.at<uint16_t>(r, c) > threshold;
      if (above) {
        if (start < 0) start = c, sum = 0.0;
        sum += image.at<uint16_t>(r, c);
      } else if (start >= 0) {
        runs.push_back({r, start, c - start, sum});
        start = -1;
      }
    }
  }
  return runs;
}

// Rows of every width from 1 to 40 (the 8-pixel blocks and their tails),
// values at, just above and just below the threshold, thresholds 0, 65534
// and 65535, and a sub-image whose rows are not contiguous or aligned.
TEST(ExtractSegments, BlockScanMatchesPixelByPixelScan) {
  Rng rng(42);
  for (int width = 1; width <= 40; ++width) {
    for (int threshold : {0, 1, 160, 40000, 65534, 65535}) {
      cv::Mat image(5, width, CV_16UC1);
      for (int r = 0; r < image.rows; ++r) {
        for (int c = 0; c < width; ++c) {
          const double u = Uniform01(&rng);
          int value = u < 0.3   ? threshold
                      : u < 0.5 ? threshold + 1
                      : u < 0.7 ? threshold - 1
                                : static_cast<int>(65536 * Uniform01(&rng));
          image.at<uint16_t>(r, c) =
              static_cast<uint16_t>(std::clamp(value, 0, 65535));
        }
      }
      SegmentOptions options;
      options.threshold_dn = threshold;
      const std::vector<Segment> expected = NaiveRuns(image, threshold);
      const SegmentSet set = ExtractSegments(image, options);
      ASSERT_EQ(set.segments.size(), expected.size())
          << "width " << width << " threshold " << threshold;
      for (size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(set.segments[i].row, expected[i].row);
        EXPECT_EQ(set.segments[i].col_start, expected[i].col_start);
        EXPECT_EQ(set.segments[i].length, expected[i].length);
        EXPECT_EQ(set.segments[i].sum, expected[i].sum);
      }
    }
  }
  const cv::Mat big = StarField(7, 200, 50, 40);
  const cv::Mat roi = big(cv::Rect(3, 5, 101, 40));  // odd offset and width
  ASSERT_FALSE(roi.isContinuous());
  SegmentOptions options;
  options.threshold_dn = 160;
  const std::vector<Segment> expected = NaiveRuns(roi, 160);
  const SegmentSet set = ExtractSegments(roi, options);
  ASSERT_EQ(set.segments.size(), expected.size());
  ASSERT_GT(expected.size(), 10u);
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(set.segments[i].col_start, expected[i].col_start);
    EXPECT_EQ(set.segments[i].length, expected[i].length);
    EXPECT_EQ(set.segments[i].sum, expected[i].sum);
  }
}

TEST(ExtractSegments, EightBitImagesAndBadInput) {
  cv::Mat image8(2, 4, CV_8UC1, cv::Scalar(0));
  image8.at<uint8_t>(0, 1) = 200;
  image8.at<uint8_t>(0, 2) = 201;
  const SegmentSet set = ExtractSegments(image8, SegmentOptions{});
  ASSERT_EQ(set.segments.size(), 1u);
  EXPECT_EQ(set.segments[0].sum, 401.0);
  cv::Mat image32f(2, 4, CV_32FC1, cv::Scalar(0));
  EXPECT_THROW(ExtractSegments(image32f, SegmentOptions{}), Error);
  SegmentOptions bad;
  bad.min_length = 0;
  EXPECT_THROW(ExtractSegments(image8, bad), Error);
  bad = SegmentOptions{};
  bad.max_segments = -1;
  EXPECT_THROW(ExtractSegments(image8, bad), Error);
  SegmentSet outside;
  outside.segments.push_back({0, 3, 2, 0.0});
  EXPECT_THROW(SegmentMask(outside, 4, 2), Error);
}

}  // namespace
}  // namespace limbnav
