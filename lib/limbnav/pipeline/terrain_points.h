// Limb points moved onto the reference sphere's limb: the chain's
// topography correction (limb_topography.h) applied to a frame's points in
// distorted pixels, for an estimator that has no shape model of its own
// (the batch, docs/batch.md "The terrain along the limb"). limb_points
// files are written before the topography correction (docs/process.md), so
// their points carry the terrain silhouette's +-0.3 px of structure along
// the limb; a constant radius bias absorbs only its mean.
//
// Each point becomes a ray of `camera` (PixelToRay), the ray is rotated in
// its plane through the Moon's centre by beta_0 - beta_t at the first
// estimate moon_in_cam_km (RemoveLimbTopography), and projected back
// (Project). Knowledge only: the first estimate is the chain's
// (measurements.csv), the orientation from the attitude knowledge and the
// calibration file's mounting, the map the calibration file names.
#ifndef LIMBNAV_PIPELINE_TERRAIN_POINTS_H_
#define LIMBNAV_PIPELINE_TERRAIN_POINTS_H_

#include <Eigen/Core>
#include <vector>

#include "limbnav/camera/camera_model.h"
#include "limbnav/pipeline/limb_topography.h"

namespace limbnav {

struct TerrainPointsResult {
  // False when the first estimate is unusable or a point could not be
  // turned into a ray and back: `points_px` is then the input, unchanged.
  bool applied = false;
  std::vector<Eigen::Vector2d> points_px;  // distorted pixels
  // Mean and largest |shift| of the points [px], statistics only.
  double mean_shift_px = 0.0;
  double max_shift_px = 0.0;
};

TerrainPointsResult MovePointsOntoSphereLimb(
    const CameraModel& camera,
    const std::vector<Eigen::Vector2d>& points_px,
    const Eigen::Vector3d& moon_in_cam_km,
    double radius_km,
    const LimbTerrainFrame& terrain,
    const LimbTopographyOptions& options = {});

}  // namespace limbnav

#endif  // LIMBNAV_PIPELINE_TERRAIN_POINTS_H_
