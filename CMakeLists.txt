# cgcosim: coupled CFD-DEM with a coarse-grain model, as three processes over ZeroMQ.
cmake_minimum_required(VERSION 3.25)
project(cgcosim VERSION 0.1.0 LANGUAGES C CXX)  # C is needed by FindHDF5's probe

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CGC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CGC_BUILD_BENCH "Build the Google Benchmark kernels" ON)
# libFuzzer targets (tests/fuzz), with clang: everything instrumented for the fuzzer,
# AddressSanitizer and UndefinedBehaviorSanitizer. Its own build directory (scripts/test).
option(CGC_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
# ASan + UBSan on every target (scripts/test --sanitize builds the unit tests so).
option(CGC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(CGC_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
elseif(CGC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# All dependencies come from Debian packages (scripts/setup installs them); nothing is
# downloaded at configure time.
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(cppzmq REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)

# Warnings for project code only (generated Protobuf code is built without them).
add_library(cgc_warnings INTERFACE)
target_compile_options(cgc_warnings INTERFACE -Wall -Wextra -Wshadow -Wnon-virtual-dtor
                                              -Wold-style-cast -Wcast-align -Wunused
                                              -Woverloaded-virtual)

# Dependency rules (DESIGN.md), written as target links:
#   cgc_core                     : no wire, socket or file-format types
#   dem_core, fluid_core, coupler_core : cgc_core (+ Eigen, OpenMP) only
#   cgc_proto                    : protobuf only
#   cgc_plumbing                 : cgc_core, cgc_proto, ZeroMQ, HDF5, yaml-cpp
#   dem_service, fluid_service, coupler executables : their core + cgc_plumbing
# No solver folder links another; tests/dependency_rules checks the includes too.
add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(dem_service)
add_subdirectory(fluid_service)
add_subdirectory(coupler)

if(CGC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CGC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(CGC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
