# render <- moon, camera (DESIGN.md): the world. The Moon's ray caster (on
# the moon module's shape map, orientation and photometry) and the sensor
# (stars, PSF, detector, over-exposure). Never linked by an estimator
# (lib/limbnav/CMakeLists.txt checks it).
set(RENDER_MOON_SRCS
  moon_renderer.cc
  roughness.cc
)
set(RENDER_MOON_TESTS
  moon_renderer_test.cc
  roughness_test.cc
)
set(RENDER_SENSOR_SRCS
  star_field.cc
  sensor.cc
  overexposure.cc
)
set(RENDER_SENSOR_TESTS
  star_field_test.cc
  sensor_test.cc
  overexposure_test.cc
)
limbnav_add_library(NAME render
  SRCS radiometry.cc ${RENDER_MOON_SRCS} ${RENDER_SENSOR_SRCS}
  DEPS moon camera astro util OpenCV::core OpenCV::imgproc Eigen3::Eigen)
if(RENDER_MOON_TESTS OR RENDER_SENSOR_TESTS)
  limbnav_add_test(NAME render_test
    SRCS ${RENDER_MOON_TESTS} ${RENDER_SENSOR_TESTS}
    DEPS render)
endif()
