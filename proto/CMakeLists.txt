# cgc_proto: the wire contract, generated from cgcosim.proto. Only the plumbing links it.
add_library(cgc_proto STATIC cgcosim.proto)
protobuf_generate(TARGET cgc_proto LANGUAGE cpp)
target_include_directories(cgc_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(cgc_proto PUBLIC protobuf::libprotobuf)
