#include "limbnav/moon/dem.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "limbnav/util/data_paths.h"
#include "limbnav/util/error.h"

namespace limbnav {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Keyword = value pairs of a PDS3 label; quoted and braced values may span
// lines. The first occurrence of a keyword wins.
std::map<std::string, std::string> ParsePdsLabel(const std::string& path) {
  std::ifstream in(path);
  LIMBNAV_REQUIRE(in.good(), "DEM label " << path << ": cannot open file");
  std::map<std::string, std::string> keywords;
  std::string line;
  while (std::getline(in, line)) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq);
    std::string value = line.substr(eq + 1);
    auto trim = [](std::string* s) {
      const size_t b = s->find_first_not_of(" \t\r");
      const size_t e = s->find_last_not_of(" \t\r");
      *s = (b == std::string::npos) ? std::string() : s->substr(b, e - b + 1);
    };
    trim(&key);
    trim(&value);
    // Continuation of a quoted or braced value.
    auto open = [](const std::string& v) {
      if (!v.empty() && v[0] == '"') {
        return std::count(v.begin(), v.end(), '"') % 2 == 1;
      }
      if (!v.empty() && v[0] == '{') return v.find('}') == std::string::npos;
      return false;
    };
    while (open(value) && std::getline(in, line)) value += " " + line;
    if (key.empty() || key.find(' ') != std::string::npos) continue;
    keywords.emplace(key, value);
  }
  return keywords;
}

std::string LabelString(const std::map<std::string, std::string>& keywords,
                        const std::string& path,
                        const std::string& key) {
  const auto it = keywords.find(key);
  LIMBNAV_REQUIRE(it != keywords.end(),
                  "DEM label " << path << ": keyword " << key << " missing");
  std::string value = it->second;
  value.erase(std::remove(value.begin(), value.end(), '"'), value.end());
  return value;
}

// Numeric value with an optional "<unit>" suffix.
double LabelNumber(const std::map<std::string, std::string>& keywords,
                   const std::string& path,
                   const std::string& key) {
  std::string value = LabelString(keywords, path, key);
  const size_t unit = value.find('<');
  if (unit != std::string::npos) value = value.substr(0, unit);
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  while (end && (*end == ' ' || *end == '\t')) ++end;
  LIMBNAV_REQUIRE(
      end != value.c_str() && end && *end == '\0' && std::isfinite(number),
      "DEM label " << path << ": keyword " << key << " = '" << value
                   << "' is not a number");
  return number;
}

int LabelInt(const std::map<std::string, std::string>& keywords,
             const std::string& path,
             const std::string& key) {
  const double number = LabelNumber(keywords, path, key);
  LIMBNAV_REQUIRE(number == std::floor(number) && number > 0 && number < 1e7,
                  "DEM label " << path << ": keyword " << key << " = " << number
                               << " is not a positive integer");
  return static_cast<int>(number);
}

}  // namespace

void LunarDem::LatLon(const Eigen::Vector3d& p, double* lat, double* lon) {
  *lon = internal::FastAtan2(p.y(), p.x());
  *lat = internal::FastAtan2(p.z(), std::sqrt(p.x() * p.x() + p.y() * p.y()));
}

std::string LunarDem::DefaultMoonDir() {
  return (DatasetsDir() / "moon").string();
}

LunarDem LunarDem::LoadLdem4(const std::string& moon_dir) {
  return Load(moon_dir + "/LDEM_4.IMG", moon_dir + "/LDEM_4.LBL");
}

