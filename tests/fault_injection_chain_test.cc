// Fault injection through the chain and the EKF (issue 14 item 4; the table
// of cases, expected and observed behaviour is docs/reliability.md, "Fault injection").
//
// The arc: the filter's synthetic 3-day, 865-frame halo arc
// (filter/synthetic.h), its measurements drawn from the 1 px covariance
// model. The image faults are rendered at frames of that arc with the
// test scene generator of the pipeline (pipeline_test_util.h: a sphere
// through the distorted AASTR-like camera, made independently of the
// chain), put through the limb chain (ProcessLimbFrame, default nominal
// configuration), and the chain's measurement (or its status) replaces the
// frame's synthetic row. The knowledge faults (attitude spike, dropped
// frames, an outlier) are applied to the filter's input directly.
//
// What is checked, for every case, against the truth of the synthetic arc
// (which only this test sees):
//  - the chain: a frame it cannot measure is flagged (status not "ok");
//    a measurement it gives is within the filter's gate of its own
//    covariance, or else the filter gates it (never a silently wrong
//    measurement with a small covariance);
//  - the filter: what is wrong is gated and counted (FilterRun::num_gated,
//    the gated flag and measurement_status of ekf.csv), the mean NEES of
//    position and velocity over the runs stays in its two-sided 99.9%
//    region after the fault, and the position sigma recovers after a gap.
// The filter is told the synthetic truth's model (no bias, no residual
// acceleration, no attitude noise: ekf_test's TruthMatchedOptions) with its
// gate on, so that its NEES is a sharp test: a fault that got through would
// move it out of the region. The cases whose fault the gate must catch are
// also run with the gate off, to show that the check can fail.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include "limbnav/camera/limb.h"
#include "limbnav/filter/chi_square.h"
#include "limbnav/filter/ekf.h"
#include "limbnav/filter/filter_test_util.h"
#include "limbnav/filter/nav_input.h"
#include "limbnav/filter/uncertainty.h"
#include "limbnav/io/csv.h"
#include "limbnav/pipeline/limb_chain.h"
#include "limbnav/pipeline/pipeline_test_util.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

namespace fs = std::filesystem;
using testing_util::DefaultArc;

constexpr double kDeg = M_PI / 180.0;
constexpr int kRuns = 12;  // Monte Carlo runs per filter case

const SyntheticTruth& Truth() {
  static const SyntheticTruth* truth =
      new SyntheticTruth(PropagateSyntheticTruth(DefaultArc(), {}, 0));
  return *truth;
}

// ekf_test's TruthMatchedOptions with the gate on (99.99%, 21.1 for 3 dof).
FilterOptions MatchedOptions() {
  FilterOptions o;
  o.bias_sigma_km = Eigen::Vector3d::Constant(1e-3);
  o.acc_sigma_kms2 = 1e-14;
  o.attitude_sigma_arcsec = 0.0;
  return o;
}

using RowFault = std::function<void(int run, std::vector<MeasurementRow>*)>;
using EpochFault = std::function<void(std::vector<NavEpoch>*)>;

struct Campaign {
  std::vector<std::vector<NavEpoch>> epochs;  // per run
  std::vector<FilterRun> runs;
};

// kRuns runs: measurement noise seed 200 + i, initial state draw i.
Campaign RunCampaign(const FilterOptions& options,
                     const RowFault& row_fault,
                     const EpochFault& epoch_fault) {
  const SyntheticArc& arc = DefaultArc();
  Campaign c;
  for (int i = 0; i < kRuns; ++i) {
    std::vector<MeasurementRow> rows =
        SynthesizeMeasurements(arc, Truth(), {}, nullptr, 200 + i);
    if (row_fault) row_fault(i, &rows);
    std::vector<NavEpoch> epochs = BuildNavEpochs(arc.frames, rows);
    if (epoch_fault) epoch_fault(&epochs);
    const Perturbation p = DrawPerturbation(UncertaintyModel{}, 7, i);
    const NavInitialState init = DrawInitialState(Truth().r_eclip_km[0],
                                                  Truth().v_eclip_kms[0],
                                                  arc.moon_eclip_km[0],
                                                  p,
                                                  options);
    c.runs.push_back(RunNavFilter(epochs, init, options, arc.table));
    c.epochs.push_back(std::move(epochs));
  }
  return c;
}

