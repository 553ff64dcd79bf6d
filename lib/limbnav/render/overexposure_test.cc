#include "limbnav/render/overexposure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "limbnav/util/error.h"

namespace limbnav {
namespace {

constexpr double kFullWell = 80000.0;

CameraModel Aastr() {
  CameraModel camera = CameraModel::FromFov(1024, 1024, 20.0 * M_PI / 180.0);
  camera.k1 = -0.12;
  camera.k2 = 0.05;
  camera.k3 = -0.02;
  return camera;
}

SensorOptions NoiseFree() {
  SensorOptions options;
  options.prnu_rms = 0.0;
  options.dark_current_e_s = 0.0;
  options.dsnu_rms = 0.0;
  options.read_noise_e = 0.0;
  options.shot_noise = false;
  options.full_well_e = kFullWell;
  return options;
}

// Only one optical effect on.
OverexposureOptions Only(const std::string& effect) {
  OverexposureOptions o;
  if (effect != "halo") o.halo_fraction = 0.0;
  if (effect != "ghost") o.ghost_fraction = 0.0;
  if (effect != "stray") o.stray_fraction = 0.0;
  return o;
}

TEST(OverexposureOptions, DefaultsAreValidAndCheckNamesTheField) {
  EXPECT_NO_THROW(OverexposureOptions().Check());
  const std::vector<
      std::pair<std::function<void(OverexposureOptions*)>, std::string>>
      cases = {
          {[](OverexposureOptions* o) { o->exposure_s = 0.5; }, "exposure_s"},
          {[](OverexposureOptions* o) { o->halo_fraction = -0.1; },
           "halo_fraction"},
          {[](OverexposureOptions* o) { o->halo_core_px = 0; }, "halo_core_px"},
          {[](OverexposureOptions* o) { o->halo_exponent = 1.0; },
           "halo_exponent"},
          {[](OverexposureOptions* o) { o->halo_downsample = 0; },
           "halo_downsample"},
          {[](OverexposureOptions* o) { o->ghost_fraction = 0.5; },
           "ghost_fraction"},
          {[](OverexposureOptions* o) { o->ghost_blur_sigma_px = 0; },
           "ghost_blur_sigma_px"},
          {[](OverexposureOptions* o) { o->ghost_magnification = 3; },
           "ghost_magnification"},
          {[](OverexposureOptions* o) { o->stray_fraction = -1; },
           "stray_fraction"},
          {[](OverexposureOptions* o) { o->stray_gradient = 1.0; },
           "stray_gradient"},
          {[](OverexposureOptions* o) { o->anti_blooming_efficiency = 1.5; },
           "anti_blooming_efficiency"},
      };
  for (const auto& [mutate, field] : cases) {
    OverexposureOptions options;
    mutate(&options);
    try {
      options.Check();
      ADD_FAILURE() << "no error for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos)
          << e.what();
    }
  }
}

TEST(Blooming, SinglePixelSpillsHalfUpHalfDown) {
  // One pixel at 11 full wells in an empty column, no drain: the 10 full
  // wells of excess fill 5 pixels above and 5 below.
  cv::Mat charge = cv::Mat::zeros(100, 20, CV_64F);
  charge.at<double>(50, 7) = 11.0 * kFullWell;
  const BloomingSummary s = ApplyBlooming(kFullWell, 0.0, &charge);
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 20; ++c) {
      const double expected = (c == 7 && r >= 45 && r <= 55) ? kFullWell : 0.0;
      ASSERT_NEAR(charge.at<double>(r, c), expected, 1e-6) << r << ", " << c;
    }
  }
  EXPECT_EQ(s.saturated_pixels, 11);
  EXPECT_NEAR(s.excess_e, 10.0 * kFullWell, 1e-6);
  EXPECT_EQ(s.lost_e, 0.0);
  EXPECT_EQ(s.drained_e, 0.0);
}

