# coupler_core: mapping, drag laws, coarse grain, measurements (plain structs; no sockets,
# Protobuf or HDF5).
add_library(coupler_core STATIC
  coupling/drag.cpp
  coupling/forces.cpp
  coupling/interpolation.cpp
  coupling/mapping.cpp
  coupling/measure.cpp
  coupling/statistics.cpp
  coupling/particles.cpp
  coupling/smoothing.cpp
  coupling/sphere_overlap.cpp)
target_include_directories(coupler_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coupler_core PUBLIC cgc_core Eigen3::Eigen OpenMP::OpenMP_CXX
                                   PRIVATE cgc_warnings)

# coupler_app: the coupler process in parts (DESIGN.md): the scene, the links to the
# services (the only part that sees Protobuf), the interphase coupling, the schemes, the
# recorder, and the orchestrator's run loop. Tests link it.
find_package(nlohmann_json 3.10 REQUIRED)
add_library(coupler_app STATIC
  app/checkpoint.cpp
  app/gas_hold.cpp
  app/interphase.cpp
  app/link_messages.cpp
  app/links.cpp
  app/guards.cpp
  app/orchestrator.cpp
  app/recorder.cpp
  app/run_dir.cpp
  app/scene.cpp
  app/scheme.cpp)
target_include_directories(coupler_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# yaml-cpp is public here (the scene reader's API takes YAML documents) and nowhere else:
# the services never see it.
target_link_libraries(coupler_app PUBLIC coupler_core cgc_plumbing yaml-cpp
                                  PRIVATE nlohmann_json::nlohmann_json cgc_warnings)

# The coupler process: the command line only.
add_executable(coupler main.cpp)
target_link_libraries(coupler PRIVATE coupler_app cgc_warnings)
