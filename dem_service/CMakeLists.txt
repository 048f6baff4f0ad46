# dem_core: the DEM library (plain structs; no sockets, Protobuf or HDF5).
add_library(dem_core STATIC
  dem/bed.cpp
  dem/contact.cpp
  dem/neighbour.cpp
  dem/solver.cpp
  dem/time_step.cpp)
target_include_directories(dem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem_core PUBLIC cgc_core OpenMP::OpenMP_CXX PRIVATE cgc_warnings)
# The contact kernel's loop over a batch of pairs is vectorised only where a square root
# need not set errno and the floating-point operations of both sides of a selection may
# be evaluated (they raise no trap here): the values are the same IEEE results. No
# multiply and add is fused (AVX-512 brings FMA with it), so that every vector width and
# the scalar code give the same bits.
target_compile_options(dem_core PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)

# The one mapping of the wire's DemSetup and Forces to dem_core's structs, shared by every
# DEM program of cgcosim (dem_service and dem_lammps).
add_library(dem_wire STATIC wire_setup.cpp)
target_include_directories(dem_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem_wire PUBLIC dem_core cgc_plumbing PRIVATE cgc_warnings)

# The service: a thin adapter from the protocol to dem_core.
add_executable(dem_service main.cpp service.cpp)
target_link_libraries(dem_service PRIVATE dem_wire dem_core cgc_plumbing cgc_warnings)

# The LAMMPS engine (scene dem.engine: lammps): a second DEM program behind the same
# protocol, built only where Debian's liblammps-dev (LAMMPS with its GRANULAR package,
# over MPI) is installed; everything else builds without it.
option(CGC_LAMMPS "Build the LAMMPS DEM engine (dem_lammps) when liblammps-dev is found" ON)
set(CGC_HAVE_LAMMPS OFF CACHE INTERNAL "the LAMMPS engine is built")
if(CGC_LAMMPS AND NOT CGC_FUZZ)
  find_package(MPI QUIET COMPONENTS CXX)
  # Debian's LAMMPS package config also imports the lmp program (package lammps) and stops
  # configuration with an error where it is missing, so look for it first.
  find_program(CGC_LMP_PROGRAM lmp)
  if(MPI_CXX_FOUND AND CGC_LMP_PROGRAM)
    find_package(LAMMPS QUIET CONFIG)
  endif()
  if(MPI_CXX_FOUND AND LAMMPS_FOUND)
    message(STATUS "LAMMPS ${LAMMPS_VERSION} found: building the LAMMPS DEM engine (dem_lammps)")
    set(CGC_HAVE_LAMMPS ON CACHE INTERNAL "the LAMMPS engine is built")
    add_subdirectory(lammps)
  else()
    message(STATUS "liblammps-dev, lammps (the lmp program) or MPI not found: the LAMMPS DEM engine (dem_lammps) is not built")
  endif()
endif()
