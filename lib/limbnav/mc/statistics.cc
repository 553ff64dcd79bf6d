#include "limbnav/mc/statistics.h"

#include <cmath>
#include <map>
#include <sstream>

#include "limbnav/filter/chi_square.h"
#include "limbnav/io/csv.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

constexpr int kNeesDof = 6;
constexpr int kNisDof = 3;

Eigen::Vector2d ChiSquareRegion(int runs, int dof) {
  if (runs <= 0) return Eigen::Vector2d::Zero();
  const double n = static_cast<double>(runs);
  return Eigen::Vector2d(ChiSquareQuantile(0.025, n * dof) / n,
                         ChiSquareQuantile(0.975, n * dof) / n);
}

std::string Json(double v) {
  if (!std::isfinite(v)) return "null";
  return FormatNumber(v);
}

std::string Json3(const Eigen::Vector3d& v) {
  std::string out("[");
  for (int i = 0; i < 3; ++i) {
    if (i > 0) out.append(", ");
    out.append(Json(v[i]));
  }
  out.append("]");
  return out;
}

std::string JsonString(const std::string& s) {
  std::ostringstream out;
  out << '"';
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out << '\\' << c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out << buf;
    } else {
      out << c;
    }
  }
  out << '"';
  return out.str();
}

}  // namespace

void CampaignAccumulator::Welford3::Add(int n_after,
                                        const Eigen::Vector3d& err,
                                        const Eigen::Vector3d& sigma) {
  const Eigen::Vector3d delta = err - mean;
  mean += delta / n_after;
  m2 += delta.cwiseProduct(err - mean);
  sum_3sigma += 3.0 * sigma;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(err[i]) <= 3.0 * sigma[i]) inside[i] += 1.0;
  }
}

CampaignAccumulator::CampaignAccumulator(
    const std::vector<CampaignEpoch>& epochs, double window_start_h)
    : epochs_(epochs), window_start_h_(window_start_h), acc_(epochs.size()) {}

void CampaignAccumulator::Add(const RunResult& run) {
  LIMBNAV_REQUIRE(run.epochs.size() == epochs_.size(),
                  "statistics: run "
                      << run.run_index << " has " << run.epochs.size()
                      << " epochs, the campaign " << epochs_.size());
  ++runs_;
  if (run.status != FilterStatus::kOk) {
    diverged_.push_back(run.run_index);
    return;
  }
  for (std::size_t k = 0; k < acc_.size(); ++k) {
    const RunEpochError& e = run.epochs[k];
    EpochAccumulator& a = acc_[k];
    if (e.measured) {
      ++a.nis_n;
      a.nis_sum += e.nis;
      if (e.gated) ++a.gated;
    }
    if (!e.has_estimate) continue;
    ++a.n;
    a.pos_cam.Add(a.n, e.pos_err_cam_km, e.pos_sigma_cam_km);
    a.vel_cam.Add(a.n, e.vel_err_cam_kms, e.vel_sigma_cam_kms);
    a.pos_j2000.Add(a.n, e.pos_err_j2000_km, e.pos_sigma_j2000_km);
    a.vel_j2000.Add(a.n, e.vel_err_j2000_kms, e.vel_sigma_j2000_kms);
    a.nees_sum += e.nees_rv;
  }
}

