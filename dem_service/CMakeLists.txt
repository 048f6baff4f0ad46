# dem_core: the DEM library (plain structs; no sockets, Protobuf or HDF5).
add_library(dem_core STATIC
  dem/bed.cpp
  dem/contact.cpp
  dem/neighbour.cpp
  dem/solver.cpp
  dem/time_step.cpp)
target_include_directories(dem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem_core PUBLIC cgc_core OpenMP::OpenMP_CXX PRIVATE cgc_warnings)

# The service: a thin adapter from the protocol to dem_core.
add_executable(dem_service main.cpp service.cpp)
target_link_libraries(dem_service PRIVATE dem_core cgc_plumbing cgc_warnings)
