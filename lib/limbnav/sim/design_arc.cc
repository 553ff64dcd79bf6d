#include "limbnav/sim/design_arc.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "limbnav/astro/cr3bp.h"
#include "limbnav/astro/ephemeris.h"
#include "limbnav/astro/frames.h"
#include "limbnav/astro/halo.h"
#include "limbnav/astro/time.h"
#include "limbnav/sim/trajectory.h"
#include "limbnav/util/error.h"
#include "limbnav/util/parallel.h"
#include "limbnav/util/progress.h"

namespace limbnav {

namespace {

constexpr int kArcSamples = 37;  // CR3BP samples along the arc

struct PhaseArc {
  double start_phase = 0.0;
  double dist_first_nd = 0.0, dist_last_nd = 0.0;
  double dist_min_nd = 0.0, dist_max_nd = 0.0;
  Eigen::Vector3d moon_to_sc_first_nd, moon_to_sc_last_nd;
};

struct EpochGeometry {
  double tdb_s = 0.0;
  double length_km = 0.0;         // Earth-Moon distance at the start
  double length_last_km = 0.0;    // and at the end of the arc
  Eigen::Vector3d sun_first_syn;  // Moon -> Sun, synodic axes, unit
  Eigen::Vector3d sun_last_syn;
};

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) *
         180.0 / M_PI;
}

double Score(const ArcTargets& t, double r0, double r1, double p0, double p1) {
  const auto sq = [](double x) { return x * x; };
  return sq((r0 / t.range_first_km - 1.0) / t.range_tolerance) +
         sq((r1 / t.range_last_km - 1.0) / t.range_tolerance) +
         sq((p0 - t.phase_first_deg) / t.phase_tolerance_deg) +
         sq((p1 - t.phase_last_deg) / t.phase_tolerance_deg);
}

Eigen::Vector3d SunInSynodic(double tdb_s) {
  const EarthMoonSynodicFrame frame = ComputeEarthMoonSynodicFrame(tdb_s);
  const SolarSystemSnapshot snap = ComputeSolarSystemSnapshot(tdb_s);
  const EphemerisState moon_to_sun = snap.Relative(
      EphemerisBody::kSun, EphemerisBody::kMoon, EphemerisFrame::kEclipJ2000);
  return (frame.eclip_from_syn.transpose() * moon_to_sun.r_km).normalized();
}

}  // namespace

void ArcSearch::Check() const {
  UtcIsoToTdbSeconds(from_utc);
  LIMBNAV_REQUIRE(days > 0.0, "design-arc: --days must be positive");
  LIMBNAV_REQUIRE(epoch_step_hours > 0.0,
                  "design-arc: epoch step must be positive");
  LIMBNAV_REQUIRE(phase_step > 0.0 && phase_step < 0.5,
                  "design-arc: phase step must be in (0, 0.5)");
  LIMBNAV_REQUIRE(verify >= 1, "design-arc: verify at least one candidate");
}

