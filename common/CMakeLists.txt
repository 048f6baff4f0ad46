# cgc_core: errors, integer ticks, vectors, model registry, logging. Free of wire types;
# the physics libraries link only this.
add_library(cgc_core STATIC
  core/error.cpp
  core/log.cpp
  core/lattice.cpp
  core/ticks.cpp)
target_include_directories(cgc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cgc_core PRIVATE cgc_warnings)

add_subdirectory(plumbing)
