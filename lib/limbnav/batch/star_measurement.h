// Star measurements of a star frame (docs/batch.md, "Star frames"): from the
// STR's segments to identified catalogue stars, with knowledge only (the
// segments, the frame's attitude knowledge, the calibration file's camera
// and mounting, the catalogue).
//
// Centroids: segments are grouped into blobs (8-connected: a segment joins
// a segment of the row above when their column ranges overlap or touch
// diagonally). A blob's centroid is
//   v = sum_i w_i row_i / sum_i w_i,
//   u = sum_i w_i (col_start_i + (length_i - 1) / 2) / sum_i w_i,
// with w_i = sum_i - length_i background_dn (the segment's signal above
// the background: the detector bias plus the mean dark signal of the
// exposure, from the calibration file) when the segments carry sums, else w_i =
// length_i. So the row coordinate is intensity weighted, while within a row the
// STR's segments give no pixel values and the column of a segment is its
// geometric midpoint. For a star symmetric about its centre both are
// exact when the centre is on a pixel centre or a pixel boundary; between
// them the column midpoint is quantised (errors up to 0.5 px per row,
// averaged over the blob's rows), which the residual's sigma has to hold.
//
// Identification: every catalogue star is projected through cam_from_body
// * body_from_j2000 (knowledge) and the camera; a centroid is matched to
// the nearest predicted star within gate_px, and rejected when another
// catalogue star (of any magnitude) is predicted within ambiguity_px of it
// (a double star or a wrong neighbour could give the blob), or when two
// centroids fall on one star. Blobs touching the detector border or with
// fewer than min_pixels pixels are not used.
#ifndef LIMBNAV_BATCH_STAR_MEASUREMENT_H_
#define LIMBNAV_BATCH_STAR_MEASUREMENT_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "limbnav/astro/star_catalog.h"
#include "limbnav/camera/camera_model.h"
#include "limbnav/str/str_types.h"

namespace limbnav {

struct StarCentroid {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // distorted pixel
  double signal_dn = 0.0;  // sum of w_i (DN above bias, or pixels)
  int pixels = 0;
  int rows = 0;
  bool touches_border = false;
  bool intensity_weighted = false;  // the segments had sums
};

struct StarCentroidOptions {
  double background_dn = 0.0;  // bias + mean dark signal [DN]
  int width_px = 1024;         // detector size, for the border test
  int height_px = 1024;
};

// Blobs and centroids of one frame's segments (in readout order).
std::vector<StarCentroid> StarCentroids(const SegmentSet& segments,
                                        const StarCentroidOptions& options);

struct StarIdentificationOptions {
  double gate_px = 5.0;        // largest centroid - prediction distance
  double ambiguity_px = 10.0;  // no other catalogue star this close
  int min_pixels = 3;          // smaller blobs are not used
};

struct StarMatch {
  int centroid = 0;  // index into the centroids
  int hr = 0;        // catalogue number
  double vmag = 0.0;
  Eigen::Vector3d dir_j2000 = Eigen::Vector3d::UnitZ();
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // measured centroid
  Eigen::Vector2d predicted_px = Eigen::Vector2d::Zero();
};

// Predicted pixel of every catalogue star in front of the camera and
// within margin_px of the detector (index into catalog.stars, pixel).
std::vector<std::pair<int, Eigen::Vector2d>> PredictStars(
    const StarCatalog& catalog,
    const Eigen::Matrix3d& cam_from_j2000,
    const CameraModel& camera,
    double margin_px);

std::vector<StarMatch> IdentifyStars(const std::vector<StarCentroid>& centroids,
                                     const StarCatalog& catalog,
                                     const Eigen::Matrix3d& cam_from_j2000,
                                     const CameraModel& camera,
                                     const StarIdentificationOptions& options);

}  // namespace limbnav

#endif  // LIMBNAV_BATCH_STAR_MEASUREMENT_H_
