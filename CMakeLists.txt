cmake_minimum_required(VERSION 3.22)
project(berth VERSION 0.1.0 LANGUAGES CXX)

# Berth: LiDAR-only MPPI docking of a fully actuated surface vessel.
# Algorithms are plain C++ libraries (sim/, components/*/); DDS lives in components/common/dds
# and the thin component mains. See README.md and docs/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(BERTH_BUILD_TESTS "Build the tests" ON)
option(BERTH_BUILD_BENCHMARKS "Build the benchmark binaries" ON)
option(BERTH_NATIVE "Compile for this machine's CPU (-march=native: AVX-512 here)" ON)
set(BERTH_EXCLUDE "" CACHE STRING "Areas to leave out of the build (e.g. \"mppi;perception\"), for partial builds")
option(BERTH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BERTH_SANITIZE_THREAD "Build with ThreadSanitizer (CI builds only the MPPI library tests with it)" OFF)

set(BERTH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wno-unused-parameter -Wno-restrict)
if(BERTH_NATIVE)
  add_compile_options(-march=native)
endif()
if(BERTH_SANITIZE)
  # float-cast-overflow is not part of GCC's `undefined` (it is of clang's, which the fuzz build uses).
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

if(BERTH_SANITIZE_THREAD)
  if(BERTH_SANITIZE)
    message(FATAL_ERROR "BERTH_SANITIZE and BERTH_SANITIZE_THREAD: ThreadSanitizer cannot be combined with "
                        "AddressSanitizer; configure one build directory for each")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)

# Config files are found relative to the executable's build tree by default.
set(BERTH_CONFIG_DIR ${CMAKE_SOURCE_DIR}/config)
add_compile_definitions(BERTH_CONFIG_DIR="${BERTH_CONFIG_DIR}")

add_subdirectory(idl)
add_subdirectory(components/common)
add_subdirectory(sim)
foreach(dir components/perception components/mppi components/tools components/record)
  get_filename_component(area ${dir} NAME)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT area IN_LIST BERTH_EXCLUDE)
    add_subdirectory(${dir})
  endif()
endforeach()

# Component mains of the perception and the controller (thin DDS adapters over the libraries).
foreach(area perception mppi)
  if(TARGET berth_${area}_lib AND EXISTS ${CMAKE_SOURCE_DIR}/components/${area}/node/CMakeLists.txt)
    add_subdirectory(components/${area}/node)
  endif()
endforeach()

if(BERTH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
