#include "limbnav/pipeline/terrain_points.h"

#include <algorithm>
#include <optional>

namespace limbnav {

TerrainPointsResult MovePointsOntoSphereLimb(
    const CameraModel& camera,
    const std::vector<Eigen::Vector2d>& points_px,
    const Eigen::Vector3d& moon_in_cam_km,
    double radius_km,
    const LimbTerrainFrame& terrain,
    const LimbTopographyOptions& options) {
  TerrainPointsResult result;
  result.points_px = points_px;
  if (points_px.empty()) return result;
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(points_px.size());
  for (const Eigen::Vector2d& p : points_px) {
    const std::optional<Eigen::Vector3d> ray = camera.PixelToRay(p);
    if (!ray) return result;
    rays.push_back(*ray);
  }
  LimbTopographyStats stats;
  const std::vector<Eigen::Vector3d> moved = RemoveLimbTopography(
      rays, moon_in_cam_km, radius_km, terrain, options, camera.fx_px, &stats);
  if (!stats.applied) return result;
  std::vector<Eigen::Vector2d> out;
  out.reserve(moved.size());
  double sum = 0.0, largest = 0.0;
  for (size_t i = 0; i < moved.size(); ++i) {
    const std::optional<Eigen::Vector2d> q = camera.Project(moved[i]);
    if (!q) return result;
    const double shift = (*q - points_px[i]).norm();
    sum += shift;
    largest = std::max(largest, shift);
    out.push_back(*q);
  }
  result.applied = true;
  result.points_px = std::move(out);
  result.mean_shift_px = sum / static_cast<double>(moved.size());
  result.max_shift_px = largest;
  return result;
}

}  // namespace limbnav
