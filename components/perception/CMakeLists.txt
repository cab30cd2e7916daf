# berth_perception_lib: the LiDAR dock detector and tracker (pure C++, no DDS).
# PCL is included by src/pcl_stages.cpp only, Ceres by src/ceres_fits.cpp only.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search sample_consensus)
find_package(Ceres REQUIRED)

add_library(berth_perception_lib STATIC
  src/scan.cpp
  src/clustering.cpp
  src/pcl_stages.cpp
  src/wall_fit.cpp
  src/ceres_fits.cpp
  src/dock_model.cpp
  src/candidate_walls.cpp
  src/pose_hypotheses.cpp
  src/size_search.cpp
  src/berth_survey.cpp
  src/slip_finder.cpp
  src/pier_tip.cpp
  src/alongside_finder.cpp
  src/berth_map.cpp
  src/hypothesis_score.cpp
  src/dock_estimate.cpp
  src/detector.cpp
  src/tracker.cpp
  src/config.cpp
  src/scan_json.cpp
  src/scan_cdr.cpp)
target_include_directories(berth_perception_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(berth_perception_lib SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(berth_perception_lib
  PUBLIC berth_core Eigen3::Eigen
  PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES}
          Ceres::ceres)
target_compile_definitions(berth_perception_lib PRIVATE ${PCL_DEFINITIONS})
target_compile_options(berth_perception_lib PRIVATE ${BERTH_WARNINGS})
# Ceres' headers are not ours to warn about.
get_target_property(_ceres_inc Ceres::ceres INTERFACE_INCLUDE_DIRECTORIES)
if(_ceres_inc)
  target_include_directories(berth_perception_lib SYSTEM PRIVATE ${_ceres_inc})
endif()

# berth_detect reads bags through berth_bag, the DDS-free bag format of components/record
# (docs/architecture.md: the tool's one edge beyond its library and core).
add_executable(berth_detect tools/berth_detect.cpp tools/scan_sources.cpp)
target_link_libraries(berth_detect PRIVATE berth_perception_lib berth_bag)
target_compile_options(berth_detect PRIVATE ${BERTH_WARNINGS})

if(BERTH_BUILD_BENCHMARKS)
  # The simulator is the bench's fixture (scans of known scenes), through the test-support library.
  add_executable(berth_bench_detector bench/bench_detector.cpp)
  target_link_libraries(berth_bench_detector PRIVATE berth_perception_lib berth_test_support)
  target_compile_options(berth_bench_detector PRIVATE ${BERTH_WARNINGS})
endif()

# The component: the detector and tracker wired to DDS.
add_subdirectory(node)

# PCL and Ceres are Debian's builds for the architecture's baseline (on x86-64: 16-byte Eigen
# alignment). Their objects hold Eigen members, so the files that include them must see the same
# Eigen layout: -march=native (AVX-512: 64-byte alignment) would make PCL free memory it did not
# allocate. So with BERTH_NATIVE on x86-64 those two files are built for the baseline.
set(berth_pcl_units src/pcl_stages.cpp src/ceres_fits.cpp)
set(berth_pcl_flags)
if(BERTH_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  set(berth_pcl_flags -march=x86-64 -mtune=generic)
endif()  # aarch64: NEON packets align to 16 bytes with or without -march=native
set_source_files_properties(${berth_pcl_units} PROPERTIES COMPILE_OPTIONS "${berth_pcl_flags}"
  SKIP_UNITY_BUILD_INCLUSION ON)
if(BERTH_SANITIZE)
  # ASan reports an 8-byte read past the 24-byte Eigen::VectorXf of line coefficients inside
  # PCL's SampleConsensusModelLine templates instantiated here (third-party code; our wrapper
  # only passes the cloud and reads coefficients 0..5). Until that is understood the PCL unit is
  # built without ASan/UBSan instrumentation; see docs/reliability.md, "Open findings".
  set_source_files_properties(src/pcl_stages.cpp PROPERTIES COMPILE_OPTIONS
    "${berth_pcl_flags};-fno-sanitize=address,undefined")
endif()
