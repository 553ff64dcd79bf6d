# The process stage (docs/process.md): the per-frame limb chain from STR
# outputs or images to measurements.csv, limb points and overlay pictures.
# An estimator: it reads the calibration file and the knowledge columns of
# frames.csv only, and links neither sim nor render (lib/limbnav/
# CMakeLists.txt checks it).
limbnav_add_library(NAME pipeline
  SRCS overexposure_correction.cc limb_topography.cc terrain_points.cc limb_profile.cc limb_chain.cc measurements_io.cc process.cc
       overlay.cc
  DEPS ip opnav str io camera moon astro util OpenCV::core OpenCV::imgproc
       OpenCV::imgcodecs Eigen3::Eigen)
# Test support: synthetic images and datasets made independently of the
# chain (a test library; it links sim to write a dataset's scenario).
limbnav_add_library(NAME pipeline_test_util
  SRCS pipeline_test_util.cc
  DEPS pipeline sim io camera)
limbnav_add_test(NAME pipeline_test
  SRCS overexposure_correction_test.cc process_test.cc
       limb_topography_test.cc limb_profile_test.cc
  DEPS pipeline pipeline_test_util sim)
