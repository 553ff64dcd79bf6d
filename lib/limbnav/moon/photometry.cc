#include "limbnav/moon/photometry.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "limbnav/util/error.h"

namespace limbnav {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;
// Beyond this phase the phase function is held constant.
constexpr double kMaxPhaseFunctionRad = 150.0 * M_PI / 180.0;
constexpr int kTableSteps = 3600;  // 0.05 deg
}  // namespace

const char* ReflectanceModelName(ReflectanceModel model) {
  switch (model) {
    case ReflectanceModel::kLunarLambert:
      return "lunar_lambert";
    case ReflectanceModel::kLommelSeeliger:
      return "lommel_seeliger";
    case ReflectanceModel::kLambert:
      return "lambert";
    case ReflectanceModel::kFlat:
      return "flat";
    case ReflectanceModel::kHapke:
      return "hapke";
  }
  return "unknown";
}

ReflectanceModel ParseReflectanceModel(const char* name) {
  for (ReflectanceModel model : {ReflectanceModel::kLunarLambert,
                                 ReflectanceModel::kLommelSeeliger,
                                 ReflectanceModel::kLambert,
                                 ReflectanceModel::kFlat,
                                 ReflectanceModel::kHapke}) {
    if (std::strcmp(name, ReflectanceModelName(model)) == 0) return model;
  }
  ThrowError(std::string("photometry.model: unknown reflectance model '") +
             name + "' (lunar_lambert, lommel_seeliger, lambert, flat, hapke)");
}

void HapkeParameters::Check() const {
  LIMBNAV_REQUIRE(std::isfinite(single_scattering_albedo) &&
                      single_scattering_albedo > 0.0 &&
                      single_scattering_albedo <= 1.0,
                  "photometry.hapke.w must be in (0, 1] (got "
                      << single_scattering_albedo << ")");
  LIMBNAV_REQUIRE(std::isfinite(hg_b) && hg_b >= 0.0 && hg_b < 1.0,
                  "photometry.hapke.b must be in [0, 1) (got " << hg_b << ")");
  LIMBNAV_REQUIRE(std::isfinite(hg_c) && hg_c >= -1.0 && hg_c <= 1.0,
                  "photometry.hapke.c must be in [-1, 1] (got " << hg_c << ")");
  LIMBNAV_REQUIRE(std::isfinite(shoe_amplitude) && shoe_amplitude >= 0.0 &&
                      shoe_amplitude <= 10.0,
                  "photometry.hapke.shoe_amplitude must be in [0, 10] (got "
                      << shoe_amplitude << ")");
  LIMBNAV_REQUIRE(std::isfinite(shoe_width) && shoe_width > 0.0,
                  "photometry.hapke.shoe_width must be positive (got "
                      << shoe_width << ")");
  LIMBNAV_REQUIRE(std::isfinite(roughness_deg) && roughness_deg >= 0.0 &&
                      roughness_deg <= 60.0,
                  "photometry.hapke.roughness_deg must be in [0, 60] (got "
                      << roughness_deg << ")");
}

double HapkeH(double x, double w) {
  if (!(x > 0.0)) return 1.0;  // H(0) = 1
  const double gamma = std::sqrt(1.0 - w);
  const double r0 = (1.0 - gamma) / (1.0 + gamma);
  return 1.0 /
         (1.0 -
          w * x * (r0 + 0.5 * (1.0 - 2.0 * r0 * x) * std::log((1.0 + x) / x)));
}

double DoubleHenyeyGreenstein(double phase_rad, double b, double c) {
  const double cg = std::cos(phase_rad);
  const double b2 = b * b;
  const double back = (1.0 - b2) / std::pow(1.0 - 2.0 * b * cg + b2, 1.5);
  const double forward = (1.0 - b2) / std::pow(1.0 + 2.0 * b * cg + b2, 1.5);
  return 0.5 * (1.0 + c) * back + 0.5 * (1.0 - c) * forward;
}

