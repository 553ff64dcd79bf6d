#include "limbnav/render/roughness.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {

namespace {

// Reference radius of the Moon-fixed coordinates [km] (IAU mean radius).
constexpr double kReferenceRadiusKm = 1737.4;
constexpr uint64_t kRotationSalt = 0x524F5547;  // "ROUG"
constexpr uint64_t kLatticeSalt = 0x4C415454;   // "LATT"

// Quintic fade f(t) = 6t^5 - 15t^4 + 10t^3 and its derivative (Perlin 2002).
inline double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
inline double FadeDerivative(double t) {
  return 30.0 * t * t * (t * (t - 2) + 1);
}

// The 12 edge gradients of improved noise (Perlin 2002).
constexpr double kGradients[12][3] = {{1, 1, 0},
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

// Improved noise at p given the gradient indices of the 8 corners of its
// cell: fetch(ix, iy, iz) returns them, corner c = (c & 1, c >> 1 & 1,
// c >> 2 & 1) at index c. One body for the hashed and the cached field, so
// both do the same arithmetic.
template <typename Fetch>
double NoiseWithGradients(const Eigen::Vector3d& p,
                          Fetch&& fetch,
                          Eigen::Vector3d* gradient) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()),
               fz = std::floor(p.z());
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy),
                iz = static_cast<int64_t>(fz);
  const uint8_t* corner_gradient = fetch(ix, iy, iz);
  const double t[3] = {p.x() - fx, p.y() - fy, p.z() - fz};
  const double w1[3] = {Fade(t[0]), Fade(t[1]), Fade(t[2])};
  const double dw[3] = {
      FadeDerivative(t[0]), FadeDerivative(t[1]), FadeDerivative(t[2])};
  double value = 0.0;
  double gx = 0.0, gy = 0.0, gz = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int bx = c & 1, by = (c >> 1) & 1, bz = (c >> 2) & 1;
    const double* g = kGradients[corner_gradient[c]];
    const double dx = t[0] - bx, dy = t[1] - by, dz = t[2] - bz;
    const double dot = g[0] * dx + g[1] * dy + g[2] * dz;
    const double wx = bx ? w1[0] : 1.0 - w1[0];
    const double wy = by ? w1[1] : 1.0 - w1[1];
    const double wz = bz ? w1[2] : 1.0 - w1[2];
    const double weight = wx * wy * wz;
    value += weight * dot;
    if (gradient) {
      const double sx = bx ? dw[0] : -dw[0];
      const double sy = by ? dw[1] : -dw[1];
      const double sz = bz ? dw[2] : -dw[2];
      gx += sx * wy * wz * dot + weight * g[0];
      gy += wx * sy * wz * dot + weight * g[1];
      gz += wx * wy * sz * dot + weight * g[2];
    }
  }
  if (gradient) *gradient = Eigen::Vector3d(gx, gy, gz);
  return value;
}

// The 8 corner gradient indices of cell (ix, iy, iz), hashed: the hash of
// lattice point (i, j, k) chains SplitMix64 through i, then j, then k
// (internal::GradientIndex), so the corners share their first two links:
// 2 + 4 + 8 calls instead of 24, the same indices.
void HashCell(int64_t ix, int64_t iy, int64_t iz, uint64_t salt, uint8_t* out) {
  for (int bx = 0; bx < 2; ++bx) {
    const uint64_t hx = SplitMix64(salt ^ static_cast<uint64_t>(ix + bx));
    for (int by = 0; by < 2; ++by) {
      const uint64_t hy = SplitMix64(hx ^ static_cast<uint64_t>(iy + by));
      for (int bz = 0; bz < 2; ++bz) {
        const uint64_t h = SplitMix64(hy ^ static_cast<uint64_t>(iz + bz));
        out[bx | (by << 1) | (bz << 2)] = static_cast<uint8_t>((h >> 32) % 12);
      }
    }
  }
}

}  // namespace

