# astro <- util (DESIGN.md). Two groups of sources, kept apart so they can be
# worked on independently: ephemerides/time/frames/dynamics, and
# integrators/CR3BP/halo orbits.
set(ASTRO_EPHEM_SRCS
  time.cc ephemeris.cc frames.cc dynamics.cc nav_dynamics.cc star_catalog.cc
)
set(ASTRO_EPHEM_TESTS
  time_test.cc ephemeris_test.cc frames_test.cc dynamics_test.cc
  star_catalog_test.cc
)
set(ASTRO_CR3BP_SRCS
  integrators.cc cr3bp.cc halo.cc
)
set(ASTRO_CR3BP_TESTS
  integrators_test.cc cr3bp_test.cc halo_test.cc
)
limbnav_add_library(NAME astro
  SRCS ${ASTRO_EPHEM_SRCS} ${ASTRO_CR3BP_SRCS} astro.cc
  DEPS util Eigen3::Eigen PkgConfig::ERFA)
if(ASTRO_EPHEM_TESTS OR ASTRO_CR3BP_TESTS)
  limbnav_add_test(NAME astro_test
    SRCS ${ASTRO_EPHEM_TESTS} ${ASTRO_CR3BP_TESTS}
    DEPS astro)
endif()
