#include "limbnav/batch/limb_point_cost.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "limbnav/batch/batch.h"
#include "limbnav/batch/synthetic.h"

namespace limbnav {
namespace {

constexpr double kArcsec = M_PI / 180.0 / 3600.0;

// The blocks of LimbPointPositionResidual at frame k of a synthetic arc,
// with tangential distortion and attitude error switched on so that every
// derivative is exercised.
struct PositionBlocks {
  std::array<double, kIntrinsicsSize> intrinsics;
  double q[4];
  double r[3];
  double dtheta[3];
  double bias = 0.03;
  std::vector<double*> Pointers() {
    return {intrinsics.data(), q, r, dtheta, &bias};
  }
};

class LimbPointCostTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SyntheticArcOptions o;
    o.frames = 2;
    o.points_per_frame = 12;
    o.noise_px = 0.3;
    mounting_ = Eigen::Quaterniond(
        Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
    arc_ = MakeSyntheticArc(o, SyntheticDistortedCamera(), mounting_);
  }

  PositionBlocks Blocks(const Eigen::Vector3d& dtheta) const {
    PositionBlocks b;
    b.intrinsics = ToIntrinsics(arc_.camera);
    b.intrinsics[kIntrinsicP1] = 2e-3;
    b.intrinsics[kIntrinsicP2] = -1.5e-3;
    b.q[0] = mounting_.x();
    b.q[1] = mounting_.y();
    b.q[2] = mounting_.z();
    b.q[3] = mounting_.w();
    for (int i = 0; i < 3; ++i) {
      b.r[i] = arc_.states[1][i] + 3.0 * (i + 1);  // km off the truth
      b.dtheta[i] = dtheta[i];
    }
    return b;
  }

  LimbPointObservation Observation(int i, double skew_px) const {
    LimbPointObservation obs;
    obs.uv_px = arc_.frames[1].points_uv_px[i];
    obs.sigma_px = 0.2;
    obs.skew_px = skew_px;
    obs.known_offset_px = 0.05;
    obs.body_from_eclip = BodyFromEclip(arc_.frames[1].body_from_j2000);
    obs.moon_eclip_km =
        ComputeDynamicsEnvironment(arc_.frames[1].tdb_s).moon_km;
    return obs;
  }

  Eigen::Quaterniond mounting_;
  SyntheticArc arc_;
};

const int kSizes[5] = {kIntrinsicsSize, 4, 3, 3, 1};

// Central-difference steps per block: px / unitless, quaternion, km, rad,
// px.
double Step(int block, int entry) {
  switch (block) {
    case 0:
      return entry < kIntrinsicK1 ? 1e-3 : 1e-6;
    case 1:
      return 1e-7;
    case 2:
      return 1e-2;
    case 3:
      return 1e-8;
    default:
      return 1e-4;
  }
}

TEST_F(LimbPointCostTest, JacobiansMatchCentralDifferencesAndAutodiff) {
  int checked = 0;
  // dtheta zero (Ceres' first-order rotation) and of arcseconds
  // (Rodrigues); with and without skew.
  const std::vector<Eigen::Vector3d> dthetas = {
      Eigen::Vector3d::Zero(), Eigen::Vector3d(3.0, -7.0, 5.0) * kArcsec};
  for (const Eigen::Vector3d& dtheta : dthetas) {
    for (double skew_px : {0.0, 0.7}) {
      for (int i = 0; i < 12; ++i) {
        const LimbPointObservation obs = Observation(i, skew_px);
        const LimbPointPositionCost analytic(obs);
        std::unique_ptr<ceres::CostFunction> autodiff(
            LimbPointPositionResidual::Create(obs));
        PositionBlocks b = Blocks(dtheta);
        std::vector<double*> p = b.Pointers();
        std::vector<std::vector<double>> J(5), J_auto(5);
        double* j[5];
        double* j_auto[5];
        for (int k = 0; k < 5; ++k) {
          J[k].assign(kSizes[k], 0.0);
          J_auto[k].assign(kSizes[k], 0.0);
          j[k] = J[k].data();
          j_auto[k] = J_auto[k].data();
        }
        double res = 0.0, res_auto = 0.0, res_only = 0.0;
        ASSERT_TRUE(analytic.Evaluate(p.data(), &res, j));
        ASSERT_TRUE(autodiff->Evaluate(p.data(), &res_auto, j_auto));
        ASSERT_TRUE(analytic.Evaluate(p.data(), &res_only, nullptr));
        EXPECT_NEAR(res, res_auto, 1e-12 * (1.0 + std::abs(res_auto)));
        EXPECT_NEAR(res, res_only, 1e-13 * (1.0 + std::abs(res)));

        // The functor (templated code, plain doubles) differenced.
        const LimbPointPositionResidual functor(obs);
        for (int k = 0; k < 5; ++k) {
          for (int e = 0; e < kSizes[k]; ++e) {
            const double h = Step(k, e);
            auto evaluate = [&](double delta) {
              PositionBlocks x = b;
              x.Pointers()[k][e] += delta;
              std::vector<double*> xp = x.Pointers();
              double r = 0.0;
              EXPECT_TRUE(functor(xp[0], xp[1], xp[2], xp[3], xp[4], &r));
              return r;
            };
            const double numeric = (evaluate(h) - evaluate(-h)) / (2.0 * h);
            EXPECT_NEAR(J[k][e], numeric, 1e-6 * (1.0 + std::abs(numeric)))
                << "block " << k << " entry " << e << " point " << i;
            EXPECT_NEAR(
                J[k][e], J_auto[k][e], 1e-9 * (1.0 + std::abs(J_auto[k][e])))
                << "block " << k << " entry " << e << " point " << i;
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 2 * 2 * 12 * 20);
}

TEST_F(LimbPointCostTest, BehindTheCameraIsRefusedAsByTheFunctor) {
  const LimbPointObservation obs = Observation(0, 0.0);
  PositionBlocks b = Blocks(Eigen::Vector3d::Zero());
  // The spacecraft moved to the far side of the Moon's centre along the
  // line of sight: the Moon's centre behind the camera.
  const Eigen::Vector3d moon = obs.moon_eclip_km;
  for (int i = 0; i < 3; ++i) b.r[i] = 2.0 * moon[i] - b.r[i];
  std::vector<double*> p = b.Pointers();
  double res = 0.0, res_functor = 0.0;
  const LimbPointPositionResidual functor(obs);
  EXPECT_FALSE(functor(p[0], p[1], p[2], p[3], p[4], &res_functor));
  const LimbPointPositionCost analytic(obs);
  EXPECT_FALSE(analytic.Evaluate(p.data(), &res, nullptr));
}

}  // namespace
}  // namespace limbnav
