#include "limbnav/batch/star_measurement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "limbnav/util/data_paths.h"

namespace limbnav {
namespace {

constexpr double kArcsec = M_PI / 180.0 / 3600.0;

// Electrons of a pixel-integrated Gaussian of sigma s centred at (u0, v0)
// in pixel (c, r) (pixel centres at integers), times `total`.
double PixelGaussian(
    double total, double u0, double v0, double s, int c, int r) {
  const auto cdf = [&](double x) {
    return 0.5 * std::erfc(-x / (std::sqrt(2.0) * s));
  };
  return total * (cdf(c + 0.5 - u0) - cdf(c - 0.5 - u0)) *
         (cdf(r + 0.5 - v0) - cdf(r - 0.5 - v0));
}

// Segments of a star over a bias of bias_dn: the pixels of the
// (2 half + 1)^2 stamp around the star whose value exceeds threshold_dn
// (threshold below the bias: the whole stamp).
SegmentSet StarSegments(double u0,
                        double v0,
                        double sigma,
                        double total,
                        double bias_dn,
                        double threshold_dn,
                        int half,
                        bool with_sum) {
  SegmentSet set;
  const int uc = static_cast<int>(std::lround(u0));
  const int vc = static_cast<int>(std::lround(v0));
  for (int r = vc - half; r <= vc + half; ++r) {
    Segment run;
    run.row = r;
    run.length = 0;
    for (int c = uc - half; c <= uc + half + 1; ++c) {
      const double value =
          c <= uc + half ? bias_dn + PixelGaussian(total, u0, v0, sigma, c, r)
                         : 0.0;
      if (value > threshold_dn) {
        if (run.length == 0) run.col_start = c;
        ++run.length;
        run.sum += value;
      } else if (run.length > 0) {
        if (!with_sum) run.sum = 0.0;
        set.segments.push_back(run);
        run = Segment{};
        run.row = r;
      }
    }
  }
  return set;
}

TEST(StarCentroids, WholeStampGivesTheFirstMomentOfTheRows) {
  // Whole stamp above threshold: v is the exact first moment of the pixel-
  // integrated Gaussian (the stamp holds it to 6 sigma: 2e-9 of the mass),
  // u the stamp's midpoint, round(u0).
  for (double du : {0.0, 0.13, -0.37}) {
    for (double dv : {0.0, 0.21, -0.44, 0.5}) {
      const double u0 = 300.0 + du, v0 = 400.0 + dv;
      const SegmentSet set =
          StarSegments(u0, v0, 1.0, 5e4, 100.0, 50.0, 6, true);
      StarCentroidOptions options;
      options.background_dn = 100.0;
      const auto c = StarCentroids(set, options);
      ASSERT_EQ(c.size(), 1u);
      EXPECT_TRUE(c[0].intensity_weighted);
      EXPECT_NEAR(c[0].uv_px.y(), v0, 1e-6) << du << " " << dv;
      EXPECT_NEAR(c[0].uv_px.x(), std::round(u0), 1e-12);
      EXPECT_EQ(c[0].pixels, 13 * 13);
      EXPECT_EQ(c[0].rows, 13);
      EXPECT_NEAR(c[0].signal_dn, 5e4, 1e-3);
    }
  }
}

TEST(StarCentroids, ThresholdedSymmetricStarIsExact) {
  // A star centred on a pixel centre or a pixel boundary is symmetric about
  // its centre, and so is the set of pixels above any threshold: both the
  // intensity-weighted rows and the geometric column midpoints give the
  // centre exactly, with sums and without.
  for (double u0 : {200.0, 200.5}) {
    for (double v0 : {600.0, 600.5}) {
      for (bool with_sum : {true, false}) {
        const SegmentSet set =
            StarSegments(u0, v0, 1.2, 2e4, 100.0, 400.0, 7, with_sum);
        StarCentroidOptions options;
        options.background_dn = 100.0;
        const auto c = StarCentroids(set, options);
        ASSERT_EQ(c.size(), 1u);
        EXPECT_EQ(c[0].intensity_weighted, with_sum);
        EXPECT_NEAR(c[0].uv_px.x(), u0, 1e-9);
        EXPECT_NEAR(c[0].uv_px.y(), v0, 1e-9);
        EXPECT_GT(c[0].pixels, 9);
      }
    }
  }
}

TEST(StarCentroids, BlobsAreEightConnected) {
  SegmentSet set;
  // Blob A: rows 10-11, diagonal touch between (10, 20..22) and (11, 23).
  set.segments.push_back({10, 20, 3, 30.0});
  set.segments.push_back({10, 40, 2, 20.0});  // blob B, row 10
  set.segments.push_back({11, 23, 1, 10.0});
  set.segments.push_back({12, 43, 1, 10.0});   // not touching B (row 11 gap)
  set.segments.push_back({1023, 5, 2, 20.0});  // on the border
  StarCentroidOptions options;                 // bias 0
  const auto c = StarCentroids(set, options);
  ASSERT_EQ(c.size(), 4u);
  // A: w = 30 at row 10, u 21; w = 10 at row 11, u 23.
  EXPECT_NEAR(c[0].uv_px.x(), (30 * 21.0 + 10 * 23.0) / 40.0, 1e-12);
  EXPECT_NEAR(c[0].uv_px.y(), (30 * 10.0 + 10 * 11.0) / 40.0, 1e-12);
  EXPECT_EQ(c[0].pixels, 4);
  EXPECT_EQ(c[0].rows, 2);
  EXPECT_FALSE(c[0].touches_border);
  EXPECT_NEAR(c[1].uv_px.x(), 40.5, 1e-12);
  EXPECT_NEAR(c[2].uv_px.y(), 12.0, 1e-12);
  EXPECT_TRUE(c[3].touches_border);
}

CameraModel TestCamera() {
  CameraModel camera = CameraModel::FromFov(1024, 1024, 20.0 * M_PI / 180.0);
  camera.cx_px = 510.3;
  camera.cy_px = 514.1;
  camera.k1 = -0.02;
  return camera;
}

TEST(IdentifyStars, SyntheticFieldWithAKnownRotation) {
  // The catalogue's stars projected through a known attitude become the
  // centroids (0.1 px noise); identified with an attitude knowledge 20
  // arcsec off: every identification is the star that made the centroid,
  // and all isolated stars are found.
  const StarCatalog catalog =
      ReadBsc5Catalog(DatasetsDir() / "stars" / "bsc5.dat");
  const CameraModel camera = TestCamera();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  int total_matches = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Matrix3d truth =
        Eigen::AngleAxisd(
            0.9 * trial + 0.3,
            Eigen::Vector3d(1.0, 0.4 * trial - 1.0, 0.7).normalized())
            .toRotationMatrix();
    const Eigen::Matrix3d knowledge =
        Eigen::AngleAxisd(20.0 * kArcsec,
                          Eigen::Vector3d(0.3, -0.8, 0.5).normalized())
            .toRotationMatrix() *
        truth;
    const auto predicted = PredictStars(catalog, truth, camera, 0.0);
    std::vector<StarCentroid> centroids;
    std::vector<int> source;  // catalogue index of each centroid
    for (const auto& [index, uv] : predicted) {
      if (catalog.stars[index].vmag > 6.0) continue;
      StarCentroid c;
      c.uv_px = uv + Eigen::Vector2d(noise(rng), noise(rng));
      c.pixels = 10;
      if (!camera.InDetector(c.uv_px, 2.0)) continue;
      centroids.push_back(c);
      source.push_back(index);
    }
    ASSERT_GT(centroids.size(), 5u);
    StarIdentificationOptions options;
    const auto matches =
        IdentifyStars(centroids, catalog, knowledge, camera, options);
    // Isolated: no other catalogue star (also just off the detector)
    // within 10.5 px, the ambiguity radius plus the noise and the
    // knowledge error.
    const auto around = PredictStars(catalog, truth, camera, 12.0);
    int isolated = 0;
    for (std::size_t c = 0; c < centroids.size(); ++c) {
      bool alone = true;
      for (const auto& [index, uv] : around) {
        if (index != source[c] && (uv - centroids[c].uv_px).norm() < 10.5)
          alone = false;
      }
      isolated += alone;
    }
    for (const StarMatch& m : matches) {
      EXPECT_EQ(m.hr, catalog.stars[source[m.centroid]].hr);
      EXPECT_LT((m.predicted_px - m.uv_px).norm(), 1.5);
    }
    EXPECT_GE(static_cast<int>(matches.size()), isolated);
    total_matches += static_cast<int>(matches.size());
  }
  EXPECT_GT(total_matches, 60);
}

TEST(IdentifyStars, AmbiguousAndDuplicatedCentroidsAreRejected) {
  const StarCatalog catalog =
      ReadBsc5Catalog(DatasetsDir() / "stars" / "bsc5.dat");
  const CameraModel camera = TestCamera();
  const Eigen::Matrix3d attitude =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.2, 1.0, -0.3).normalized())
          .toRotationMatrix();
  const auto predicted = PredictStars(catalog, attitude, camera, 0.0);
  // An isolated star (no other within 30 px, 50 px inside the detector).
  int chosen = -1;
  for (std::size_t i = 0; i < predicted.size() && chosen < 0; ++i) {
    if (!camera.InDetector(predicted[i].second, 50.0)) continue;
    bool alone = true;
    for (std::size_t j = 0; j < predicted.size(); ++j) {
      if (j != i && (predicted[j].second - predicted[i].second).norm() < 30.0)
        alone = false;
    }
    if (alone) chosen = static_cast<int>(i);
  }
  ASSERT_GE(chosen, 0);
  const Eigen::Vector2d uv = predicted[chosen].second;
  StarCentroid c;
  c.pixels = 10;
  c.uv_px = uv + Eigen::Vector2d(0.5, 0.0);
  StarIdentificationOptions options;
  EXPECT_EQ(IdentifyStars({c}, catalog, attitude, camera, options).size(), 1u);
  // Outside the gate: no match.
  c.uv_px = uv + Eigen::Vector2d(5.5, 0.0);
  EXPECT_TRUE(IdentifyStars({c}, catalog, attitude, camera, options).empty());
  // Two blobs on the one star: neither is used.
  StarCentroid d = c;
  c.uv_px = uv + Eigen::Vector2d(1.0, 0.0);
  d.uv_px = uv + Eigen::Vector2d(-1.0, 0.0);
  EXPECT_TRUE(
      IdentifyStars({c, d}, catalog, attitude, camera, options).empty());
  // Another catalogue star within the ambiguity radius: rejected. With a
  // radius just beyond the distance to the chosen star's nearest
  // neighbour (at least 30 px) it is, just below it is not.
  double nearest = 1e9;
  for (const auto& [index, other] :
       PredictStars(catalog, attitude, camera, 300.0)) {
    if (index != predicted[chosen].first)
      nearest = std::min(nearest, (other - uv).norm());
  }
  c.uv_px = uv;
  options.ambiguity_px = nearest + 1.0;
  options.gate_px = 5.0;
  EXPECT_TRUE(IdentifyStars({c}, catalog, attitude, camera, options).empty());
  options.ambiguity_px = nearest - 1.0;
  EXPECT_EQ(IdentifyStars({c}, catalog, attitude, camera, options).size(), 1u);
  // Too small a blob: not used.
  c.pixels = 2;
  EXPECT_TRUE(IdentifyStars({c}, catalog, attitude, camera, options).empty());
}

}  // namespace
}  // namespace limbnav
