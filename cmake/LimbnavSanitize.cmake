# Sanitizer and fuzzing builds (docs/fuzzing.md).
#   -DLIMBNAV_SANITIZE=ON  AddressSanitizer + UndefinedBehaviorSanitizer on
#                          every target; undefined behaviour aborts
#                          (-fno-sanitize-recover) so a test that hits it fails.
#   -DLIMBNAV_FUZZ=ON      (clang only) coverage instrumentation for libFuzzer
#                          on every target, and the fuzz/ targets linked with
#                          libFuzzer's main. Implies LIMBNAV_SANITIZE.
# Without LIMBNAV_FUZZ the fuzz/ entry points are still built, each linked
# with a replay main that runs the seed corpus and the regression inputs
# through it under CTest (fuzz/CMakeLists.txt).
option(LIMBNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LIMBNAV_FUZZ "Build the libFuzzer targets of fuzz/ (clang)" OFF)

if(LIMBNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LIMBNAV_FUZZ needs clang (libFuzzer): configure with "
      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "
      "(Debian packages clang and libclang-rt-14-dev)")
  endif()
  set(LIMBNAV_SANITIZE ON CACHE BOOL "" FORCE)
endif()

if(LIMBNAV_SANITIZE)
  set(_limbnav_san -fsanitize=address,undefined -fno-sanitize-recover=undefined)
  add_compile_options(${_limbnav_san} -fno-omit-frame-pointer)
  # -O1 after the build type's -O3: a shorter build and readable reports,
  # and line tables only (no full debug info) for the symbolised stacks.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_compile_options(-O1 -gline-tables-only)
  else()
    add_compile_options(-O1 -g1)
  endif()
  add_link_options(${_limbnav_san})
  if(LIMBNAV_FUZZ)
    # Edge coverage for libFuzzer in the libraries too, not only in the
    # fuzz targets; libFuzzer's main is linked into fuzz/ targets only.
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()
