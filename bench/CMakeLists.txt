# Kernel benchmarks (Google Benchmark) and whole-run sweeps. Figures go to
# docs/PERFORMANCE.md with the command that produced them; no test depends on a timing.
function(cgc_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark cgc_warnings)
endfunction()

add_subdirectory(dem)
add_subdirectory(fluid)
add_subdirectory(coupling)
add_subdirectory(messaging)
