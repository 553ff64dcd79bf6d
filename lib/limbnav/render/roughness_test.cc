#include "limbnav/render/roughness.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <vector>

#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

constexpr double kRefKm = 1737.4;

Eigen::Vector3d RandomDirection(Rng* rng) {
  return StandardNormal3(rng).normalized();
}

// A unit tangent at u in a random direction.
Eigen::Vector3d RandomTangent(const Eigen::Vector3d& u, Rng* rng) {
  Eigen::Vector3d t = StandardNormal3(rng);
  t -= t.dot(u) * u;
  return t.normalized();
}

// The point at arc length s_km from u along the great circle of tangent t.
Eigen::Vector3d Along(const Eigen::Vector3d& u,
                      const Eigen::Vector3d& t,
                      double s_km) {
  const double a = s_km / kRefKm;
  return std::cos(a) * u + std::sin(a) * t;
}

// RMS deviation nu(L) = sqrt(<(r(x + L) - r(x))^2>) over n random pairs [m].
double RmsDeviationM(const SubPostRoughness& field,
                     double l_km,
                     int n,
                     uint64_t seed) {
  Rng rng(seed);
  double sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d u = RandomDirection(&rng);
    const Eigen::Vector3d t = RandomTangent(u, &rng);
    const double d = field.HeightKm(Along(u, t, l_km)) - field.HeightKm(u);
    sum2 += d * d;
  }
  return 1e3 * std::sqrt(sum2 / n);
}

TEST(Roughness, NoiseVarianceMatchesItsEnsemble) {
  // The analytic sigma_n against the sample variance of the noise at random
  // positions with random hash salts (an independent estimate).
  Rng rng(7);
  const int n = 400000;
  double sum = 0.0, sum2 = 0.0, max_abs = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d p =
        1e3 *
        Eigen::Vector3d(Uniform01(&rng), Uniform01(&rng), Uniform01(&rng));
    const double v = internal::GradientNoise(p, rng(), nullptr);
    sum += v;
    sum2 += v * v;
    max_abs = std::max(max_abs, std::abs(v));
  }
  const double mean = sum / n;
  const double sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4.0 * sigma / std::sqrt(n));
  EXPECT_NEAR(sigma / SubPostRoughness::NoiseSigma(), 1.0, 0.01);
  // Improved noise stays inside [-1, 1] (so the clamp does not act).
  EXPECT_LT(max_abs, 1.0);
}

TEST(Roughness, ZeroMeanAndRequestedRms) {
  for (double rms_m : {68.0, 300.0}) {
    RoughnessOptions o;
    o.enabled = true;
    o.rms_height_m = rms_m;
    const SubPostRoughness field(o);
    Rng rng(11);
    const int n = 200000;
    double sum = 0.0, sum2 = 0.0, max_abs = 0.0;
    for (int k = 0; k < n; ++k) {
      const double h = 1e3 * field.HeightKm(RandomDirection(&rng));
      sum += h;
      sum2 += h * h;
      max_abs = std::max(max_abs, std::abs(h));
    }
    const double mean = sum / n;
    const double rms = std::sqrt(sum2 / n);
    // Samples kilometres apart on the sphere are nearly independent:
    // standard error rms / sqrt(n) = 0.3 m at 150 m.
    EXPECT_NEAR(mean, 0.0, 5.0 * rms_m / std::sqrt(n)) << rms_m;
    EXPECT_NEAR(rms / rms_m, 1.0, 0.03) << rms_m;
    EXPECT_LE(max_abs, 1e3 * field.BoundKm());
    std::printf(
        "rms %.1f m: mean %.2f m, measured rms %.1f m, max |h| %.0f m, "
        "bound %.0f m\n",
        rms_m,
        mean,
        rms,
        max_abs,
        1e3 * field.BoundKm());
  }
}

TEST(Roughness, StructureFunctionFollowsTheHurstExponent) {
  // Slope of log nu(L) against log L well inside a wide band (0.1 to 100
  // km; baselines 0.4 to 6.4 km, least squares on 5 of them), for two Hurst
  // exponents. Towards the top of a band the deviogram flattens: the L^2
  // rise of the octaves longer than L sums like lambda^(2H - 2), which
  // converges slowly as H -> 1, so a finite band shows a lower slope there
  // (the default 0.5-7.6 km band: docs/render_moon.md).
  for (double hurst : {0.5, 0.75}) {
    RoughnessOptions o;
    o.enabled = true;
    o.hurst = hurst;
    o.min_wavelength_km = 0.1;
    o.max_wavelength_km = 100.0;
    const SubPostRoughness field(o);
    std::vector<double> x, y;
    for (double l_km : {0.4, 0.8, 1.6, 3.2, 6.4}) {
      x.push_back(std::log(l_km));
      y.push_back(std::log(RmsDeviationM(field, l_km, 40000, 5)));
    }
    double mx = 0, my = 0;
    for (size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
    mx /= x.size();
    my /= y.size();
    double sxy = 0, sxx = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      sxy += (x[i] - mx) * (y[i] - my);
      sxx += (x[i] - mx) * (x[i] - mx);
    }
    EXPECT_NEAR(sxy / sxx, hurst, 0.08) << "H = " << hurst;
  }
}

