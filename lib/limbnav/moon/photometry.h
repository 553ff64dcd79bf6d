// Reflectance of the lunar surface: radiance factor I/F (the bidirectional
// reflectance r times pi, Hapke 2012 "Theory of Reflectance and Emittance
// Spectroscopy", 2nd ed., Sec. 10.3) as a function of the incidence angle i,
// the emission angle e and the phase angle alpha (mu0 = cos i, mu = cos e).
//
// Models, with A the normal albedo (I/F at i = e = alpha = 0):
//   kLambert         I/F = A mu0
//   kLommelSeeliger  I/F = A 2 mu0 / (mu0 + mu)
//   kLunarLambert    I/F = A f(alpha) [ 2 L(alpha) mu0 / (mu0 + mu)
//                                      + (1 - L(alpha)) mu0 ]
//                    McEwen 1991, "Photometric functions for photoclinometry
//                    and other applications", Icarus 92, 298-311: the
//                    lunar-Lambert function with his fit of the limb-darkening
//                    weight to the Moon,
//                      L(alpha) = 1 - 0.019 alpha + 2.42e-4 alpha^2
//                                 - 1.46e-6 alpha^3     (alpha in degrees)
//                    (the same coefficients are used by USGS ISIS's
//                    LunarLambertMcEwen model). L = 1 is Lommel-Seeliger,
//                    L = 0 is Lambert.
//   kFlat            I/F = A wherever mu0 > 0 and mu > 0 (a uniform disk on
//                    the lit side; for tests of geometry and radiometry).
//   kHapke           the Hapke IMSA model with shadow-hiding opposition surge
//                    and macroscopic roughness, the form Sato et al. 2014
//                    (JGR Planets 119, 1775-1805) fitted to the LROC WAC
//                    images (Hapke 2012, Eqs. 6.7a, 8.56, 9.22, 12.55):
//                      I/F = pi r = (w/4) mu0e / (mu0e + mue)
//                            [p(g) (1 + B_S(g)) + H(mu0e) H(mue) - 1]
//                            S(i, e, psi)
//                    p: double Henyey-Greenstein (b, c), B_S = B_S0 / (1 +
//                    tan(g/2) / h_S), H: Hapke's 2002 approximation of the
//                    Ambartsumian-Chandrasekhar H function (error < 1%),
//                    mu0e, mue, S: Hapke's 1984 (Icarus 59, 41-59)
//                    effective cosines and shadowing function of a surface
//                    with mean slope theta_bar; psi, the azimuth between the
//                    planes of incidence and emission, follows from
//                    cos g = mu0 mu + sin i sin e cos psi. No coherent
//                    backscatter (B_C0 = 0) and no porosity factor (K = 1),
//                    as in Sato et al.'s product. normal_albedo and
//                    phase_function are not used: the albedo follows from w
//                    (HapkeParameters gives the values and what they imply).
//                    The chain never assumes this model: it is the world's.
// Every model is 0 where mu0 <= 0 or mu <= 0.
//
// Phase function f(alpha) (kLunarLambert only, optional): scales the model so
// that the disk-integrated brightness follows the Moon's observed phase curve
// (Krisciunas and Schaefer 1991, "A model of the brightness of moonlight",
// PASP 103, 1033-1039, Eq. 9, from Allen's Astrophysical Quantities):
//   m(alpha) - m(0) = 0.026 |alpha| + 4e-9 alpha^4      (alpha in degrees)
//   f(alpha) = 10^(-0.4 (m(alpha) - m(0))) Phi_model(0) / Phi_model(alpha)
// where Phi_model is the disk integral of the bracket above, in closed form:
// L Phi_LS + (1 - L) Phi_Lambert with (unit disk, normalised to pi at alpha 0)
//   Phi_LS(alpha)      = pi [1 - sin(alpha/2) tan(alpha/2) ln(cot(alpha/4))]
//   Phi_Lambert(alpha) = (2/3) [sin alpha + (pi - alpha) cos alpha]
// (the Lommel-Seeliger and Lambert sphere phase integrals, e.g. Hapke 2012
// Sec. 9.4). f is held at its 150 deg value beyond 150 deg, where the phase
// curve is not constrained.
//
// Normal albedo default 0.12: with Lommel-Seeliger-like models the full disk
// at alpha = 0 is uniform with I/F = A, so A equals the geometric albedo, and
// the Moon's visual geometric albedo is 0.12 (NASA GSFC Moon Fact Sheet,
// D. R. Williams; 0.113 in V from Lane and Irvine 1973, AJ 78, 267).
//
// Radiance of the surface: L = I/F * E_sun(d) / pi, with the band solar
// irradiance E_sun(d) = E_sun(1 au) (1 au / d)^2 at Sun-Moon distance d.
#ifndef LIMBNAV_MOON_PHOTOMETRY_H_
#define LIMBNAV_MOON_PHOTOMETRY_H_

