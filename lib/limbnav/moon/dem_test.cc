#include "limbnav/moon/dem.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "limbnav/util/error.h"

namespace limbnav {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The raw LDEM_4 grid read independently of LunarDem, with the pixel-centre
// convention of the PDS DSMAP.CAT (1-based LINE, SAMPLE):
//   lon = 180 + (SAMPLE - 719.5 - 1) / 4,  lat = -(LINE - 359.5 - 1) / 4.
struct RawLdem4 {
  std::vector<int16_t> dn;  // 720 x 1440
  int At(int line0, int sample0) const { return dn[line0 * 1440 + sample0]; }
  static double RadiusKm(int dn) { return (dn * 0.5 + 1737400.0) * 1e-3; }
  static double LatDeg(int line0) { return -(line0 + 1 - 359.5 - 1) / 4.0; }
  static double LonDeg(int sample0) {
    return 180.0 + (sample0 + 1 - 719.5 - 1) / 4.0;
  }
};

std::string MoonDir() { return LunarDem::DefaultMoonDir(); }

const RawLdem4& Raw() {
  static const RawLdem4 raw = [] {
    RawLdem4 r;
    std::ifstream in(MoonDir() + "/LDEM_4.IMG", std::ios::binary);
    std::vector<unsigned char> bytes(720 * 1440 * 2);
    in.read(reinterpret_cast<char*>(bytes.data()), bytes.size());
    r.dn.resize(720 * 1440);
    for (size_t k = 0; k < r.dn.size(); ++k) {
      r.dn[k] = static_cast<int16_t>(bytes[2 * k] | (bytes[2 * k + 1] << 8));
    }
    return r;
  }();
  return raw;
}

const LunarDem& Dem() {
  static const LunarDem dem = LunarDem::LoadLdem4(MoonDir());
  return dem;
}

TEST(LunarDem, FastAtan2MatchesLibm) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double y = normal(rng) * std::pow(10.0, k % 7 - 3);
    const double x = normal(rng);
    worst =
        std::max(worst, std::abs(internal::FastAtan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 1e-11);
  for (double y : {0.0, 1.0, -1.0}) {
    for (double x : {0.0, 1.0, -1.0, 1e-300}) {
      EXPECT_NEAR(internal::FastAtan2(y, x), std::atan2(y, x), 3e-12)
          << y << " " << x;
    }
  }
}

TEST(LunarDem, SizeAndExtremesMatchTheLabel) {
  const LunarDem& dem = Dem();
  EXPECT_EQ(dem.lines(), 720);
  EXPECT_EQ(dem.samples(), 1440);
  // Label: MINIMUM = -17758, MAXIMUM = 21008, SCALING_FACTOR 0.5, OFFSET
  // 1737400 m. The pixel-registered file reaches them to 1 DN (its minimum
  // is -17757).
  EXPECT_NEAR(dem.MinRadiusKm(), 1737.4 - 17758 * 0.5e-3, 0.5e-3 + 1e-6);
  EXPECT_NEAR(dem.MaxRadiusKm(), 1737.4 + 21008 * 0.5e-3, 1e-6);
  // And they are the extremes of the raw file.
  int lo = 1 << 20, hi = -(1 << 20);
  for (int16_t v : Raw().dn) {
    lo = std::min<int>(lo, v);
    hi = std::max<int>(hi, v);
  }
  EXPECT_NEAR(dem.MinRadiusKm(), RawLdem4::RadiusKm(lo), 1e-6);
  EXPECT_NEAR(dem.MaxRadiusKm(), RawLdem4::RadiusKm(hi), 1e-6);
  EXPECT_NEAR(lo, -17758, 1);
  EXPECT_EQ(hi, 21008);
  EXPECT_NEAR(dem.PostSpacingKm(), 7.58084, 1e-4);  // label MAP_SCALE
}

TEST(LunarDem, PixelCentresReproduceTheRawFile) {
  const LunarDem& dem = Dem();
  const RawLdem4& raw = Raw();
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> line(0, 719), sample(0, 1439);
  for (int k = 0; k < 200; ++k) {
    const int l = line(rng), s = sample(rng);
    const double expected = RawLdem4::RadiusKm(raw.At(l, s));
    const double lat = RawLdem4::LatDeg(l) * kDeg;
    const double lon = RawLdem4::LonDeg(s) * kDeg;
    EXPECT_NEAR(dem.RadiusKm(lat, lon), expected, 2e-6)
        << "line " << l << " sample " << s;
    EXPECT_NEAR(dem.PostRadiusKm(l, s), expected, 2e-6);
    EXPECT_NEAR(dem.PostLatLonRad(l, s).x(), lat, 1e-12);
    EXPECT_NEAR(dem.PostLatLonRad(l, s).y(), lon, 1e-12);
  }
  // First pixel centre at (89.875 N, 0.125 E).
  EXPECT_NEAR(dem.RadiusKm(89.875 * kDeg, 0.125 * kDeg),
              RawLdem4::RadiusKm(raw.At(0, 0)),
              2e-6);
}

TEST(LunarDem, ExtremesAreAtTheKnownFeatures) {
  // The highest point of the Moon (the "Selenean summit", about 5.4 N,
  // 201.4 E) and the lowest (the floor of Antoniadi crater, about 70 S,
  // 172 W = 188 E), as found in LOLA topography (e.g. Smith et al. 2010,
  // GRL 37, L18204). This pins the longitude origin and sense and the line
  // order of the raw file independently of the label.
  const RawLdem4& raw = Raw();
  int imax = 0, imin = 0;
  for (int k = 0; k < 720 * 1440; ++k) {
    if (raw.dn[k] > raw.dn[imax]) imax = k;
    if (raw.dn[k] < raw.dn[imin]) imin = k;
  }
  EXPECT_NEAR(RawLdem4::LatDeg(imax / 1440), 5.4, 1.0);
  EXPECT_NEAR(RawLdem4::LonDeg(imax % 1440), 201.4, 1.0);
  EXPECT_NEAR(RawLdem4::LatDeg(imin / 1440), -70.0, 1.5);
  EXPECT_NEAR(RawLdem4::LonDeg(imin % 1440), 188.0, 2.0);
}

TEST(LunarDem, BilinearBetweenPostsAndWrapsInLongitude) {
  const LunarDem& dem = Dem();
  const RawLdem4& raw = Raw();
  for (int l : {100, 359, 360, 600}) {
    const double lat = RawLdem4::LatDeg(l) * kDeg;
    // Midway between samples 700 and 701.
    const double mid = 0.5 * (RawLdem4::LonDeg(700) + RawLdem4::LonDeg(701));
    EXPECT_NEAR(dem.RadiusKm(lat, mid * kDeg),
                0.5 * (RawLdem4::RadiusKm(raw.At(l, 700)) +
                       RawLdem4::RadiusKm(raw.At(l, 701))),
                2e-6);
    // Longitude 0 lies midway between the last and the first sample.
    EXPECT_NEAR(dem.RadiusKm(lat, 0.0),
                0.5 * (RawLdem4::RadiusKm(raw.At(l, 1439)) +
                       RawLdem4::RadiusKm(raw.At(l, 0))),
                2e-6);
    // Any multiple of 360 deg gives the same radius.
    for (double lon_deg : {0.01, 33.3, 359.99}) {
      const double r = dem.RadiusKm(lat, lon_deg * kDeg);
      EXPECT_NEAR(dem.RadiusKm(lat, (lon_deg - 360.0) * kDeg), r, 2e-6);
      EXPECT_NEAR(dem.RadiusKm(lat, (lon_deg + 720.0) * kDeg), r, 2e-6);
    }
  }
  // Quarter way between two lines at a pixel-centre longitude.
  const double lat =
      (0.75 * RawLdem4::LatDeg(200) + 0.25 * RawLdem4::LatDeg(201));
  EXPECT_NEAR(dem.RadiusKm(lat * kDeg, RawLdem4::LonDeg(50) * kDeg),
              0.75 * RawLdem4::RadiusKm(raw.At(200, 50)) +
                  0.25 * RawLdem4::RadiusKm(raw.At(201, 50)),
              2e-6);
}

TEST(LunarDem, PolesAreSingleValuedAndContinuous) {
  const LunarDem& dem = Dem();
  const RawLdem4& raw = Raw();
  double north = 0.0, south = 0.0;
  for (int s = 0; s < 1440; ++s) {
    north += RawLdem4::RadiusKm(raw.At(0, s)) / 1440.0;
    south += RawLdem4::RadiusKm(raw.At(719, s)) / 1440.0;
  }
  for (double lon_deg : {0.0, 77.0, 190.0, -45.0}) {
    EXPECT_NEAR(dem.RadiusKm(M_PI / 2, lon_deg * kDeg), north, 1e-6);
    EXPECT_NEAR(dem.RadiusKm(-M_PI / 2, lon_deg * kDeg), south, 1e-6);
    // Approaching the pole converges to the pole value.
    EXPECT_NEAR(dem.RadiusKm(M_PI / 2 - 1e-7, lon_deg * kDeg), north, 1e-3);
    EXPECT_NEAR(dem.RadiusKm(-M_PI / 2 + 1e-7, lon_deg * kDeg), south, 1e-3);
  }
  // At the first line's latitude the line itself is returned.
  EXPECT_NEAR(
      dem.RadiusKm(RawLdem4::LatDeg(0) * kDeg, RawLdem4::LonDeg(10) * kDeg),
      RawLdem4::RadiusKm(raw.At(0, 10)),
      2e-6);
  // The vector form agrees with (lat, lon).
  const double lat = 0.3, lon = 2.0;
  const Eigen::Vector3d p(std::cos(lat) * std::cos(lon),
                          std::cos(lat) * std::sin(lon),
                          std::sin(lat));
  EXPECT_NEAR(dem.RadiusKmAt(1234.0 * p), dem.RadiusKm(lat, lon), 1e-9);
}

TEST(LunarDem, LocalMaximumBoundsTheSurfaceWithinTheSafeDistance) {
  const LunarDem& dem = Dem();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  int checked = 0;
  for (int k = 0; k < 3000; ++k) {
    Eigen::Vector3d p(normal(rng), normal(rng), normal(rng));
    if (k % 10 == 0) p.z() = 30.0 * (k % 20 == 0 ? 1.0 : -1.0);  // polar
    p = p.normalized() * 1740.0;
    double safe_km;
    const int level = k % LunarDem::kBlockLevels;
    const double bound = dem.LocalMaxRadiusKm(p, level, &safe_km);
    EXPECT_GE(bound, dem.RadiusKmAt(p));
    if (safe_km <= 0.0) continue;
    // Points within safe_km (3-D displacement at radius >= MinRadiusKm).
    for (int m = 0; m < 20; ++m) {
      Eigen::Vector3d step(normal(rng), normal(rng), normal(rng));
      step = step.normalized() * safe_km * 0.999 *
             std::uniform_real_distribution<double>(0.0, 1.0)(rng);
      Eigen::Vector3d q = p + step;
      if (q.norm() < dem.MinRadiusKm()) continue;
      EXPECT_GE(bound, dem.RadiusKmAt(q) - 1e-9);
      ++checked;
    }
  }
  EXPECT_GT(checked, 30000);
}

TEST(LunarDem, LocatedDirectionGivesTheSameRadiusAndBound) {
  // The grid-point overloads against the vector ones, which convert the
  // direction themselves: equal to the last bit, at any scale of the vector
  // (LatLon is scale-free), both block levels, near the poles too.
  const LunarDem& dem = Dem();
  std::mt19937_64 rng(17);
  std::normal_distribution<double> normal;
  for (int k = 0; k < 2000; ++k) {
    Eigen::Vector3d p(normal(rng), normal(rng), normal(rng));
    if (k % 10 == 0) p.z() = 40.0 * (k % 20 == 0 ? 1.0 : -1.0);
    const LunarDem::GridPoint where = dem.Locate(p);
    ASSERT_EQ(dem.RadiusKmAt(where), dem.RadiusKmAt(p)) << k;
    double lat, lon;
    LunarDem::LatLonRad(p, &lat, &lon);
    EXPECT_NEAR(lat, std::atan2(p.z(), std::hypot(p.x(), p.y())), 1e-11);
    EXPECT_NEAR(lon, std::atan2(p.y(), p.x()), 1e-11);
    const LunarDem::GridPoint two_steps = dem.LocateLatLon(lat, lon);
    ASSERT_EQ(two_steps.line, where.line) << k;
    ASSERT_EQ(two_steps.sample, where.sample) << k;
    for (int level = 0; level < LunarDem::kBlockLevels; ++level) {
      double safe_vector_km = -1.0, safe_grid_km = -2.0;
      const double bound_vector =
          dem.LocalMaxRadiusKm(p, level, &safe_vector_km);
      const double bound_grid =
          dem.LocalMaxRadiusKm(where, level, &safe_grid_km);
      ASSERT_EQ(bound_grid, bound_vector) << k << " level " << level;
      ASSERT_EQ(safe_grid_km, safe_vector_km) << k << " level " << level;
    }
  }
}

TEST(LunarDem, RaysDeclaredEscapingReallyEscape) {
  const LunarDem& dem = Dem();
  std::mt19937_64 rng(13);
  std::normal_distribution<double> normal;
  int escaping = 0, high = 0;
  for (int k = 0; k < 3000; ++k) {
    Eigen::Vector3d up(normal(rng), normal(rng), normal(rng));
    up.normalize();
    const Eigen::Vector3d q = up * (dem.RadiusKmAt(up) + 1e-3);
    Eigen::Vector3d side(normal(rng), normal(rng), normal(rng));
    side = (side - side.dot(up) * up).normalized();
    const double elevation = (k % 60 + 0.5) * M_PI / 120;  // 0.75-89 deg
    const Eigen::Vector3d s =
        std::sin(elevation) * up + std::cos(elevation) * side;
    if (!dem.RayCertainlyEscapes(q, s)) continue;
    ++escaping;
    if (elevation > M_PI / 4) ++high;
    // Brute force: 20 m steps until above the bounding sphere.
    for (double t = 0.02; (q + t * s).norm() <= dem.MaxRadiusKm(); t += 0.02) {
      const Eigen::Vector3d p = q + t * s;
      ASSERT_GT(p.norm(), dem.RadiusKmAt(p)) << "k " << k << " t " << t;
    }
  }
  // The bound is useful: most rays above 45 deg are known to escape.
  EXPECT_GT(high, 0.6 * 1500);
  EXPECT_GT(escaping, high);
}

class LunarDemFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("limbnav_dem_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    std::filesystem::copy_file(
        MoonDir() + "/LDEM_4.LBL",
        dir_ / "LDEM_4.LBL",
        std::filesystem::copy_options::overwrite_existing);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void WriteImage(const std::vector<unsigned char>& bytes) {
    std::ofstream out(dir_ / "LDEM_4.IMG", std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  std::vector<unsigned char> Original() {
    std::ifstream in(MoonDir() + "/LDEM_4.IMG", std::ios::binary);
    return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
  }
  std::string ErrorOf() {
    try {
      LunarDem::LoadLdem4(dir_.string());
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(LunarDemFiles, MissingImageNamesThePath) {
  const std::string message = ErrorOf();
  EXPECT_NE(message.find((dir_ / "LDEM_4.IMG").string()), std::string::npos)
      << message;
  EXPECT_NE(message.find("does not exist"), std::string::npos) << message;
}

TEST_F(LunarDemFiles, TruncatedImageIsRefused) {
  std::vector<unsigned char> bytes = Original();
  bytes.resize(bytes.size() - 2880);
  WriteImage(bytes);
  const std::string message = ErrorOf();
  EXPECT_NE(message.find("LDEM_4.IMG"), std::string::npos) << message;
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;
}

TEST_F(LunarDemFiles, CorruptImageIsRefused) {
  std::vector<unsigned char> bytes = Original();
  // Byte-swapped samples (read as big-endian) contradict the label.
  for (size_t k = 0; k + 1 < bytes.size(); k += 2) {
    std::swap(bytes[k], bytes[k + 1]);
  }
  WriteImage(bytes);
  const std::string message = ErrorOf();
  EXPECT_NE(message.find("LDEM_4.IMG"), std::string::npos) << message;
  EXPECT_NE(message.find("corrupt"), std::string::npos) << message;
}

TEST_F(LunarDemFiles, LabelWithoutAKeywordIsRefused) {
  WriteImage(Original());
  std::ifstream in(dir_ / "LDEM_4.LBL");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const size_t at = text.find("SAMPLE_PROJECTION_OFFSET");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 6, "XAMPLE");
  std::ofstream(dir_ / "LDEM_4.LBL") << text;
  const std::string message = ErrorOf();
  EXPECT_NE(message.find("LDEM_4.LBL"), std::string::npos) << message;
  EXPECT_NE(message.find("SAMPLE_PROJECTION_OFFSET"), std::string::npos)
      << message;
  // And the original pair loads from the copy.
  std::filesystem::copy_file(MoonDir() + "/LDEM_4.LBL",
                             dir_ / "LDEM_4.LBL",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(ErrorOf(), "");
}

}  // namespace
}  // namespace limbnav