void HapkeRoughness(double mu0,
                    double mu,
                    double psi_rad,
                    double theta_bar_rad,
                    double* mu0e,
                    double* mue,
                    double* s) {
  if (!(theta_bar_rad > 0.0)) {
    *mu0e = mu0;
    *mue = mu;
    *s = 1.0;
    return;
  }
  const double tan_t = std::tan(theta_bar_rad);
  // Hapke 2012 Eq. 12.45a: chi = 1 / sqrt(1 + pi tan^2 theta_bar).
  const double chi = 1.0 / std::sqrt(1.0 + M_PI * tan_t * tan_t);
  const double sin_i = std::sqrt(std::max(0.0, 1.0 - mu0 * mu0));
  const double sin_e = std::sqrt(std::max(0.0, 1.0 - mu * mu));
  // E1(x) = exp(-2 / (pi tan theta_bar tan x)),
  // E2(x) = exp(-1 / (pi tan^2 theta_bar tan^2 x)) (Eqs. 12.45b, c);
  // both tend to 0 as x -> 0.
  auto e1 = [&](double sin_x, double cos_x) {
    if (!(sin_x > 1e-12)) return 0.0;
    return std::exp(-2.0 * cos_x / (M_PI * tan_t * sin_x));
  };
  auto e2 = [&](double sin_x, double cos_x) {
    if (!(sin_x > 1e-12)) return 0.0;
    const double cot = cos_x / sin_x;
    return std::exp(-cot * cot / (M_PI * tan_t * tan_t));
  };
  const double e1i = e1(sin_i, mu0), e2i = e2(sin_i, mu0);
  const double e1e = e1(sin_e, mu), e2e = e2(sin_e, mu);
  // eta(x): the effective cosine at psi = 0 of one direction alone
  // (Eqs. 12.48, 12.49).
  const double eta_i = chi * (mu0 + sin_i * tan_t * e2i / (2.0 - e1i));
  const double eta_e = chi * (mu + sin_e * tan_t * e2e / (2.0 - e1e));
  const double psi = std::clamp(psi_rad, 0.0, M_PI);
  const double cos_psi = std::cos(psi);
  const double sin2_half = std::sin(0.5 * psi) * std::sin(0.5 * psi);
  // f(psi) = exp(-2 tan(psi/2)) (Eq. 12.51), 0 at psi = pi.
  const double f =
      psi < M_PI - 1e-9 ? std::exp(-2.0 * std::tan(0.5 * psi)) : 0.0;
  if (mu0 >= mu) {
    // i <= e (Eqs. 12.46, 12.47, 12.50).
    const double den = 2.0 - e1e - (psi / M_PI) * e1i;
    *mu0e =
        chi * (mu0 + sin_i * tan_t * (cos_psi * e2e + sin2_half * e2i) / den);
    *mue = chi * (mu + sin_e * tan_t * (e2e - sin2_half * e2i) / den);
    *s = (*mue / eta_e) * (mu0 / eta_i) * chi /
         (1.0 - f + f * chi * (mu0 / eta_i));
  } else {
    // e < i (Eqs. 12.52, 12.53, 12.54).
    const double den = 2.0 - e1i - (psi / M_PI) * e1e;
    *mu0e = chi * (mu0 + sin_i * tan_t * (e2i - sin2_half * e2e) / den);
    *mue = chi * (mu + sin_e * tan_t * (cos_psi * e2i + sin2_half * e2e) / den);
    *s = (*mue / eta_e) * (mu0 / eta_i) * chi /
         (1.0 - f + f * chi * (mu / eta_e));
  }
  *s = std::max(*s, 0.0);
}