// Mean over the runs of the 6-dof NEES (position, velocity) at epoch k.
double MeanNees(const Campaign& c, int k) {
  double sum = 0.0;
  for (const FilterRun& run : c.runs) {
    const NavEpochEstimate& est = run.epochs[k];
    if (!est.has_estimate()) return INFINITY;
    Eigen::Matrix<double, 6, 1> e;
    e << est.x.segment<3>(kNavPos) - Truth().r_eclip_km[k],
        est.x.segment<3>(kNavVel) - Truth().v_eclip_kms[k];
    sum += e.dot(est.P.topLeftCorner<6, 6>().ldlt().solve(e));
  }
  return sum / c.runs.size();
}

// Two-sided 99.9% region of the mean of kRuns chi-square(6) draws.
struct Region {
  double lo, hi;
};
Region NeesRegion() {
  return {ChiSquareQuantile(0.0005, 6.0 * kRuns) / kRuns,
          ChiSquareQuantile(0.9995, 6.0 * kRuns) / kRuns};
}

// rms over the runs of sqrt(trace P_rr) [km] and of the position error.
double MeanPositionSigma(const Campaign& c, int k) {
  double s = 0.0;
  for (const FilterRun& run : c.runs) {
    s += std::sqrt(run.epochs[k].P.block<3, 3>(kNavPos, kNavPos).trace());
  }
  return s / c.runs.size();
}
double RmsPositionError(const Campaign& c, int k) {
  double s = 0.0;
  for (const FilterRun& run : c.runs) {
    s += (run.epochs[k].x.segment<3>(kNavPos) - Truth().r_eclip_km[k])
             .squaredNorm();
  }
  return std::sqrt(s / c.runs.size());
}

int TotalGated(const Campaign& c) {
  int n = 0;
  for (const FilterRun& run : c.runs) n += run.num_gated;
  return n;
}

void ExpectAllOk(const Campaign& c) {
  for (const FilterRun& run : c.runs) {
    ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;
  }
}

// The NEES checks at the given epochs; prints them for the table.
void ExpectNeesInRegion(const Campaign& c,
                        const std::vector<int>& epochs,
                        const char* what) {
  const Region region = NeesRegion();
  for (int k : epochs) {
    const double nees = MeanNees(c, k);
    std::printf("%s: frame %d mean NEES %.2f (99.9%% region [%.2f, %.2f])\n",
                what,
                k,
                nees,
                region.lo,
                region.hi);
    EXPECT_GT(nees, region.lo) << what << " frame " << k;
    EXPECT_LT(nees, region.hi) << what << " frame " << k;
  }
}

const Campaign& Baseline() {
  static const Campaign* c =
      new Campaign(RunCampaign(MatchedOptions(), nullptr, nullptr));
  return *c;
}

// The undisturbed campaign: the control every case is compared with.
TEST(FaultInjection, BaselineIsConsistent) {
  const Campaign& c = Baseline();
  ExpectAllOk(c);
  ExpectNeesInRegion(c, {200, 472, 544, 864}, "baseline");
  std::printf("baseline: %d gated over %d runs\n", TotalGated(c), kRuns);
}

// Frames dropped at random: 30% of the rows removed (a different draw per
// run). Expected: the dropped frames are propagated and reported
// "missing", nothing is gated that the baseline did not gate, the NEES
// stays in its region.
TEST(FaultInjection, FramesDroppedAtRandom) {
  const Campaign c =
      RunCampaign(MatchedOptions(),
                  [](int run, std::vector<MeasurementRow>* rows) {
                    Rng rng(DeriveSeed(31, run));
                    std::vector<MeasurementRow> kept;
                    for (const MeasurementRow& r : *rows) {
                      if (Uniform01(&rng) >= 0.3) kept.push_back(r);
                    }
                    *rows = kept;
                  },
                  nullptr);
  ExpectAllOk(c);
  int missing = 0, updates = 0;
  for (std::size_t i = 0; i < c.runs.size(); ++i) {
    updates += c.runs[i].num_updates;
    for (std::size_t k = 0; k < c.epochs[i].size(); ++k) {
      if (c.epochs[i][k].measurement_status == "missing") {
        ++missing;
        EXPECT_EQ(c.runs[i].epochs[k].status, NavEpochStatus::kPropagated);
      }
    }
  }
  std::printf("random drops: %d of %d frames missing, %d updates, %d gated\n",
              missing,
              kRuns * 865,
              updates,
              TotalGated(c));
  EXPECT_NEAR(missing / (kRuns * 865.0), 0.3, 0.02);
  EXPECT_LE(TotalGated(c), TotalGated(Baseline()));
  ExpectNeesInRegion(c, {200, 472, 864}, "random drops");
}

