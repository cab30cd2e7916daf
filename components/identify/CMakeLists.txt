# berth_identify_lib: system identification of the vessel model and the excitation manoeuvre
# (pure C++, no DDS; Ceres in src/identify.cpp only, the stages before and after its fit in
# src/identify_guess.cpp and src/identify_holdout.cpp, the model they share in
# src/identify_model.*). berth_identify (the bag tool, through the DDS-free bag format berth_bag)
# and berth_excite (the manoeuvre wired to DDS) stand on it.
find_package(Ceres REQUIRED)

add_library(berth_identify_lib STATIC
  src/identify.cpp
  src/identify_model.cpp
  src/identify_guess.cpp
  src/identify_holdout.cpp
  src/excitation.cpp
  src/recording.cpp)
target_include_directories(berth_identify_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_identify_lib PUBLIC berth_core Eigen3::Eigen PRIVATE Ceres::ceres)
target_compile_options(berth_identify_lib PRIVATE ${BERTH_WARNINGS})
get_target_property(_ceres_inc Ceres::ceres INTERFACE_INCLUDE_DIRECTORIES)
if(_ceres_inc)
  target_include_directories(berth_identify_lib SYSTEM PRIVATE ${_ceres_inc})  # not ours to warn about
endif()
# Ceres is Debian's build for the architecture's baseline: its Eigen objects need the baseline's
# alignment (see components/perception/CMakeLists.txt), and its heavy headers stay in one unit.
# The units that share identify.cpp's model templates (src/identify_model.hpp) get the same flags,
# so each template is the same code wherever it is instantiated; each is built alone.
set(berth_identify_ceres_flags)
if(BERTH_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  set(berth_identify_ceres_flags -march=x86-64 -mtune=generic)
endif()
set_source_files_properties(src/identify.cpp src/identify_model.cpp src/identify_guess.cpp src/identify_holdout.cpp
  PROPERTIES COMPILE_OPTIONS "${berth_identify_ceres_flags}" SKIP_UNITY_BUILD_INCLUSION ON)

# The bag tool: its library, core and the DDS-free bag format (no DDS symbol: check_layers.py).
add_executable(berth_identify tools/berth_identify.cpp)
target_link_libraries(berth_identify PRIVATE berth_identify_lib berth_bag)
target_compile_options(berth_identify PRIVATE ${BERTH_WARNINGS})
# The manoeuvre as a component.
add_executable(berth_excite node/excite_main.cpp)
target_link_libraries(berth_excite PRIVATE berth_identify_lib berth_dds)
target_compile_options(berth_excite PRIVATE ${BERTH_WARNINGS})

if(BERTH_BUILD_BENCHMARKS)
  add_executable(berth_bench_identify bench/bench_identify.cpp)
  target_link_libraries(berth_bench_identify PRIVATE berth_identify_lib)
  target_compile_options(berth_bench_identify PRIVATE ${BERTH_WARNINGS})
endif()
