cgc_add_gtest(plumbing_tests
  SOURCES transport_test.cpp scene_reader_test.cpp output_test.cpp
  LIBS cgc_plumbing cppzmq yaml-cpp
  LABELS unit)
