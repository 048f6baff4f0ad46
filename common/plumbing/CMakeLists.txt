# cgc_plumbing: what the executables use around the physics: ZeroMQ transport, envelopes,
# the service lifecycle, scene reading and validation, HDF5 output and its XDMF index.
add_library(cgc_plumbing STATIC
  arrays.cpp
  curve.cpp
  h5.cpp
  scene_reader.cpp
  service_loop.cpp
  transport.cpp
  xdmf.cpp)
target_include_directories(cgc_plumbing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(cgc_plumbing
  PUBLIC cgc_core cgc_proto
  PRIVATE yaml-cpp cppzmq HDF5::HDF5 Threads::Threads cgc_warnings)
