# dem_core kernels: solver steps on settled-like beds of ~10k, ~83k and ~280k grains
# (particle-steps per second, 1 and 2 threads) and the neighbour-list build. The settled
# 6 mm bed they are made from is computed once and cached in this build folder.
cgc_add_bench(bench_dem
  SOURCES bench_dem.cpp
  LIBS dem_core cgc_core)
target_compile_definitions(bench_dem PRIVATE CGC_BENCH_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
# bench/dem/peers/run: one timed window of dem::Solver on a bed from a LAMMPS data file.
add_executable(cgc_window peers/cgc_window.cpp)
target_link_libraries(cgc_window PRIVATE dem_core cgc_core cgc_warnings)
# The cost of an OpenMP fork/join and a barrier on 2 threads (the hand-overs of a DEM step).
cgc_add_bench(bench_omp_sync
  SOURCES omp_sync.cpp
  LIBS OpenMP::OpenMP_CXX)
# How long a poured bed takes to fall asleep over jitter seeds (docs/PERFORMANCE.md, "The
# cells numbered up the bed": why the Sleep tests start from a stack).
add_executable(pour_settle pour_settle.cpp)
target_link_libraries(pour_settle PRIVATE dem_core cgc_core cgc_warnings)
