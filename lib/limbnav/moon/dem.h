// The Moon's shape from the LRO LOLA gridded radius map LDEM_4 (PDS product
// of data set LRO-L-LOLA-4-GDR-V1.0, version 3.0; datasets/moon/PROVENANCE.md).
//
// The .IMG is LINES x LINE_SAMPLES little-endian int16 digital numbers,
//   radius [m] = DN * SCALING_FACTOR + OFFSET       (label NOTE)
// in a pixel-registered simple-cylindrical grid whose pixel centres are, with
// 1-based LINE and SAMPLE (the PDS DSMAP.CAT of the LOLA GDR data set):
//   lon = CENTER_LONGITUDE + (SAMPLE - SAMPLE_PROJECTION_OFFSET - 1) / RES
//   lat = CENTER_LATITUDE  - (LINE   - LINE_PROJECTION_OFFSET   - 1) / RES
// (RES = MAP_RESOLUTION [pix/deg], longitude positive east, in the "mean
// Earth / polar axis" body frame of DE421). For LDEM_4 the first pixel centre
// is (lat, lon) = (89.875, 0.125) deg.
//
// RadiusKm interpolates bilinearly between pixel centres, wraps around in
// longitude, and between the first (last) line and the pole uses a pole value
// equal to the mean of that line, so the surface is continuous and
// single-valued at both poles.
#ifndef LIMBNAV_MOON_DEM_H_
#define LIMBNAV_MOON_DEM_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace limbnav {

namespace internal {
// atan2(y, x) to 1e-11 rad without libm: the first-octant ratio is reduced
// by one of four table angles (2k+1) pi/16 to |z| <= tan(pi/16) and atan(z)
// summed to z^13 (Taylor; remainder < 3e-12). atan2(0, 0) = 0. Inline and
// branch-light: the ray marcher calls it twice per DEM lookup.
inline double FastAtan2(double y, double x) {
  // tan(k pi/8), the interval bounds, and tan((2k+1) pi/16), the reduction
  // angles.
  constexpr double kBound0 = 0.41421356237309503;  // tan(pi/8)
  constexpr double kBound1 = 1.0;                  // tan(pi/4)
  constexpr double kBound2 = 2.4142135623730949;   // tan(3 pi/8)
  constexpr double kTan[4] = {0.19891236737965800,
                              0.66817863791929891,
                              1.4966057626654890,
                              5.0273394921246700};
  constexpr double kPi = 3.14159265358979323846;
  const double ax = x < 0.0 ? -x : x;
  const double ay = y < 0.0 ? -y : y;
  const double denominator_guard = (ax == 0.0 && ay == 0.0) ? 1.0 : 0.0;
  const int k = (ay > kBound0 * ax) + (ay > kBound1 * ax) + (ay > kBound2 * ax);
  const double t = kTan[k];
  // tan(a - c) = (ay - t ax) / (ax + t ay) with t = tan(c).
  const double z = (ay - t * ax) / (ax + t * ay + denominator_guard);
  const double z2 = z * z;
  // atan z = z (1 - z2/3 + z2^2/5 - ... + z2^6/13).
  const double poly =
      1.0 +
      z2 * (-1.0 / 3 +
            z2 * (1.0 / 5 +
                  z2 * (-1.0 / 7 +
                        z2 * (1.0 / 9 + z2 * (-1.0 / 11 + z2 * (1.0 / 13))))));
  double a = (2 * k + 1) * (kPi / 16) + z * poly;
  if (denominator_guard != 0.0) a = 0.0;
  if (x < 0.0) a = kPi - a;
  return y < 0.0 ? -a : a;
}
}  // namespace internal

