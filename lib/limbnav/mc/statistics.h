// Monte Carlo statistics (the study's figures of merit), per epoch and per
// axis, in the camera frame and in J2000:
//   error mean          m_k = (1/N_k) sum_i e_ik
//   1 sigma across runs s_k = sqrt(sum_i (e_ik - m_k)^2 / (N_k - 1))
//   filter 3 sigma      mean over runs of 3 sqrt(P_ii)
//   inside 3 sigma      fraction of runs with |e_ik| <= 3 sqrt(P_ii)
// over the N_k runs that have an estimate at epoch k (diverged runs are
// left out entirely and counted). Accumulated in run-index order (Welford),
// so the numbers are the same bit for bit whatever the thread or process
// layout that produced the runs.
//
// Consistency (Bar-Shalom, Li, Kirubarajan 2001, sec. 5.4.2):
//   ANEES_k = (1/N_k) sum_i e_ik^T P_ik^-1 e_ik  (position-velocity, n = 6);
//   N_k ANEES_k ~ chi2(N_k n) for a consistent filter, so the two-sided 95%
//   region is [chi2^-1(0.025, N n), chi2^-1(0.975, N n)] / N.
//   The summary's `anees` is the time average of ANEES_k over the window and
//   `anees_bounds` is the N-run region above (N = runs used); since the
//   errors are strongly correlated in time, the time average is compared to
//   the per-epoch region, not to the much narrower chi2(N K n) region that
//   independent epochs would give. `anees_epochs_inside` is the fraction of
//   window epochs whose ANEES_k lies in its region (0.95 expected).
//   The NIS (n = 3) is treated the same way over the measured epochs.
//
// Summary over the window (epochs with t_s >= window_start_h): the 1-sigma
// figures are the RMS over the window epochs of the per-epoch 1 sigma,
// sqrt(mean_k s_k^2); within_3sigma_fraction pools all (run, epoch) pairs.
#ifndef LIMBNAV_MC_STATISTICS_H_
#define LIMBNAV_MC_STATISTICS_H_

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "limbnav/mc/run_result.h"

namespace limbnav {

struct CampaignEpoch {
  int frame = 0;
  double t_s = 0.0;
};

// Per-axis statistics of one quantity at one epoch.
struct AxisStatistics {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();  // across runs
  Eigen::Vector3d filter_3sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d within_3sigma = Eigen::Vector3d::Zero();  // fraction
};

struct EpochStatistics {
  int frame = 0;
  double t_s = 0.0;
  int runs = 0;  // N_k
  AxisStatistics pos_cam_km, vel_cam_kms, pos_j2000_km, vel_j2000_kms;
  double anees = 0.0;
  Eigen::Vector2d anees_bounds = Eigen::Vector2d::Zero();
  int nis_runs = 0;
  double nis_mean = 0.0;
  double gated_fraction = 0.0;
};

struct CampaignStatistics {
  int runs = 0;       // runs in the campaign
  int runs_used = 0;  // not diverged
  int runs_diverged = 0;
  std::vector<int> diverged_runs;
  int images = 0;  // epochs per run
  double window_start_h = 0.0;
  std::vector<EpochStatistics> epochs;
  // Window summary.
  Eigen::Vector3d position_1sigma_cam_km = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_1sigma_cam_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_1sigma_j2000_km = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_1sigma_j2000_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_mean_error_cam_km = Eigen::Vector3d::Zero();
  Eigen::Vector3d within_3sigma_fraction_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d within_3sigma_fraction_j2000 = Eigen::Vector3d::Zero();
  double anees = 0.0;
  Eigen::Vector2d anees_bounds = Eigen::Vector2d::Zero();
  double anees_epochs_inside = 0.0;
  double nis_mean = 0.0;
  Eigen::Vector2d nis_bounds = Eigen::Vector2d::Zero();
  double gated_fraction = 0.0;
  int window_epochs = 0;
  // A filter is called consistent only when both its ANEES and its NIS lie
  // in their 95 % regions (issue 13): an ANEES inside with the NIS outside
  // means a wrong measurement model whose errors P happens to cover.
  bool anees_inside() const {
    return anees >= anees_bounds.x() && anees <= anees_bounds.y();
  }
  bool nis_inside() const {
    return nis_mean >= nis_bounds.x() && nis_mean <= nis_bounds.y();
  }
  bool consistent() const { return anees_inside() && nis_inside(); }
};

// Accumulates run results one at a time, in run-index order.
class CampaignAccumulator {
 public:
  CampaignAccumulator(const std::vector<CampaignEpoch>& epochs,
                      double window_start_h);
  // Throws limbnav::Error if the run's epoch count differs.
  void Add(const RunResult& run);
  CampaignStatistics Finish() const;

 private:
  struct Welford3 {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Vector3d m2 = Eigen::Vector3d::Zero();
    Eigen::Vector3d sum_3sigma = Eigen::Vector3d::Zero();
    Eigen::Vector3d inside = Eigen::Vector3d::Zero();
    void Add(int n_after,
             const Eigen::Vector3d& err,
             const Eigen::Vector3d& sigma);
  };
  struct EpochAccumulator {
    int n = 0;
    Welford3 pos_cam, vel_cam, pos_j2000, vel_j2000;
    double nees_sum = 0.0;
    int nis_n = 0;
    double nis_sum = 0.0;
    int gated = 0;
  };
  std::vector<CampaignEpoch> epochs_;
  double window_start_h_;
  std::vector<EpochAccumulator> acc_;
  int runs_ = 0;
  std::vector<int> diverged_;
};

// summary.json (DESIGN.md contract keys plus extras; docs/mc.md). wall_s is
// written on a line of its own, last.
void WriteSummaryJson(const std::filesystem::path& path,
                      const CampaignStatistics& stats,
                      const std::string& config,
                      uint64_t seed,
                      double wall_s);
// epochs.csv (columns in docs/mc.md).
void WriteEpochsCsv(const std::filesystem::path& path,
                    const CampaignStatistics& stats);

}  // namespace limbnav

#endif  // LIMBNAV_MC_STATISTICS_H_
