// Sub-post roughness of the world's Moon: seeded terrain below the 1/4 deg
// (7.6 km) posts of LDEM_4, added to the DEM radius by the renderer only.
// The navigation chain's map (LunarDem) never contains it.
//
// Field. A band-limited fractional Brownian surface built as a sum of K
// octaves of gradient noise (Perlin 2002, "Improving noise", SIGGRAPH,
// ACM TOG 21(3), 681-682: quintic fade, 12 edge gradients) in Moon-fixed
// coordinates x = R_ref u (u the unit direction, R_ref = 1737.4 km):
//   r(u) = sum_k a_k n(Q_k x / d_k + o_k),   d_k = lambda_k / 2,
//   lambda_k = lambda_max 2^-k  (k = 0 .. K-1, lambda_{K-1} >= lambda_min),
//   a_k = c lambda_k^H / sigma_n,  c such that sum_k (a_k sigma_n)^2 = rms^2.
// Gradient noise vanishes at every lattice point, so an octave of lattice
// spacing d has its dominant wavelength near 2 d. Q_k (a rotation) and o_k
// (an offset) are drawn from the seed, so the octaves' lattices are not
// aligned; the lattice gradients come from a hash of (seed, octave, lattice
// point), so the field is not periodic. Amplitudes a_k ~ lambda_k^H make the
// structure function D(L) = <(r(x + L) - r(x))^2> grow as L^(2H) between
// lambda_min and lambda_max (the deviogram of a self-affine surface with
// Hurst exponent H, Rosenburg et al. 2011, JGR 116, E02001).
//
// Statistics. Over random gradients and positions the noise has mean 0 and
// variance sigma_n^2 = (2/3) sum_corners <w_c^2 |x - c|^2> = 16 alpha^2 beta
// with alpha = int_0^1 f^2, beta = int_0^1 f^2 (1 - t)^2 (f the fade; the
// 12 gradients have <g g^T> = (2/3) I), so r has mean 0 and RMS rms_height
// by construction. Each octave's noise is clamped to [-1, 1] (improved
// noise stays inside it), which bounds |r| by BoundKm() = sum_k a_k: the ray
// marcher widens its bounding shell and block maxima by it.
#ifndef LIMBNAV_RENDER_ROUGHNESS_H_
#define LIMBNAV_RENDER_ROUGHNESS_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace limbnav {

struct RoughnessOptions {
  // Add the field to the DEM radius (off: the renderer is bit-identical to
  // one without roughness).
  bool enabled = false;
  // RMS height of the field [m]. 68 m with the defaults below gives an RMS
  // deviation of 39 m at the 560 m baseline (an RMS slope of 4 deg), a
  // representative lunar value between the smooth maria and the rough
  // highlands of the LOLA slope maps (Rosenburg et al. 2011);
  // docs/render_moon.md "Sub-post roughness".
  double rms_height_m = 68.0;
  // Hurst exponent H [-], 0 < H < 1. 0.9: within the lunar range of the
  // LOLA deviograms over 57 m - 2.7 km (Rosenburg et al. 2011: maria near
  // 0.75, highlands near 0.95).
  double hurst = 0.9;
  // Shortest and longest wavelengths of the band [km]. The longest is the
  // LDEM_4 post spacing (the map holds what is longer); the shortest is a
  // few hundred metres, 1/30 of the 15-25 km footprint of a pixel.
  double min_wavelength_km = 0.5;
  double max_wavelength_km = 7.6;
  // Seed of the field (lattice gradients, octave rotations and offsets).
  uint64_t seed = 1;
  // Throws limbnav::Error naming the first invalid field.
  void Check() const;
};

class SubPostRoughness;

// Lattice gradients of recently visited noise cells, per octave: a ray
// marching through the roughness band steps a quarter of the shortest
// wavelength, so consecutive evaluations (and neighbouring rays of an image
// row) mostly fall in cells already seen, and the three hashes per cell
// corner are the larger part of an evaluation. A direct-mapped table of
// kSlots cells per octave; a lookup compares the cell's integer coordinates,
// so results are bit-identical to the uncached field. Not thread-safe: one
// per thread (the renderer keeps one per image row).
class RoughnessCache {
 public:
  explicit RoughnessCache(const SubPostRoughness& field);
  int64_t hits() const { return hits_; }
  int64_t misses() const { return misses_; }

 private:
  friend class SubPostRoughness;
  static constexpr int kSlots = 256;
  struct Entry {
    int64_t i = 0, j = 0, k = 0;
    bool valid = false;
    uint8_t gradient[8] = {};  // indices into the 12 edge gradients
  };
  // The 8 gradient indices of cell (i, j, k) of the octave, from the table
  // or hashed and stored.
  const uint8_t* Gradients(
      int octave, int64_t i, int64_t j, int64_t k, uint64_t salt);
  std::vector<Entry> entries_;  // octave * kSlots + slot
  int64_t hits_ = 0, misses_ = 0;
};

class SubPostRoughness {
 public:
  explicit SubPostRoughness(const RoughnessOptions& options);

  // Height [km] of the field in the body-fixed direction u (unit vector).
  double HeightKm(const Eigen::Vector3d& u) const;
  // The same and its gradient with respect to x = R_ref u [km/km], 3-D (the
  // caller takes the tangential part for the surface slope).
  double HeightKm(const Eigen::Vector3d& u, Eigen::Vector3d* gradient) const;
  // The same two with a cache of lattice gradients (nullptr: none); the
  // values are bit-identical to the uncached ones.
  double HeightKm(const Eigen::Vector3d& u, RoughnessCache* cache) const;
  double HeightKm(const Eigen::Vector3d& u,
                  Eigen::Vector3d* gradient,
                  RoughnessCache* cache) const;
  // |HeightKm| <= BoundKm() everywhere, by construction [km].
  double BoundKm() const { return bound_km_; }
  // Standard deviation of the gradient noise over its ensemble [-].
  static double NoiseSigma();
  int octaves() const { return static_cast<int>(octaves_.size()); }
  const RoughnessOptions& options() const { return options_; }

 private:
  struct Octave {
    Eigen::Matrix3d rotation;   // Q_k / d_k [1/km]
    Eigen::Vector3d offset;     // o_k [lattice units]
    double amplitude_km = 0.0;  // a_k
    uint64_t salt = 0;          // of the lattice hash
  };
  RoughnessOptions options_;
  std::vector<Octave> octaves_;
  double bound_km_ = 0.0;
};

namespace internal {
// Improved gradient noise at p (lattice units) with hash salt; *gradient
// (optional) receives its gradient [1/lattice unit]. Not clamped.
double GradientNoise(const Eigen::Vector3d& p,
                     uint64_t salt,
                     Eigen::Vector3d* gradient);
// Index (0..11) of the edge gradient at lattice point (i, j, k).
int GradientIndex(int64_t i, int64_t j, int64_t k, uint64_t salt);
}  // namespace internal

}  // namespace limbnav

#endif  // LIMBNAV_RENDER_ROUGHNESS_H_