TEST(Blooming, ConservesChargeUpToTheDrainAndTheEdges) {
  for (const double efficiency : {0.0, 0.5, 0.9999, 1.0}) {
    cv::Mat charge(200, 150, CV_64F);
    Rng rng(5);
    for (int r = 0; r < 200; ++r) {
      for (int c = 0; c < 150; ++c) {
        charge.at<double>(r, c) = 0.3 * kFullWell * Uniform01(&rng);
      }
    }
    // A saturated disk and a column hot enough to spill off the array.
    cv::circle(
        charge, cv::Point(75, 100), 25, cv::Scalar(40.0 * kFullWell), -1);
    charge.at<double>(3, 140) = 400.0 * kFullWell;
    const cv::Mat before = charge.clone();
    double excess = 0.0;
    for (int r = 0; r < 200; ++r) {
      for (int c = 0; c < 150; ++c) {
        excess += std::max(0.0, before.at<double>(r, c) - kFullWell);
      }
    }
    const BloomingSummary s = ApplyBlooming(kFullWell, efficiency, &charge);
    const double in = cv::sum(before)[0], out = cv::sum(charge)[0];
    EXPECT_NEAR(s.excess_e, excess, 1e-9 * excess);
    EXPECT_NEAR(s.drained_e, efficiency * excess, 1e-9 * excess);
    EXPECT_NEAR(in, out + s.drained_e + s.lost_e, 1e-12 * in) << efficiency;
    EXPECT_NEAR(s.spilled_e, (1.0 - efficiency) * excess, 1e-9 * excess);
    double max_charge = 0.0;
    cv::minMaxLoc(charge, nullptr, &max_charge);
    EXPECT_LE(max_charge, kFullWell);
    if (efficiency < 0.6) {
      EXPECT_GT(s.lost_e, 0.0);  // the hot column runs off its end
    }
    if (efficiency == 1.0) {
      cv::Mat clipped = cv::min(before, kFullWell);
      EXPECT_EQ(cv::norm(clipped, charge, cv::NORM_INF), 0.0);
    }
    // Columns without a saturated pixel are untouched.
    EXPECT_EQ(cv::norm(before.col(10), charge.col(10), cv::NORM_INF), 0.0);
  }
}

// Equivalent radius sqrt(area / pi) of the saturated pixels of a uniform disk
// of `level` full wells and radius radius_px through the whole chain.
double SaturatedRadius(double level, double radius_px) {
  const CameraModel camera = Aastr();
  const SensorModel sensor(NoiseFree(), 1024, 1024, 1);
  const OverexposureModel model(OverexposureOptions(), camera);
  cv::Mat optical = cv::Mat::zeros(1024, 1024, CV_64F);
  cv::circle(optical,
             cv::Point(500, 530),
             static_cast<int>(radius_px),
             cv::Scalar(level * kFullWell),
             -1,
             cv::LINE_8);
  sensor.ConvolvePsf(&optical);
  const cv::Mat dn = model.Expose(sensor, optical, 1);
  // Saturation reads FW / gain + bias = 4100 -> the ADC's 4095.
  cv::Mat saturated;
  cv::compare(dn, sensor.options().MaxDn(), saturated, cv::CMP_GE);
  return std::sqrt(cv::countNonZero(saturated) / M_PI);
}

TEST(Overexposure, SaturatedDiskGrowsWithTheSignal) {
  const double radius = 60.0;
  // The rasterised disk's own equivalent radius.
  cv::Mat disk = cv::Mat::zeros(1024, 1024, CV_8U);
  cv::circle(disk, cv::Point(500, 530), 60, cv::Scalar(255), -1, cv::LINE_8);
  const double r_disk = std::sqrt(cv::countNonZero(disk) / M_PI);
  const double r_low = SaturatedRadius(5.0, radius);
  const double r_high = SaturatedRadius(500.0, radius);
  std::printf(
      "[ figures ] disk r_eq %.2f px; saturated r_eq at 5 FW %.2f px, "
      "at 500 FW %.2f px\n",
      r_disk,
      r_low,
      r_high);
  // A Gaussian PSF alone saturates out to where the edge profile
  // level * Phi(-d / sigma) = 1, d = 0.84 sigma at 5 full wells.
  EXPECT_GT(r_low, r_disk + 0.5);
  EXPECT_GT(r_high, r_low + 2.0);
  // At a fixed level a larger disk (a closer Moon) spreads more: the halo
  // and blooming add up the flux.
  const double excess_small = SaturatedRadius(500.0, 30.0) - 30.0;
  const double excess_large = SaturatedRadius(500.0, 90.0) - 90.0;
  EXPECT_GT(excess_large, excess_small + 1.0);
}

