# dem_lammps: the LAMMPS engine behind the DEM half of the protocol (dem.engine: lammps).
# Included by dem_service/CMakeLists.txt only where liblammps-dev and MPI are found.
# dem_lammps_engine: dem_core's model on LAMMPS over MPI (plain structs, no wire types).
add_library(dem_lammps_engine STATIC engine.cpp)
target_include_directories(dem_lammps_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem_lammps_engine PUBLIC dem_core MPI::MPI_CXX PRIVATE LAMMPS::lammps cgc_warnings)

add_executable(dem_lammps main.cpp service.cpp)
target_link_libraries(dem_lammps PRIVATE dem_lammps_engine dem_wire dem_core cgc_plumbing cgc_warnings)
