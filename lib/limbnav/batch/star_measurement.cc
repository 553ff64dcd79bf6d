#include "limbnav/batch/star_measurement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace limbnav {

namespace {

int Find(std::vector<int>* parent, int i) {
  while ((*parent)[i] != i) {
    (*parent)[i] = (*parent)[(*parent)[i]];
    i = (*parent)[i];
  }
  return i;
}

}  // namespace

std::vector<StarCentroid> StarCentroids(const SegmentSet& set,
                                        const StarCentroidOptions& options) {
  const std::vector<Segment>& s = set.segments;
  const int n = static_cast<int>(s.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  bool with_sum = false;
  for (const Segment& g : s) with_sum = with_sum || g.sum > 0.0;
  // Segments of the previous row are a contiguous range in readout order.
  int prev_begin = 0, prev_end = 0;  // [begin, end) of row r - 1
  int i = 0;
  while (i < n) {
    const int row = s[i].row;
    int j = i;
    while (j < n && s[j].row == row) ++j;
    const bool prev_adjacent =
        prev_end > prev_begin && s[prev_begin].row == row - 1;
    if (prev_adjacent) {
      for (int a = i; a < j; ++a) {
        for (int b = prev_begin; b < prev_end; ++b) {
          // 8-connected: overlap or diagonal touch.
          if (s[b].col_start <= s[a].col_end() + 1 &&
              s[a].col_start <= s[b].col_end() + 1) {
            parent[Find(&parent, a)] = Find(&parent, b);
          }
        }
      }
    }
    prev_begin = i;
    prev_end = j;
    i = j;
  }
  struct Acc {
    double w = 0.0, wu = 0.0, wv = 0.0;
    int pixels = 0, rows = 0, last_row = -1;
    bool border = false;
  };
  std::vector<int> index(n, -1);
  std::vector<Acc> acc;
  for (int k = 0; k < n; ++k) {
    const int root = Find(&parent, k);
    if (index[root] < 0) {
      index[root] = static_cast<int>(acc.size());
      acc.emplace_back();
    }
    Acc& a = acc[index[root]];
    const Segment& g = s[k];
    const double w = with_sum ? g.sum - g.length * options.background_dn
                              : static_cast<double>(g.length);
    a.w += w;
    a.wu += w * (g.col_start + 0.5 * (g.length - 1));
    a.wv += w * g.row;
    a.pixels += g.length;
    if (g.row != a.last_row) {
      ++a.rows;
      a.last_row = g.row;
    }
    a.border = a.border || g.row == 0 || g.row == options.height_px - 1 ||
               g.col_start == 0 || g.col_end() == options.width_px - 1;
  }
  std::vector<StarCentroid> out;
  for (const Acc& a : acc) {
    if (!(a.w > 0.0)) continue;
    StarCentroid c;
    c.uv_px = Eigen::Vector2d(a.wu / a.w, a.wv / a.w);
    c.signal_dn = a.w;
    c.pixels = a.pixels;
    c.rows = a.rows;
    c.touches_border = a.border;
    c.intensity_weighted = with_sum;
    out.push_back(c);
  }
  return out;
}

std::vector<std::pair<int, Eigen::Vector2d>> PredictStars(
    const StarCatalog& catalog,
    const Eigen::Matrix3d& cam_from_j2000,
    const CameraModel& camera,
    double margin_px) {
  // Only directions within the half-diagonal field plus a margin can land
  // on the detector (keeps the projection out of the region behind it).
  const double half_diagonal = std::atan(
      std::hypot((camera.width_px + 2.0 * margin_px) / camera.fx_px,
                 (camera.height_px + 2.0 * margin_px) / camera.fy_px) /
      2.0);
  const double min_z = std::cos(std::min(half_diagonal + 0.02, M_PI / 2));
  std::vector<std::pair<int, Eigen::Vector2d>> out;
  for (int i = 0; i < static_cast<int>(catalog.stars.size()); ++i) {
    const Eigen::Vector3d d = cam_from_j2000 * catalog.stars[i].dir_j2000;
    if (d.z() < min_z) continue;
    const auto uv = camera.Project(d);
    if (uv && camera.InDetector(*uv, -margin_px)) out.emplace_back(i, *uv);
  }
  return out;
}

std::vector<StarMatch> IdentifyStars(const std::vector<StarCentroid>& centroids,
                                     const StarCatalog& catalog,
                                     const Eigen::Matrix3d& cam_from_j2000,
                                     const CameraModel& camera,
                                     const StarIdentificationOptions& options) {
  const auto predicted =
      PredictStars(catalog, cam_from_j2000, camera, options.ambiguity_px);
  std::vector<StarMatch> matches;
  std::vector<int> used_by(catalog.stars.size(), -1);  // star -> match
  std::vector<bool> drop;
  for (int c = 0; c < static_cast<int>(centroids.size()); ++c) {
    const StarCentroid& centroid = centroids[c];
    if (centroid.touches_border || centroid.pixels < options.min_pixels) {
      continue;
    }
    double best = std::numeric_limits<double>::infinity(), second = best;
    int best_k = -1;
    for (int k = 0; k < static_cast<int>(predicted.size()); ++k) {
      const double d = (predicted[k].second - centroid.uv_px).norm();
      if (d < best) {
        second = best;
        best = d;
        best_k = k;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_k < 0 || best > options.gate_px || second < options.ambiguity_px) {
      continue;
    }
    const int star = predicted[best_k].first;
    if (used_by[star] >= 0) {  // two blobs on one star: neither is used
      drop[used_by[star]] = true;
      continue;
    }
    StarMatch m;
    m.centroid = c;
    m.hr = catalog.stars[star].hr;
    m.vmag = catalog.stars[star].vmag;
    m.dir_j2000 = catalog.stars[star].dir_j2000;
    m.uv_px = centroid.uv_px;
    m.predicted_px = predicted[best_k].second;
    used_by[star] = static_cast<int>(matches.size());
    matches.push_back(m);
    drop.push_back(false);
  }
  std::vector<StarMatch> kept;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    if (!drop[i]) kept.push_back(matches[i]);
  }
  return kept;
}

}  // namespace limbnav