LunarDem LunarDem::Load(const std::string& img_path,
                        const std::string& label_path) {
  const auto keywords = ParsePdsLabel(label_path);
  const std::string& lp = label_path;
  LunarDem dem;
  dem.lines_ = LabelInt(keywords, lp, "LINES");
  dem.samples_ = LabelInt(keywords, lp, "LINE_SAMPLES");
  const int sample_bits = LabelInt(keywords, lp, "SAMPLE_BITS");
  const std::string sample_type = LabelString(keywords, lp, "SAMPLE_TYPE");
  LIMBNAV_REQUIRE(sample_bits == 16 && sample_type == "LSB_INTEGER",
                  "DEM label " << lp << ": SAMPLE_TYPE " << sample_type
                               << " with " << sample_bits
                               << " bits is not supported (need 16-bit "
                                  "LSB_INTEGER)");
  const int file_records = LabelInt(keywords, lp, "FILE_RECORDS");
  const int record_bytes = LabelInt(keywords, lp, "RECORD_BYTES");
  LIMBNAV_REQUIRE(
      file_records == dem.lines_ && record_bytes == 2 * dem.samples_,
      "DEM label " << lp << ": FILE_RECORDS x RECORD_BYTES = " << file_records
                   << " x " << record_bytes
                   << " does not match LINES x LINE_SAMPLES = " << dem.lines_
                   << " x " << dem.samples_ << " 16-bit samples");
  const std::string positive_lon =
      LabelString(keywords, lp, "POSITIVE_LONGITUDE_DIRECTION");
  LIMBNAV_REQUIRE(positive_lon == "EAST",
                  "DEM label " << lp << ": POSITIVE_LONGITUDE_DIRECTION "
                               << positive_lon << " (need EAST)");
  const std::string projection =
      LabelString(keywords, lp, "MAP_PROJECTION_TYPE");
  LIMBNAV_REQUIRE(projection == "SIMPLE CYLINDRICAL",
                  "DEM label " << lp << ": MAP_PROJECTION_TYPE " << projection
                               << " (need SIMPLE CYLINDRICAL)");
  const double scaling = LabelNumber(keywords, lp, "SCALING_FACTOR");
  const double offset_m = LabelNumber(keywords, lp, "OFFSET");
  const double res_per_deg = LabelNumber(keywords, lp, "MAP_RESOLUTION");
  LIMBNAV_REQUIRE(scaling > 0.0 && offset_m > 0.0 && res_per_deg > 0.0,
                  "DEM label " << lp
                               << ": SCALING_FACTOR, OFFSET and MAP_RESOLUTION "
                                  "must be positive");
  LIMBNAV_REQUIRE(std::abs(dem.samples_ - 360.0 * res_per_deg) < 1e-6 &&
                      std::abs(dem.lines_ - 180.0 * res_per_deg) < 1e-6,
                  "DEM label "
                      << lp << ": " << dem.lines_ << " x " << dem.samples_
                      << " samples do not cover the globe at MAP_RESOLUTION "
                      << res_per_deg << " pix/deg");
  // DSMAP.CAT: 1-based LINE = LINE_PROJECTION_OFFSET + 1 at the centre
  // latitude, i.e. 0-based line = LINE_PROJECTION_OFFSET.
  dem.line_offset_ = LabelNumber(keywords, lp, "LINE_PROJECTION_OFFSET");
  dem.sample_offset_ = LabelNumber(keywords, lp, "SAMPLE_PROJECTION_OFFSET");
  dem.center_lat_rad_ =
      LabelNumber(keywords, lp, "CENTER_LATITUDE") * kDegToRad;
  dem.center_lon_rad_ =
      LabelNumber(keywords, lp, "CENTER_LONGITUDE") * kDegToRad;
  dem.res_per_rad_ = res_per_deg / kDegToRad;
  dem.offset_km_ = offset_m * 1e-3;
  // The grid must be pixel registered from pole to pole.
  const Eigen::Vector2d first = dem.PostLatLonRad(0, 0);
  const Eigen::Vector2d last =
      dem.PostLatLonRad(dem.lines_ - 1, dem.samples_ - 1);
  const double half_px = 0.5 / dem.res_per_rad_;
  LIMBNAV_REQUIRE(std::abs(first.x() - (M_PI / 2 - half_px)) < 1e-9 &&
                      std::abs(last.x() - (-M_PI / 2 + half_px)) < 1e-9,
                  "DEM label " << lp
                               << ": LINE_PROJECTION_OFFSET/CENTER_LATITUDE do "
                                  "not give a pixel-registered pole-to-pole "
                                  "grid");
  const double label_min = LabelNumber(keywords, lp, "MINIMUM");
  const double label_max = LabelNumber(keywords, lp, "MAXIMUM");

  // The image.
  std::error_code ec;
  LIMBNAV_REQUIRE(std::filesystem::exists(img_path, ec),
                  "DEM image " << img_path << ": file does not exist");
  const auto size = std::filesystem::file_size(img_path, ec);
  LIMBNAV_REQUIRE(!ec, "DEM image " << img_path << ": cannot read its size");
  const uintmax_t expected = static_cast<uintmax_t>(dem.lines_) *
                             static_cast<uintmax_t>(dem.samples_) * 2u;
  LIMBNAV_REQUIRE(size == expected,
                  "DEM image " << img_path << ": " << size
                               << " bytes, the label " << lp << " says "
                               << dem.lines_ << " x " << dem.samples_
                               << " x 2 = " << expected
                               << (size < expected ? " (truncated)" : ""));
  std::ifstream in(img_path, std::ios::binary);
  LIMBNAV_REQUIRE(in.good(), "DEM image " << img_path << ": cannot open file");
  std::vector<unsigned char> bytes(expected);
  in.read(reinterpret_cast<char*>(bytes.data()),
          static_cast<std::streamsize>(expected));
  LIMBNAV_REQUIRE(in.gcount() == static_cast<std::streamsize>(expected),
                  "DEM image " << img_path << ": short read");

  dem.stride_ = dem.samples_ + 2;
  dem.dn_.assign(static_cast<size_t>(dem.lines_) * dem.stride_, 0);
  dem.dn_scale_km_ = scaling * 1e-3;
  int dn_min = 1 << 20, dn_max = -(1 << 20);
  double north_sum = 0.0, south_sum = 0.0;
  for (int l = 0; l < dem.lines_; ++l) {
    for (int s = 0; s < dem.samples_; ++s) {
      const size_t k = 2 * (static_cast<size_t>(l) * dem.samples_ + s);
      const int dn = static_cast<int16_t>(
          static_cast<uint16_t>(bytes[k] | (bytes[k + 1] << 8)));
      dn_min = std::min(dn_min, dn);
      dn_max = std::max(dn_max, dn);
      const double r_km = (dn * scaling + offset_m) * 1e-3;
      dem.dn_[l * dem.stride_ + s + 1] = static_cast<int16_t>(dn);
      if (l == 0) north_sum += r_km;
      if (l == dem.lines_ - 1) south_sum += r_km;
    }
    int16_t* row = &dem.dn_[l * dem.stride_];
    row[0] = row[dem.samples_];
    row[dem.samples_ + 1] = row[1];
  }
  // The label's MINIMUM/MAXIMUM describe the product before its resampling
  // to pixel registration; the LDEM_4 file stays inside them and reaches
  // them to 1 DN. Values outside, or extremes far inside (more than 0.1% of
  // the range), mean the file is not the one the label describes.
  const double slack = 1e-3 * (label_max - label_min);
  LIMBNAV_REQUIRE(
      dn_min >= label_min && dn_max <= label_max &&
          dn_min - label_min <= slack && label_max - dn_max <= slack,
      "DEM image " << img_path << ": corrupt data, values span [" << dn_min
                   << ", " << dn_max << "] but the label " << lp << " says ["
                   << label_min << ", " << label_max << "]");
  // Widened by 1 um so that no rounded interpolated radius lies outside
  // [MinRadiusKm, MaxRadiusKm].
  dem.min_radius_km_ = dem.offset_km_ + dn_min * dem.dn_scale_km_ - 1e-9;
  dem.max_radius_km_ = dem.offset_km_ + dn_max * dem.dn_scale_km_ + 1e-9;
  dem.north_pole_km_ = north_sum / dem.samples_ - dem.offset_km_;
  dem.south_pole_km_ = south_sum / dem.samples_ - dem.offset_km_;
  dem.BuildGradients();
  dem.BuildBlocks(0, 4);
  dem.BuildBlocks(1, 16);
  return dem;
}