std::vector<ArcCandidate> DesignArc(const Scenario& base,
                                    const ArcTargets& targets,
                                    const ArcSearch& search) {
  search.Check();
  const Cr3bpSystem system;
  const HaloOrbit halo = ScenarioHalo(base);
  const Eigen::Vector3d moon_nd(1.0 - system.mu, 0.0, 0.0);
  const double duration_s = (base.num_frames() - 1) * base.step_s;
  const double duration_nd = Cr3bpSecondsToTime(system, duration_s);

  // (1) CR3BP arcs on the start-phase grid.
  const int num_phases = static_cast<int>(1.0 / search.phase_step);
  std::vector<PhaseArc> arcs(num_phases);
  SetProgressStage("design-arc (1/4)");
  Progress phase_progress(
      num_phases, "start phases (CR3BP arcs)", search.progress);
  ParallelFor(num_phases, 0, [&](int i) {
    PhaseArc& arc = arcs[i];
    arc.start_phase = i * search.phase_step;
    const double tau0 = ScenarioStartTau(halo, arc.start_phase);
    std::vector<double> taus(kArcSamples);
    for (int k = 0; k < kArcSamples; ++k) {
      taus[k] = tau0 + duration_nd * k / (kArcSamples - 1);
    }
    const auto states = HaloStatesAt(system, halo, taus);
    arc.dist_min_nd = 1e300;
    arc.dist_max_nd = 0.0;
    for (const auto& x : states) {
      const double d = (x.head<3>() - moon_nd).norm();
      arc.dist_min_nd = std::min(arc.dist_min_nd, d);
      arc.dist_max_nd = std::max(arc.dist_max_nd, d);
    }
    arc.dist_first_nd = (states.front().head<3>() - moon_nd).norm();
    arc.dist_last_nd = (states.back().head<3>() - moon_nd).norm();
    arc.moon_to_sc_first_nd = states.front().head<3>() - moon_nd;
    arc.moon_to_sc_last_nd = states.back().head<3>() - moon_nd;
    phase_progress.Advance();
  });
  phase_progress.Finish();

  // (2) Epoch geometry on the epoch grid.
  const double tdb_from = UtcIsoToTdbSeconds(search.from_utc);
  const int num_epochs =
      static_cast<int>(search.days * 24.0 / search.epoch_step_hours) + 1;
  std::vector<EpochGeometry> epochs(num_epochs);
  SetProgressStage("design-arc (2/4)");
  Progress epoch_progress(
      num_epochs, "epochs (ephemeris geometry)", search.progress);
  ParallelFor(num_epochs, 0, [&](int j) {
    EpochGeometry& e = epochs[j];
    e.tdb_s = tdb_from + j * search.epoch_step_hours * 3600.0;
    e.length_km = ComputeEarthMoonSynodicFrame(e.tdb_s).length_km;
    e.length_last_km =
        ComputeEarthMoonSynodicFrame(e.tdb_s + duration_s).length_km;
    e.sun_first_syn = SunInSynodic(e.tdb_s);
    e.sun_last_syn = SunInSynodic(e.tdb_s + duration_s);
    epoch_progress.Advance();
  });
  epoch_progress.Finish();

  // Predicted score of every pair; keep the best per epoch.
  std::vector<ArcCandidate> predicted(num_epochs);
  ParallelFor(num_epochs, 0, [&](int j) {
    const EpochGeometry& e = epochs[j];
    ArcCandidate best;
    best.score = 1e300;
    for (const PhaseArc& arc : arcs) {
      const double r0 = arc.dist_first_nd * e.length_km;
      const double r1 = arc.dist_last_nd * e.length_last_km;
      const double p0 = AngleDeg(arc.moon_to_sc_first_nd, e.sun_first_syn);
      const double p1 = AngleDeg(arc.moon_to_sc_last_nd, e.sun_last_syn);
      const double score = Score(targets, r0, r1, p0, p1);
      if (score < best.score) {
        best.epoch_utc = TdbSecondsToUtcIso(e.tdb_s);
        best.start_phase = arc.start_phase;
        best.range_first_km = r0;
        best.range_last_km = r1;
        best.range_min_km = arc.dist_min_nd * e.length_km;
        best.range_max_km = arc.dist_max_nd * e.length_km;
        best.phase_first_deg = p0;
        best.phase_last_deg = p1;
        best.score = score;
      }
    }
    predicted[j] = best;
  });
  std::sort(predicted.begin(),
            predicted.end(),
            [](const ArcCandidate& a, const ArcCandidate& b) {
              return a.score < b.score;
            });
  // Distinct candidates: at least a day apart.
  std::vector<ArcCandidate> shortlist;
  for (const ArcCandidate& c : predicted) {
    if (static_cast<int>(shortlist.size()) >= search.verify) break;
    const double t = UtcIsoToTdbSeconds(c.epoch_utc);
    bool distinct = true;
    for (const ArcCandidate& s : shortlist) {
      distinct =
          distinct && std::abs(UtcIsoToTdbSeconds(s.epoch_utc) - t) > 86400.0;
    }
    if (distinct) shortlist.push_back(c);
  }

  // (3) Full truth for the shortlist, each refined by a Nelder-Mead search
  // (Nelder and Mead 1965) over (epoch offset, start phase) on the full
  // truth's score. The refinement propagates the same dynamics but asks for
  // the first and the last frame only (the score needs no others), which
  // frees the integrator from stopping at every frame: about 15 times
  // faster, the same ranges to 1e-6 km. The refined candidates are then
  // re-run on every frame (range_min_km, range_max_km).
  Scenario ends_only = base;
  ends_only.duration_s = duration_s;
  ends_only.step_s = duration_s;
  const auto evaluate = [&](const std::string& epoch_utc,
                            double start_phase,
                            bool every_frame = false) {
    Scenario s = every_frame ? base : ends_only;
    s.epoch_utc = epoch_utc;
    s.orbit.start_phase = start_phase - std::floor(start_phase);
    const TruthTrajectory truth = GenerateTruthTrajectory(s, &halo);
    ArcCandidate c;
    c.epoch_utc = epoch_utc;
    c.start_phase = s.orbit.start_phase;
    c.range_min_km = 1e300;
    for (const auto& sample : truth.samples) {
      c.range_min_km = std::min(c.range_min_km, sample.range_km);
      c.range_max_km = std::max(c.range_max_km, sample.range_km);
    }
    c.range_first_km = truth.samples.front().range_km;
    c.range_last_km = truth.samples.back().range_km;
    c.phase_first_deg = truth.samples.front().phase_deg;
    c.phase_last_deg = truth.samples.back().phase_deg;
    c.score = Score(targets,
                    c.range_first_km,
                    c.range_last_km,
                    c.phase_first_deg,
                    c.phase_last_deg);
    return c;
  };
  SetProgressStage("design-arc (3/4)");
  Progress refine_progress(static_cast<int>(shortlist.size()),
                           "candidates refined on the full truth (Nelder-Mead)",
                           search.progress);
  ParallelFor(static_cast<int>(shortlist.size()), 0, [&](int i) {
    const double tdb0 = UtcIsoToTdbSeconds(shortlist[i].epoch_utc);
    // Epochs are kept on whole minutes so the scenario file reads cleanly.
    const auto at = [&](const Eigen::Vector2d& p) {
      const double minutes = std::round(p.x() * 60.0);
      return evaluate(TdbSecondsToUtcIso(tdb0 + 60.0 * minutes),
                      std::round(p.y() * 1e5) / 1e5);
    };
    std::vector<Eigen::Vector2d> simplex = {
        {0.0, shortlist[i].start_phase},
        {search.epoch_step_hours, shortlist[i].start_phase},
        {0.0, shortlist[i].start_phase + search.phase_step}};
    std::vector<ArcCandidate> values;
    for (const auto& p : simplex) values.push_back(at(p));
    for (int iteration = 0; iteration < search.refine_iterations; ++iteration) {
      std::array<int, 3> order = {0, 1, 2};
      std::sort(order.begin(), order.end(), [&](int a, int b) {
        return values[a].score < values[b].score;
      });
      const int best = order[0], mid = order[1], worst = order[2];
      const Eigen::Vector2d centroid = 0.5 * (simplex[best] + simplex[mid]);
      const Eigen::Vector2d reflected = 2.0 * centroid - simplex[worst];
      const ArcCandidate r = at(reflected);
      if (r.score < values[best].score) {
        const Eigen::Vector2d expanded = 3.0 * centroid - 2.0 * simplex[worst];
        const ArcCandidate e = at(expanded);
        simplex[worst] = e.score < r.score ? expanded : reflected;
        values[worst] = e.score < r.score ? e : r;
      } else if (r.score < values[mid].score) {
        simplex[worst] = reflected;
        values[worst] = r;
      } else {
        const Eigen::Vector2d contracted = 0.5 * (centroid + simplex[worst]);
        const ArcCandidate c = at(contracted);
        if (c.score < values[worst].score) {
          simplex[worst] = contracted;
          values[worst] = c;
        } else {  // shrink towards the best
          for (int k : {mid, worst}) {
            simplex[k] = 0.5 * (simplex[k] + simplex[best]);
            values[k] = at(simplex[k]);
          }
        }
      }
    }
    shortlist[i] =
        *std::min_element(values.begin(),
                          values.end(),
                          [](const ArcCandidate& a, const ArcCandidate& b) {
                            return a.score < b.score;
                          });
    refine_progress.Advance();
  });
  refine_progress.Finish();
  // (4) Newton's method on the two range equations r(first) = target and
  // r(last) = target over (epoch, start phase), with finite-difference
  // Jacobians on the full truth; the phase angles follow. Kept when it
  // lowers the score.
  SetProgressStage("design-arc (4/4)");
  Progress newton_progress(static_cast<int>(shortlist.size()),
                           "candidates solved (Newton) and run on every frame",
                           search.progress);
  ParallelFor(static_cast<int>(shortlist.size()), 0, [&](int i) {
    double tdb = UtcIsoToTdbSeconds(shortlist[i].epoch_utc);
    double phase = shortlist[i].start_phase;
    const auto residual = [&](double t, double p, ArcCandidate* c) {
      *c = evaluate(TdbSecondsToUtcIso(t), p);
      return Eigen::Vector2d(c->range_first_km / targets.range_first_km - 1.0,
                             c->range_last_km / targets.range_last_km - 1.0);
    };
    ArcCandidate current;
    Eigen::Vector2d f = residual(tdb, phase, &current);
    for (int iteration = 0; iteration < 8 && f.norm() > 1e-5; ++iteration) {
      ArcCandidate scratch;
      const double dt_s = 600.0, dp = 2e-4;
      Eigen::Matrix2d jacobian;
      jacobian.col(0) = (residual(tdb + dt_s, phase, &scratch) - f) / dt_s;
      jacobian.col(1) = (residual(tdb, phase + dp, &scratch) - f) / dp;
      Eigen::Vector2d step = -jacobian.fullPivLu().solve(f);
      if (!step.allFinite()) break;
      // Limit the step to 1 day and 0.01 of the period.
      const double scale = std::max(
          {1.0, std::abs(step.x()) / 86400.0, std::abs(step.y()) / 0.01});
      step /= scale;
      tdb += step.x();
      phase += step.y();
      f = residual(tdb, phase, &current);
    }
    // Round the epoch to the second for a clean scenario file.
    tdb = UtcIsoToTdbSeconds(TdbSecondsToUtcIso(std::round(tdb)).substr(0, 19));
    residual(tdb, std::round(phase * 1e6) / 1e6, &current);
    if (current.score < shortlist[i].score) shortlist[i] = current;
    // (5) The figures on every frame, at the epoch rounded to the whole UTC
    // second (TDB -> UTC conversions leave strings like 08:07:59.999).
    const std::string epoch_utc =
        TdbSecondsToUtcIso(UtcIsoToTdbSeconds(shortlist[i].epoch_utc) + 0.5)
            .substr(0, 19);
    shortlist[i] =
        evaluate(epoch_utc, shortlist[i].start_phase, /*every_frame=*/true);
    newton_progress.Advance();
  });
  newton_progress.Finish();
  SetProgressStage("");
  std::sort(shortlist.begin(),
            shortlist.end(),
            [](const ArcCandidate& a, const ArcCandidate& b) {
              return a.score < b.score;
            });
  // Refinements started from different predictions can end on the same
  // arc: keep the best of those within a day of each other.
  std::vector<ArcCandidate> arcs_found;
  for (const ArcCandidate& c : shortlist) {
    const double t = UtcIsoToTdbSeconds(c.epoch_utc);
    const bool distinct = std::none_of(
        arcs_found.begin(), arcs_found.end(), [&](const ArcCandidate& a) {
          return std::abs(UtcIsoToTdbSeconds(a.epoch_utc) - t) <= 86400.0;
        });
    if (distinct) arcs_found.push_back(c);
  }
  return arcs_found;
}

}  // namespace limbnav
