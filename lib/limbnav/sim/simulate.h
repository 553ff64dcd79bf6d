// `limbnav simulate`: from a scenario to a dataset directory (DESIGN.md
// "Data flow"): DIR/scenario.yaml (the truth, every value explicit),
// DIR/calibration.yaml (the navigator's pre-flight calibration, with errors:
// sim/knowledge.h), DIR/frames.csv (knowledge columns and truth columns),
// DIR/trajectory.oem (truth), and, with images, DIR/images/{nominal,
// overexposed}/NNNN.png and DIR/str/<set>/NNNN.segments.csv; with star
// frames (imaging.star_frames) also DIR/star_frames.csv,
// DIR/images/stars/NNNN.png, DIR/images/stars/stars_truth.csv and
// DIR/str/stars/NNNN.segments.csv.
//
// The dataset is built in a staging directory beside DIR and renamed onto
// DIR only when complete, so a failed run leaves DIR as it was.
#ifndef LIMBNAV_SIM_SIMULATE_H_
#define LIMBNAV_SIM_SIMULATE_H_

#include <filesystem>
#include <string>
#include <vector>

#include "limbnav/io/calibration.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/io/star_frames_csv.h"
#include "limbnav/sim/imaging.h"
#include "limbnav/sim/scenario.h"
#include "limbnav/sim/trajectory.h"

namespace limbnav {

struct SimulateOptions {
  std::filesystem::path out_dir;  // DIR
  bool quiet = false;             // no progress output
  bool images = true;             // render images/{nominal,overexposed}
  bool segments = false;          // write str/<set>/NNNN.segments.csv
  std::vector<int> frames;        // frames to render (empty = all)
  int threads = 0;                // 0 = all cores
  bool exposure_sweep = false;    // also the imaging.exposure_sweep_ms sets
  // Replace an existing out_dir (else an existing, non-empty out_dir is
  // refused: a dataset and its results are never replaced by accident).
  bool overwrite = false;
  void Check() const;
};

struct SimulateSummary {
  int frames = 0;
  int frames_ok = 0;  // frames whose status is "ok"
  double range_min_km = 0.0, range_max_km = 0.0;
  double range_first_km = 0.0, range_last_km = 0.0;
  std::string calibration_source;  // "preflight" or "truth" (ideal world)
  double phase_first_deg = 0.0, phase_last_deg = 0.0;
  double halo_period_days = 0.0;
  int frames_rendered = 0;
  int star_frames = 0;  // star frames rendered (imaging.star_frames)
  double render_wall_s = 0.0;
  double wall_s = 0.0;
};

// The frames as the simulator makes them: what the navigator is given and
// what only the simulator knows, one of each per frame.
struct SimulatedFrames {
  std::vector<FrameKnowledge> knowledge;
  std::vector<FrameTruth> truth;
};

// Per frame: the true pointing (sim/attitude.h), the truth columns, and the
// knowledge: the attitude rotated by AttitudeKnowledgeErrors (none in the
// ideal world), the mounting of `calibration`, and the Sun direction from
// the ephemeris (Moon to Sun) in the camera frame of that knowledge.
SimulatedFrames BuildFrames(const Scenario& scenario,
                            const TruthTrajectory& truth,
                            const SensorCalibration& calibration);

// The star frames of scenario.imaging.star_frames (imaging.h): the epochs
// k % every_n_epochs == 0 among `selected` (empty = all frames), each
// pointed at R_x(offset) times the limb frame's true camera attitude, with
// its own attitude knowledge error (AttitudeKnowledgeErrors over the star
// frames' epochs, a seed of its own; none in the ideal world). Throws
// limbnav::Error if the Moon would be in a star frame's field of view.
struct SimulatedStarFrames {
  std::vector<StarFrameKnowledge> knowledge;
  std::vector<StarFrameTruth> truth;
  std::vector<StarFrameRender> render;
};
SimulatedStarFrames BuildStarFrames(const Scenario& scenario,
                                    const SimulatedFrames& frames,
                                    const SensorCalibration& calibration,
                                    const std::vector<int>& selected);

SimulateSummary RunSimulate(const Scenario& scenario,
                            const SimulateOptions& options);

}  // namespace limbnav

#endif  // LIMBNAV_SIM_SIMULATE_H_