// A 6-hour block (72 frames, 400..471) without measurements. Expected:
// propagated, nothing gated, the position sigma grows over the block and
// the NEES stays in its region at its end (the filter knows it is less
// sure); 3 hours (36 frames) after the block the position sigma and the
// rms error are back within 1.5 times the baseline's.
TEST(FaultInjection, SixHourBlockDropped) {
  const int first = 400, last = 471;
  const Campaign c =
      RunCampaign(MatchedOptions(),
                  [&](int, std::vector<MeasurementRow>* rows) {
                    std::vector<MeasurementRow> kept;
                    for (const MeasurementRow& r : *rows) {
                      if (r.frame < first || r.frame > last) kept.push_back(r);
                    }
                    *rows = kept;
                  },
                  nullptr);
  ExpectAllOk(c);
  for (const FilterRun& run : c.runs) {
    for (int k = first; k <= last; ++k) {
      EXPECT_EQ(run.epochs[k].status, NavEpochStatus::kPropagated);
    }
  }
  const Campaign& b = Baseline();
  const int after = last + 1 + 36;
  std::printf(
      "6 h block: sigma_r %.2f km at frame %d (baseline %.2f), %.2f km at "
      "the block's end (baseline %.2f), %.2f km 3 h later (baseline %.2f); "
      "rms error %.2f km then (baseline %.2f); %d gated\n",
      MeanPositionSigma(c, first - 1),
      first - 1,
      MeanPositionSigma(b, first - 1),
      MeanPositionSigma(c, last),
      MeanPositionSigma(b, last),
      MeanPositionSigma(c, after),
      MeanPositionSigma(b, after),
      RmsPositionError(c, after),
      RmsPositionError(b, after),
      TotalGated(c));
  EXPECT_GT(MeanPositionSigma(c, last), 1.2 * MeanPositionSigma(b, last));
  EXPECT_LT(MeanPositionSigma(c, after), 1.5 * MeanPositionSigma(b, after));
  EXPECT_LT(RmsPositionError(c, after), 1.5 * RmsPositionError(b, after));
  EXPECT_LE(TotalGated(c), TotalGated(Baseline()));
  ExpectNeesInRegion(c, {last, after, 864}, "6 h block");
}

// The frame's attitude knowledge rotated by 1 deg while the image is the
// true one: about a cross-boresight axis at frame 500, about the boresight
// at frame 560 (there the Moon is off axis, so the roll moves it on the
// image). Expected: both gated in every run (a 1 deg error at 60,000 km is
// ~1,000 km, the measurement's sigma a few km), counted, the NEES in its
// region after them; with the gate off the NEES after the spike leaves the
// region (the check can fail).
TEST(FaultInjection, AttitudeSpikeOfOneDegreeIsGated) {
  const int k_cross = 500;
  int k_roll = 560;
  while (std::acos(Truth().moon_in_cam_km[k_roll].normalized().z()) <
         3.0 * kDeg) {
    ++k_roll;
  }
  const EpochFault spike = [&](std::vector<NavEpoch>* epochs) {
    (*epochs)[k_cross].cam_from_eclip =
        Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d::UnitX()) *
        (*epochs)[k_cross].cam_from_eclip;
    (*epochs)[k_roll].cam_from_eclip =
        Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d::UnitZ()) *
        (*epochs)[k_roll].cam_from_eclip;
  };
  const Campaign c = RunCampaign(MatchedOptions(), nullptr, spike);
  ExpectAllOk(c);
  double min_nis_cross = INFINITY, min_nis_roll = INFINITY;
  for (const FilterRun& run : c.runs) {
    EXPECT_EQ(run.epochs[k_cross].status, NavEpochStatus::kGated);
    EXPECT_EQ(run.epochs[k_roll].status, NavEpochStatus::kGated);
    min_nis_cross = std::min(min_nis_cross, run.epochs[k_cross].nis);
    min_nis_roll = std::min(min_nis_roll, run.epochs[k_roll].nis);
  }
  EXPECT_GE(TotalGated(c), 2 * kRuns);
  EXPECT_LE(TotalGated(c), 2 * kRuns + TotalGated(Baseline()));
  std::printf(
      "attitude spike: smallest NIS %.0f (cross-boresight, frame %d), %.0f "
      "(roll, frame %d, Moon %.1f deg off axis); %d gated over %d runs\n",
      min_nis_cross,
      k_cross,
      min_nis_roll,
      k_roll,
      std::acos(Truth().moon_in_cam_km[k_roll].normalized().z()) / kDeg,
      TotalGated(c),
      kRuns);
  ExpectNeesInRegion(c, {k_cross + 1, k_roll + 1, 864}, "attitude spike");

  FilterOptions open = MatchedOptions();
  open.gate_enabled = false;
  const Campaign u = RunCampaign(open, nullptr, spike);
  const double nees_open = MeanNees(u, k_cross + 1);
  std::printf("attitude spike, gate off: frame %d mean NEES %.1f\n",
              k_cross + 1,
              nees_open);
  EXPECT_GT(nees_open, 10.0 * NeesRegion().hi);
}