CampaignStatistics CampaignAccumulator::Finish() const {
  CampaignStatistics s;
  s.runs = runs_;
  s.runs_diverged = static_cast<int>(diverged_.size());
  s.diverged_runs = diverged_;
  s.runs_used = runs_ - s.runs_diverged;
  s.images = static_cast<int>(epochs_.size());
  s.window_start_h = window_start_h_;
  s.epochs.resize(epochs_.size());
  auto finish_axes = [](const Welford3& w, int n) {
    AxisStatistics a;
    if (n == 0) return a;
    a.mean = w.mean;
    if (n > 1) a.sigma = (w.m2 / (n - 1)).cwiseSqrt();
    a.filter_3sigma = w.sum_3sigma / n;
    a.within_3sigma = w.inside / n;
    return a;
  };
  Eigen::Vector3d var_pos_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d var_vel_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d var_pos_j2000 = Eigen::Vector3d::Zero();
  Eigen::Vector3d var_vel_j2000 = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_pos_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d inside_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d inside_j2000 = Eigen::Vector3d::Zero();
  std::map<int, Eigen::Vector2d> nees_regions;  // by N_k: quantiles are slow
  double pairs = 0.0;
  double anees_sum = 0.0;
  int anees_inside = 0;
  double nis_sum = 0.0;
  int nis_n = 0;
  int gated = 0;
  int window = 0;
  for (std::size_t k = 0; k < epochs_.size(); ++k) {
    const EpochAccumulator& a = acc_[k];
    EpochStatistics& e = s.epochs[k];
    e.frame = epochs_[k].frame;
    e.t_s = epochs_[k].t_s;
    e.runs = a.n;
    e.pos_cam_km = finish_axes(a.pos_cam, a.n);
    e.vel_cam_kms = finish_axes(a.vel_cam, a.n);
    e.pos_j2000_km = finish_axes(a.pos_j2000, a.n);
    e.vel_j2000_kms = finish_axes(a.vel_j2000, a.n);
    e.anees = a.n > 0 ? a.nees_sum / a.n : std::nan("");
    auto region = nees_regions.find(a.n);
    if (region == nees_regions.end()) {
      region = nees_regions.emplace(a.n, ChiSquareRegion(a.n, kNeesDof)).first;
    }
    e.anees_bounds = region->second;
    e.nis_runs = a.nis_n;
    e.nis_mean = a.nis_n > 0 ? a.nis_sum / a.nis_n : std::nan("");
    e.gated_fraction =
        a.nis_n > 0 ? static_cast<double>(a.gated) / a.nis_n : 0.0;
    if (e.t_s < window_start_h_ * 3600.0 || a.n == 0) continue;
    ++window;
    var_pos_cam += e.pos_cam_km.sigma.cwiseAbs2();
    var_vel_cam += e.vel_cam_kms.sigma.cwiseAbs2();
    var_pos_j2000 += e.pos_j2000_km.sigma.cwiseAbs2();
    var_vel_j2000 += e.vel_j2000_kms.sigma.cwiseAbs2();
    mean_pos_cam += e.pos_cam_km.mean;
    inside_cam += a.pos_cam.inside;
    inside_j2000 += a.pos_j2000.inside;
    pairs += a.n;
    anees_sum += e.anees;
    if (e.anees >= e.anees_bounds[0] && e.anees <= e.anees_bounds[1]) {
      ++anees_inside;
    }
    nis_sum += a.nis_sum;
    nis_n += a.nis_n;
    gated += a.gated;
  }
  s.window_epochs = window;
  if (window > 0) {
    s.position_1sigma_cam_km = (var_pos_cam / window).cwiseSqrt();
    s.velocity_1sigma_cam_mps = 1e3 * (var_vel_cam / window).cwiseSqrt();
    s.position_1sigma_j2000_km = (var_pos_j2000 / window).cwiseSqrt();
    s.velocity_1sigma_j2000_mps = 1e3 * (var_vel_j2000 / window).cwiseSqrt();
    s.position_mean_error_cam_km = mean_pos_cam / window;
    s.within_3sigma_fraction_cam = inside_cam / pairs;
    s.within_3sigma_fraction_j2000 = inside_j2000 / pairs;
    s.anees = anees_sum / window;
    s.anees_epochs_inside = static_cast<double>(anees_inside) / window;
  }
  s.anees_bounds = ChiSquareRegion(s.runs_used, kNeesDof);
  s.nis_mean = nis_n > 0 ? nis_sum / nis_n : std::nan("");
  s.nis_bounds = ChiSquareRegion(s.runs_used, kNisDof);
  s.gated_fraction = nis_n > 0 ? static_cast<double>(gated) / nis_n : 0.0;
  return s;
}