double LunarDem::PostSpacingKm() const { return offset_km_ / res_per_rad_; }

double LunarDem::PostRadiusKm(int line, int sample) const {
  LIMBNAV_REQUIRE(
      line >= 0 && line < lines_ && sample >= 0 && sample < samples_,
      "DEM post (" << line << ", " << sample << ") outside " << lines_ << " x "
                   << samples_);
  return offset_km_ + dn_scale_km_ * dn_[line * stride_ + sample + 1];
}

Eigen::Vector2d LunarDem::PostLatLonRad(int line, int sample) const {
  return Eigen::Vector2d(
      center_lat_rad_ - (line - line_offset_) / res_per_rad_,
      center_lon_rad_ + (sample - sample_offset_) / res_per_rad_);
}

void LunarDem::GridCoordinates(double lat_rad,
                               double lon_rad,
                               double* line,
                               double* sample) const {
  *line = line_offset_ - (lat_rad - center_lat_rad_) * res_per_rad_;
  double s = sample_offset_ + (lon_rad - center_lon_rad_) * res_per_rad_;
  // Wrap into [-0.5, samples - 0.5).
  s = s + 0.5 - samples_ * std::floor((s + 0.5) / samples_) - 0.5;
  *sample = s;
}

template <typename T>
double LunarDem::InterpolateGrid(const std::vector<T>& grid,
                                 double scale,
                                 double north_pole,
                                 double south_pole,
                                 double line,
                                 double sample) const {
  // Longitude: padded columns make s0 in [-1, samples-1] valid.
  const double fs = std::floor(sample);
  const int s0 = static_cast<int>(fs);
  const double ws = sample - fs;
  auto row_value = [&](int l) {
    const T* row = &grid[l * stride_ + s0 + 1];
    return scale * (row[0] + ws * (row[1] - row[0]));
  };
  if (line <= 0.0) {
    // Between the first line (line 0) and the north pole (line -0.5).
    const double w = std::clamp(-2.0 * line, 0.0, 1.0);
    return row_value(0) + w * (north_pole - row_value(0));
  }
  const double last = lines_ - 1;
  if (line >= last) {
    const double w = std::clamp(2.0 * (line - last), 0.0, 1.0);
    return row_value(lines_ - 1) + w * (south_pole - row_value(lines_ - 1));
  }
  const double fl = std::floor(line);
  const int l0 = static_cast<int>(fl);
  const double wl = line - fl;
  const double a = row_value(l0);
  const double b = row_value(l0 + 1);
  return a + wl * (b - a);
}

