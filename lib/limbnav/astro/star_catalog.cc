#include "limbnav/astro/star_catalog.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {

namespace {

constexpr double kArcsecRad = M_PI / (180.0 * 3600.0);
constexpr double kJulianYearS = 365.25 * 86400.0;
constexpr int kBsc5LastHr = 9110;  // readme: HR [1/9110]
// The record must reach the end of pmDE (byte 160) to be complete.
constexpr size_t kBsc5MinLength = 160;

// Bytes first..last (1-based, inclusive, as in the readme) of the record.
std::string_view Field(std::string_view line, int first, int last) {
  const size_t begin = static_cast<size_t>(first - 1);
  if (begin >= line.size()) return {};
  const size_t count =
      std::min(static_cast<size_t>(last - first + 1), line.size() - begin);
  return line.substr(begin, count);
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

bool IsBlank(std::string_view s) { return Trim(s).empty(); }

// A numeric field; throws naming the field if it is blank or not a number.
double ParseNumber(std::string_view line,
                   int first,
                   int last,
                   const char* label,
                   const std::string& where) {
  std::string_view text = Trim(Field(line, first, last));
  LIMBNAV_REQUIRE(!text.empty(),
                  where << ": field " << label << " (bytes " << first << "-"
                        << last << ") is blank");
  const std::string_view original = text;
  bool negative = false;
  if (text.front() == '+' || text.front() == '-') {
    negative = text.front() == '-';
    text.remove_prefix(1);
  }
  double value = 0.0;
  const auto [end, ec] =
      std::from_chars(text.data(), text.data() + text.size(), value);
  LIMBNAV_REQUIRE(ec == std::errc() && end == text.data() + text.size() &&
                      !text.empty() && text.front() != '+' &&
                      text.front() != '-',
                  where << ": field " << label << " (bytes " << first << "-"
                        << last << ") is not a number: '" << original << "'");
  return negative ? -value : value;
}

// An optional numeric field (blank -> fallback).
double ParseOptional(std::string_view line,
                     int first,
                     int last,
                     const char* label,
                     const std::string& where,
                     double fallback) {
  if (IsBlank(Field(line, first, last))) return fallback;
  return ParseNumber(line, first, last, label, where);
}

void RequireRange(double value,
                  double low,
                  double high,
                  const char* label,
                  const std::string& where) {
  LIMBNAV_REQUIRE(value >= low && value <= high,
                  where << ": field " << label << " = " << value << " outside ["
                        << low << ", " << high << "]");
}

bool IsInteger(double value) { return value == std::floor(value); }

}  // namespace

Eigen::Vector3d RaDecToUnit(double ra_rad, double dec_rad) {
  return Eigen::Vector3d(std::cos(dec_rad) * std::cos(ra_rad),
                         std::cos(dec_rad) * std::sin(ra_rad),
                         std::sin(dec_rad));
}

Eigen::Vector3d StarDirectionAtEpoch(const CatalogStar& star,
                                     double epoch_tdb_s) {
  const double t_yr = epoch_tdb_s / kJulianYearS;
  const double sa = std::sin(star.ra_rad), ca = std::cos(star.ra_rad);
  const double sd = std::sin(star.dec_rad), cd = std::cos(star.dec_rad);
  const Eigen::Vector3d d0(cd * ca, cd * sa, sd);
  const Eigen::Vector3d e_ra(-sa, ca, 0.0);
  const Eigen::Vector3d e_dec(-sd * ca, -sd * sa, cd);
  return (d0 + t_yr * (star.pm_ra_rad_yr * e_ra + star.pm_dec_rad_yr * e_dec))
      .normalized();
}

void StarCatalog::PropagateTo(double epoch) {
  for (CatalogStar& star : stars) {
    star.dir_j2000 = StarDirectionAtEpoch(star, epoch);
  }
  epoch_tdb_s = epoch;
}

bool ParseBsc5Record(std::string_view line,
                     const std::string& where,
                     CatalogStar* star) {
  const double hr = ParseNumber(line, 1, 4, "HR", where);
  RequireRange(hr, 1, kBsc5LastHr, "HR", where);
  LIMBNAV_REQUIRE(IsInteger(hr), where << ": field HR is not an integer");
  // Removed objects: every J2000 position field blank (readme Note 1).
  if (IsBlank(Field(line, 76, 90))) return false;
  LIMBNAV_REQUIRE(line.size() >= kBsc5MinLength,
                  where << ": record is " << line.size()
                        << " bytes, shorter than the " << kBsc5MinLength
                        << " needed up to pmDE (truncated?)");

  const double ra_h = ParseNumber(line, 76, 77, "RAh", where);
  const double ra_m = ParseNumber(line, 78, 79, "RAm", where);
  const double ra_s = ParseNumber(line, 80, 83, "RAs", where);
  const std::string_view sign = Field(line, 84, 84);
  const double de_d = ParseNumber(line, 85, 86, "DEd", where);
  const double de_m = ParseNumber(line, 87, 88, "DEm", where);
  const double de_s = ParseNumber(line, 89, 90, "DEs", where);
  RequireRange(ra_h, 0, 23, "RAh", where);
  RequireRange(ra_m, 0, 59, "RAm", where);
  RequireRange(ra_s, 0, 59.99, "RAs", where);
  RequireRange(de_d, 0, 90, "DEd", where);
  RequireRange(de_m, 0, 59, "DEm", where);
  RequireRange(de_s, 0, 59, "DEs", where);
  LIMBNAV_REQUIRE(IsInteger(ra_h) && IsInteger(ra_m) && IsInteger(de_d) &&
                      IsInteger(de_m) && IsInteger(de_s),
                  where << ": RA/Dec hours, degrees and minutes must be "
                           "integers");
  LIMBNAV_REQUIRE(sign == "+" || sign == "-",
                  where << ": field DE- (byte 84) must be '+' or '-', got '"
                        << sign << "'");
  const double vmag = ParseNumber(line, 103, 107, "Vmag", where);
  RequireRange(vmag, -2.0, 10.0, "Vmag", where);
  const double pm_ra = ParseOptional(line, 149, 154, "pmRA", where, 0.0);
  const double pm_de = ParseOptional(line, 155, 160, "pmDE", where, 0.0);
  RequireRange(pm_ra, -10.0, 10.0, "pmRA", where);
  RequireRange(pm_de, -10.0, 10.0, "pmDE", where);

  const double ra_deg = 15.0 * (ra_h + ra_m / 60.0 + ra_s / 3600.0);
  double dec_deg = de_d + de_m / 60.0 + de_s / 3600.0;
  if (sign == "-") dec_deg = -dec_deg;
  RequireRange(dec_deg, -90.0, 90.0, "Dec", where);

  star->hr = static_cast<int>(hr);
  star->ra_rad = ra_deg * M_PI / 180.0;
  star->dec_rad = dec_deg * M_PI / 180.0;
  star->vmag = vmag;
  star->pm_ra_rad_yr = pm_ra * kArcsecRad;
  star->pm_dec_rad_yr = pm_de * kArcsecRad;
  star->dir_j2000 = RaDecToUnit(star->ra_rad, star->dec_rad);
  return true;
}

StarCatalog ReadBsc5Catalog(const std::filesystem::path& path,
                            double epoch_tdb_s) {
  LIMBNAV_REQUIRE(std::filesystem::exists(path),
                  path.string() << ": star catalogue not found");
  const std::string content = ReadFileToString(path);
  StarCatalog catalog;
  catalog.stars.reserve(9110);
  int line_number = 0;
  int last_hr = 0;
  size_t pos = 0;
  while (pos < content.size()) {
    size_t end = content.find('\n', pos);
    if (end == std::string::npos) end = content.size();
    const std::string_view line(content.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    const std::string where = path.string() + ":" + std::to_string(line_number);
    if (IsBlank(line)) {
      LIMBNAV_REQUIRE(false, where << ": blank record");
    }
    CatalogStar star;
    const bool is_star = ParseBsc5Record(line, where, &star);
    const int hr = static_cast<int>(ParseNumber(line, 1, 4, "HR", where));
    LIMBNAV_REQUIRE(hr > last_hr,
                    where << ": HR " << hr << " does not follow HR " << last_hr
                          << " (records out of order or duplicated)");
    last_hr = hr;
    if (is_star) catalog.stars.push_back(star);
  }
  LIMBNAV_REQUIRE(line_number > 0, path.string() << ": empty star catalogue");
  LIMBNAV_REQUIRE(last_hr == kBsc5LastHr,
                  path.string()
                      << ":" << line_number << ": catalogue ends at HR "
                      << last_hr << ", before the last record HR "
                      << kBsc5LastHr << " (truncated file?)");
  if (epoch_tdb_s != 0.0) catalog.PropagateTo(epoch_tdb_s);
  return catalog;
}

}  // namespace limbnav
