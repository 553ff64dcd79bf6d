# batch <- opnav, astro, io, Ceres (DESIGN.md "Layout"): the arc least
# squares with calibration, covariance and observability.
limbnav_add_library(NAME batch
  SRCS dynamics_residual.cc single_shooting.cc limb_point_cost.cc
       marginal_covariance.cc batch.cc batch_io.cc star_measurement.cc
  DEPS opnav astro io str camera util Ceres::ceres Eigen3::Eigen)
# The synthetic arc of the batch's tests and benchmark: it makes truth, so
# it is a library of its own that the batch library does not link.
limbnav_add_library(NAME batch_synthetic
  SRCS synthetic.cc
  DEPS batch astro camera util Eigen3::Eigen)
limbnav_add_test(NAME batch_test
  SRCS limb_residual_test.cc limb_point_cost_test.cc dynamics_residual_test.cc
       single_shooting_test.cc marginal_covariance_test.cc batch_test.cc
       batch_io_test.cc star_measurement_test.cc star_residual_test.cc
  DEPS batch batch_synthetic)
