# The LAMMPS engine (dem_service/lammps) against the analytic contact law and dem_core:
# in-process tests of the engine on 1 and on 2 MPI ranks (one executable; rank 0 runs the
# tests, the other ranks follow it), and process tests of dem_lammps through scripts/run.
add_executable(lammps_engine_tests test_engine.cpp)
target_link_libraries(lammps_engine_tests PRIVATE dem_lammps_engine dem_core GTest::gtest cgc_warnings)
find_program(CGC_MPIRUN mpirun REQUIRED)
# Open MPI refuses root without --allow-run-as-root (CI runs as root).
set(cgc_mpirun ${CGC_MPIRUN} --allow-run-as-root --oversubscribe --bind-to none --mca mpi_yield_when_idle 1
               -x OMP_NUM_THREADS=1)
add_test(NAME lammps_engine_1rank COMMAND ${cgc_mpirun} -np 1 $<TARGET_FILE:lammps_engine_tests>)
add_test(NAME lammps_engine_2ranks COMMAND ${cgc_mpirun} -np 2 $<TARGET_FILE:lammps_engine_tests>)
set_tests_properties(lammps_engine_1rank lammps_engine_2ranks PROPERTIES LABELS "lammps;dem" RUN_SERIAL TRUE TIMEOUT 300)

cgc_add_gtest(lammps_process_tests
  SOURCES lammps_process_test.cpp ../process/process.cpp
  LIBS cgc_plumbing
  LABELS "process;lammps"
  RUN_SERIAL)
target_include_directories(lammps_process_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../process)
add_dependencies(lammps_process_tests coupler dem_service dem_lammps fluid_service)