namespace internal {

int GradientIndex(int64_t i, int64_t j, int64_t k, uint64_t salt) {
  uint64_t h = salt;
  h = SplitMix64(h ^ static_cast<uint64_t>(i));
  h = SplitMix64(h ^ static_cast<uint64_t>(j));
  h = SplitMix64(h ^ static_cast<uint64_t>(k));
  return static_cast<int>((h >> 32) % 12);
}

double GradientNoise(const Eigen::Vector3d& p,
                     uint64_t salt,
                     Eigen::Vector3d* gradient) {
  uint8_t corners[8];
  return NoiseWithGradients(
      p,
      [&](int64_t ix, int64_t iy, int64_t iz) {
        HashCell(ix, iy, iz, salt, corners);
        return static_cast<const uint8_t*>(corners);
      },
      gradient);
}

}  // namespace internal

void RoughnessOptions::Check() const {
  LIMBNAV_REQUIRE(std::isfinite(rms_height_m) && rms_height_m >= 0.0 &&
                      rms_height_m <= 5000.0,
                  "roughness.rms_height_m must be in [0, 5000] m (got "
                      << rms_height_m << ")");
  LIMBNAV_REQUIRE(std::isfinite(hurst) && hurst > 0.0 && hurst < 1.0,
                  "roughness.hurst must be in (0, 1) (got " << hurst << ")");
  LIMBNAV_REQUIRE(std::isfinite(min_wavelength_km) && min_wavelength_km >= 0.05,
                  "roughness.min_wavelength_km must be >= 0.05 km (got "
                      << min_wavelength_km << ")");
  LIMBNAV_REQUIRE(std::isfinite(max_wavelength_km) &&
                      max_wavelength_km >= min_wavelength_km &&
                      max_wavelength_km <= 100.0,
                  "roughness.max_wavelength_km must be in [min_wavelength_km, "
                  "100] km (got "
                      << max_wavelength_km << ")");
}

double SubPostRoughness::NoiseSigma() {
  // alpha = int_0^1 f^2 dt, beta = int_0^1 f^2 (1 - t)^2 dt by Simpson's rule
  // (the integrands are polynomials of degree 12: 4000 intervals leave an
  // error below 1e-14).
  static const double sigma = [] {
    const int n = 4000;
    double alpha = 0.0, beta = 0.0;
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      const double weight = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
      const double f2 = Fade(t) * Fade(t);
      alpha += weight * f2;
      beta += weight * f2 * (1 - t) * (1 - t);
    }
    alpha /= 3.0 * n;
    beta /= 3.0 * n;
    return std::sqrt(16.0 * alpha * alpha * beta);
  }();
  return sigma;
}

SubPostRoughness::SubPostRoughness(const RoughnessOptions& options)
    : options_(options) {
  options_.Check();
  const double lambda_max = options_.max_wavelength_km;
  const int k_count =
      1 + static_cast<int>(std::floor(
              std::log2(lambda_max / options_.min_wavelength_km) + 1e-9));
  std::vector<double> weights;
  double sum2 = 0.0;
  for (int k = 0; k < k_count; ++k) {
    const double lambda = lambda_max * std::ldexp(1.0, -k);
    weights.push_back(std::pow(lambda / lambda_max, options_.hurst));
    sum2 += weights.back() * weights.back();
  }
  const double rms_km = 1e-3 * options_.rms_height_m;
  const double sigma_n = NoiseSigma();
  Rng rng(DeriveSeed(options_.seed, 0, kRotationSalt));
  for (int k = 0; k < k_count; ++k) {
    const double lambda = lambda_max * std::ldexp(1.0, -k);
    const double spacing_km = 0.5 * lambda;
    // One draw per statement: the order of a call's arguments is
    // unspecified, so draws inside one call differed between compilers.
    // This is the order GCC used (last argument first), which rendered the
    // datasets measured so far.
    const double qz = StandardNormal(&rng);
    const double qy = StandardNormal(&rng);
    const double qx = StandardNormal(&rng);
    const double qw = StandardNormal(&rng);
    Eigen::Quaterniond q(qw, qx, qy, qz);
    q.normalize();
    Octave octave;
    octave.rotation = q.toRotationMatrix() / spacing_km;
    const double oz = 1e3 * Uniform01(&rng);
    const double oy = 1e3 * Uniform01(&rng);
    const double ox = 1e3 * Uniform01(&rng);
    octave.offset = Eigen::Vector3d(ox, oy, oz);
    octave.amplitude_km = rms_km * weights[k] / std::sqrt(sum2) / sigma_n;
    octave.salt =
        DeriveSeed(options_.seed, static_cast<uint64_t>(k) + 1, kLatticeSalt);
    bound_km_ += octave.amplitude_km;
    octaves_.push_back(octave);
  }
}