TEST(Overexposure, HaloFollowsTheMoffatProfile) {
  const CameraModel camera = Aastr();
  const OverexposureOptions options = Only("halo");
  const OverexposureModel model(options, camera);
  cv::Mat image = cv::Mat::zeros(1024, 1024, CV_64F);
  const double total = 1e12;
  image.at<double>(512, 512) = total;
  OverexposureSummary summary;
  model.ApplyOptics(&image, &summary);
  // Energy kept, except the halo wing leaving the detector: the fraction of
  // a (1 + r^2/r0^2)^-3/2 profile beyond r is r0 / sqrt(r0^2 + r^2), about
  // 6/512 of the halo at the detector edge.
  const double out = cv::sum(image)[0];
  EXPECT_LT(out, total);
  EXPECT_GT(out, total * (1.0 - options.halo_fraction * 6.0 / 400.0));
  // The wing away from the core: f * total * h(d) / (2 pi r0^2), the
  // normalisation of the profile over the plane (pi r0^2 / (beta - 1)).
  const double r0 = options.halo_core_px;
  for (const double d : {30.0, 60.0, 120.0, 240.0}) {
    const double expected = options.halo_fraction * total *
                            std::pow(1.0 + d * d / (r0 * r0), -1.5) /
                            (2.0 * M_PI * r0 * r0);
    const double measured = image.at<double>(512, 512 + static_cast<int>(d));
    EXPECT_NEAR(measured, expected, 0.05 * expected) << "d = " << d;
    const double measured_v = image.at<double>(512 - static_cast<int>(d), 512);
    EXPECT_NEAR(measured_v, expected, 0.05 * expected) << "d = " << d;
  }
}

TEST(Overexposure, GhostIsReflectedAboutThePrincipalPoint) {
  CameraModel camera = Aastr();
  camera.cx_px = 520.0;
  camera.cy_px = 505.0;
  for (const double magnification : {1.0, 1.2}) {
    OverexposureOptions options = Only("ghost");
    options.ghost_magnification = magnification;
    const OverexposureModel model(options, camera);
    cv::Mat image = cv::Mat::zeros(1024, 1024, CV_64F);
    cv::circle(image, cv::Point(300, 200), 20, cv::Scalar(1e6), -1);
    const cv::Mat direct = image.clone();
    OverexposureSummary summary;
    model.ApplyOptics(&image, &summary);
    // The ghost is what is left after removing the (attenuated) direct
    // image; its centroid is c - m (p - c).
    const cv::Mat ghost = image - direct * (1.0 - options.ghost_fraction);
    const cv::Moments mo = cv::moments(ghost);
    const double source_u = 300.0, source_v = 200.0;
    EXPECT_NEAR(mo.m10 / mo.m00,
                camera.cx_px - magnification * (source_u - camera.cx_px),
                0.5);
    EXPECT_NEAR(mo.m01 / mo.m00,
                camera.cy_px - magnification * (source_v - camera.cy_px),
                0.5);
    EXPECT_NEAR(mo.m00,
                options.ghost_fraction * cv::sum(direct)[0],
                0.01 * options.ghost_fraction * cv::sum(direct)[0]);
    EXPECT_NEAR(summary.ghost_e, mo.m00, 1e-6 * mo.m00);
    // Total energy conserved (the ghost lies inside the detector).
    EXPECT_NEAR(
        cv::sum(image)[0], cv::sum(direct)[0], 1e-3 * cv::sum(direct)[0]);
  }
}