double LunarDem::InterpolateHeight(double line, double sample) const {
  return InterpolateGrid(
      dn_, dn_scale_km_, north_pole_km_, south_pole_km_, line, sample);
}

void LunarDem::BuildGradients() {
  // Central differences over +-1 post of the height along north and east
  // (arc length at the reference radius); one-sided on the first and last
  // lines.
  grad_north_.assign(dn_.size(), 0.0f);
  grad_east_.assign(dn_.size(), 0.0f);
  const double spacing_km = PostSpacingKm();
  for (int l = 0; l < lines_; ++l) {
    const double lat = PostLatLonRad(l, 0).x();
    const double east_km = 2.0 * spacing_km * std::cos(lat);
    const int up = std::max(l - 1, 0), down = std::min(l + 1, lines_ - 1);
    const double north_km = (down - up) * spacing_km;
    for (int s = 1; s <= samples_; ++s) {
      const int k = l * stride_ + s;
      grad_north_[k] = static_cast<float>(
          dn_scale_km_ * (dn_[up * stride_ + s] - dn_[down * stride_ + s]) /
          north_km);
      grad_east_[k] = static_cast<float>(dn_scale_km_ *
                                         (dn_[k + 1] - dn_[k - 1]) / east_km);
    }
    for (std::vector<float>* g : {&grad_north_, &grad_east_}) {
      (*g)[l * stride_] = (*g)[l * stride_ + samples_];
      (*g)[l * stride_ + samples_ + 1] = (*g)[l * stride_ + 1];
    }
  }
}