#include <vector>

namespace limbnav {

enum class ReflectanceModel {
  kLunarLambert,
  kLommelSeeliger,
  kLambert,
  kFlat,
  kHapke,
};

// "lunar_lambert", "lommel_seeliger", "lambert", "flat", "hapke" (for files
// and CLI).
const char* ReflectanceModelName(ReflectanceModel model);
// Inverse of ReflectanceModelName; throws limbnav::Error listing the names.
ReflectanceModel ParseReflectanceModel(const char* name);

// Parameters of kHapke. Defaults: a lunar-average set. theta_bar is the
// constant of the Sato et al. (2014) LROC WAC Hapke product (23.657 deg);
// b, c, B_S0 and h_S are representative lunar values within the ranges of
// their maps (the paper's table of global means could not be consulted when
// this was written). w = 0.27 makes the geometric albedo 0.121 and the
// normal albedo 0.122, the Moon's visual 0.12 on which the scenario's
// radiometry is based (the WAC's red bands are brighter: w = 0.32 gives
// 0.145). docs/render_moon.md "Hapke photometry" compares the
// disk-integrated phase curve with Krisciunas and Schaefer (1991).
struct HapkeParameters {
  // Single-scattering albedo w [-].
  double single_scattering_albedo = 0.27;
  // Double Henyey-Greenstein lobe shape b [-], 0 <= b < 1 (Hapke 2012
  // Eq. 6.7a).
  double hg_b = 0.25;
  // Double Henyey-Greenstein back-scattering weight c [-], -1 <= c <= 1
  // (c > 0: more backward than forward scattering).
  double hg_c = 0.40;
  // Shadow-hiding opposition surge amplitude B_S0 [-] and width h_S [-]
  // (Hapke 2012 Eq. 9.22).
  double shoe_amplitude = 1.0;
  double shoe_width = 0.07;
  // Mean slope angle theta_bar of the macroscopic roughness [deg].
  double roughness_deg = 23.657;
  void Check() const;
};

struct PhotometryOptions {
  ReflectanceModel model = ReflectanceModel::kLunarLambert;
  // Normal albedo A [-] (see header comment for its source); not used by
  // kHapke.
  double normal_albedo = 0.12;
  // Apply the Krisciunas-Schaefer phase function f(alpha) (lunar-Lambert).
  bool phase_function = true;
  // Parameters of kHapke (ignored by the other models).
  HapkeParameters hapke;
  void Check() const;
};

// Hapke's (2002, Icarus 157, 523-534, Eq. 13; Hapke 2012 Eq. 8.56)
// approximation of the Ambartsumian-Chandrasekhar H function for isotropic
// scatterers of single-scattering albedo w, x = cos of the angle:
//   H(x) = 1 / (1 - w x [r0 + (1 - 2 r0 x)/2 ln((1 + x)/x)]),
//   r0 = (1 - gamma)/(1 + gamma), gamma = sqrt(1 - w).
double HapkeH(double x, double w);
// Double Henyey-Greenstein single-particle phase function p(g), g [rad]
// (Hapke 2012 Eq. 6.7a; normalised: its average over the sphere is 1).
double DoubleHenyeyGreenstein(double phase_rad, double b, double c);
// Hapke's (1984; 2012 Sec. 12.3) roughness correction for mean slope
// theta_bar [rad] at mu0 = cos i, mu = cos e and azimuth psi [rad] between
// the planes of incidence and emission: effective cosines *mu0e, *mue and
// shadowing function *s. theta_bar = 0 returns (mu0, mu, 1).
void HapkeRoughness(double mu0,
                    double mu,
                    double psi_rad,
                    double theta_bar_rad,
                    double* mu0e,
                    double* mue,
                    double* s);
// The full Hapke radiance factor I/F (header comment), psi from the three
// angles. 0 where mu0 <= 0 or mu <= 0.
double HapkeRadianceFactor(const HapkeParameters& hapke,
                           double mu0,
                           double mu,
                           double phase_rad);

// McEwen (1991) L(alpha), alpha [rad].
double McEwenLunarLambertL(double phase_rad);
// Disk integrals Phi_LS and Phi_Lambert (see header comment), alpha [rad].
double LommelSeeligerDiskIntegral(double phase_rad);
double LambertDiskIntegral(double phase_rad);
// Observed lunar phase curve relative to full Moon (flux ratio),
// Krisciunas and Schaefer (1991) Eq. 9.
double KrisciunasSchaeferPhaseRatio(double phase_rad);

class Photometry {
 public:
  explicit Photometry(const PhotometryOptions& options);
  // Radiance factor I/F [-] at mu0 = cos i, mu = cos e, phase alpha [rad].
  double RadianceFactor(double mu0, double mu, double phase_rad) const;
  // Phase-only factor f(alpha) (1 unless the phase function applies),
  // evaluated in closed form.
  double PhaseFactor(double phase_rad) const;
  const PhotometryOptions& options() const { return options_; }
  // For the lunar-Lambert model: the interpolated A f(alpha) and
  // L(alpha) RadianceFactor uses at this phase, so that
  //   RadianceFactor(mu0, mu, phase) =
  //       albedo_f (2 L mu0 / (mu0 + mu) + (1 - L) mu0)
  // (mu0, mu > 0) with the same arithmetic; false for the other models.
  bool LunarLambertTerms(double phase_rad,
                         double* albedo_f,
                         double* weight_l) const;
  // The lunar-Lambert radiance factor from those terms (0 unless mu0 and
  // mu are > 0): RadianceFactor's own arithmetic, for callers that hoist
  // the terms out of a loop over one phase angle.
  static double LunarLambertFromTerms(double albedo_f,
                                      double weight_l,
                                      double mu0,
                                      double mu) {
    if (!(mu0 > 0.0) || !(mu > 0.0)) return 0.0;
    return albedo_f *
           (2.0 * weight_l * mu0 / (mu0 + mu) + (1.0 - weight_l) * mu0);
  }