// One measurement 50 sigma off along its least certain axis (frame 600).
// Expected: gated in every run with its NIS logged, the next frames
// updated, the NEES in its region; with the gate off it leaves the region.
TEST(FaultInjection, FiftySigmaMeasurementIsGated) {
  const int k_bad = 600;
  const RowFault outlier = [&](int, std::vector<MeasurementRow>* rows) {
    MeasurementRow& r = (*rows)[k_bad];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(r.cov_km2);
    r.moon_in_cam_km +=
        50.0 * std::sqrt(eig.eigenvalues()(2)) * eig.eigenvectors().col(2);
  };
  const Campaign c = RunCampaign(MatchedOptions(), outlier, nullptr);
  ExpectAllOk(c);
  double min_nis = INFINITY;
  for (const FilterRun& run : c.runs) {
    EXPECT_EQ(run.epochs[k_bad].status, NavEpochStatus::kGated);
    EXPECT_EQ(run.epochs[k_bad + 1].status, NavEpochStatus::kUpdated);
    min_nis = std::min(min_nis, run.epochs[k_bad].nis);
  }
  EXPECT_GE(TotalGated(c), kRuns);
  EXPECT_LE(TotalGated(c), kRuns + TotalGated(Baseline()));
  std::printf("50 sigma: smallest NIS %.0f; %d gated over %d runs\n",
              min_nis,
              TotalGated(c),
              kRuns);
  ExpectNeesInRegion(c, {k_bad + 1, k_bad + 36, 864}, "50 sigma");

  FilterOptions open = MatchedOptions();
  open.gate_enabled = false;
  const Campaign u = RunCampaign(open, outlier, nullptr);
  const double nees_open = MeanNees(u, k_bad + 1);
  std::printf("50 sigma, gate off: frame %d mean NEES %.1f\n",
              k_bad + 1,
              nees_open);
  EXPECT_GT(nees_open, NeesRegion().hi);
}

// ---------------------------------------------------------------------------
// Image faults through the chain.

// The chain as process runs it on nominal images (default configuration),
// without the terrain and limb-profile corrections, which model the LOLA
// Moon and its photometry, not the test's smooth uniformly lit sphere (as
// pipeline's process_test does).
LimbChainOptions ChainOptions() {
  LimbChainOptions c = MakeLimbChainOptions("default", "nominal");
  c.str_segments.threshold_dn = 200;  // the default scenario's STR
  c.str_segments.max_segments = 2000;
  c.terrain = nullptr;
  c.correct_limb_profile = false;
  return c;
}

struct Scene {
  int frame = 0;
  testing::SyntheticMoonImage image;  // camera, moon_in_cam, sun_in_cam
  // The knowledge the filter gets for the frame when the fault changes the
  // pointing (the Moon half outside the field of view); identity: as is.
  Eigen::Matrix3d delta_cam = Eigen::Matrix3d::Identity();
  PixelCircle limb;              // true limb circle (distorted pixels)
  Eigen::Vector2d to_sun_px;     // unit direction towards the Sun, image
};

