#include "limbnav/render/moon_renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "limbnav/camera/limb.h"
#include "limbnav/util/error.h"

namespace limbnav {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kR = kMoonMeanRadiusKm;

CameraModel IdealCamera() {
  return CameraModel::FromFov(1024, 1024, 20 * kDeg);
}

// The default AASTR-like lens (calibration/cameras/aastr_default.yaml).
CameraModel DistortedCamera() {
  CameraModel camera = IdealCamera();
  camera.k1 = -0.12;
  camera.k2 = 0.05;
  camera.k3 = -0.02;
  camera.Check();
  return camera;
}

// Moon centred on the distorted pixel (u, v) at range_km, fully lit (Sun
// behind the camera).
MoonScene FullMoonAt(const CameraModel& camera,
                     double u,
                     double v,
                     double range_km) {
  MoonScene scene;
  scene.moon_in_cam_km = *camera.PixelToRay(Eigen::Vector2d(u, v)) * range_km;
  scene.moon_to_sun_in_cam = -scene.moon_in_cam_km.normalized();
  scene.sun_moon_distance_km = kAstronomicalUnitKm;
  return scene;
}

MoonRenderOptions FlatOptions() {
  MoonRenderOptions options;
  options.photometry.model = ReflectanceModel::kFlat;
  return options;
}

// Sub-pixel edge points of a uniformly lit disk, from the coverage of its
// boundary pixels: along a row, the covered area left of the first fully
// covered pixel equals the mean distance of the edge from that pixel's left
// side over the row height, so the edge crosses the row's centre line at
//   x = (u_full - 1/2) - sum of the coverage of the pixels left of u_full
// (exact for a straight edge; a circle's curvature biases it by < 0.002 px).
// Rows serve within 45 deg of the horizontal diameter, columns elsewhere.
struct EdgePoint {
  Eigen::Vector2d uv;
  bool from_row;
};
std::vector<EdgePoint> DiskEdgePoints(const cv::Mat& image, double full) {
  const int h = image.rows, w = image.cols;
  auto f = [&](int u, int v) { return image.at<double>(v, u) / full; };
  double area = 0.0, su = 0.0, sv = 0.0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      area += f(u, v);
      su += u * f(u, v);
      sv += v * f(u, v);
    }
  }
  const double uc = su / area, vc = sv / area, r0 = std::sqrt(area / M_PI);
  const double reach = r0 / std::sqrt(2.0);
  const double kFull = 1.0 - 1e-9;
  std::vector<EdgePoint> points;
  for (int pass = 0; pass < 2; ++pass) {
    const bool rows = pass == 0;
    const int lines = rows ? h : w;
    const int length = rows ? w : h;
    const double line_centre = rows ? vc : uc;
    const double along_centre = rows ? uc : vc;
    auto at = [&](int along, int line) {
      return rows ? f(along, line) : f(line, along);
    };
    for (int line = 0; line < lines; ++line) {
      if (std::abs(line - line_centre) > reach) continue;
      const int mid = static_cast<int>(std::lround(along_centre));
      if (at(mid, line) < kFull) continue;
      int lo = mid, hi = mid;
      while (lo - 1 >= 0 && at(lo - 1, line) >= kFull) --lo;
      while (hi + 1 < length && at(hi + 1, line) >= kFull) ++hi;
      double left = 0.0, right = 0.0;
      for (int k = 0; k < lo; ++k) left += at(k, line);
      for (int k = hi + 1; k < length; ++k) right += at(k, line);
      if (lo == 0 || hi == length - 1) continue;  // touches the border
      const double x_left = lo - 0.5 - left;
      const double x_right = hi + 0.5 + right;
      for (double x : {x_left, x_right}) {
        points.push_back(
            {rows ? Eigen::Vector2d(x, line) : Eigen::Vector2d(line, x), rows});
      }
    }
  }
  return points;
}