 private:
  PhotometryOptions options_;
  // A f(alpha) and L(alpha) tabulated every 0.05 deg from 0 to 180 deg
  // (linear interpolation, relative error < 1e-6) for RadianceFactor.
  std::vector<double> albedo_f_table_;
  std::vector<double> l_table_;
};

// Disk-integrated radiance factor of a sphere of this photometry at phase
// angle alpha [rad]: (1/pi) times the integral of I/F over the unit disk
// seen by the observer (Gauss-Legendre in radius, midpoint in angle). At
// alpha = 0 it is the geometric albedo; Phi(alpha)/Phi(0) is the phase
// curve.
double DiskIntegratedRadianceFactor(const Photometry& photometry,
                                    double phase_rad);

// Band solar irradiance [W m^-2] at distance sun_distance_km from the Sun.
double SolarIrradianceAt(double irradiance_1au_w_m2, double sun_distance_km);
// Radiance [W m^-2 sr^-1] of a surface of radiance factor i_over_f under
// irradiance irradiance_w_m2.
inline double RadianceFromRadianceFactor(double i_over_f,
                                         double irradiance_w_m2) {
  return i_over_f * irradiance_w_m2 / 3.14159265358979323846;
}

// IAU 2012 Resolution B2: the astronomical unit [km], exact.
inline constexpr double kAstronomicalUnitKm = 149597870.700;

}  // namespace limbnav

#endif  // LIMBNAV_MOON_PHOTOMETRY_H_