double HapkeRadianceFactor(const HapkeParameters& hapke,
                           double mu0,
                           double mu,
                           double phase_rad) {
  if (!(mu0 > 0.0) || !(mu > 0.0)) return 0.0;
  mu0 = std::min(mu0, 1.0);
  mu = std::min(mu, 1.0);
  const double g = std::min(std::abs(phase_rad), M_PI);
  // cos g = mu0 mu + sin i sin e cos psi.
  const double sin_ie =
      std::sqrt(std::max(0.0, (1.0 - mu0 * mu0) * (1.0 - mu * mu)));
  const double psi =
      sin_ie > 1e-12
          ? std::acos(std::clamp((std::cos(g) - mu0 * mu) / sin_ie, -1.0, 1.0))
          : 0.0;
  double mu0e, mue, s;
  HapkeRoughness(
      mu0, mu, psi, hapke.roughness_deg * M_PI / 180.0, &mu0e, &mue, &s);
  if (!(mu0e > 0.0) || !(mue > 0.0)) return 0.0;
  const double w = hapke.single_scattering_albedo;
  const double b_s =
      hapke.shoe_amplitude / (1.0 + std::tan(0.5 * g) / hapke.shoe_width);
  const double p = DoubleHenyeyGreenstein(g, hapke.hg_b, hapke.hg_c);
  return 0.25 * w * mu0e / (mu0e + mue) *
         (p * (1.0 + b_s) + HapkeH(mu0e, w) * HapkeH(mue, w) - 1.0) * s;
}

void PhotometryOptions::Check() const {
  if (model == ReflectanceModel::kHapke) hapke.Check();
  LIMBNAV_REQUIRE(std::isfinite(normal_albedo) && normal_albedo > 0.0 &&
                      normal_albedo <= 1.0,
                  "photometry.normal_albedo must be in (0, 1] (got "
                      << normal_albedo << ")");
}

double McEwenLunarLambertL(double phase_rad) {
  const double a = std::abs(phase_rad) * kRadToDeg;
  return 1.0 + a * (-0.019 + a * (2.42e-4 + a * (-1.46e-6)));
}

double LommelSeeligerDiskIntegral(double phase_rad) {
  const double a = std::abs(phase_rad);
  if (a < 1e-12) return M_PI;
  if (a >= M_PI) return 0.0;
  const double half = 0.5 * a;
  return M_PI * (1.0 - std::sin(half) * std::tan(half) *
                           std::log(1.0 / std::tan(0.5 * half)));
}

double LambertDiskIntegral(double phase_rad) {
  const double a = std::min(std::abs(phase_rad), M_PI);
  return (2.0 / 3.0) * (std::sin(a) + (M_PI - a) * std::cos(a));
}

double KrisciunasSchaeferPhaseRatio(double phase_rad) {
  const double a = std::abs(phase_rad) * kRadToDeg;
  const double dm = 0.026 * a + 4e-9 * a * a * a * a;
  return std::pow(10.0, -0.4 * dm);
}

Photometry::Photometry(const PhotometryOptions& options) : options_(options) {
  options_.Check();
  albedo_f_table_.resize(kTableSteps + 2);
  l_table_.resize(kTableSteps + 2);
  for (int k = 0; k <= kTableSteps + 1; ++k) {
    const double a = std::min(k, kTableSteps) * M_PI / kTableSteps;
    albedo_f_table_[k] = options_.normal_albedo * PhaseFactor(a);
    l_table_[k] = McEwenLunarLambertL(a);
  }
}

double Photometry::PhaseFactor(double phase_rad) const {
  if (options_.model != ReflectanceModel::kLunarLambert ||
      !options_.phase_function) {
    return 1.0;
  }
  const double a = std::min(std::abs(phase_rad), kMaxPhaseFunctionRad);
  const double l = McEwenLunarLambertL(a);
  const double model =
      l * LommelSeeligerDiskIntegral(a) + (1.0 - l) * LambertDiskIntegral(a);
  return KrisciunasSchaeferPhaseRatio(a) * M_PI / model;
}