TEST(Overexposure, StrayLightIsProportionalToFluxAndBrighterTowardTheMoon) {
  const CameraModel camera = Aastr();
  const OverexposureOptions options = Only("stray");
  const OverexposureModel model(options, camera);
  for (const double level : {1e5, 1e7}) {
    cv::Mat image = cv::Mat::zeros(1024, 1024, CV_64F);
    cv::circle(image, cv::Point(850, 300), 50, cv::Scalar(level), -1);
    const double total = cv::sum(image)[0];
    model.ApplyOptics(&image, nullptr);
    // Mean added background = stray_fraction * total / N (checked far from
    // the disk at the mirror points, whose gradient terms cancel).
    const double base = options.stray_fraction * total / (1024.0 * 1024.0);
    const double near_moon = image.at<double>(900, 100);  // toward: v smaller
    const double mirror = image.at<double>(123, 923);     // mirror about c
    EXPECT_NEAR(0.5 * (image.at<double>(100, 100) + image.at<double>(923, 923)),
                base,
                1e-9 * base);
    // Brighter on the Moon's side (+u, -v from the centre).
    EXPECT_GT(image.at<double>(100, 1000), image.at<double>(923, 23));
    EXPECT_GT(mirror, near_moon);
    // Total energy conserved.
    EXPECT_NEAR(cv::sum(image)[0], total, 1e-9 * total);
  }
}

TEST(Overexposure, NominalExposurePutsThePeakAt80PercentOfFullWell) {
  const SensorOptions sensor_options = NoiseFree();
  const SensorModel sensor(sensor_options, 512, 512, 1);
  cv::Mat reference = cv::Mat::zeros(512, 512, CV_64F);
  cv::circle(reference, cv::Point(256, 256), 80, cv::Scalar(3e6), -1);
  cv::circle(reference, cv::Point(256, 256), 20, cv::Scalar(1.2e7), -1);
  sensor.ConvolvePsf(&reference);
  const double t_ref = 0.010;
  const double t = NominalExposureS(reference, t_ref, sensor_options, 0.8);
  double peak = 0.0;
  cv::minMaxLoc(reference, nullptr, &peak);
  EXPECT_NEAR(t, t_ref * 0.8 * kFullWell / peak, 1e-15);
  // At t nothing saturates; 30% longer, the brightest pixels do.
  const cv::Mat at_t = sensor.Expose(reference * (t / t_ref), t, 1);
  const cv::Mat longer = sensor.Expose(reference * (1.3 * t / t_ref), t, 1);
  const int saturation_dn = sensor_options.MaxDn();
  cv::Mat mask;
  cv::compare(at_t, saturation_dn, mask, cv::CMP_GE);
  EXPECT_EQ(cv::countNonZero(mask), 0);
  cv::compare(longer, saturation_dn, mask, cv::CMP_GE);
  EXPECT_GT(cv::countNonZero(mask), 0);

  // From radiance: full Moon, 750 W m^-2 x 0.12 / pi, by hand.
  const Radiometry radiometry;
  const CameraModel camera = Aastr();
  const double radiance = 750.0 * 0.12 / M_PI;
  const double h = 6.62607015e-34, c = 299792458.0;
  const double e_per_s = radiance * M_PI / 4.0 * 0.02 * 0.02 * 0.7 * 0.5 *
                         650e-9 / (h * c) / (camera.fx_px * camera.fy_px);
  const double t_moon = NominalExposureFromRadianceS(
      radiance, radiometry, camera, sensor_options, 0.8);
  EXPECT_NEAR(t_moon, 0.8 * kFullWell / e_per_s, 1e-9 * t_moon);
  std::printf(
      "[ figures ] full Moon: %.4g e-/px at 10 ms = %.1f full wells, "
      "at 200 ms = %.0f; nominal exposure %.1f us\n",
      e_per_s * 0.010,
      e_per_s * 0.010 / kFullWell,
      e_per_s * 0.200 / kFullWell,
      t_moon * 1e6);
}

}  // namespace
}  // namespace limbnav
