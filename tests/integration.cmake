# Integration tests across modules.
limbnav_add_test(NAME simulate_integration_test
  SRCS simulate_integration_test.cc
  DEPS sim)
limbnav_add_test(NAME cli_test
  SRCS cli_test.cc
  DEPS util)
target_compile_definitions(cli_test PRIVATE
  LIMBNAV_BINARY="$<TARGET_FILE:limbnav>"
  LIMBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test limbnav)
limbnav_add_test(NAME imaging_integration_test
  SRCS imaging_integration_test.cc
  DEPS sim)

# Every package the configure step found is installed by
# scripts/install_deps.sh (tests/check_build_deps.py), and the check fails
# when the OpenCV packages are dropped from that list.
if(LIMBNAV_WITH_MPI)
  set(_limbnav_mpi_env LIMBNAV_WITH_MPI=1)
else()
  set(_limbnav_mpi_env LIMBNAV_WITH_MPI=0)
endif()
add_test(NAME build_deps_installed
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_build_deps.py
          ${CMAKE_BINARY_DIR}/CMakeCache.txt ${PROJECT_SOURCE_DIR}/scripts/install_deps.sh)
add_test(NAME build_deps_check_fails_without_opencv
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_build_deps.py
          ${CMAKE_BINARY_DIR}/CMakeCache.txt ${PROJECT_SOURCE_DIR}/scripts/install_deps.sh
          --without libopencv-core-dev --without libopencv-imgproc-dev
          --without libopencv-imgcodecs-dev)
set_tests_properties(build_deps_installed build_deps_check_fails_without_opencv
  PROPERTIES ENVIRONMENT "${_limbnav_mpi_env}" TIMEOUT 120)
set_tests_properties(build_deps_check_fails_without_opencv PROPERTIES
  PASS_REGULAR_EXPRESSION "FAIL OpenCVModules_core_LIBRARY = [^\n]*owned by libopencv-core-dev")

# The link rule itself (cmake/LimbnavLinkRules.cmake) on stand-in targets:
# an estimator that links sim through another target fails the configure
# step, and one that does not passes it.
foreach(_violate ON OFF)
  add_test(NAME build_link_rule_violate_${_violate}
    COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/link_rule
            -B ${CMAKE_CURRENT_BINARY_DIR}/link_rule_${_violate}
            -DLIMBNAV_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DVIOLATE=${_violate})
endforeach()
set_tests_properties(build_link_rule_violate_ON PROPERTIES
  PASS_REGULAR_EXPRESSION "target 'pipeline' links 'sim'")
set_tests_properties(build_link_rule_violate_OFF PROPERTIES
  PASS_REGULAR_EXPRESSION "link rule: pipeline does not link sim")

# Stripping the truth from a dataset changes no estimate (issue 11).
limbnav_add_test(NAME knowledge_test
  SRCS knowledge_test.cc
  DEPS sim pipeline filter io)

# Tuning kept apart from evaluation (issue 13): the seeds of the datasets in
# calibration/tuning/filter_tuning.yaml.
limbnav_add_test(NAME tuning_seeds_test
  SRCS tuning_seeds_test.cc
  DEPS sim io)
target_compile_definitions(tuning_seeds_test PRIVATE
  LIMBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Fault injection (issue 14 item 4, docs/reliability.md, "Fault injection"): image faults
# through the limb chain into the EKF, knowledge faults into the EKF, and
# outliers into the batch's calibration. Two programs: the filter's and
# the batch's synthetic arcs are two types of one name.
limbnav_add_test(NAME fault_injection_chain_test
  SRCS fault_injection_chain_test.cc
  DEPS filter filter_synthetic pipeline pipeline_test_util io)
limbnav_add_test(NAME fault_injection_batch_test
  SRCS fault_injection_batch_test.cc
  DEPS batch batch_synthetic)

# Failure behaviour of the executable: interrupts, kill and resume, resource
# limits (docs/reliability.md).
limbnav_add_test(NAME reliability_test
  SRCS reliability_test.cc
  DEPS util)
target_compile_definitions(reliability_test PRIVATE
  LIMBNAV_BINARY="$<TARGET_FILE:limbnav>"
  LIMBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(reliability_test limbnav)
