# Fuzz targets (tests/fuzz/README in docs/reliability.md, "Fuzzing and sanitizers"):
#   fuzz_params      Parameters::loadString + setOverride + declares + detectorConfigFromParameters
#   fuzz_scan_json   perception::parseScanJson
#   fuzz_perception  perception::DockPerception::process on fuzzed ranges/angles/pose
#   fuzz_cdr         PubSubType::deserialize of every berth_msgs type (+ the layer's checked one)
#   fuzz_scan_cdr    perception::decodeLaserScanCdr / decodeOdometryPoseCdr (berth_detect --bag)
# Two ways to build the same sources:
#   -DBERTH_FUZZ=ON with clang (tests/fuzz/run_fuzzers.sh, build-fuzz/): libFuzzer executables,
#     -fsanitize=fuzzer,address,undefined;
#   default (the g++ builds, incl. the ASan one): fuzz_replay_<target>, which replays the seed
#     corpus in tests/fuzz/corpus/<target>/ once, as a ctest test labelled `reliability`.
option(BERTH_FUZZ "Build libFuzzer targets (needs clang; see tests/fuzz/run_fuzzers.sh)" OFF)


set(berth_fuzz_targets params scan_json perception cdr scan_cdr)
set(berth_fuzz_libs_params berth_core berth_perception_lib)
set(berth_fuzz_libs_scan_json berth_perception_lib)
set(berth_fuzz_libs_perception berth_perception_lib)
set(berth_fuzz_libs_cdr berth_dds)
set(berth_fuzz_libs_scan_cdr berth_perception_lib)

foreach(t ${berth_fuzz_targets})
  if(BERTH_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${BERTH_WARNINGS})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set(exe fuzz_${t})
  else()
    add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
    target_compile_options(fuzz_replay_${t} PRIVATE ${BERTH_WARNINGS})
    set(exe fuzz_replay_${t})
    add_test(NAME FuzzCorpusReplay.${t} COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(FuzzCorpusReplay.${t} PROPERTIES LABELS "reliability;fuzz" TIMEOUT 300)
  endif()
  target_link_libraries(${exe} PRIVATE ${berth_fuzz_libs_${t}})
endforeach()
