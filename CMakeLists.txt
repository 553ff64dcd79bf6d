cmake_minimum_required(VERSION 3.20)
project(limbnav VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LIMBNAV_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(LIMBNAV_WITH_MPI "Build the MPI campaign runner (OpenMPI)" OFF)
option(LIMBNAV_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
# LIMBNAV_SANITIZE (ASan + UBSan) and LIMBNAV_FUZZ (libFuzzer, clang).
include(LimbnavSanitize)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCVModules 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ERFA REQUIRED IMPORTED_TARGET erfa)
if(LIMBNAV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
if(LIMBNAV_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

include(LimbnavHelpers)

# Where the shipped data (LOLA DEM, star catalogue, scenarios, camera files)
# is found at run time unless --datasets_dir / LIMBNAV_DATASETS says otherwise.
set(LIMBNAV_DATASETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/datasets")
set(LIMBNAV_CALIBRATION_DIR "${CMAKE_CURRENT_SOURCE_DIR}/calibration")

enable_testing()
add_subdirectory(lib/limbnav)
add_subdirectory(apps)
add_subdirectory(tests)
add_subdirectory(fuzz)
if(LIMBNAV_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# `cmake --install build --prefix P`: P/bin/limbnav, and the shipped data in
# P/share/limbnav/{datasets,calibration}, where util/data_paths.h finds it.
install(TARGETS limbnav RUNTIME DESTINATION bin)
install(DIRECTORY datasets/ DESTINATION share/limbnav/datasets)
install(DIRECTORY calibration/ DESTINATION share/limbnav/calibration)