RoughnessCache::RoughnessCache(const SubPostRoughness& field)
    : entries_(static_cast<size_t>(field.octaves()) * kSlots) {}

const uint8_t* RoughnessCache::Gradients(
    int octave, int64_t i, int64_t j, int64_t k, uint64_t salt) {
  // Slot from the low bits of the cell coordinates (neighbouring cells of a
  // march land in different slots).
  const uint64_t slot = ((static_cast<uint64_t>(i) * 0x9E3779B1u ^
                          static_cast<uint64_t>(j) * 0x85EBCA77u ^
                          static_cast<uint64_t>(k) * 0xC2B2AE3Du) >>
                         5) &
                        (kSlots - 1);
  Entry& e = entries_[static_cast<size_t>(octave) * kSlots + slot];
  if (e.valid && e.i == i && e.j == j && e.k == k) {
    ++hits_;
    return e.gradient;
  }
  ++misses_;
  HashCell(i, j, k, salt, e.gradient);
  e.i = i;
  e.j = j;
  e.k = k;
  e.valid = true;
  return e.gradient;
}

double SubPostRoughness::HeightKm(const Eigen::Vector3d& u) const {
  return HeightKm(u, static_cast<RoughnessCache*>(nullptr));
}

double SubPostRoughness::HeightKm(const Eigen::Vector3d& u,
                                  Eigen::Vector3d* gradient) const {
  return HeightKm(u, gradient, nullptr);
}

double SubPostRoughness::HeightKm(const Eigen::Vector3d& u,
                                  RoughnessCache* cache) const {
  const Eigen::Vector3d x = kReferenceRadiusKm * u;
  double h = 0.0;
  uint8_t corners[8];
  for (size_t k = 0; k < octaves_.size(); ++k) {
    const Octave& o = octaves_[k];
    const double n = NoiseWithGradients(
        o.rotation * x + o.offset,
        [&](int64_t ix, int64_t iy, int64_t iz) -> const uint8_t* {
          if (cache) {
            return cache->Gradients(static_cast<int>(k), ix, iy, iz, o.salt);
          }
          HashCell(ix, iy, iz, o.salt, corners);
          return corners;
        },
        nullptr);
    h += o.amplitude_km * std::clamp(n, -1.0, 1.0);
  }
  return h;
}

double SubPostRoughness::HeightKm(const Eigen::Vector3d& u,
                                  Eigen::Vector3d* gradient,
                                  RoughnessCache* cache) const {
  const Eigen::Vector3d x = kReferenceRadiusKm * u;
  double h = 0.0;
  Eigen::Vector3d grad = Eigen::Vector3d::Zero();
  uint8_t corners[8];
  for (size_t k = 0; k < octaves_.size(); ++k) {
    const Octave& o = octaves_[k];
    Eigen::Vector3d g;
    const double n = NoiseWithGradients(
        o.rotation * x + o.offset,
        [&](int64_t ix, int64_t iy, int64_t iz) -> const uint8_t* {
          if (cache) {
            return cache->Gradients(static_cast<int>(k), ix, iy, iz, o.salt);
          }
          HashCell(ix, iy, iz, o.salt, corners);
          return corners;
        },
        &g);
    if (n > -1.0 && n < 1.0)
      grad += o.amplitude_km * (o.rotation.transpose() * g);
    h += o.amplitude_km * std::clamp(n, -1.0, 1.0);
  }
  *gradient = grad;
  return h;
}

}  // namespace limbnav