double LunarDem::RadiusKm(double lat_rad, double lon_rad) const {
  double line, sample;
  GridCoordinates(lat_rad, lon_rad, &line, &sample);
  return offset_km_ + InterpolateHeight(line, sample);
}

double LunarDem::RadiusKmAt(const Eigen::Vector3d& p_in_body) const {
  double lat, lon;
  LatLon(p_in_body, &lat, &lon);
  return RadiusKm(lat, lon);
}

double LunarDem::RadiusKmAt(const GridPoint& where) const {
  return offset_km_ + InterpolateHeight(where.line, where.sample);
}

void LunarDem::BuildBlocks(int level, int block) {
  BlockLevel& b = levels_[level];
  // Blocks must tile the longitudes exactly for the wrap-around dilation.
  while (block > 1 && samples_ % block != 0) block /= 2;
  b.block = block;
  b.inv_block = 1.0 / block;
  b.lines = (lines_ + block - 1) / block;
  b.samples = samples_ / block;
  b.cos_far_lat.resize(b.lines);
  for (int bl = 0; bl < b.lines; ++bl) {
    auto lat_of = [&](double line) {
      return std::min(
          std::abs(center_lat_rad_ - (line - line_offset_) / res_per_rad_),
          M_PI / 2);
    };
    const double lo = (bl - 1) * block - 1.0;
    const double hi = (bl + 2) * block;
    b.cos_far_lat[bl] = std::cos(std::max(lat_of(lo), lat_of(hi)));
  }
  // Raw maxima over each block's posts and the posts bordering it (the
  // bilinear cells that reach into the block).
  std::vector<float> raw(static_cast<size_t>(b.lines) * b.samples, -1e30f);
  for (int bl = 0; bl < b.lines; ++bl) {
    for (int bs = 0; bs < b.samples; ++bs) {
      float m = -1e30f;
      for (int l = bl * block - 1; l <= (bl + 1) * block; ++l) {
        if (l < 0 || l >= lines_) continue;
        for (int s = bs * block - 1; s <= (bs + 1) * block; ++s) {
          const int sw = (s % samples_ + samples_) % samples_;
          m = std::max(
              m, static_cast<float>(dn_scale_km_ * dn_[l * stride_ + sw + 1]));
        }
      }
      raw[bl * b.samples + bs] = m;
    }
  }
  // Slope bound: in a bilinear cell d h/d(east) lies between its two
  // east-west edge differences and d h/d(north) between its two north-south
  // ones, so |grad h| <= hypot(max |edge difference| / edge length) over
  // the cells reaching into the block.
  std::vector<float> raw_slope(raw.size(), 0.0f);
  const double spacing_km = PostSpacingKm();
  for (int bl = 0; bl < b.lines; ++bl) {
    for (int bs = 0; bs < b.samples; ++bs) {
      double gx = 0.0, gy = 0.0;
      for (int l = bl * block - 1; l <= (bl + 1) * block; ++l) {
        if (l < 0 || l >= lines_) continue;
        // The east-west edge length shrinks towards the pole within a cell:
        // use the cell's higher |latitude|.
        const double cos_lat = std::cos(std::min(
            std::abs(PostLatLonRad(l, 0).x()) + 1.0 / res_per_rad_, M_PI / 2));
        for (int s = bs * block - 1; s <= (bs + 1) * block; ++s) {
          const int sw = (s % samples_ + samples_) % samples_;
          const int k = l * stride_ + sw + 1;
          gx = std::max(gx,
                        dn_scale_km_ * std::abs(dn_[k + 1] - dn_[k]) /
                            (spacing_km * cos_lat));
          if (l + 1 < lines_) {
            gy = std::max(gy,
                          dn_scale_km_ * std::abs(dn_[k + stride_] - dn_[k]) /
                              spacing_km);
          }
        }
      }
      raw_slope[bl * b.samples + bs] = static_cast<float>(std::hypot(gx, gy));
    }
  }
  // Dilation over the 3 x 3 neighbouring blocks (wrapping in longitude).
  b.max_km.assign(raw.size(), -1e30f);
  b.max_slope.assign(raw.size(), 0.0f);
  for (int bl = 0; bl < b.lines; ++bl) {
    for (int bs = 0; bs < b.samples; ++bs) {
      float m = -1e30f, g = 0.0f;
      for (int dl = -1; dl <= 1; ++dl) {
        const int l = bl + dl;
        if (l < 0 || l >= b.lines) continue;
        for (int ds = -1; ds <= 1; ++ds) {
          const int s = (bs + ds + b.samples) % b.samples;
          m = std::max(m, raw[l * b.samples + s]);
          g = std::max(g, raw_slope[l * b.samples + s]);
        }
      }
      b.max_km[bl * b.samples + bs] = m;
      b.max_slope[bl * b.samples + bs] = g;
    }
  }
  // Polar caps: the first (last) two block rows get the maximum over the
  // first (last) three block rows at every longitude, so that paths across a
  // pole are covered.
  // (Slopes are not bounded near the poles, where the longitude spacing
  // vanishes: their bound is set infinite there.)
  for (int cap = 0; cap < 2; ++cap) {
    float m = -1e30f;
    for (int k = 0; k < 3 && k < b.lines; ++k) {
      const int bl = cap == 0 ? k : b.lines - 1 - k;
      for (int bs = 0; bs < b.samples; ++bs) {
        m = std::max(m, raw[bl * b.samples + bs]);
      }
    }
    for (int k = 0; k < 2 && k < b.lines; ++k) {
      const int bl = cap == 0 ? k : b.lines - 1 - k;
      for (int bs = 0; bs < b.samples; ++bs) {
        b.max_km[bl * b.samples + bs] = m;
        b.max_slope[bl * b.samples + bs] = 1e30f;
      }
    }
  }
}

