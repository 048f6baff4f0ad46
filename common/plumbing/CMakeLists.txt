# cgc_plumbing: what the executables use around the physics: ZeroMQ transport, envelopes,
# scene parsing and validation, HDF5 output, JSON summaries, progress.
add_library(cgc_plumbing STATIC
  placeholder.cpp)
target_include_directories(cgc_plumbing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(cgc_plumbing
  PUBLIC cgc_core cgc_proto
  PRIVATE cppzmq yaml-cpp HDF5::HDF5 Threads::Threads cgc_warnings)
