// star_frames.csv: the star frames of a dataset (docs/datasets.md, "Star
// frames"): extra long exposures pointed away from the Moon, whose images
// are DIR/images/stars/NNNN.png and whose STR segments are
// DIR/str/stars/NNNN.segments.csv (NNNN = the frame number, which is the
// epoch index of the limb frame the star frame accompanies).
//
// Knowledge columns (what a navigator has):
//   frame, epoch_utc, t_s, q_body_from_j2000_{w,x,y,z} (the attitude
//   knowledge of the star frame's own pointing, with its errors),
//   q_cam_from_body_{w,x,y,z} (the mounting knowledge of the calibration
//   file at the time of writing), exposure_s.
// Truth columns (simulated data only; read by statistics and tests):
//   true_q_cam_from_j2000_{w,x,y,z} (the rendering attitude),
//   stars_drawn (catalogue stars drawn on the detector).
// As with frames.csv, knowledge and truth are separate types and separate
// readers: an estimator calls ReadStarFrameKnowledge, which never looks at
// a truth column.
#ifndef LIMBNAV_IO_STAR_FRAMES_CSV_H_
#define LIMBNAV_IO_STAR_FRAMES_CSV_H_

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace limbnav {

struct StarFrameKnowledge {
  int frame = 0;
  std::string epoch_utc;
  double t_s = 0.0;  // seconds since the first frame's epoch
  Eigen::Quaterniond body_from_j2000 = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond cam_from_body = Eigen::Quaterniond::Identity();
  double exposure_s = 0.0;
};

struct StarFrameTruth {
  int frame = 0;
  Eigen::Quaterniond cam_from_j2000 = Eigen::Quaterniond::Identity();
  int stars_drawn = 0;
};

// `truth` is empty (recorded data) or one entry per frame, in order.
void WriteStarFramesCsv(const std::filesystem::path& path,
                        const std::vector<StarFrameKnowledge>& frames,
                        const std::vector<StarFrameTruth>& truth = {});
// Throws limbnav::Error naming file, line and column for a missing column,
// a non-unit quaternion, a non-positive exposure, or frame numbers that do
// not increase strictly.
std::vector<StarFrameKnowledge> ReadStarFrameKnowledge(
    const std::filesystem::path& path);
// Truth columns (statistics only); throws when they are absent.
std::vector<StarFrameTruth> ReadStarFrameTruth(
    const std::filesystem::path& path);

}  // namespace limbnav

#endif  // LIMBNAV_IO_STAR_FRAMES_CSV_H_
