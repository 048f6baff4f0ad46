# fluid_core: the gas-flow library (plain structs; no sockets, Protobuf or HDF5).
add_library(fluid_core STATIC
  fluid/checks.cpp
  fluid/mac.cpp
  fluid/mac_grid.cpp
  fluid/model.cpp
  fluid/momentum.cpp
  fluid/multigrid.cpp
  fluid/plug_flow.cpp
  fluid/projection.cpp
  fluid/uniform.cpp)
target_include_directories(fluid_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fluid_core PUBLIC cgc_core Eigen3::Eigen OpenMP::OpenMP_CXX
                                 PRIVATE cgc_warnings)

# The service: a thin adapter from the protocol to fluid_core.
add_executable(fluid_service main.cpp service.cpp)
target_link_libraries(fluid_service PRIVATE fluid_core cgc_plumbing cgc_warnings)