// Circle minimising sum w_k (|p_k - c| - r)^2 with w_k the angle each point
// represents about the centre (so that the fit weighs the limb uniformly in
// angle, like TrueLimbCircle). Gauss-Newton from the centroid.
PixelCircle AngleWeightedCircleFit(const std::vector<EdgePoint>& edge) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& e : edge) c += e.uv;
  c /= edge.size();
  double r = 0.0;
  for (const auto& e : edge) r += (e.uv - c).norm() / edge.size();
  for (int iteration = 0; iteration < 20; ++iteration) {
    std::vector<std::pair<double, int>> angles;
    for (int k = 0; k < static_cast<int>(edge.size()); ++k) {
      const Eigen::Vector2d d = edge[k].uv - c;
      angles.push_back({std::atan2(d.y(), d.x()), k});
    }
    std::sort(angles.begin(), angles.end());
    std::vector<double> weight(edge.size());
    const int n = angles.size();
    for (int k = 0; k < n; ++k) {
      double prev = angles[(k + n - 1) % n].first;
      double next = angles[(k + 1) % n].first;
      if (k == 0) prev -= 2 * M_PI;
      if (k == n - 1) next += 2 * M_PI;
      weight[angles[k].second] = 0.5 * (next - prev);
    }
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d d = edge[k].uv - c;
      const double dist = d.norm();
      const Eigen::Vector3d j(-d.x() / dist, -d.y() / dist, -1.0);
      jtj += weight[k] * j * j.transpose();
      jtr += weight[k] * j * (dist - r);
    }
    const Eigen::Vector3d step = jtj.ldlt().solve(-jtr);
    c += step.head<2>();
    r += step.z();
    if (step.norm() < 1e-12) break;
  }
  return PixelCircle{c, r};
}

// Where the exact (distorted) limb crosses the centre line of a row (or
// column) on the given side, from a dense polyline of the projected limb.
double ExactCrossing(const std::vector<Eigen::Vector2d>& limb,
                     const EdgePoint& edge,
                     const Eigen::Vector2d& centre) {
  const int axis = edge.from_row ? 1 : 0;  // fixed coordinate
  const int other = 1 - axis;
  const double line = edge.uv[axis];
  const double side = edge.uv[other] - centre[other];
  double best = 1e300;
  for (size_t k = 0; k < limb.size(); ++k) {
    const Eigen::Vector2d& a = limb[k];
    const Eigen::Vector2d& b = limb[(k + 1) % limb.size()];
    if ((a[axis] - line) * (b[axis] - line) > 0.0 || a[axis] == b[axis]) {
      continue;
    }
    const double t = (line - a[axis]) / (b[axis] - a[axis]);
    const double x = a[other] + t * (b[other] - a[other]);
    if ((x - centre[other]) * side > 0.0) best = x;
  }
  return best;
}

struct LimbCase {
  const char* name;
  bool distorted;
  double u, v, range_km;
};

class MoonRendererLimb : public ::testing::TestWithParam<LimbCase> {};