double Photometry::RadianceFactor(double mu0,
                                  double mu,
                                  double phase_rad) const {
  if (!(mu0 > 0.0) || !(mu > 0.0)) return 0.0;
  const double albedo = options_.normal_albedo;
  switch (options_.model) {
    case ReflectanceModel::kLambert:
      return albedo * mu0;
    case ReflectanceModel::kLommelSeeliger:
      return albedo * 2.0 * mu0 / (mu0 + mu);
    case ReflectanceModel::kFlat:
      return albedo;
    case ReflectanceModel::kHapke:
      return HapkeRadianceFactor(options_.hapke, mu0, mu, phase_rad);
    case ReflectanceModel::kLunarLambert: {
      double af = 0.0, l = 0.0;
      LunarLambertTerms(phase_rad, &af, &l);
      return LunarLambertFromTerms(af, l, mu0, mu);
    }
  }
  return 0.0;
}

bool Photometry::LunarLambertTerms(double phase_rad,
                                   double* albedo_f,
                                   double* weight_l) const {
  if (options_.model != ReflectanceModel::kLunarLambert) return false;
  const double x = std::min(std::abs(phase_rad), M_PI) * (kTableSteps / M_PI);
  const int k = static_cast<int>(x);
  const double w = x - k;
  *albedo_f =
      albedo_f_table_[k] + w * (albedo_f_table_[k + 1] - albedo_f_table_[k]);
  *weight_l = l_table_[k] + w * (l_table_[k + 1] - l_table_[k]);
  return true;
}

double DiskIntegratedRadianceFactor(const Photometry& photometry,
                                    double phase_rad) {
  // Unit disk seen along +z, Sun at phase angle alpha in the xz plane.
  // Radius: 48-point Gauss-Legendre on [0, 1] in s = r^2 (dA = ds dt / 2);
  // angle: 720-point midpoint rule (the terminator is a kink in t).
  static const std::vector<std::pair<double, double>> nodes = [] {
    // Gauss-Legendre nodes and weights on [-1, 1] by Newton on P_n.
    const int n = 48;
    std::vector<std::pair<double, double>> out;
    for (int k = 1; k <= n; ++k) {
      double x = std::cos(M_PI * (k - 0.25) / (n + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = x;
        for (int j = 2; j <= n; ++j) {
          const double p2 = ((2 * j - 1) * x * p1 - (j - 1) * p0) / j;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1.0);
        const double dx = p1 / dp;
        x -= dx;
        if (std::abs(dx) < 1e-15) break;
      }
      out.emplace_back(x, 2.0 / ((1.0 - x * x) * dp * dp));
    }
    return out;
  }();
  const double sa = std::sin(phase_rad), ca = std::cos(phase_rad);
  const int nt = 720;
  double sum = 0.0;
  for (const auto& [x, weight] : nodes) {
    const double s = 0.5 * (x + 1.0);  // r^2
    const double r = std::sqrt(s);
    const double z = std::sqrt(std::max(0.0, 1.0 - s));
    double ring = 0.0;
    for (int j = 0; j < nt; ++j) {
      const double t = (j + 0.5) * 2.0 * M_PI / nt;
      const double nx = r * std::cos(t);
      const double mu0 = nx * sa + z * ca;
      if (mu0 <= 0.0) continue;
      ring += photometry.RadianceFactor(mu0, z, phase_rad);
    }
    sum += 0.5 * weight * ring * (2.0 * M_PI / nt) * 0.5;
  }
  return sum / M_PI;
}

double SolarIrradianceAt(double irradiance_1au_w_m2, double sun_distance_km) {
  LIMBNAV_REQUIRE(
      sun_distance_km > 0.0,
      "sun distance must be positive (got " << sun_distance_km << " km)");
  const double ratio = kAstronomicalUnitKm / sun_distance_km;
  return irradiance_1au_w_m2 * ratio * ratio;
}

}  // namespace limbnav
