// limbnav locate: the Moon's (or a body's) position in the camera frame
// from a list of limb points in pixels (Christian-Robinson with its
// covariance, lib/limbnav/opnav/locate.h). Output: one JSON object on
// stdout, or in --out.
#include "limbnav/opnav/locate.h"

#include <gflags/gflags.h>

#include <cstdio>
#include <sstream>

#include "apps/command.h"
#include "apps/common_flags.h"
#include "limbnav/io/camera_io.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

DEFINE_string(points,
              "",
              "Limb points CSV: header u_px,v_px[,sigma_px], distorted pixels "
              "(example: datasets/examples/limb_points_example.csv).");
DEFINE_string(camera,
              "",
              "Camera file of the points (calibration/cameras/*.yaml).");
DEFINE_string(body,
              "moon",
              "moon (sphere of 1737.4 km), a radius in km, or semi-axes a,b,c "
              "in km (principal axes along the camera axes).");
DEFINE_double(sigma_px,
              1.0,
              "Pixel noise of points without a sigma_px column.");

namespace limbnav {

namespace {

HorizonBody ParseBody(const std::string& text) {
  if (text == "moon") return HorizonBody::Sphere(1737.4);
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    LIMBNAV_REQUIRE(!item.empty() && *end == '\0' && v > 0.0,
                    "--body: '" << item << "' is not a positive radius in km");
    values.push_back(v);
  }
  LIMBNAV_REQUIRE(
      values.size() == 1 || values.size() == 3,
      "--body: expected moon, R or a,b,c (km), got '" << text << "'");
  if (values.size() == 1) return HorizonBody::Sphere(values[0]);
  return HorizonBody::Ellipsoid(
      Eigen::Vector3d(values[0], values[1], values[2]),
      Eigen::Matrix3d::Identity());
}

}  // namespace

int LocateMain() {
  RequireNoPositionalArgs("locate");
  LIMBNAV_REQUIRE(!FLAGS_points.empty(),
                  "--points: a limb points file is required");
  LIMBNAV_REQUIRE(!FLAGS_camera.empty(), "--camera: a camera file is required");
  LocateOptions options;
  options.camera = LoadCameraFile(FLAGS_camera);
  options.body = ParseBody(FLAGS_body);
  options.default_sigma_px = FLAGS_sigma_px;
  options.Check();
  const LocateResult result = LocateFile(FLAGS_points, options);
  const std::string json = result.ToJson() + "\n";
  if (FLAGS_out.empty()) {
    std::fputs(json.c_str(), stdout);
  } else {
    WriteFileAtomic(FLAGS_out, json);
  }
  return result.ok() ? 0 : kExitNoEstimate;
}

}  // namespace limbnav
