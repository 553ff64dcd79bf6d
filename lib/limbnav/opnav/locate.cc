#include "limbnav/opnav/locate.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>

#include "limbnav/opnav/limb_rays.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/text.h"

namespace limbnav {
namespace {

template <typename... Args>
std::string Str(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}

double ParseFiniteReal(std::string_view text,
                       const std::string& source,
                       int line,
                       const char* field) {
  double value = 0.0;
  const auto [end, ec] =
      std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    ThrowError(Str(source,
                   ":",
                   line,
                   ": field '",
                   field,
                   "': '",
                   text,
                   "' is not a number"));
  }
  if (!std::isfinite(value)) {
    ThrowError(Str(source,
                   ":",
                   line,
                   ": field '",
                   field,
                   "': '",
                   text,
                   "' is not finite"));
  }
  return value;
}

void AppendNumber(double value, std::string* out) {
  if (!std::isfinite(value)) {
    *out += "null";
    return;
  }
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  (void)ec;  // 64 bytes always hold the shortest round-trip form
  out->append(buffer, end);
}

void AppendVector(const Eigen::Vector3d& v, std::string* out) {
  *out += '[';
  for (int i = 0; i < 3; ++i) {
    if (i > 0) *out += ", ";
    AppendNumber(v(i), out);
  }
  *out += ']';
}

}  // namespace

LimbPointsFile ParseLimbPointsCsv(const std::string& text,
                                  const std::string& source_name) {
  LimbPointsFile out;
  std::string_view rest(text);
  int line_number = 0;
  bool have_header = false;
  size_t n_columns = 0;
  int col_u = -1, col_v = -1, col_sigma = -1;
  while (!rest.empty()) {
    ++line_number;
    const size_t newline = rest.find('\n');
    const std::string_view line = rest.substr(0, newline);
    rest = newline == std::string_view::npos ? std::string_view()
                                             : rest.substr(newline + 1);
    if (TrimField(line).empty()) continue;
    const std::vector<std::string_view> fields = SplitCommaFields(line);
    if (!have_header) {
      have_header = true;
      n_columns = fields.size();
      for (size_t i = 0; i < fields.size(); ++i) {
        int* target = fields[i] == "u_px"       ? &col_u
                      : fields[i] == "v_px"     ? &col_v
                      : fields[i] == "sigma_px" ? &col_sigma
                                                : nullptr;
        if (target == nullptr) continue;
        LIMBNAV_REQUIRE(*target < 0,
                        source_name << ":" << line_number << ": column '"
                                    << fields[i] << "' appears twice");
        *target = static_cast<int>(i);
      }
      LIMBNAV_REQUIRE(col_u >= 0 && col_v >= 0,
                      source_name << ":" << line_number
                                  << ": header must name columns u_px and "
                                     "v_px (optionally sigma_px)");
      continue;
    }
    LIMBNAV_REQUIRE(fields.size() == n_columns,
                    source_name
                        << ":" << line_number << ": expected " << n_columns
                        << " fields as in the header, found " << fields.size());
    const double u =
        ParseFiniteReal(fields[col_u], source_name, line_number, "u_px");
    const double v =
        ParseFiniteReal(fields[col_v], source_name, line_number, "v_px");
    LIMBNAV_REQUIRE(static_cast<long>(out.uv_px.size()) < kMaxLimbPoints,
                    source_name << ":" << line_number << ": more than "
                                << kMaxLimbPoints
                                << " limb points (a limb has thousands); "
                                   "refused");
    out.uv_px.emplace_back(u, v);
    if (col_sigma >= 0) {
      const double sigma = ParseFiniteReal(
          fields[col_sigma], source_name, line_number, "sigma_px");
      LIMBNAV_REQUIRE(sigma > 0.0,
                      source_name << ":" << line_number
                                  << ": field 'sigma_px': " << sigma
                                  << " must be > 0");
      out.sigma_px.push_back(sigma);
    }
  }
  LIMBNAV_REQUIRE(have_header,
                  source_name << ": empty points file (no header line)");
  return out;
}

