# Fuzz targets, one per input format the tools read and one for the limb
# chain (docs/fuzzing.md). Each fuzz_<name>.cc defines
# LLVMFuzzerTestOneInput.
#   LIMBNAV_FUZZ=ON (clang): fuzz_<name>, a libFuzzer executable
#     (fuzz/run.sh runs it); CTest replays the seed corpus and the
#     regression inputs through it (-runs=0).
#   otherwise: fuzz_<name>_replay, the same entry point with replay_main.cc;
#     CTest test fuzz_replay_<name> runs fuzz/corpus/<name>/ and
#     tests/fuzz_regressions/<name>/ (when present) through it.
set(LIMBNAV_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(LIMBNAV_FUZZ_REGRESSIONS ${PROJECT_SOURCE_DIR}/tests/fuzz_regressions)

function(limbnav_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  if(LIMBNAV_FUZZ)
    set(_target fuzz_${name})
    add_executable(${_target} fuzz_${name}.cc)
    target_link_options(${_target} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz_replay_${name}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay.sh $<TARGET_FILE:${_target}>
              ${LIMBNAV_FUZZ_CORPUS}/${name} ${LIMBNAV_FUZZ_REGRESSIONS}/${name})
  else()
    set(_target fuzz_${name}_replay)
    add_executable(${_target} fuzz_${name}.cc replay_main.cc)
    add_test(NAME fuzz_replay_${name}
      COMMAND ${_target} ${LIMBNAV_FUZZ_CORPUS}/${name}
              ${LIMBNAV_FUZZ_REGRESSIONS}/${name})
  endif()
  target_include_directories(${_target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${_target} PRIVATE ${ARG_DEPS})
  target_compile_options(${_target} PRIVATE ${LIMBNAV_WARNING_FLAGS})
  set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 300 LABELS fuzz
    ENVIRONMENT "LIMBNAV_DATASETS=${LIMBNAV_DATASETS_DIR};LIMBNAV_CALIBRATION=${LIMBNAV_CALIBRATION_DIR}")
endfunction()

limbnav_add_fuzzer(scenario DEPS sim)
limbnav_add_fuzzer(calibration DEPS io)
limbnav_add_fuzzer(frames_csv DEPS io)
limbnav_add_fuzzer(measurements_csv DEPS io pipeline)
limbnav_add_fuzzer(segments DEPS str)
limbnav_add_fuzzer(windows DEPS str)
limbnav_add_fuzzer(limb_points DEPS opnav)
limbnav_add_fuzzer(png DEPS io)
limbnav_add_fuzzer(oem DEPS io)
limbnav_add_fuzzer(limb_chain DEPS pipeline io)
