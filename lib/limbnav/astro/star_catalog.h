// The star catalogue: Yale Bright Star Catalogue, 5th revised edition
// (Hoffleit and Warren 1991, ADC/CDS catalogue V/50), as shipped in
// datasets/stars/bsc5.dat with its byte-by-byte description in
// datasets/stars/bsc5.readme.txt.
//
// Each record gives the J2000 equatorial position at epoch 2000.0 (bytes
// 76-90), the V magnitude (103-107) and the annual proper motion in the FK5
// system (149-160, the RA component already multiplied by cos(Dec)). The 14
// objects removed from the catalogue (novae, galaxies) have blank positions
// (readme Note 1) and are skipped; the shipped file holds the 9096 stars.
//
// Proper motion (optional, on by passing an epoch): the direction is moved
// linearly on the tangent plane and renormalised,
//   d(t) = normalise(d0 + t (mu_a* e_a + mu_d e_d)),
//   e_a = (-sin a, cos a, 0),  e_d = (-sin d cos a, -sin d sin a, cos d),
// with t in Julian years of TDB since J2000.0. Parallax, radial velocity and
// light-time are neglected: the largest proper motion in the BSC (about 4"/yr)
// moves a star by 0.1" in 25 yr beyond the linear model, while one pixel of
// the AASTR-like STR is 71".
#ifndef LIMBNAV_ASTRO_STAR_CATALOG_H_
#define LIMBNAV_ASTRO_STAR_CATALOG_H_

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace limbnav {

struct CatalogStar {
  int hr = 0;                  // Harvard Revised (= Bright Star) number
  double ra_rad = 0.0;         // right ascension, J2000, epoch 2000.0 [rad]
  double dec_rad = 0.0;        // declination, J2000, epoch 2000.0 [rad]
  double vmag = 0.0;           // Johnson V magnitude [mag]
  double pm_ra_rad_yr = 0.0;   // proper motion cos(Dec) dRA/dt [rad/yr]
  double pm_dec_rad_yr = 0.0;  // proper motion dDec/dt [rad/yr]
  // Unit direction in J2000 at the catalogue's epoch_tdb_s (below).
  Eigen::Vector3d dir_j2000 = Eigen::Vector3d::UnitZ();
};

struct StarCatalog {
  std::vector<CatalogStar> stars;
  // Epoch of every dir_j2000 [TDB s past J2000]; 0 = catalogue epoch 2000.0.
  double epoch_tdb_s = 0.0;

  // Moves every dir_j2000 to epoch_tdb_s by the proper-motion model above.
  void PropagateTo(double epoch_tdb_s);
};

// Unit vector of right ascension / declination [rad].
Eigen::Vector3d RaDecToUnit(double ra_rad, double dec_rad);

// Direction of `star` at epoch_tdb_s (linear proper motion, see above).
Eigen::Vector3d StarDirectionAtEpoch(const CatalogStar& star,
                                     double epoch_tdb_s);

// Parses one BSC5 record. Returns false for a removed object (blank J2000
// position). Throws limbnav::Error starting with `where` (e.g. "file:line")
// for a malformed record: too short, a non-numeric or out-of-range field.
bool ParseBsc5Record(std::string_view line,
                     const std::string& where,
                     CatalogStar* star);

// Reads the whole catalogue and propagates it to epoch_tdb_s. Throws
// limbnav::Error naming the file (and the line) if the file is missing,
// holds a malformed record, has HR numbers out of order, or ends before the
// catalogue's last record HR 9110 (a truncated file).
StarCatalog ReadBsc5Catalog(const std::filesystem::path& path,
                            double epoch_tdb_s = 0.0);

}  // namespace limbnav

#endif  // LIMBNAV_ASTRO_STAR_CATALOG_H_