LimbPointsFile ReadLimbPointsCsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  LIMBNAV_REQUIRE(in.good(),
                  path.string() << ": cannot open for reading ("
                                << std::strerror(errno) << ")");
  // In chunks, so that a small file costs little and a huge one (or an
  // endless pipe) stops at the limit.
  std::string text;
  char chunk[1 << 16];
  while (in) {
    in.read(chunk, sizeof(chunk));
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    LIMBNAV_REQUIRE(static_cast<long>(text.size()) <= kMaxLimbPointsFileBytes,
                    path.string()
                        << ": larger than " << (kMaxLimbPointsFileBytes >> 20)
                        << " MiB, the limit for a limb points file (a limb has "
                           "thousands of points); refused");
  }
  LIMBNAV_REQUIRE(!in.bad(), path.string() << ": read error");
  return ParseLimbPointsCsv(text, path.string());
}

void LocateOptions::Check() const {
  camera.Check();
  body.Check();
  estimator.Check();
  LIMBNAV_REQUIRE(std::isfinite(default_sigma_px) && default_sigma_px > 0.0,
                  "locate: default_sigma_px must be positive (got "
                      << default_sigma_px << ")");
}

LocateResult Locate(const LimbPointsFile& points,
                    const LocateOptions& options) {
  options.Check();
  LIMBNAV_REQUIRE(
      points.sigma_px.empty() || points.sigma_px.size() == points.uv_px.size(),
      "locate: " << points.sigma_px.size() << " sigma_px values for "
                 << points.uv_px.size() << " points");
  LocateResult result;
  result.n_points = static_cast<int>(points.uv_px.size());
  const std::vector<double> sigma =
      points.sigma_px.empty() ? std::vector<double>{options.default_sigma_px}
                              : points.sigma_px;
  const LimbRays rays = LimbRaysFromPixels(options.camera, points.uv_px, sigma);
  result.n_undistort_failed = rays.n_failed;
  result.n_used = static_cast<int>(rays.rays_in_cam.size());
  const HorizonEstimate estimate = EstimateChristianRobinson(
      rays.rays_in_cam, options.body, options.estimator, rays.covariances);
  result.status = estimate.status;
  if (!estimate.ok()) return result;
  result.moon_in_cam_km = estimate.moon_in_cam_km;
  result.cov_moon_in_cam_km2 = estimate.cov_moon_in_cam_km2;
  result.range_km = estimate.moon_in_cam_km.norm();
  result.normalized_residual_rms = estimate.normalized_residual_rms;
  double sum_sq = 0.0;
  for (size_t i = 0; i < estimate.residuals.size(); ++i) {
    const double per_px =
        (estimate.residual_gradients[i].transpose() * rays.jacobians[i]).norm();
    const double distance_px =
        per_px > 0.0 ? estimate.residuals[i] / per_px : 0.0;
    sum_sq += distance_px * distance_px;
  }
  result.residual_rms_px =
      std::sqrt(sum_sq / static_cast<double>(estimate.residuals.size()));
  return result;
}

LocateResult LocateFile(const std::filesystem::path& points_path,
                        const LocateOptions& options) {
  return Locate(ReadLimbPointsCsv(points_path), options);
}

std::string LocateResult::ToJson() const {
  std::string out = "{\"status\": \"";
  out += HorizonStatusName(status);
  out += Str("\", \"n_points\": ",
             n_points,
             ", \"n_used\": ",
             n_used,
             ", \"n_undistort_failed\": ",
             n_undistort_failed);
  out += ", \"moon_in_cam_km\": ";
  AppendVector(moon_in_cam_km, &out);
  out += ", \"cov_moon_in_cam_km2\": [";
  for (int r = 0; r < 3; ++r) {
    if (r > 0) out += ", ";
    AppendVector(cov_moon_in_cam_km2.row(r).transpose(), &out);
  }
  out += "], \"sigma_km\": ";
  AppendVector(cov_moon_in_cam_km2.diagonal().cwiseMax(0.0).cwiseSqrt(), &out);
  out += ", \"range_km\": ";
  AppendNumber(range_km, &out);
  out += ", \"residual_rms_px\": ";
  AppendNumber(residual_rms_px, &out);
  out += ", \"normalized_residual_rms\": ";
  AppendNumber(normalized_residual_rms, &out);
  out += "}";
  return out;
}

}  // namespace limbnav