Scene SceneAt(int frame, const Eigen::Matrix3d& delta_cam) {
  const SyntheticArc& arc = DefaultArc();
  Scene s;
  s.frame = frame;
  s.delta_cam = delta_cam;
  s.image.camera = testing::DistortedTestCamera();
  s.image.moon_in_cam_km = delta_cam * Truth().moon_in_cam_km[frame];
  s.image.sun_in_cam = delta_cam * arc.frames[frame].sun_in_cam;
  s.image.seed = 1000 + frame;
  s.limb = *TrueLimbCircle(
      s.image.camera, s.image.moon_in_cam_km, s.image.radius_km);
  const Eigen::Vector3d& m = s.image.moon_in_cam_km;
  const Eigen::Vector2d p0 = *s.image.camera.Project(m);
  const Eigen::Vector2d p1 =
      *s.image.camera.Project(m + 0.01 * m.norm() * s.image.sun_in_cam);
  s.to_sun_px = (p1 - p0).normalized();
  return s;
}

Eigen::Vector2d Rotate(const Eigen::Vector2d& d, double angle_rad) {
  return Eigen::Rotation2Dd(angle_rad) * d;
}

void AddDn(cv::Mat* image, int u, int v, double dn) {
  if (u < 0 || v < 0 || u >= image->cols || v >= image->rows) return;
  uint16_t& p = image->at<uint16_t>(v, u);
  p = static_cast<uint16_t>(std::clamp(p + dn, 0.0, 4095.0));
}

// A star: a Gaussian PSF of sigma_px with peak_dn above the background.
void AddStar(cv::Mat* image, const Eigen::Vector2d& c, double peak_dn,
             double sigma_px) {
  for (int v = int(c.y()) - 6; v <= int(c.y()) + 6; ++v) {
    for (int u = int(c.x()) - 6; u <= int(c.x()) + 6; ++u) {
      const double r2 = (Eigen::Vector2d(u, v) - c).squaredNorm();
      AddDn(image, u, v, peak_dn * std::exp(-0.5 * r2 / (sigma_px * sigma_px)));
    }
  }
}

// The Earth behind the Moon: a disk of radius_px whose pixels not covered
// by the Moon (a ray-sphere test per sub-sample) get dn above background.
void AddEarth(cv::Mat* image, const Scene& s, const Eigen::Vector2d& c,
              double radius_px, double dn) {
  const CameraModel& cam = s.image.camera;
  const Eigen::Vector3d& m = s.image.moon_in_cam_km;
  const double r2 = s.image.radius_km * s.image.radius_km;
  const int n = 4;
  for (int v = int(c.y() - radius_px) - 1; v <= int(c.y() + radius_px) + 1;
       ++v) {
    for (int u = int(c.x() - radius_px) - 1; u <= int(c.x() + radius_px) + 1;
         ++u) {
      int inside = 0;
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          const Eigen::Vector2d p(u + (i + 0.5) / n - 0.5,
                                  v + (j + 0.5) / n - 0.5);
          if ((p - c).norm() > radius_px) continue;
          const std::optional<Eigen::Vector3d> ray = cam.PixelToRay(p);
          if (!ray) continue;
          const double b = ray->dot(m);
          if (b * b - (m.squaredNorm() - r2) >= 0.0) continue;  // the Moon
          ++inside;
        }
      }
      if (inside > 0) AddDn(image, u, v, dn * inside / (n * n));
    }
  }
}

// A cosmic-ray track: a line from a to b with a Gaussian cross-section.
void AddStreak(cv::Mat* image, const Eigen::Vector2d& a,
               const Eigen::Vector2d& b, double dn, double sigma_px) {
  const Eigen::Vector2d d = (b - a).normalized();
  const double len = (b - a).norm();
  const int u0 = int(std::min(a.x(), b.x())) - 4,
            u1 = int(std::max(a.x(), b.x())) + 4;
  const int v0 = int(std::min(a.y(), b.y())) - 4,
            v1 = int(std::max(a.y(), b.y())) + 4;
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      const Eigen::Vector2d p = Eigen::Vector2d(u, v) - a;
      const double t = p.dot(d);
      if (t < 0.0 || t > len) continue;
      const double off = (p - t * d).norm();
      AddDn(image, u, v, dn * std::exp(-0.5 * off * off / (sigma_px * sigma_px)));
    }
  }
}

enum class Expect {
  kOkWithinGate,  // measured, error within the gate of its covariance
  kFlagged,       // not measured: a status other than ok
  kEither,        // one of the two (our prediction was not sure)
};
const char* ExpectName(Expect e) {
  switch (e) {
    case Expect::kOkWithinGate:
      return "ok within gate";
    case Expect::kFlagged:
      return "flagged";
    case Expect::kEither:
      return "flagged or ok within gate";
  }
  return "?";
}

