# coupler_core: mapping, drag laws, coarse grain (plain structs; no sockets, Protobuf or HDF5).
add_library(coupler_core STATIC
  coupling/drag.cpp
  coupling/forces.cpp
  coupling/interpolation.cpp
  coupling/mapping.cpp
  coupling/particles.cpp
  coupling/smoothing.cpp
  coupling/sphere_overlap.cpp)
target_include_directories(coupler_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coupler_core PUBLIC cgc_core Eigen3::Eigen OpenMP::OpenMP_CXX
                                   PRIVATE cgc_warnings)

# The coupler process: scene, orchestration, output.
add_executable(coupler main.cpp orchestrator.cpp scene.cpp)
target_link_libraries(coupler PRIVATE coupler_core cgc_plumbing cgc_warnings)
