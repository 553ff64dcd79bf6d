// Fault injection into the batch estimator and calibration (issue 14 item
// 4, with issue 12's robust loss; the table of cases is
// docs/reliability.md, "Fault injection").
//
// The arc: the batch's synthetic arc (batch/synthetic.h: DOP853 truth,
// limb points projected with the true CameraModel, 0.1 px noise across the
// limb, a -0.05 px limb-radius bias, 6 arcsec of white attitude knowledge
// error), calibrated from the reference study's Table 1 pre-flight errors
// with their priors (as batch_test's NormalisedErrorsOverSeedsHaveUnitSpread,
// distortion held at its value). Faults are put into what the batch sees:
// limb points 50 sigma off, one frame's whole limb 50 sigma off (a limb
// found on a star or the Earth), a 1 deg attitude knowledge spike on one
// frame, frames dropped at random and in a 6-hour block.
//
// Expected for the outliers, stated before running: with the Huber loss
// (BatchOptions::huber_sigma 3, the default) the calibration stays within
// issue 12's goals and 3 sigma of the truth, and the batch counts the
// points it down-weighted (at least every injected one); without the loss
// the faults move it out. Observed: this arc (120 frames, 10 h) determines
// fx to 0.15 px and the radius bias to 1 px only (issue 12's 0.1 px and
// 0.01 px are for the 3-day arc with all its points), so the goals are
// asked of the fault's effect instead: the faulted solution within 0.1 px
// (fx) and 0.5 sigma (both) of the clean one, and within 3 sigma of the
// truth. Huber alone failed that for one frame's whole limb 5 px off (fx
// moved by 0.82 px, 5.6 sigma: bounded influence is not no influence), so
// the batch got a redescending second stage (BatchOptions::reject_sigma,
// Tukey's biweight at 4.685 sigma from the Huber solution); the cases are
// run with it, and with Huber alone and plain least squares to show what
// they do. For dropped frames: converged, the calibration within 3 sigma,
// nothing down-weighted beyond the clean arc's.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "limbnav/batch/batch.h"
#include "limbnav/batch/synthetic.h"
#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

constexpr double kArcsec = M_PI / 180.0 / 3600.0;
constexpr double kNoisePx = 0.1;

Eigen::Quaterniond TrueMounting() {
  return Eigen::Quaterniond(
             Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()))
      .normalized();
}

SyntheticArc Arc() {
  SyntheticArcOptions o;
  o.frames = 120;
  o.points_per_frame = 30;
  o.noise_px = kNoisePx;
  o.attitude_white_arcsec = 6.0;
  o.radius_bias_px = -0.05;
  o.seed = 4242;
  return MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
}

// Table 1's pre-flight errors (1 px focal, 0.5 px centre, 100 arcsec of
// misalignment), distortion exact (held), the radius bias unknown (0).
SensorCalibration Preflight(const SyntheticArc& arc) {
  SensorCalibration c;
  c.source = "manual";
  c.camera = arc.camera;
  c.camera.fx_px += 1.0;
  c.camera.fy_px += 1.0;
  c.camera.cx_px += 0.5;
  c.camera.cy_px -= 0.4;
  const Eigen::Vector3d theta(100 * kArcsec, -80 * kArcsec, 60 * kArcsec);
  c.cam_from_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(theta.norm(), theta.normalized())) *
      arc.cam_from_body;
  c.moon.shape = "sphere";
  c.uncertainty.attitude.white_arcsec = 6.0;
  c.uncertainty.attitude.markov_arcsec = 0.0;
  return c;
}

constexpr double kTukey = 4.685;

BatchOptions Options(double huber_sigma, double reject_sigma) {
  BatchOptions o;
  o.distortion = BatchParameterMode::kFixed;
  o.huber_sigma = huber_sigma;
  o.reject_sigma = reject_sigma;
  return o;
}

struct Outcome {
  BatchResult result;
  double fx_error_px = NAN, fx_sigma_px = NAN;
  double bias_error_px = NAN, bias_sigma_px = NAN;
};