struct ChainCase {
  std::string name;
  Expect expect;
  Scene scene;
  LimbFrameResult result;
  double d2 = NAN;      // e^T C^-1 e, C the chain's 1 px covariance
  double d2_own = NAN;  // with C scaled by sigma_px_est^2
  Eigen::Vector3d error_km = Eigen::Vector3d::Constant(NAN);
};

// The chain's result for a scene with a fault, and its errors against the
// scene's truth.
ChainCase RunChainCase(const std::string& name, Expect expect,
                       const Scene& scene, const cv::Mat& image,
                       const std::vector<Window>* windows = nullptr) {
  ChainCase c;
  c.name = name;
  c.expect = expect;
  c.scene = scene;
  LimbFrameInput input;
  input.frame = scene.frame;
  input.image = &image;
  input.windows = windows;
  input.sun_in_cam = scene.image.sun_in_cam;
  c.result = ProcessLimbFrame(input, scene.image.camera, ChainOptions());
  if (c.result.ok()) {
    c.error_km = c.result.moon_in_cam_km - scene.image.moon_in_cam_km;
    c.d2 = c.error_km.dot(c.result.cov_km2.ldlt().solve(c.error_km));
    c.d2_own = c.d2 / (c.result.sigma_px_est * c.result.sigma_px_est);
  }
  return c;
}

