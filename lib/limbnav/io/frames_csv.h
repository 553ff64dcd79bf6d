// frames.csv (DESIGN.md "File contracts"): one row per frame with what a
// navigator knows of it (the epoch, the attitude knowledge, the mounting
// knowledge, the Sun direction computed from them) and, for simulated data
// only, the truth columns.
//
// Knowledge and truth are separate types, read by separate functions:
// every estimating stage reads FrameKnowledge only (ReadFrameKnowledge
// never looks at a truth column); FrameTruth (ReadFrameTruth) is for
// statistics, tests and reports. Positions are relative to the Earth-Moon
// barycentre in J2000 axes; moon_in_cam is the Moon's centre in the TRUE
// camera frame; center/radius are the true limb circle in the distorted
// image of the TRUE camera (camera/limb.h); alpha_sun_deg follows
// ip/light.h.
#ifndef LIMBNAV_IO_FRAMES_CSV_H_
#define LIMBNAV_IO_FRAMES_CSV_H_

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace limbnav {

// What the navigator knows of a frame.
struct FrameKnowledge {
  int frame = 0;
  std::string epoch_utc;
  double t_s = 0.0;  // seconds since the first frame's epoch
  // Attitude knowledge (the attitude solution, with its errors).
  Eigen::Quaterniond body_from_j2000 = Eigen::Quaterniond::Identity();
  // Mounting knowledge at the time the file was written (the calibration
  // file's; an estimator takes the mounting from its calibration file).
  Eigen::Quaterniond cam_from_body = Eigen::Quaterniond::Identity();
  // Unit Moon -> Sun direction from the ephemeris, in the camera frame of
  // the attitude and mounting knowledge.
  Eigen::Vector3d sun_in_cam = Eigen::Vector3d::UnitZ();
  // "ok", or why the frame has no usable image (e.g. "moon_outside_fov").
  std::string status = "ok";
};

// What only the simulator knows of a frame.
struct FrameTruth {
  int frame = 0;
  Eigen::Vector3d r_sc_j2000_km = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_sc_j2000_kms = Eigen::Vector3d::Zero();
  Eigen::Vector3d r_moon_j2000_km = Eigen::Vector3d::Zero();
  double range_km = 0.0;
  double phase_deg = 0.0;
  Eigen::Vector3d moon_in_cam_km = Eigen::Vector3d::Zero();
  double center_u_px = 0.0;
  double center_v_px = 0.0;
  double radius_px = 0.0;
  double alpha_sun_deg = 0.0;
  // The rendering attitude: true camera from J2000 (true mounting times
  // true body attitude); columns true_q_cam_from_j2000_{w,x,y,z}.
  Eigen::Quaterniond cam_from_j2000 = Eigen::Quaterniond::Identity();
};

// Writes frames.csv; `truth` is empty (recorded data) or has one entry per
// frame, in the same order.
void WriteFramesCsv(const std::filesystem::path& path,
                    const std::vector<FrameKnowledge>& frames,
                    const std::vector<FrameTruth>& truth = {});
// Reads the knowledge columns (errors name file, line, column; frames must
// be strictly increasing in frame number and t_s). Truth columns, present or
// not, are never read.
std::vector<FrameKnowledge> ReadFrameKnowledge(
    const std::filesystem::path& path);
// True when every truth column is present.
bool FramesCsvHasTruth(const std::filesystem::path& path);
// Reads the truth columns (statistics only); throws limbnav::Error naming
// the file when they are absent.
std::vector<FrameTruth> ReadFrameTruth(const std::filesystem::path& path);

// The knowledge columns of frames.csv, in file order (for tests and tools
// that strip the truth from a dataset).
const std::vector<std::string>& FrameKnowledgeColumns();
const std::vector<std::string>& FrameTruthColumns();

class CsvTable;
// Quaternion columns PREFIX_{w,x,y,z}, shared by the frame tables
// (frames.csv, star_frames.csv): appended as four cells with w >= 0 (q and
// -q are the same rotation), 17 significant digits; read back as a unit
// quaternion (throws limbnav::Error naming file, line and prefix when the
// norm is not 1 to 1e-6).
void AppendQuaternionCells(const Eigen::Quaterniond& q,
                           std::vector<std::string>* cells);
Eigen::Quaterniond ReadUnitQuaternion(const CsvTable& table,
                                      int row,
                                      const std::string& prefix,
                                      const std::filesystem::path& path);

}  // namespace limbnav

#endif  // LIMBNAV_IO_FRAMES_CSV_H_