Outcome Solve(const SyntheticArc& arc, const std::vector<BatchFrame>& frames,
              double huber_sigma, double reject_sigma) {
  Outcome out;
  out.result =
      SolveBatch(frames, Preflight(arc), Options(huber_sigma, reject_sigma));
  const BatchResult& r = out.result;
  out.fx_error_px = r.calibration[kIntrinsicFx].estimate - arc.camera.fx_px;
  out.fx_sigma_px = r.calibration[kIntrinsicFx].sigma;
  out.bias_error_px = r.radius_bias_px - arc.radius_bias_px;
  out.bias_sigma_px = r.calibration.back().sigma;
  return out;
}

void Print(const char* what, const Outcome& o) {
  std::printf(
      "%s: converged %d, fx error %+.4f px (sigma %.4f), radius bias error "
      "%+.4f px (sigma %.4f), %d of %d points down-weighted, %d rejected, "
      "weighted rms %.2f\n",
      what, o.result.converged, o.fx_error_px, o.fx_sigma_px, o.bias_error_px,
      o.bias_sigma_px, o.result.n_downweighted, o.result.n_points,
      o.result.n_rejected, o.result.weighted_rms);
}

// Within 3 sigma of the truth.
void ExpectConsistent(const Outcome& o, const char* what) {
  ASSERT_TRUE(o.result.converged) << what << ": " << o.result.message;
  ASSERT_TRUE(o.result.covariance_ok) << what << ": "
                                      << o.result.covariance_message;
  EXPECT_LT(std::abs(o.fx_error_px), 3.0 * o.fx_sigma_px) << what;
  EXPECT_LT(std::abs(o.bias_error_px), 3.0 * o.bias_sigma_px) << what;
}

const Outcome& Clean();

// The fault's effect below the goals (see the header comment) and the
// result consistent with its covariance.
void ExpectWithinGoal(const Outcome& o, const char* what) {
  ExpectConsistent(o, what);
  const Outcome& c = Clean();
  const double dfx = o.fx_error_px - c.fx_error_px;
  const double dbias = o.bias_error_px - c.bias_error_px;
  std::printf("%s: moved fx by %+.4f px (%+.2f sigma), the radius bias by "
              "%+.4f px (%+.2f sigma) from the clean solution\n",
              what, dfx, dfx / c.fx_sigma_px, dbias, dbias / c.bias_sigma_px);
  EXPECT_LT(std::abs(dfx), 0.1) << what;
  EXPECT_LT(std::abs(dfx), 0.5 * c.fx_sigma_px) << what;
  EXPECT_LT(std::abs(dbias), 0.5 * c.bias_sigma_px) << what;
}