class LunarDem {
 public:
  // Reads the PDS3 label (keywords above plus FILE_RECORDS, RECORD_BYTES,
  // SAMPLE_TYPE = LSB_INTEGER, SAMPLE_BITS = 16, MINIMUM, MAXIMUM) and the
  // image. Throws limbnav::Error naming the path and what is wrong if either
  // file is missing, a keyword is missing or unusable, the image size differs
  // from the label's, or the data contradict the label (values outside
  // [MINIMUM, MAXIMUM], or extremes more than 0.1% of that range inside it;
  // LDEM_4 reaches the label's MAXIMUM and comes within 1 DN of MINIMUM).
  static LunarDem Load(const std::string& img_path,
                       const std::string& label_path);
  // Load(dir/LDEM_4.IMG, dir/LDEM_4.LBL).
  static LunarDem LoadLdem4(const std::string& moon_dir);
  // DatasetsDir()/moon (util/data_paths.h: $LIMBNAV_DATASETS, an installed
  // share/limbnav/datasets, or the source tree's).
  static std::string DefaultMoonDir();

  // Radius [km] of the surface in the direction (lat, lon) [rad]
  // (planetocentric, lon positive east, any real value).
  double RadiusKm(double lat_rad, double lon_rad) const;
  // Radius [km] in the direction of a body-fixed vector (need not be unit;
  // must not be zero).
  double RadiusKmAt(const Eigen::Vector3d& p_in_body) const;

  // A direction located on the grid, for callers that ask several things
  // about one point (continuous 0-based line and sample).
  struct GridPoint {
    double line = 0.0;
    double sample = 0.0;
  };
  GridPoint Locate(const Eigen::Vector3d& p_in_body) const;
  // Locate in two steps, for callers that find latitude and longitude
  // another way: Locate(p) == LocateLatLon(lat, lon) exactly, with
  // (lat, lon) from LatLonRad(p) (internal::FastAtan2, to 1e-11 rad).
  static void LatLonRad(const Eigen::Vector3d& p_in_body,
                        double* lat_rad,
                        double* lon_rad) {
    LatLon(p_in_body, lat_rad, lon_rad);
  }
  GridPoint LocateLatLon(double lat_rad, double lon_rad) const;
  // RadiusKmAt and LocalMaxRadiusKm of a direction already located: the
  // same values (RadiusKmAt(p) == RadiusKmAt(Locate(p)) exactly) without a
  // second conversion to latitude and longitude.
  double RadiusKmAt(const GridPoint& where) const;
  double LocalMaxRadiusKm(const GridPoint& where,
                          int level,
                          double* safe_km) const;

  // Radius [km] and outward unit normal of the surface in the direction of
  // p_in_body. The normal is that of the height field with the gradient
  // interpolated bilinearly from central differences over +-1 post (a
  // surface smoothed over one post, so shading has no facets); within 2 deg
  // of a pole, central differences of RadiusKm on the tangent plane.
  // where (optional) receives Locate(p_in_body).
  void SurfaceAt(const Eigen::Vector3d& p_in_body,
                 double* radius_km,
                 Eigen::Vector3d* normal,
                 GridPoint* where = nullptr) const;

  double MaxRadiusKm() const { return max_radius_km_; }  // bounding sphere
  double MinRadiusKm() const { return min_radius_km_; }  // inscribed sphere
  // Reference radius of the map (label OFFSET) [km].
  double ReferenceRadiusKm() const { return offset_km_; }
  // Grid spacing along a meridian [km at the reference radius].
  double PostSpacingKm() const;
  int lines() const { return lines_; }
  int samples() const { return samples_; }
  // Raw radius [km] at 0-based (line, sample), no interpolation.
  double PostRadiusKm(int line, int sample) const;
  // Planetocentric (lat, lon) [rad] of the centre of 0-based (line, sample).
  Eigen::Vector2d PostLatLonRad(int line, int sample) const;