// The scenes and their faults, frames 300, 330, ... (one fault per frame).
std::vector<ChainCase> MakeChainCases() {
  std::vector<ChainCase> cases;
  int frame = 300;
  auto next = [&]() {
    const Scene s = SceneAt(frame, Eigen::Matrix3d::Identity());
    frame += 30;
    return s;
  };
  {
    const Scene s = next();
    cases.push_back(RunChainCase("clean control", Expect::kOkWithinGate, s,
                                 testing::RenderSyntheticMoon(s.image)));
  }
  {
    // A bright star (4,000 DN peak, PSF sigma 1 px) 3 px outside the lit
    // limb, 20 deg from the sub-solar point.
    const Scene s = next();
    cv::Mat image = testing::RenderSyntheticMoon(s.image);
    AddStar(&image,
            s.limb.center_px +
                (s.limb.radius_px + 3.0) * Rotate(s.to_sun_px, 20.0 * kDeg),
            4000.0, 1.0);
    cases.push_back(
        RunChainCase("bright star on the limb", Expect::kOkWithinGate, s, image));
  }
  {
    // The Earth (radius 42 px: 6,371 km at ~445,000 km through this camera)
    // behind the lit limb, 25 deg from the sub-solar point, its centre 0.6
    // of its radius outside the Moon's limb (so the Moon hides part of it),
    // saturating (3,500 DN above the background).
    const Scene s = next();
    cv::Mat image = testing::RenderSyntheticMoon(s.image);
    const double re = 42.0;
    AddEarth(&image, s,
             s.limb.center_px + (s.limb.radius_px + 0.6 * re) *
                                    Rotate(s.to_sun_px, -25.0 * kDeg),
             re, 3500.0);
    // Predicted before running: flagged or within its covariance
    // (kEither). Observed first: the chain fitted the Earth's limb (range
    // twice the truth, d2 ~ 4,800), a defect; since the bright-core check
    // runs in the nominal pipeline too, the frame is flagged
    // (docs/reliability.md, "Fault injection").
    cases.push_back(
        RunChainCase("Earth on the limb", Expect::kFlagged, s, image));
  }
  {
    // The Moon half outside the field of view: the camera turned so that
    // the Moon's centre is on the detector's border, the lit half inside.
    const Scene s0 = SceneAt(frame, Eigen::Matrix3d::Identity());
    const Eigen::Vector2d mid(511.5, 511.5);
    // The border point opposite the Sun from the detector's centre.
    const Eigen::Vector2d d = -s0.to_sun_px;
    const double t = 511.5 / std::max(std::abs(d.x()), std::abs(d.y()));
    const Eigen::Vector2d target = mid + t * d;
    const Eigen::Vector3d to =
        *s0.image.camera.PixelToRay(target);
    const Eigen::Matrix3d delta =
        Eigen::Quaterniond::FromTwoVectors(
            s0.image.moon_in_cam_km.normalized(), to.normalized())
            .toRotationMatrix();
    const Scene s = SceneAt(frame, delta);
    frame += 30;
    cases.push_back(RunChainCase("Moon half outside the FOV",
                                 Expect::kOkWithinGate, s,
                                 testing::RenderSyntheticMoon(s.image)));
  }
  {
    // Window readout of zeros: the windows the chain places on this frame,
    // read out with every pixel 0 (all of them; then every other one).
    const Scene s = next();
    const cv::Mat image = testing::RenderSyntheticMoon(s.image);
    LimbChainOptions keep = ChainOptions();
    keep.keep_window_pixels = true;
    LimbFrameInput input;
    input.image = &image;
    input.sun_in_cam = s.image.sun_in_cam;
    const LimbFrameResult clean =
        ProcessLimbFrame(input, s.image.camera, keep);
    std::vector<Window> zeros = clean.windows;
    for (Window& w : zeros) std::fill(w.pixels.begin(), w.pixels.end(), 0);
    cases.push_back(RunChainCase("window readout of zeros (all)",
                                 Expect::kFlagged, s, image, &zeros));
  }
  {
    // The same fault on every other window of the next frame.
    const Scene s = next();
    const cv::Mat image = testing::RenderSyntheticMoon(s.image);
    LimbChainOptions keep = ChainOptions();
    keep.keep_window_pixels = true;
    LimbFrameInput input;
    input.image = &image;
    input.sun_in_cam = s.image.sun_in_cam;
    std::vector<Window> half =
        ProcessLimbFrame(input, s.image.camera, keep).windows;
    for (std::size_t i = 0; i < half.size(); i += 2) {
      std::fill(half[i].pixels.begin(), half[i].pixels.end(), 0);
    }
    cases.push_back(RunChainCase("window readout of zeros (every other)",
                                 Expect::kOkWithinGate, s, image, &half));
  }
  {
    // Hot pixels: 300 at 4,095 DN anywhere on the detector and 12 within
    // 4 px of the lit limb (either side).
    const Scene s = next();
    cv::Mat image = testing::RenderSyntheticMoon(s.image);
    Rng rng(77);
    for (int i = 0; i < 300; ++i) {
      image.at<uint16_t>(int(Uniform01(&rng) * 1024),
                         int(Uniform01(&rng) * 1024)) = 4095;
    }
    for (int i = 0; i < 12; ++i) {
      const double a = (Uniform01(&rng) - 0.5) * 150.0 * kDeg;
      const double dr = (Uniform01(&rng) - 0.5) * 8.0;
      const Eigen::Vector2d p =
          s.limb.center_px + (s.limb.radius_px + dr) * Rotate(s.to_sun_px, a);
      image.at<uint16_t>(int(std::lround(p.y())), int(std::lround(p.x()))) =
          4095;
    }
    cases.push_back(
        RunChainCase("hot pixels", Expect::kOkWithinGate, s, image));
  }
  {
    // A cosmic-ray track across the lit limb: 120 px long, 30 deg from the
    // radial direction, 2,500 DN above the background, sigma 0.7 px.
    const Scene s = next();
    cv::Mat image = testing::RenderSyntheticMoon(s.image);
    const Eigen::Vector2d cross =
        s.limb.center_px + s.limb.radius_px * Rotate(s.to_sun_px, 10.0 * kDeg);
    const Eigen::Vector2d dir = Rotate(Rotate(s.to_sun_px, 10.0 * kDeg),
                                       30.0 * kDeg);
    AddStreak(&image, cross - 60.0 * dir, cross + 60.0 * dir, 2500.0, 0.7);
    cases.push_back(RunChainCase("cosmic-ray streak across the limb",
                                 Expect::kOkWithinGate, s, image));
  }
  return cases;
}

const std::vector<ChainCase>& ChainCases() {
  static const std::vector<ChainCase>* cases =
      new std::vector<ChainCase>(MakeChainCases());
  return *cases;
}

// The chain's rows for the fault frames (a status without a measurement
// when it flagged the frame).
void ApplyChainRows(std::vector<MeasurementRow>* rows) {
  for (const ChainCase& c : ChainCases()) {
    MeasurementRow& row = (*rows)[c.scene.frame];
    ASSERT_EQ(row.frame, c.scene.frame);
    row.status = c.result.status;
    if (c.result.ok()) {
      row.moon_in_cam_km = c.result.moon_in_cam_km;
      row.cov_km2 = c.result.cov_km2;
      row.radius_px = c.result.circle.radius_px;
      row.sigma_px_est = c.result.sigma_px_est;
    } else {
      row.moon_in_cam_km.setConstant(NAN);
      row.cov_km2.setConstant(NAN);
    }
  }
}
void ApplyChainKnowledge(std::vector<NavEpoch>* epochs) {
  for (const ChainCase& c : ChainCases()) {
    NavEpoch& e = (*epochs)[c.scene.frame];
    e.cam_from_eclip = c.scene.delta_cam * e.cam_from_eclip;
  }
}

