// Choosing where a scenario's arc sits: the epoch and the halo start phase
// that reproduce a wanted geometry (range from the Moon and Sun-Moon-
// spacecraft phase angle at the first and the last frame).
// `limbnav design-arc` runs it; the default scenario's epoch_utc and
// start_phase come from it (docs/scenario.md).
//
// Search: (1) on a grid of start phases, the CR3BP arc's Moon distances in
// units of the Earth-Moon distance; (2) on a grid of epochs, the
// instantaneous Earth-Moon distance and the Sun direction in the synodic
// frame at the first and last frame, which with (1) predict range and phase
// for every (epoch, phase) pair; (3) the best-scoring pairs (`verify` of
// them, at least a day apart) are re-run with the full ephemeris truth
// (GenerateTruthTrajectory, first and last frame only), refined there by a
// Nelder-Mead search and Newton's method over epoch and start phase, re-run
// on every frame, and ranked.
//
// The CR3BP prediction ranks imperfectly: on the default 1100-day search
// the two receding arcs that meet the reference study's figures
// (2024-05-28, 2025-07-15) are its 19th and 20th distinct candidates, so
// `verify` defaults to 40.
#ifndef LIMBNAV_SIM_DESIGN_ARC_H_
#define LIMBNAV_SIM_DESIGN_ARC_H_

#include <string>
#include <vector>

#include "limbnav/sim/scenario.h"

namespace limbnav {

struct ArcTargets {
  double range_first_km = 44426.0;  // reference study: receding from
  double range_last_km = 71609.0;   // 44,426 km to 71,609 km
  double phase_first_deg = 90.0;    // phase angle at the first/last frame
  double phase_last_deg = 40.0;
  // Scales of the score (its terms are squared errors over these).
  double range_tolerance = 0.01;  // relative
  double phase_tolerance_deg = 5.0;
};

struct ArcSearch {
  std::string from_utc = "2024-01-01T00:00:00";  // first epoch tried
  double days = 1100.0;                          // span of epochs tried
  double epoch_step_hours = 1.0;
  double phase_step = 0.002;   // start_phase grid
  int verify = 40;             // candidates re-run with the full truth
  int refine_iterations = 40;  // Nelder-Mead iterations per candidate
  bool progress = false;       // progress of each stage on stderr
  void Check() const;
};

struct ArcCandidate {
  std::string epoch_utc;
  double start_phase = 0.0;
  double range_first_km = 0.0, range_last_km = 0.0;
  double range_min_km = 0.0, range_max_km = 0.0;
  double phase_first_deg = 0.0, phase_last_deg = 0.0;
  double score = 0.0;  // sum of squared errors over tolerances (< 4: all in)
};

// Best candidates first, scored on the full truth; a candidate within a day
// of a better one is dropped (two predictions refined to the same arc), so
// fewer than search.verify may come back.
std::vector<ArcCandidate> DesignArc(const Scenario& base,
                                    const ArcTargets& targets,
                                    const ArcSearch& search);

}  // namespace limbnav

#endif  // LIMBNAV_SIM_DESIGN_ARC_H_