void WriteSummaryJson(const std::filesystem::path& path,
                      const CampaignStatistics& s,
                      const std::string& config,
                      uint64_t seed,
                      double wall_s) {
  std::ostringstream os;
  os << "{\n";
  os << "  \"runs\": " << s.runs << ",\n";
  os << "  \"runs_used\": " << s.runs_used << ",\n";
  os << "  \"runs_diverged\": " << s.runs_diverged << ",\n";
  os << "  \"diverged_run_indices\": [";
  for (std::size_t i = 0; i < s.diverged_runs.size(); ++i) {
    os << (i ? ", " : "") << s.diverged_runs[i];
  }
  os << "],\n";
  os << "  \"images\": " << s.images << ",\n";
  os << "  \"config\": " << JsonString(config) << ",\n";
  os << "  \"seed\": " << seed << ",\n";
  os << "  \"window_start_h\": " << Json(s.window_start_h) << ",\n";
  os << "  \"window_epochs\": " << s.window_epochs << ",\n";
  os << "  \"position_1sigma_cam_km\": " << Json3(s.position_1sigma_cam_km)
     << ",\n";
  os << "  \"velocity_1sigma_cam_mps\": " << Json3(s.velocity_1sigma_cam_mps)
     << ",\n";
  os << "  \"position_1sigma_j2000_km\": " << Json3(s.position_1sigma_j2000_km)
     << ",\n";
  os << "  \"velocity_1sigma_j2000_mps\": "
     << Json3(s.velocity_1sigma_j2000_mps) << ",\n";
  os << "  \"position_mean_error_cam_km\": "
     << Json3(s.position_mean_error_cam_km) << ",\n";
  os << "  \"within_3sigma_fraction_cam\": "
     << Json3(s.within_3sigma_fraction_cam) << ",\n";
  os << "  \"within_3sigma_fraction_j2000\": "
     << Json3(s.within_3sigma_fraction_j2000) << ",\n";
  os << "  \"anees\": " << Json(s.anees) << ",\n";
  os << "  \"anees_bounds\": [" << Json(s.anees_bounds[0]) << ", "
     << Json(s.anees_bounds[1]) << "],\n";
  os << "  \"anees_epochs_inside\": " << Json(s.anees_epochs_inside) << ",\n";
  os << "  \"nis_mean\": " << Json(s.nis_mean) << ",\n";
  os << "  \"nis_bounds\": [" << Json(s.nis_bounds[0]) << ", "
     << Json(s.nis_bounds[1]) << "],\n";
  os << "  \"consistent\": " << (s.consistent() ? "true" : "false") << ",\n";
  os << "  \"gated_fraction\": " << Json(s.gated_fraction) << ",\n";
  os << "  \"wall_s\": " << FormatNumber(wall_s, 3) << "\n";
  os << "}\n";
  WriteFileAtomic(path, os.str());
}

void WriteEpochsCsv(const std::filesystem::path& path,
                    const CampaignStatistics& s) {
  const char* ax[3] = {"x", "y", "z"};
  struct Group {
    const char* name;
    const char* unit;
    double scale;
    AxisStatistics EpochStatistics::*member;
  };
  const Group groups[4] = {
      {"pos_cam", "km", 1.0, &EpochStatistics::pos_cam_km},
      {"vel_cam", "mps", 1e3, &EpochStatistics::vel_cam_kms},
      {"pos_j2000", "km", 1.0, &EpochStatistics::pos_j2000_km},
      {"vel_j2000", "mps", 1e3, &EpochStatistics::vel_j2000_kms},
  };
  std::vector<std::string> columns = {"frame", "t_s", "t_h", "runs"};
  for (const Group& g : groups) {
    for (const char* a : ax) {
      const std::string base = std::string(g.name) + "_" + a;
      columns.push_back(base + "_err_mean_" + g.unit);
      columns.push_back(base + "_err_1sigma_" + g.unit);
      columns.push_back(base + "_filter_3sigma_" + g.unit);
      columns.push_back(base + "_within_3sigma");
    }
  }
  for (const char* c : {"anees",
                        "anees_lo",
                        "anees_hi",
                        "nis_runs",
                        "nis_mean",
                        "gated_fraction"}) {
    columns.push_back(c);
  }
  CsvWriter writer(path, columns);
  for (const EpochStatistics& e : s.epochs) {
    std::vector<std::string> cells = {std::to_string(e.frame),
                                      FormatNumber(e.t_s),
                                      FormatNumber(e.t_s / 3600.0),
                                      std::to_string(e.runs)};
    for (const Group& g : groups) {
      const AxisStatistics& a = e.*(g.member);
      for (int i = 0; i < 3; ++i) {
        cells.push_back(FormatNumber(g.scale * a.mean[i]));
        cells.push_back(FormatNumber(g.scale * a.sigma[i]));
        cells.push_back(FormatNumber(g.scale * a.filter_3sigma[i]));
        cells.push_back(FormatNumber(a.within_3sigma[i]));
      }
    }
    cells.push_back(FormatNumber(e.anees));
    cells.push_back(FormatNumber(e.anees_bounds[0]));
    cells.push_back(FormatNumber(e.anees_bounds[1]));
    cells.push_back(std::to_string(e.nis_runs));
    cells.push_back(FormatNumber(e.nis_mean));
    cells.push_back(FormatNumber(e.gated_fraction));
    writer.AddRow(cells);
  }
  writer.Commit();
}

}  // namespace limbnav