TEST(FaultInjection, ImageFaultsAreFlaggedOrMeasuredWithinTheirCovariance) {
  const double gate = MatchedOptions().GateThreshold();
  for (const ChainCase& c : ChainCases()) {
    const LimbFrameResult& r = c.result;
    std::printf(
        "chain: %-38s frame %d: status %s (%s); expected %s; points %d, "
        "sigma_px_est %.3f, error %.2f %.2f %.2f km, d2 %.2f (1 px "
        "covariance), %.1f (own scatter)\n",
        c.name.c_str(), c.scene.frame, r.status.c_str(), r.reason.c_str(),
        ExpectName(c.expect), r.n_points, r.sigma_px_est, c.error_km.x(),
        c.error_km.y(), c.error_km.z(), c.d2, c.d2_own);
    if (!r.ok()) {
      EXPECT_FALSE(r.reason.empty()) << c.name;
      EXPECT_NE(c.expect, Expect::kOkWithinGate) << c.name << ": " << r.status
                                                 << " " << r.reason;
    } else {
      EXPECT_NE(c.expect, Expect::kFlagged) << c.name;
      EXPECT_TRUE(r.cov_km2.allFinite()) << c.name;
      EXPECT_LT(c.d2, gate) << c.name;
    }
  }
}

// The chain's outputs of the fault frames in the filter: flagged frames
// are propagated and carry the chain's status to ekf.csv; a measurement
// outside the gate is gated and flagged there; the NEES stays in its
// region after the faults and at the end.
TEST(FaultInjection, ImageFaultsThroughTheFilter) {
  const Campaign c = RunCampaign(
      MatchedOptions(),
      [](int, std::vector<MeasurementRow>* rows) { ApplyChainRows(rows); },
      ApplyChainKnowledge);
  ExpectAllOk(c);
  int last = 0;
  for (const ChainCase& cc : ChainCases()) {
    last = std::max(last, cc.scene.frame);
    for (const FilterRun& run : c.runs) {
      const NavEpochEstimate& est = run.epochs[cc.scene.frame];
      if (!cc.result.ok()) {
        EXPECT_EQ(est.status, NavEpochStatus::kPropagated) << cc.name;
      } else if (cc.d2 >= run.gate_threshold) {
        // Outside the gate of its own covariance against the truth: it must
        // not enter the filter (the NIS adds H P H^T to the covariance and
        // measures from the prediction, so this is the requirement, not an
        // identity).
        EXPECT_EQ(est.status, NavEpochStatus::kGated) << cc.name;
      } else if (cc.expect == Expect::kOkWithinGate) {
        // A good measurement is used, not thrown away by the gate.
        EXPECT_EQ(est.status, NavEpochStatus::kUpdated) << cc.name;
      }
    }
    std::printf("filter: %-38s frame %d: %s, NIS %.2f (run 0)\n",
                cc.name.c_str(), cc.scene.frame,
                NavEpochStatusName(c.runs[0].epochs[cc.scene.frame].status),
                c.runs[0].epochs[cc.scene.frame].nis);
  }
  ExpectNeesInRegion(c, {last + 1, last + 36, 864}, "image faults");

  // ekf.csv reports each fault frame: the chain's status or the gate.
  const fs::path dir = fs::temp_directory_path() /
                       ("limbnav_faults_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  WriteEkfCsv(dir / "ekf.csv", c.epochs[0], c.runs[0]);
  const CsvTable table = CsvTable::Load(dir / "ekf.csv");
  std::map<int, int> row_of;
  for (int i = 0; i < table.num_rows(); ++i) {
    row_of[table.GetInt(i, "frame")] = i;
  }
  for (const ChainCase& cc : ChainCases()) {
    const int i = row_of.at(cc.scene.frame);
    EXPECT_EQ(table.GetString(i, "measurement_status"), cc.result.status);
    EXPECT_EQ(table.GetInt(i, "gated") == 1,
              c.runs[0].epochs[cc.scene.frame].gated());
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace limbnav