TEST(Roughness, DefaultSlopeAt560mBaseline) {
  // The default field's RMS deviation at the 560 m baseline of the LOLA
  // slope maps: 560 m tan(4 deg) = 39 m, within 15%.
  const SubPostRoughness field(RoughnessOptions{});
  const double nu = RmsDeviationM(field, 0.56, 40000, 3);
  for (double l_km : {0.057, 0.225, 0.56, 1.0, 2.7, 7.6, 30.0}) {
    std::printf(
        "nu(%.3f km) = %.1f m\n", l_km, RmsDeviationM(field, l_km, 20000, 4));
  }
  EXPECT_NEAR(nu / (560.0 * std::tan(4.0 * M_PI / 180.0)), 1.0, 0.15) << nu;
}

TEST(Roughness, ReproducibleFromItsSeed) {
  RoughnessOptions o;
  const SubPostRoughness a(o), b(o);
  o.seed = 2;
  const SubPostRoughness c(o);
  Rng rng(3);
  int differ = 0;
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d u = RandomDirection(&rng);
    EXPECT_EQ(a.HeightKm(u), b.HeightKm(u));
    differ += a.HeightKm(u) != c.HeightKm(u);
  }
  EXPECT_EQ(differ, 1000);
}

TEST(Roughness, GradientMatchesFiniteDifferences) {
  const SubPostRoughness field(RoughnessOptions{});
  Rng rng(9);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d u = RandomDirection(&rng);
    const Eigen::Vector3d t = RandomTangent(u, &rng);
    Eigen::Vector3d gradient;
    const double h = field.HeightKm(u, &gradient);
    EXPECT_EQ(h, field.HeightKm(u));
    const double ds = 1e-4;  // km
    const double numeric =
        (field.HeightKm(Along(u, t, ds)) - field.HeightKm(Along(u, t, -ds))) /
        (2 * ds);
    EXPECT_NEAR(gradient.dot(t), numeric, 1e-5 + 1e-4 * std::abs(numeric));
  }
}

// Improved noise as first written (one GradientIndex per corner, summed in
// corner order), the reference for the shared-hash GradientNoise.
double ReferenceNoise(const Eigen::Vector3d& p, uint64_t salt) {
  static constexpr double kG[12][3] = {{1, 1, 0},
                                       {-1, 1, 0},
                                       {1, -1, 0},
                                       {-1, -1, 0},
                                       {1, 0, 1},
                                       {-1, 0, 1},
                                       {1, 0, -1},
                                       {-1, 0, -1},
                                       {0, 1, 1},
                                       {0, -1, 1},
                                       {0, 1, -1},
                                       {0, -1, -1}};
  auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  const double fx = std::floor(p.x()), fy = std::floor(p.y()),
               fz = std::floor(p.z());
  const double t[3] = {p.x() - fx, p.y() - fy, p.z() - fz};
  const double w1[3] = {fade(t[0]), fade(t[1]), fade(t[2])};
  double value = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int bx = c & 1, by = (c >> 1) & 1, bz = (c >> 2) & 1;
    const double* g = kG[internal::GradientIndex(static_cast<int64_t>(fx) + bx,
                                                 static_cast<int64_t>(fy) + by,
                                                 static_cast<int64_t>(fz) + bz,
                                                 salt)];
    const double dot =
        g[0] * (t[0] - bx) + g[1] * (t[1] - by) + g[2] * (t[2] - bz);
    const double weight = (bx ? w1[0] : 1.0 - w1[0]) *
                          (by ? w1[1] : 1.0 - w1[1]) *
                          (bz ? w1[2] : 1.0 - w1[2]);
    value += weight * dot;
  }
  return value;
}

TEST(Roughness, SharedCornerHashesGiveTheSameNoise) {
  Rng rng(13);
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d p = 2000.0 * StandardNormal3(&rng);
    const uint64_t salt = rng();
    EXPECT_EQ(internal::GradientNoise(p, salt, nullptr),
              ReferenceNoise(p, salt));
  }
}

TEST(Roughness, CachedFieldIsBitIdentical) {
  // The lattice-gradient cache against the hashed field, along march-like
  // paths (steps of 0.1 km: mostly cache hits) and at random directions
  // (mostly misses and slot collisions), value and gradient.
  const SubPostRoughness field(RoughnessOptions{});
  RoughnessCache cache(field);
  Rng rng(11);
  for (int path = 0; path < 50; ++path) {
    const Eigen::Vector3d u = RandomDirection(&rng);
    const Eigen::Vector3d t = RandomTangent(u, &rng);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d p = Along(u, t, 0.1 * k);
      Eigen::Vector3d g_hashed, g_cached;
      EXPECT_EQ(field.HeightKm(p, &cache), field.HeightKm(p));
      EXPECT_EQ(field.HeightKm(p, &g_cached, &cache),
                field.HeightKm(p, &g_hashed));
      EXPECT_EQ(g_cached, g_hashed);
    }
    const Eigen::Vector3d r = RandomDirection(&rng);
    EXPECT_EQ(field.HeightKm(r, &cache), field.HeightKm(r));
  }
  // The paths reuse cells: most lookups are hits, and the random points
  // missed.
  EXPECT_GT(cache.hits(), 10 * cache.misses());
  EXPECT_GE(cache.misses(), 50);
}

TEST(Roughness, OptionsChecked) {
  RoughnessOptions o;
  EXPECT_NO_THROW(o.Check());
  o.hurst = 1.0;
  EXPECT_THROW(o.Check(), Error);
  o = RoughnessOptions{};
  o.min_wavelength_km = 10.0;
  EXPECT_THROW(o.Check(), Error);
  o = RoughnessOptions{};
  o.rms_height_m = -1.0;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace limbnav