// THE acceptance test: the limb of a noise-free, uniformly lit sphere
// against the geometric truth circle.
TEST_P(MoonRendererLimb, RenderedLimbMatchesTheTrueLimbCircle) {
  const LimbCase& lc = GetParam();
  const CameraModel camera = lc.distorted ? DistortedCamera() : IdealCamera();
  const Radiometry radiometry;
  const MoonRenderer renderer(camera, radiometry, FlatOptions());
  const MoonScene scene = FullMoonAt(camera, lc.u, lc.v, lc.range_km);
  cv::Mat image;
  const MoonRenderSummary summary = renderer.Render(scene, &image);
  ASSERT_EQ(summary.status, MoonRenderStatus::kOk);
  const double full =
      0.12 *
      SolarIrradianceAt(radiometry.solar_irradiance_1au_w_m2,
                        kAstronomicalUnitKm) /
      M_PI * radiometry.ElectronsPerRadiance(camera.fx_px, camera.fy_px);
  EXPECT_NEAR(summary.max_electrons, full, 1e-9 * full);

  const std::vector<EdgePoint> edge = DiskEdgePoints(image, full);
  ASSERT_GT(edge.size(), 300u);
  const PixelCircle fit = AngleWeightedCircleFit(edge);
  const auto truth = TrueLimbCircle(camera, scene.moon_in_cam_km, kR);
  ASSERT_TRUE(truth.has_value());
  EXPECT_NEAR(fit.center_px.x(), truth->center_px.x(), 0.02);
  EXPECT_NEAR(fit.center_px.y(), truth->center_px.y(), 0.02);
  EXPECT_NEAR(fit.radius_px, truth->radius_px, 0.02);

  // Edge point by edge point against the exact limb curve.
  const std::vector<Eigen::Vector2d> limb =
      SphereLimbPixels(camera, scene.moon_in_cam_km, kR, 40000);
  double sum2 = 0.0, worst = 0.0;
  for (const EdgePoint& e : edge) {
    const double exact = ExactCrossing(limb, e, fit.center_px);
    const double err = e.uv[e.from_row ? 0 : 1] - exact;
    sum2 += err * err;
    worst = std::max(worst, std::abs(err));
  }
  const double rms = std::sqrt(sum2 / edge.size());
  // Per point the coverage of one or two pixels, quantised by the 8 x 8
  // sub-samples (+-1/16 px at worst), sets the error; the circle fit
  // averages it away.
  EXPECT_LT(rms, 0.02);
  EXPECT_LT(worst, 0.07);
  std::printf(
      "[ %s ] range %.0f km: fit (%.4f, %.4f) r %.4f; truth (%.4f, %.4f) r "
      "%.4f; d = (%+.4f, %+.4f, %+.4f) px; edge rms %.4f max %.4f px; "
      "%.2f ms\n",
      lc.name,
      lc.range_km,
      fit.center_px.x(),
      fit.center_px.y(),
      fit.radius_px,
      truth->center_px.x(),
      truth->center_px.y(),
      truth->radius_px,
      fit.center_px.x() - truth->center_px.x(),
      fit.center_px.y() - truth->center_px.y(),
      fit.radius_px - truth->radius_px,
      rms,
      worst,
      summary.elapsed_ms);

  if (!lc.distorted && lc.u == 511.5 && lc.v == 511.5) {
    // On the boresight of the ideal camera the apparent radius is
    // f tan(asin(R / d)).
    const double expected =
        camera.fx_px * std::tan(std::asin(kR / lc.range_km));
    EXPECT_NEAR(fit.radius_px, expected, 0.02);
    EXPECT_NEAR(expected, lc.range_km < 50000 ? 113.7 : 70.5, 0.1);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases,
    MoonRendererLimb,
    ::testing::Values(
        LimbCase{"ideal_near_boresight", false, 511.5, 511.5, 44426.0},
        LimbCase{"ideal_far_boresight", false, 511.5, 511.5, 71609.0},
        LimbCase{"ideal_near_corner", false, 180.3, 820.7, 44426.0},
        LimbCase{"distorted_near_corner", true, 180.3, 820.7, 44426.0},
        LimbCase{"distorted_near_side", true, 880.25, 500.6, 44426.0},
        LimbCase{"distorted_far_corner", true, 870.8, 140.1, 71609.0},
        LimbCase{"distorted_far_boresight", true, 511.5, 511.5, 71609.0}),
    [](const ::testing::TestParamInfo<LimbCase>& info) {
      return std::string(info.param.name);
    });

TEST(MoonRenderer, FullMoonElectronsMatchTheRadiometricChain) {
  // Total = disk solid angle x radiance x electrons per radiance x fx fy
  // (the pixel solid angle of the radiometric chain is 1 / (fx fy)).
  const CameraModel camera = IdealCamera();
  const Radiometry radiometry;
  for (double range_km : {44426.0, 71609.0}) {
    for (double sun_au : {0.98, 1.0, 1.02}) {
      MoonScene scene = FullMoonAt(camera, 511.5, 511.5, range_km);
      scene.sun_moon_distance_km = sun_au * kAstronomicalUnitKm;
      const MoonRenderer renderer(camera, radiometry, FlatOptions());
      cv::Mat image;
      const MoonRenderSummary summary = renderer.Render(scene, &image);
      ASSERT_EQ(summary.status, MoonRenderStatus::kOk);
      const double omega_sr =
          2 * M_PI * (1 - std::cos(std::asin(kR / range_km)));
      const double radiance = 0.12 * radiometry.solar_irradiance_1au_w_m2 /
                              (sun_au * sun_au) / M_PI;
      const double expected =
          omega_sr * radiance *
          radiometry.ElectronsPerRadiance(camera.fx_px, camera.fy_px) *
          camera.fx_px * camera.fy_px;
      std::printf(
          "full Moon %.0f km, %.2f au: total/analytic = %.5f, peak "
          "%.3g e-/px\n",
          range_km,
          sun_au,
          summary.total_electrons / expected,
          summary.max_electrons);
      // Finer: a pinhole maps the disk to a circle of radius f tan(theta),
      // so the rendered sum is the projected area times the pixel value,
      // (1 + cos theta) / (2 cos^2 theta) times the solid-angle figure.
      const double theta = std::asin(kR / range_km);
      const double pinhole =
          M_PI * std::pow(camera.fx_px * std::tan(theta), 2) * radiance *
          radiometry.ElectronsPerRadiance(camera.fx_px, camera.fy_px);
      EXPECT_NEAR(summary.total_electrons / pinhole, 1.0, 2e-4);
      EXPECT_NEAR(summary.total_electrons / expected, 1.0, 0.005)
          << range_km << " km, " << sun_au << " au";
      EXPECT_NEAR(cv::sum(image)[0], summary.total_electrons, 1e-9 * expected);
    }
  }
}

TEST(MoonRenderer, HalfMoonTerminatorIsAStraightLineThroughTheCentre) {
  // Flat model, Sun at 90 deg phase from +u: the lit half is u > u_c, and
  // the integrated light is half the full disk.
  const CameraModel camera = IdealCamera();
  const Radiometry radiometry;
  const MoonRenderer renderer(camera, radiometry, FlatOptions());
  MoonScene scene = FullMoonAt(camera, 511.5, 511.5, 44426.0);
  const MoonScene full_scene = scene;
  scene.moon_to_sun_in_cam = Eigen::Vector3d(1, 0, 0);
  cv::Mat half, full;
  const auto s_half = renderer.Render(scene, &half);
  const auto s_full = renderer.Render(full_scene, &full);
  // The terminator of a sphere lit at 90 deg is the great circle in the
  // plane containing the line of sight: projected, the line u = 511.5.
  EXPECT_NEAR(s_half.total_electrons / s_full.total_electrons, 0.5, 1e-3);
  EXPECT_NEAR(s_half.phase_deg, 90.0, 1e-9);
  for (int v = 430; v < 590; v += 7) {
    EXPECT_EQ(half.at<double>(v, 505), 0.0);
    EXPECT_NEAR(half.at<double>(v, 518), full.at<double>(v, 518), 1e-6);
  }
}

TEST(MoonRenderer, StatusCodesForBehindOutsideAndInside) {
  const CameraModel camera = DistortedCamera();
  const MoonRenderer renderer(camera, Radiometry(), FlatOptions());
  cv::Mat image;
  MoonScene scene;
  scene.moon_in_cam_km = Eigen::Vector3d(100, -50, -50000);
  auto summary = renderer.Render(scene, &image);
  EXPECT_EQ(summary.status, MoonRenderStatus::kBehindCamera);
  EXPECT_EQ(cv::countNonZero(image), 0);
  EXPECT_EQ(summary.samples, 0);
  ASSERT_EQ(image.rows, 1024);
  ASSERT_EQ(image.type(), CV_64FC1);

  // 40 deg off the boresight: in front, but outside the 20 deg FOV.
  scene.moon_in_cam_km =
      50000.0 * Eigen::Vector3d(std::sin(40 * kDeg), 0, std::cos(40 * kDeg));
  summary = renderer.Render(scene, &image);
  EXPECT_EQ(summary.status, MoonRenderStatus::kOutsideFov);
  EXPECT_EQ(cv::countNonZero(image), 0);

  // 85 deg off the boresight (the cone reaches the image plane: the whole
  // detector is searched, and nothing is found).
  scene.moon_in_cam_km =
      50000.0 * Eigen::Vector3d(0, std::sin(85 * kDeg), std::cos(85 * kDeg));
  summary = renderer.Render(scene, &image);
  EXPECT_EQ(summary.status, MoonRenderStatus::kOutsideFov);
  EXPECT_EQ(cv::countNonZero(image), 0);

  scene.moon_in_cam_km = Eigen::Vector3d(0, 0, 1000);
  summary = renderer.Render(scene, &image);
  EXPECT_EQ(summary.status, MoonRenderStatus::kCameraInsideMoon);
  EXPECT_EQ(cv::countNonZero(image), 0);

  // Partly in the image: its centre just beyond the right edge.
  scene = FullMoonAt(camera, 1070.0, 300.0, 44426.0);
  summary = renderer.Render(scene, &image);
  EXPECT_EQ(summary.status, MoonRenderStatus::kOk);
  EXPECT_GT(cv::countNonZero(image), 1000);
  EXPECT_EQ(image.at<double>(300, 900), 0.0);
  EXPECT_GT(image.at<double>(300, 1023), 0.0);
}

TEST(MoonRenderer, RejectsBadInput) {
  MoonRenderOptions options;
  options.boundary_samples_per_axis = 0;
  EXPECT_THROW(options.Check(), Error);
  options = MoonRenderOptions();
  options.shape = MoonShapeModel::kLolaDem;
  EXPECT_THROW(MoonRenderer(IdealCamera(), Radiometry(), options), Error);
  const MoonRenderer renderer(IdealCamera(), Radiometry(), MoonRenderOptions());
  MoonScene scene;
  scene.moon_to_sun_in_cam = Eigen::Vector3d(0, 0, 2);
  cv::Mat image;
  EXPECT_THROW(renderer.Render(scene, &image), Error);
  EXPECT_EQ(ParseMoonShapeModel("lola_dem"), MoonShapeModel::kLolaDem);
  EXPECT_THROW(ParseMoonShapeModel("ellipsoid"), Error);
}

TEST(MoonRenderer, ThreadCountDoesNotChangeTheImage) {
  const CameraModel camera = DistortedCamera();
  MoonRenderOptions options;  // lunar-Lambert sphere
  MoonScene scene = FullMoonAt(camera, 300.0, 600.0, 50000.0);
  scene.moon_to_sun_in_cam =
      (Eigen::Vector3d(1, 0.3, -0.4).normalized() + scene.moon_to_sun_in_cam)
          .normalized();
  cv::Mat one, two;
  options.threads = 1;
  MoonRenderer(camera, Radiometry(), options).Render(scene, &one);
  options.threads = 2;
  MoonRenderer(camera, Radiometry(), options).Render(scene, &two);
  EXPECT_EQ(cv::norm(one, two, cv::NORM_INF), 0.0);
}

// --- LOLA DEM ---------------------------------------------------------------

std::shared_ptr<const LunarDem> Dem() {
  static const std::shared_ptr<const LunarDem> dem =
      std::make_shared<const LunarDem>(
          LunarDem::LoadLdem4(LunarDem::DefaultMoonDir()));
  return dem;
}

// A random frame like the reference orbit's: range 44,426-71,609 km, Moon
// anywhere in the FOV, phase 40-90 deg, any orientation.
MoonScene RandomScene(const CameraModel& camera, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double range = 44426.0 + (71609.0 - 44426.0) * uni(*rng);
  const double radius_px = camera.fx_px * std::tan(std::asin(kR / range));
  const double u = radius_px + (1023 - 2 * radius_px) * uni(*rng);
  const double v = radius_px + (1023 - 2 * radius_px) * uni(*rng);
  MoonScene scene = FullMoonAt(camera, u, v, range);
  const Eigen::Vector3d to_cam = -scene.moon_in_cam_km.normalized();
  const double phase = (40.0 + 50.0 * uni(*rng)) * kDeg;
  const Eigen::Vector3d perp =
      to_cam
          .cross(Eigen::Vector3d(
              uni(*rng) - 0.5, uni(*rng) - 0.5, uni(*rng) - 0.5))
          .normalized();
  scene.moon_to_sun_in_cam =
      (std::cos(phase) * to_cam + std::sin(phase) * perp).normalized();
  scene.cam_from_body =
      Eigen::Quaterniond(
          uni(*rng) - 0.5, uni(*rng) - 0.5, uni(*rng) - 0.5, uni(*rng) - 0.5)
          .normalized()
          .toRotationMatrix();
  return scene;
}

// Brute-force silhouette: march the ray through the shell in 50 m steps;
// returns the smallest clearance |p| - R_dem(p) met (negative: a hit).
double BruteForceClearance(const LunarDem& dem,
                           const Eigen::Vector3d& o,
                           const Eigen::Vector3d& d) {
  const double b = -o.dot(d);
  const double q2 = o.squaredNorm() - b * b;
  const double rb = dem.MaxRadiusKm();
  if (q2 >= rb * rb) return std::sqrt(q2) - rb;
  const double half = std::sqrt(rb * rb - q2);
  double lowest = 1e300;
  for (double t = b - half; t <= b + half; t += 0.05) {
    const Eigen::Vector3d p = o + t * d;
    lowest = std::min(lowest, p.norm() - dem.RadiusKmAt(p));
    if (lowest < -0.5) break;  // deep inside: a clear hit
  }
  return lowest;
}

TEST(MoonRendererDem, SilhouetteMatchesABruteForceMarch) {
  // One ray per limb pixel (N = 1: the pixel value is its centre ray's hit
  // under the flat model), compared with a 50 m brute-force march. Grazing
  // rays that clip the terrain by less than 100 m may go either way.
  const CameraModel camera = IdealCamera();
  MoonRenderOptions options = FlatOptions();
  options.shape = MoonShapeModel::kLolaDem;
  options.cast_shadows = false;
  options.boundary_samples_per_axis = 1;
  const MoonRenderer renderer(camera, Radiometry(), options, Dem());
  for (double range_km : {44426.0, 71609.0}) {
    MoonScene scene = FullMoonAt(camera, 400.0, 560.0, range_km);
    scene.cam_from_body =
        Eigen::AngleAxisd(0.7 + range_km * 1e-5,
                          Eigen::Vector3d(1, 2, 3).normalized())
            .toRotationMatrix();
    cv::Mat image;
    const auto summary = renderer.Render(scene, &image);
    ASSERT_EQ(summary.status, MoonRenderStatus::kOk);
    const double full = summary.max_electrons;
    const Eigen::Matrix3d body_from_cam = scene.cam_from_body.transpose();
    const Eigen::Vector3d o = -(body_from_cam * scene.moon_in_cam_km);
    const Eigen::Vector3d& c = scene.moon_in_cam_km;
    int rays = 0, hits = 0, disagree = 0, marginal = 0;
    for (int v = 0; v < 1024; ++v) {
      for (int u = 0; u < 1024; ++u) {
        const Eigen::Vector3d ray = *camera.PixelToRay(Eigen::Vector2d(u, v));
        const double r_ca = (c - ray.dot(c) * ray).norm();
        if (std::abs(r_ca - 1738.0) > 9.0) continue;  // off the limb band
        const double clearance =
            BruteForceClearance(*Dem(), o, body_from_cam * ray);
        const bool brute_hit = clearance <= 0.0;
        const double value = image.at<double>(v, u) / full;
        ASSERT_TRUE(value == 0.0 || std::abs(value - 1.0) < 1e-9) << value;
        const bool rendered_hit = value > 0.5;
        ++rays;
        hits += brute_hit;
        if (rendered_hit != brute_hit) {
          ++disagree;
          EXPECT_LT(std::abs(clearance), 0.1)
              << "pixel (" << u << ", " << v << ") clearance " << clearance;
        }
        marginal += std::abs(clearance) < 0.1;
      }
    }
    std::printf(
        "DEM silhouette at %.0f km: %d limb rays, %d hits, %d "
        "disagree (%d within 100 m of grazing)\n",
        range_km,
        rays,
        hits,
        disagree,
        marginal);
    ASSERT_GT(rays, 250);
    EXPECT_GT(hits, rays / 5);
    EXPECT_LT(hits, rays * 4 / 5);
    EXPECT_LE(disagree, std::max(2, rays / 200));
  }
}

// --- Sub-post roughness ------------------------------------------------------

TEST(MoonRendererRoughness, MarchNeverMissesTheRoughSurface) {
  // Grazing rays at clearances spread over the roughness bound A around the
  // DEM (some pass above the DEM's bounding sphere and can only meet the
  // roughness), marched by the renderer and by a 10 m brute-force search of
  // the same surface R_dem + r: every ray that dips more than 5 m below it
  // is a hit, every ray that stays 5 m clear a miss, and a hit lies on the
  // surface (5 m) at the first crossing. A field 4x rougher than the
  // default makes misses of bumps and of the widened bounds likely if the
  // march lacked them.
  const CameraModel camera = IdealCamera();
  MoonRenderOptions options = FlatOptions();
  options.shape = MoonShapeModel::kLolaDem;
  options.roughness.enabled = true;
  options.roughness.rms_height_m = 300.0;
  const MoonRenderer renderer(camera, Radiometry(), options, Dem());
  const SubPostRoughness field(options.roughness);
  const double a_km = field.BoundKm();
  EXPECT_DOUBLE_EQ(renderer.BoundingRadiusKm(), Dem()->MaxRadiusKm() + a_km);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int hits = 0, misses = 0, marginal = 0, above_dem = 0;
  for (int k = 0; k < 240; ++k) {
    Eigen::Vector3d u(uni(rng) - 0.5, uni(rng) - 0.5, uni(rng) - 0.5);
    u.normalize();
    Eigen::Vector3d t(uni(rng) - 0.5, uni(rng) - 0.5, uni(rng) - 0.5);
    t = (t - t.dot(u) * u).normalized();
    // Every 8th ray grazes just above the DEM's highest point's radius.
    const double r_dem = Dem()->RadiusKmAt(u);
    const double r_target = k % 8 == 0 ? Dem()->MaxRadiusKm() + a_km * uni(rng)
                                       : r_dem + a_km * (2.0 * uni(rng) - 1.2);
    const Eigen::Vector3d o = r_target * u - 60000.0 * t;
    double t_hit = 0.0;
    const bool hit = renderer.IntersectBody(o, t, &t_hit);
    // Brute force through the shell R <= R_max + A.
    const double rb = renderer.BoundingRadiusKm();
    const double b = -o.dot(t);
    const double half =
        std::sqrt(std::max(0.0, rb * rb - (o + b * t).squaredNorm()));
    double lowest = 1e300, first_crossing = -1.0;
    for (double s = b - half; s <= b + half; s += 0.01) {
      const Eigen::Vector3d p = o + s * t;
      const double h = p.norm() - renderer.SurfaceRadiusKm(p);
      lowest = std::min(lowest, h);
      if (h < 0.0 && first_crossing < 0.0) first_crossing = s;
      if (lowest < -0.2) break;
    }
    above_dem += r_target > Dem()->MaxRadiusKm();
    if (std::abs(lowest) < 0.005) {
      ++marginal;
      continue;
    }
    EXPECT_EQ(hit, lowest < 0.0)
        << "ray " << k << ": brute-force clearance " << lowest << " km";
    if (hit && lowest < 0.0) {
      ++hits;
      const Eigen::Vector3d p = o + t_hit * t;
      EXPECT_LT(std::abs(p.norm() - renderer.SurfaceRadiusKm(p)), 0.0051);
      EXPECT_GT(t_hit, first_crossing - 0.5) << "ray " << k;
    } else if (!hit) {
      ++misses;
    }
  }
  std::printf("rough march: %d hits, %d misses, %d marginal, %d above R_dem\n",
              hits,
              misses,
              marginal,
              above_dem);
  EXPECT_GT(hits, 40);
  EXPECT_GT(misses, 40);
}

TEST(MoonRendererRoughness, OffIsBitIdenticalAndOnChangesTheLimb) {
  const CameraModel camera = IdealCamera();
  MoonRenderOptions options = FlatOptions();
  options.shape = MoonShapeModel::kLolaDem;
  options.photometry.model = ReflectanceModel::kLunarLambert;
  const MoonScene scene = FullMoonAt(camera, 480.0, 530.0, 44426.0);
  cv::Mat plain, off, on;
  MoonRenderer(camera, Radiometry(), options, Dem()).Render(scene, &plain);
  MoonRenderOptions disabled = options;
  disabled.roughness.rms_height_m = 500.0;  // ignored while disabled
  disabled.roughness.seed = 99;
  MoonRenderer(camera, Radiometry(), disabled, Dem()).Render(scene, &off);
  EXPECT_EQ(cv::norm(plain, off, cv::NORM_INF), 0.0);
  MoonRenderOptions enabled = options;
  enabled.roughness.enabled = true;
  const MoonRenderer rough(camera, Radiometry(), enabled, Dem());
  rough.Render(scene, &on);
  EXPECT_GT(cv::norm(plain, on, cv::NORM_INF), 0.0);
  // The whole flux changes by little: the roughness is zero-mean.
  EXPECT_NEAR(cv::sum(on)[0] / cv::sum(plain)[0], 1.0, 0.01);
  // Roughness needs the DEM.
  MoonRenderOptions sphere = enabled;
  sphere.shape = MoonShapeModel::kSphere;
  EXPECT_THROW(sphere.Check(), Error);
}

TEST(MoonRendererRoughness, RowCacheLeavesTheImageBitIdentical) {
  // The per-row cache of lattice gradients against hashing every cell (the
  // renderer before the cache), Hapke and shadows on, two random frames.
  const CameraModel camera = DistortedCamera();
  MoonRenderOptions options;
  options.shape = MoonShapeModel::kLolaDem;
  options.photometry.model = ReflectanceModel::kHapke;
  options.roughness.enabled = true;
  MoonRenderOptions uncached = options;
  uncached.roughness_cache = false;
  const MoonRenderer with(camera, Radiometry(), options, Dem());
  const MoonRenderer without(camera, Radiometry(), uncached, Dem());
  std::mt19937_64 rng(21);
  for (int k = 0; k < 2; ++k) {
    const MoonScene scene = RandomScene(camera, &rng);
    cv::Mat a, b;
    const MoonRenderSummary sa = with.Render(scene, &a);
    const MoonRenderSummary sb = without.Render(scene, &b);
    ASSERT_EQ(sa.status, MoonRenderStatus::kOk);
    EXPECT_GT(sa.total_electrons, 0.0);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
    EXPECT_EQ(sa.dem_lookups, sb.dem_lookups);
    EXPECT_EQ(sa.samples, sb.samples);
  }
}

TEST(MoonRendererDem, TerrainRaisesTheLimbByKilometres) {
  // The DEM's silhouette is the envelope of the highest terrain along each
  // grazing line of sight (a chord of +-190 km through the shell), so its
  // equivalent-area radius lies above the reference sphere's, by a few km,
  // and inside the shell [R_min, R_max].
  const CameraModel camera = IdealCamera();
  MoonRenderOptions options = FlatOptions();
  options.shape = MoonShapeModel::kLolaDem;
  options.cast_shadows = false;
  const MoonRenderer renderer(camera, Radiometry(), options, Dem());
  const MoonScene scene = FullMoonAt(camera, 511.5, 511.5, 44426.0);
  cv::Mat image;
  const auto summary = renderer.Render(scene, &image);
  ASSERT_EQ(summary.status, MoonRenderStatus::kOk);
  const double full = summary.max_electrons;
  const double area_px = cv::sum(image)[0] / full;
  // Equivalent radius at the Moon: the disk of area_px pixels subtends
  // tan(theta) = sqrt(area / pi) / f, and R = d sin(theta).
  const double theta = std::atan(std::sqrt(area_px / M_PI) / camera.fx_px);
  const double radius_km = 44426.0 * std::sin(theta);
  std::printf("DEM limb equivalent radius %.3f km\n", radius_km);
  EXPECT_GT(radius_km, kR);
  EXPECT_LT(radius_km, kR + 5.0);
  EXPECT_LT(radius_km, Dem()->MaxRadiusKm());
}

TEST(MoonRendererDem, ShadingAndShadowsAreConsistentWithTheSphere) {
  const CameraModel camera = DistortedCamera();
  std::mt19937_64 rng(5);
  MoonRenderOptions sphere_options;  // lunar-Lambert
  MoonRenderOptions dem_options;
  dem_options.shape = MoonShapeModel::kLolaDem;
  MoonRenderOptions no_shadow = dem_options;
  no_shadow.cast_shadows = false;
  const MoonRenderer sphere(camera, Radiometry(), sphere_options);
  const MoonRenderer dem(camera, Radiometry(), dem_options, Dem());
  const MoonRenderer dem_lit(camera, Radiometry(), no_shadow, Dem());
  for (int k = 0; k < 3; ++k) {
    const MoonScene scene = RandomScene(camera, &rng);
    cv::Mat a, b, c;
    const auto sa = sphere.Render(scene, &a);
    const auto sb = dem.Render(scene, &b);
    const auto sc = dem_lit.Render(scene, &c);
    ASSERT_EQ(sb.status, MoonRenderStatus::kOk);
    // Rough terrain scatters the light differently pixel by pixel but
    // reflects about the same total.
    EXPECT_NEAR(sb.total_electrons / sa.total_electrons, 1.0, 0.1);
    // Shadows only remove light, and a few percent of it at these phases.
    EXPECT_LT(sb.total_electrons, sc.total_electrons);
    EXPECT_GT(sb.total_electrons, 0.9 * sc.total_electrons);
    std::printf("phase %.1f deg: DEM/sphere %.4f, shadowed/unshadowed %.4f\n",
                sb.phase_deg,
                sb.total_electrons / sa.total_electrons,
                sb.total_electrons / sc.total_electrons);
  }
}

// Speed over frames like the reference set (DEM, lunar-Lambert, shadows,
// distorted camera, one thread).
double MillisecondsPerFrame(int frames,
                            MoonShapeModel shape,
                            int64_t* samples,
                            int64_t* lookups = nullptr) {
  const CameraModel camera = DistortedCamera();
  MoonRenderOptions options;
  options.shape = shape;
  const MoonRenderer renderer(camera, Radiometry(), options, Dem());
  std::mt19937_64 rng(2024);
  cv::Mat image;
  double total_ms = 0.0;
  *samples = 0;
  for (int k = 0; k < frames; ++k) {
    const MoonScene scene = RandomScene(camera, &rng);
    const auto summary = renderer.Render(scene, &image);
    EXPECT_EQ(summary.status, MoonRenderStatus::kOk);
    total_ms += summary.cpu_ms;
    *samples += summary.samples;
    if (lookups) *lookups += summary.dem_lookups;
  }
  return total_ms / frames;
}

TEST(MoonRendererDem, WorkPerFrameIsBounded) {
  // The machine-independent measure of the work (DEM lookups per frame,
  // deterministic for the seeded frames) guards the ray marcher's
  // efficiency; the CPU time is only printed: tests never assert on time
  // (bench/render_bench.cc measures it for docs/performance.md).
  int64_t samples = 0, lookups = 0;
  const double dem_ms =
      MillisecondsPerFrame(24, MoonShapeModel::kLolaDem, &samples, &lookups);
  std::printf("DEM: %.1f ms/frame, %.0f rays/frame, %.0f DEM lookups/frame\n",
              dem_ms,
              samples / 24.0,
              lookups / 24.0);
  int64_t sphere_samples = 0;
  const double sphere_ms =
      MillisecondsPerFrame(24, MoonShapeModel::kSphere, &sphere_samples);
  std::printf("sphere: %.1f ms/frame, %.0f rays/frame\n",
              sphere_ms,
              sphere_samples / 24.0);
  EXPECT_LT(lookups / 24.0, 1.0e6);
  EXPECT_LT(samples / 24.0, 1.5e5);
}

// The whole 865-frame set (run with --gtest_also_run_disabled_tests).
TEST(MoonRendererDem, DISABLED_FullSetTiming) {
  int64_t samples = 0;
  const auto start = std::chrono::steady_clock::now();
  const double ms =
      MillisecondsPerFrame(865, MoonShapeModel::kLolaDem, &samples);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf("865 DEM frames: %.1f ms/frame, %.1f s wall, %.0f rays/frame\n",
              ms,
              wall_s,
              samples / 865.0);
}

}  // namespace
}  // namespace limbnav