int LunarDem::BlockIndex(int level, double line, double sample) const {
  const BlockLevel& b = levels_[level];
  // line + 0.5 and sample + 0.5 are >= 0, so truncation is floor.
  const int bl =
      std::min(static_cast<int>((line + 0.5) * b.inv_block), b.lines - 1);
  const int bs =
      std::min(static_cast<int>((sample + 0.5) * b.inv_block), b.samples - 1);
  return std::max(bl, 0) * b.samples + std::max(bs, 0);
}

LunarDem::GridPoint LunarDem::Locate(const Eigen::Vector3d& p_in_body) const {
  double lat, lon;
  LatLon(p_in_body, &lat, &lon);
  GridPoint g;
  GridCoordinates(lat, lon, &g.line, &g.sample);
  return g;
}

LunarDem::GridPoint LunarDem::LocateLatLon(double lat_rad,
                                           double lon_rad) const {
  GridPoint g;
  GridCoordinates(lat_rad, lon_rad, &g.line, &g.sample);
  return g;
}

bool LunarDem::RayCertainlyEscapes(const Eigen::Vector3d& q,
                                   const Eigen::Vector3d& s,
                                   const GridPoint* where) const {
  const double r = q.norm();
  // r(t) = |q + t s| >= r + t sin(e) (convexity), while the ground track
  // moves an arc of at most t * offset / MinRadius and the surface under it
  // rises at most max_slope per km of arc.
  const double sin_e = q.dot(s) / r;
  if (!(sin_e > 0.0)) return false;
  const double t_above_km = (max_radius_km_ - r) / sin_e;
  const GridPoint g = where ? *where : Locate(q);
  const double arc_per_km = offset_km_ / min_radius_km_;
  for (int level = 0; level < kBlockLevels; ++level) {
    double safe_km, slope;
    LevelMax(level, g.line, g.sample, &safe_km, &slope);
    if (t_above_km <= safe_km && sin_e >= slope * arc_per_km) return true;
  }
  return false;
}

