#include "limbnav/astro/star_catalog.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kArcsec = kDeg / 3600.0;

std::filesystem::path Bsc5Path() {
  const char* datasets = std::getenv("LIMBNAV_DATASETS");
  const std::filesystem::path root =
      datasets != nullptr
          ? std::filesystem::path(datasets)
          : std::filesystem::path(__FILE__).parent_path() / "../../../datasets";
  return root / "stars" / "bsc5.dat";
}

std::vector<std::string> Lines(const std::string& content) {
  std::vector<std::string> lines;
  std::istringstream in(content);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

const CatalogStar* FindHr(const StarCatalog& catalog, int hr) {
  for (const CatalogStar& star : catalog.stars) {
    if (star.hr == hr) return &star;
  }
  return nullptr;
}

// Angle between two directions [rad].
double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

std::filesystem::path WriteTemp(const std::string& name,
                                const std::string& content) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("limbnav_bsc5_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

TEST(StarCatalog, ReadsAll9096Stars) {
  const StarCatalog catalog = ReadBsc5Catalog(Bsc5Path());
  // The readme: 9110 objects of which 9096 are stars; the file holds the
  // stars only, the last line without a newline.
  EXPECT_EQ(catalog.stars.size(), 9096u);
  EXPECT_EQ(catalog.stars.back().hr, 9110);
  for (const CatalogStar& star : catalog.stars) {
    ASSERT_NEAR(star.dir_j2000.norm(), 1.0, 1e-12) << "HR " << star.hr;
  }
}

TEST(StarCatalog, SiriusAndVegaMatchPublishedValues) {
  const StarCatalog catalog = ReadBsc5Catalog(Bsc5Path());
  // Published J2000 positions and V (SIMBAD; Hipparcos proper motions):
  // Sirius RA 06 45 08.917 Dec -16 42 58.02, V -1.46,
  // pm -546.0, -1223.1 mas/yr; Vega RA 18 36 56.336 Dec +38 47 01.28, V 0.03,
  // pm +200.9, +286.2 mas/yr. The BSC rounds to 0.1 s and 1".
  struct Known {
    int hr;
    double ra_deg, dec_deg, vmag, pm_ra_arcsec, pm_dec_arcsec;
  };
  const Known known[] = {
      {2491,
       15.0 * (6 + 45 / 60.0 + 8.917 / 3600.0),
       -(16 + 42 / 60.0 + 58.02 / 3600.0),
       -1.46,
       -0.546,
       -1.223},
      {7001,
       15.0 * (18 + 36 / 60.0 + 56.336 / 3600.0),
       38 + 47 / 60.0 + 1.28 / 3600.0,
       0.03,
       0.201,
       0.286},
  };
  for (const Known& k : known) {
    const CatalogStar* star = FindHr(catalog, k.hr);
    ASSERT_NE(star, nullptr) << "HR " << k.hr;
    const Eigen::Vector3d expected =
        RaDecToUnit(k.ra_deg * kDeg, k.dec_deg * kDeg);
    EXPECT_LT(Angle(star->dir_j2000, expected), 1.5 * kArcsec) << "HR " << k.hr;
    EXPECT_NEAR(star->vmag, k.vmag, 0.005) << "HR " << k.hr;
    EXPECT_NEAR(star->pm_ra_rad_yr / kArcsec, k.pm_ra_arcsec, 0.03);
    EXPECT_NEAR(star->pm_dec_rad_yr / kArcsec, k.pm_dec_arcsec, 0.03);
  }
}

TEST(StarCatalog, RecordReadFromRawBytes) {
  // Sirius's record read off the raw line with the readme's byte columns,
  // independently of the parser: RA 76-83, Dec 84-90, V 103-107.
  const std::vector<std::string> lines = Lines(ReadFileToString(Bsc5Path()));
  const std::string* sirius = nullptr;
  for (const std::string& line : lines) {
    if (line.substr(0, 4) == "2491") sirius = &line;
  }
  ASSERT_NE(sirius, nullptr);
  EXPECT_EQ(sirius->substr(75, 15), "064508.9-164258");
  EXPECT_EQ(sirius->substr(102, 5), "-1.46");
  CatalogStar star;
  ASSERT_TRUE(ParseBsc5Record(*sirius, "sirius", &star));
  EXPECT_NEAR(star.ra_rad / kDeg, 15.0 * (6 + 45 / 60.0 + 8.9 / 3600.0), 1e-12);
  EXPECT_NEAR(star.dec_rad / kDeg, -(16 + 42 / 60.0 + 58 / 3600.0), 1e-12);
  EXPECT_DOUBLE_EQ(star.vmag, -1.46);
}

TEST(StarCatalog, ProperMotionMovesAlongTheTangentPlane) {
  const StarCatalog catalog = ReadBsc5Catalog(Bsc5Path());
  const CatalogStar* sirius = FindHr(catalog, 2491);
  ASSERT_NE(sirius, nullptr);
  const double years = 100.0;
  const double epoch_s = years * 365.25 * 86400.0;
  const Eigen::Vector3d moved = StarDirectionAtEpoch(*sirius, epoch_s);
  // Small-angle displacement: |mu| t; direction from the local east/north.
  const double mu = std::hypot(sirius->pm_ra_rad_yr, sirius->pm_dec_rad_yr);
  EXPECT_NEAR(Angle(moved, sirius->dir_j2000), mu * years, 1e-3 * mu * years);
  // Position angle: RA and Dec of the moved direction.
  const double ra = std::atan2(moved.y(), moved.x());
  const double dec = std::asin(moved.z());
  EXPECT_NEAR((ra - sirius->ra_rad) * std::cos(sirius->dec_rad),
              sirius->pm_ra_rad_yr * years,
              0.01 * std::abs(sirius->pm_ra_rad_yr * years));
  EXPECT_NEAR(dec - sirius->dec_rad,
              sirius->pm_dec_rad_yr * years,
              0.01 * std::abs(sirius->pm_dec_rad_yr * years));
  // ReadBsc5Catalog with an epoch gives the same propagated direction.
  const StarCatalog at_epoch = ReadBsc5Catalog(Bsc5Path(), epoch_s);
  EXPECT_LT(Angle(FindHr(at_epoch, 2491)->dir_j2000, moved), 1e-15);
  EXPECT_DOUBLE_EQ(at_epoch.epoch_tdb_s, epoch_s);
}

TEST(StarCatalog, MissingFileNamesThePath) {
  try {
    ReadBsc5Catalog("/nonexistent/dir/bsc5.dat");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/bsc5.dat"),
              std::string::npos)
        << e.what();
  }
}

TEST(StarCatalog, TruncatedRecordNamesTheLine) {
  const std::vector<std::string> lines = Lines(ReadFileToString(Bsc5Path()));
  std::string content;
  for (int i = 0; i < 99; ++i) content += lines[i] + "\n";
  content += lines[99].substr(0, 120);  // cut inside line 100
  const auto path = WriteTemp("truncated_record.dat", content);
  try {
    ReadBsc5Catalog(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ":100:"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
}

TEST(StarCatalog, FileCutAtALineBoundaryIsTruncated) {
  const std::vector<std::string> lines = Lines(ReadFileToString(Bsc5Path()));
  std::string content;
  for (int i = 0; i < 500; ++i) content += lines[i] + "\n";
  const auto path = WriteTemp("truncated_file.dat", content);
  try {
    ReadBsc5Catalog(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string() + ":500:"), std::string::npos)
        << message;
    EXPECT_NE(message.find("9110"), std::string::npos) << message;
  }
  std::filesystem::remove(path);
}

TEST(StarCatalog, CorruptFieldNamesLineAndField) {
  std::vector<std::string> lines = Lines(ReadFileToString(Bsc5Path()));
  struct Corruption {
    int line;        // 1-based
    int first_byte;  // 1-based
    std::string text;
    std::string field;
  };
  const Corruption cases[] = {
      {50, 76, "xx", "RAh"},  // non-numeric hours
      {51, 78, "75", "RAm"},  // minutes out of range
      {52, 84, "*", "DE-"},   // bad sign
      {53, 103, " ab  ", "Vmag"},
      {54, 1, "  -3", "HR"},
  };
  for (const Corruption& k : cases) {
    std::vector<std::string> copy = lines;
    copy[k.line - 1].replace(k.first_byte - 1, k.text.size(), k.text);
    std::string content;
    for (size_t i = 0; i < copy.size(); ++i) {
      content += copy[i];
      if (i + 1 < copy.size()) content += "\n";
    }
    const auto path = WriteTemp("corrupt.dat", content);
    try {
      ReadBsc5Catalog(path);
      ADD_FAILURE() << "no error for " << k.field;
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_NE(
          message.find(path.string() + ":" + std::to_string(k.line) + ":"),
          std::string::npos)
          << message;
      EXPECT_NE(message.find(k.field), std::string::npos) << message;
    }
    std::filesystem::remove(path);
  }
}

TEST(StarCatalog, RemovedObjectIsSkipped) {
  // A record with a blank J2000 position (readme Note 1) is not a star.
  const std::string removed = std::string("  92") + std::string(150, ' ');
  CatalogStar star;
  EXPECT_FALSE(ParseBsc5Record(removed, "removed", &star));
}

}  // namespace
}  // namespace limbnav