// The centre of a frame's points (algebraic circle fit, Kasa 1976:
// u^2 + v^2 = 2 a u + 2 b v + c in least squares), for moving points
// across the limb.
Eigen::Vector2d PointsCentre(const BatchFrame& f) {
  Eigen::MatrixXd A(f.points_uv_px.size(), 3);
  Eigen::VectorXd y(f.points_uv_px.size());
  for (std::size_t i = 0; i < f.points_uv_px.size(); ++i) {
    const Eigen::Vector2d& p = f.points_uv_px[i];
    A.row(i) << 2.0 * p.x(), 2.0 * p.y(), 1.0;
    y(i) = p.squaredNorm();
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(y);
  return s.head<2>();
}

void MoveOutwards(BatchFrame* f, std::size_t i, double px) {
  const Eigen::Vector2d c = PointsCentre(*f);
  f->points_uv_px[i] += px * (f->points_uv_px[i] - c).normalized();
}

const SyntheticArc& TheArc() {
  static const SyntheticArc* arc = new SyntheticArc(Arc());
  return *arc;
}
const Outcome& Clean() {
  static const Outcome* o =
      new Outcome(Solve(TheArc(), TheArc().frames, 3.0, kTukey));
  return *o;
}

TEST(BatchFaultInjection, CleanArcMeetsTheGoal) {
  const Outcome& o = Clean();
  Print("clean", o);
  ExpectConsistent(o, "clean");
  // Gaussian residuals: 0.27% beyond 3 sigma, 0.0003% beyond 4.685.
  EXPECT_LT(o.result.n_downweighted, 0.01 * o.result.n_points);
  EXPECT_LE(o.result.n_rejected, 3);
  const Outcome huber = Solve(TheArc(), TheArc().frames, 3.0, 0.0);
  Print("clean, Huber only", huber);
  ExpectConsistent(huber, "clean, Huber only");
}

// 2% of the points (one in 50, at random) moved 50 sigma (5 px) outwards:
// stars, hot pixels and cosmic rays next to the limb give points outside
// it, so the outliers are one-sided, the worst case for the radius bias.
TEST(BatchFaultInjection, FiftySigmaPointsAreDownWeighted) {
  std::vector<BatchFrame> frames = TheArc().frames;
  Rng rng(99);
  int injected = 0;
  for (BatchFrame& f : frames) {
    for (std::size_t i = 0; i < f.points_uv_px.size(); ++i) {
      if (Uniform01(&rng) < 0.02) {
        MoveOutwards(&f, i, 50.0 * kNoisePx);
        ++injected;
      }
    }
  }
  const Outcome robust = Solve(TheArc(), frames, 3.0, kTukey);
  const Outcome huber = Solve(TheArc(), frames, 3.0, 0.0);
  const Outcome plain = Solve(TheArc(), frames, 0.0, 0.0);
  std::printf("%d points 50 sigma outwards\n", injected);
  Print("outlier points, Huber + Tukey", robust);
  Print("outlier points, Huber only", huber);
  Print("outlier points, no robust loss", plain);
  ExpectWithinGoal(robust, "outlier points");
  EXPECT_GE(robust.result.n_downweighted, injected);
  EXPECT_GE(robust.result.n_rejected, injected);
  EXPECT_LE(robust.result.n_rejected, injected + 3);
  EXPECT_LE(robust.result.n_downweighted,
            injected + Clean().result.n_downweighted + 5);
  // Without the loss the radius bias takes the outliers' mean (0.1 px).
  EXPECT_GT(std::abs(plain.bias_error_px - Clean().bias_error_px),
            0.5 * Clean().bias_sigma_px);
}

// One frame's whole limb 50 sigma (5 px) outwards: a limb found on a
// merged star or the Earth, self-consistent (a circle) but wrong.
TEST(BatchFaultInjection, OneWrongLimbIsDownWeighted) {
  std::vector<BatchFrame> frames = TheArc().frames;
  BatchFrame& f = frames[60];
  const int injected = static_cast<int>(f.points_uv_px.size());
  const Eigen::Vector2d c = PointsCentre(f);
  for (Eigen::Vector2d& p : f.points_uv_px) {
    p += 50.0 * kNoisePx * (p - c).normalized();
  }
  const Outcome robust = Solve(TheArc(), frames, 3.0, kTukey);
  const Outcome huber = Solve(TheArc(), frames, 3.0, 0.0);
  const Outcome plain = Solve(TheArc(), frames, 0.0, 0.0);
  Print("one limb 5 px out, Huber + Tukey", robust);
  Print("one limb 5 px out, Huber only", huber);
  Print("one limb 5 px out, no robust loss", plain);
  ExpectWithinGoal(robust, "one wrong limb");
  EXPECT_GE(robust.result.n_downweighted, injected);
  EXPECT_GE(robust.result.n_rejected, injected);
  // The wrong limb is left where it is, not fitted.
  EXPECT_GT(robust.result.trajectory[60].rms_px, 40.0 * kNoisePx);
  // Huber alone lets the coherent fault move the focal length (observed
  // 0.82 px, 5.6 sigma): the reason for the second stage.
  EXPECT_GT(std::abs(huber.fx_error_px - Clean().fx_error_px), 0.1);
}

// A 1 deg spike of the attitude knowledge of frame 40 (the image is the
// true one): the frame's limb is ~50 px away from where the knowledge puts
// it. Expected: the attitude nuisance (6 arcsec prior) does not take it in
// under the robust loss; the frame's points are down-weighted and the
// calibration keeps its goal.
TEST(BatchFaultInjection, AttitudeSpikeIsDownWeighted) {
  std::vector<BatchFrame> frames = TheArc().frames;
  BatchFrame& f = frames[40];
  f.body_from_j2000 =
      Eigen::Quaterniond(Eigen::AngleAxisd(
          M_PI / 180.0, Eigen::Vector3d(1.0, -0.5, 0.2).normalized())) *
      f.body_from_j2000;
  const Outcome robust = Solve(TheArc(), frames, 3.0, kTukey);
  const Outcome huber = Solve(TheArc(), frames, 3.0, 0.0);
  Print("attitude spike 1 deg, Huber + Tukey", robust);
  Print("attitude spike 1 deg, Huber only", huber);
  std::printf("attitude spike: nuisance of the frame %.0f arcsec (Huber + "
              "Tukey), %.0f arcsec (Huber only)\n",
              robust.result.trajectory[40].dtheta_rad.norm() / kArcsec,
              huber.result.trajectory[40].dtheta_rad.norm() / kArcsec);
  ExpectWithinGoal(robust, "attitude spike");
  EXPECT_GE(robust.result.n_downweighted,
            static_cast<int>(f.points_uv_px.size()));
  EXPECT_GE(robust.result.n_rejected,
            static_cast<int>(f.points_uv_px.size()));
}

// Frames dropped: 30% at random, and a 6-hour block (72 frames at 300 s,
// frames 30..101). Expected: bridged by the dynamics, converged, the
// calibration within 3 sigma of the truth (fewer points: the 0.1 px goal
// is not asked of a shorter arc), nothing down-weighted that the clean arc
// did not down-weight by more than a few.
TEST(BatchFaultInjection, DroppedFramesAreBridged) {
  for (const bool block : {false, true}) {
    std::vector<BatchFrame> frames = TheArc().frames;
    Rng rng(5);
    int dropped = 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const bool drop = block ? (k >= 30 && k < 102) : Uniform01(&rng) < 0.3;
      if (drop && k > 0 && k + 1 < frames.size()) {
        frames[k].points_uv_px.clear();
        frames[k].sigma_px.clear();
        ++dropped;
      }
    }
    const Outcome o = Solve(TheArc(), frames, 3.0, kTukey);
    const std::string what = block ? "6 h block dropped" : "30% dropped";
    std::printf("%s (%d frames)\n", what.c_str(), dropped);
    Print(what.c_str(), o);
    ASSERT_TRUE(o.result.converged) << what << ": " << o.result.message;
    ASSERT_TRUE(o.result.covariance_ok) << o.result.covariance_message;
    EXPECT_EQ(o.result.n_frames_with_points,
              static_cast<int>(frames.size()) - dropped);
    EXPECT_LT(std::abs(o.fx_error_px), 3.0 * o.fx_sigma_px) << what;
    EXPECT_LT(std::abs(o.bias_error_px), 3.0 * o.bias_sigma_px) << what;
    EXPECT_LE(o.result.n_downweighted, Clean().result.n_downweighted + 5);
    double worst = 0.0;
    for (std::size_t k = 0; k < o.result.trajectory.size(); ++k) {
      const Eigen::Vector3d e =
          o.result.trajectory[k].x.head<3>() - TheArc().states[k].head<3>();
      const Eigen::Matrix3d P =
          o.result.trajectory[k].cov_rv.topLeftCorner<3, 3>();
      worst = std::max(worst, std::sqrt(e.dot(P.ldlt().solve(e))));
    }
    std::printf("%s: largest normalised position error %.2f\n", what.c_str(),
                worst);
    // One orbit's error shared by all frames: a few sigma at most.
    EXPECT_LT(worst, 4.0) << what;
  }
}

// The second stage's options: a negative threshold, or Tukey without the
// Huber start, are refused with the field's name.
TEST(BatchFaultInjection, RejectSigmaOptionsAreChecked) {
  BatchOptions o = Options(3.0, -1.0);
  try {
    o.Check();
    ADD_FAILURE() << "reject_sigma -1 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("reject_sigma"), std::string::npos)
        << e.what();
  }
  o = Options(0.0, kTukey);
  try {
    o.Check();
    ADD_FAILURE() << "reject_sigma without huber_sigma accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("huber_sigma"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(Options(3.0, kTukey).Check());
}

}  // namespace
}  // namespace limbnav