  // Upper bound [km] on the surface radius over every direction that a
  // straight path of length safe_km (returned, >= 0) from p_in_body can
  // reach while staying at radii >= MinRadiusKm. Built from maxima over
  // blocks of posts dilated by one block; level 0 uses blocks of 4 x 4
  // posts (tight bound, short reach), level 1 blocks of 16 x 16. Used by the
  // ray marcher to skip empty space.
  double LocalMaxRadiusKm(const Eigen::Vector3d& p_in_body,
                          int level,
                          double* safe_km) const;
  static constexpr int kBlockLevels = 2;
  // True if the ray q + t s (t >= 0, s unit, q on or above the surface)
  // certainly leaves the bounding sphere without meeting the surface: it
  // rises at least as steeply as sin(elevation) = q.s/|q| exceeds the
  // largest surface slope (bilinear-cell gradient bound of the block region)
  // all the way until it is above MaxRadiusKm inside that region. False
  // means "not known" (march it). where: Locate(q), if the caller has it.
  bool RayCertainlyEscapes(const Eigen::Vector3d& q,
                           const Eigen::Vector3d& s,
                           const GridPoint* where = nullptr) const;
  // Both levels at once and the radius (one conversion to latitude and
  // longitude): returns RadiusKmAt(p), fills max_km[level], safe_km[level]
  // and slope[level], a bound on |grad h| [km/km] over the same region.
  double ProbeAt(const Eigen::Vector3d& p_in_body,
                 double* max_km,
                 double* safe_km,
                 double* slope) const;

 private:
  LunarDem() = default;
  // Continuous 0-based grid coordinates of a direction.
  void GridCoordinates(double lat_rad,
                       double lon_rad,
                       double* line,
                       double* sample) const;
  // Bilinear interpolation of a padded grid at continuous grid coordinates,
  // tending to the given pole values beyond the first and last lines.
  template <typename T>
  double InterpolateGrid(const std::vector<T>& grid,
                         double scale,
                         double north_pole,
                         double south_pole,
                         double line,
                         double sample) const;
  // Height above the reference radius [km] at continuous grid coordinates.
  double InterpolateHeight(double line, double sample) const;
  void BuildGradients();
  struct BlockLevel {
    int block = 0;  // posts per block side
    double inv_block = 0.0;
    int lines = 0;    // block rows
    int samples = 0;  // block columns
    // Maxima of the heights over each block and its border posts, dilated
    // over the 3 x 3 neighbouring blocks; the two block rows at each pole
    // hold the maximum of the three polar block rows [km].
    std::vector<float> max_km;
    // Per block row: cos of the highest |latitude| its dilated region
    // reaches (longitude margins shrink by it).
    std::vector<double> cos_far_lat;
    // Bound on the height-field slope |grad h| [km/km] over the same
    // dilated region as max_km.
    std::vector<float> max_slope;
  };
  // Both (lat, lon) of a direction [rad].
  static void LatLon(const Eigen::Vector3d& p, double* lat, double* lon);
  // Level bound at grid coordinates: returns the maximum radius, fills the
  // safe distance and (optional) the slope bound.
  double LevelMax(int level,
                  double line,
                  double sample,
                  double* safe_km,
                  double* slope) const;
  int BlockIndex(int level, double line, double sample) const;
  void BuildBlocks(int level, int block);

  int lines_ = 0;
  int samples_ = 0;
  double res_per_rad_ = 0.0;    // pixels per radian
  double line_offset_ = 0.0;    // 0-based line of CENTER_LATITUDE
  double sample_offset_ = 0.0;  // 0-based sample of CENTER_LONGITUDE
  double center_lat_rad_ = 0.0;
  double center_lon_rad_ = 0.0;
  double offset_km_ = 0.0;
  double max_radius_km_ = 0.0;
  double min_radius_km_ = 0.0;
  double north_pole_km_ = 0.0;  // pole heights above the reference [km]
  double south_pole_km_ = 0.0;
  // Raw digital numbers (height above the reference = DN * dn_scale_km_),
  // row-major, each line padded with one wrapped sample on each side:
  // dn_[l * stride_ + (s + 1)] for s in [-1, samples_]. 16 bits keep the
  // grid small for the caches of the ray marcher.
  std::vector<int16_t> dn_;
  double dn_scale_km_ = 0.0;
  // Height gradients along north and east [km/km], same layout.
  std::vector<float> grad_north_;
  std::vector<float> grad_east_;
  int stride_ = 0;
  BlockLevel levels_[kBlockLevels];
};

}  // namespace limbnav

#endif  // LIMBNAV_MOON_DEM_H_
