# cgc_proto: the wire contract, generated from cgcosim.proto. Only the plumbing links it.
add_library(cgc_proto STATIC cgcosim.proto)
protobuf_generate(TARGET cgc_proto LANGUAGE cpp)
target_include_directories(cgc_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(cgc_proto PUBLIC protobuf::libprotobuf)

# Python bindings, for fluid services written in Python (fluid_service/python).
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/python/cgcosim_pb2.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/python
  COMMAND protobuf::protoc --python_out=${CMAKE_CURRENT_BINARY_DIR}/python
          -I${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/cgcosim.proto
  DEPENDS cgcosim.proto
  COMMENT "Python bindings of cgcosim.proto")
add_custom_target(cgc_proto_python ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/python/cgcosim_pb2.py)