double LunarDem::LevelMax(int level,
                          double line,
                          double sample,
                          double* safe_km,
                          double* slope) const {
  const BlockLevel& b = levels_[level];
  const int block = b.block;
  const int index = BlockIndex(level, line, sample);
  const int bl = index / b.samples;
  const int bs = index % b.samples;
  // Margins (in posts) from the point to the edge of the region whose posts
  // the value bounds. Interpolation at line coordinate x uses posts
  // floor(x) and floor(x) + 1.
  double margin_posts;
  if (bl < 2) {
    // North cap: every longitude down to line 3 * block (inclusive posts).
    margin_posts = 3.0 * block - line;
  } else if (bl >= b.lines - 2) {
    margin_posts = line - (lines_ - 1 - 3.0 * block);
  } else {
    const double lo = (bl - 1) * block - 1.0;
    const double hi = (bl + 2) * block;
    const double slo = (bs - 1) * block - 1.0;
    const double shi = (bs + 2) * block;
    margin_posts =
        std::min(std::min(line - lo, hi - line),
                 std::min(sample - slo, shi - sample) * b.cos_far_lat[bl]);
  }
  *safe_km = std::max(0.0, margin_posts) / res_per_rad_ * min_radius_km_;
  if (slope) *slope = b.max_slope[index];
  return offset_km_ + b.max_km[index];
}

double LunarDem::ProbeAt(const Eigen::Vector3d& p_in_body,
                         double* max_km,
                         double* safe_km,
                         double* slope) const {
  double lat, lon, line, sample;
  LatLon(p_in_body, &lat, &lon);
  GridCoordinates(lat, lon, &line, &sample);
  for (int level = 0; level < kBlockLevels; ++level) {
    max_km[level] =
        LevelMax(level, line, sample, &safe_km[level], &slope[level]);
  }
  return offset_km_ + InterpolateHeight(line, sample);
}

void LunarDem::SurfaceAt(const Eigen::Vector3d& p_in_body,
                         double* radius_km,
                         Eigen::Vector3d* normal,
                         GridPoint* where) const {
  const Eigen::Vector3d up = p_in_body.normalized();
  const GridPoint g = Locate(p_in_body);
  if (where) *where = g;
  const double line = g.line, sample = g.sample;
  *radius_km = offset_km_ + InterpolateHeight(line, sample);
  Eigen::Vector3d east, north;
  double g_east, g_north;
  const double rho = std::sqrt(up.x() * up.x() + up.y() * up.y());
  if (rho > std::sin(2.0 * M_PI / 180.0)) {
    east = Eigen::Vector3d(-up.y() / rho, up.x() / rho, 0.0);
    north = up.cross(east);
    g_east = InterpolateGrid(grad_east_, 1.0, 0.0, 0.0, line, sample);
    g_north = InterpolateGrid(grad_north_, 1.0, 0.0, 0.0, line, sample);
  } else {
    // Within 2 deg of a pole: central differences of the surface on the
    // tangent plane, over +-1 post.
    east = Eigen::Vector3d::UnitX().cross(up).normalized();
    north = up.cross(east);
    const double k = PostSpacingKm() / offset_km_;
    const double arc_km = 2.0 * std::atan(k) * offset_km_;
    g_east = (RadiusKmAt(up + k * east) - RadiusKmAt(up - k * east)) / arc_km;
    g_north =
        (RadiusKmAt(up + k * north) - RadiusKmAt(up - k * north)) / arc_km;
  }
  *normal = (up - g_east * east - g_north * north).normalized();
}

double LunarDem::LocalMaxRadiusKm(const Eigen::Vector3d& p_in_body,
                                  int level,
                                  double* safe_km) const {
  double lat, lon, line, sample;
  LatLon(p_in_body, &lat, &lon);
  GridCoordinates(lat, lon, &line, &sample);
  return LevelMax(
      std::clamp(level, 0, kBlockLevels - 1), line, sample, safe_km, nullptr);
}

double LunarDem::LocalMaxRadiusKm(const GridPoint& where,
                                  int level,
                                  double* safe_km) const {
  return LevelMax(std::clamp(level, 0, kBlockLevels - 1),
                  where.line,
                  where.sample,
                  safe_km,
                  nullptr);
}

}  // namespace limbnav
