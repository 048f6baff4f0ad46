# fluid_core: analytic and invariant tests of the gas models (tests/fluid/*.cpp).
cgc_add_gtest(fluid_tests
  SOURCES checkpoint_test.cpp mac_bed_test.cpp mac_flow_test.cpp multigrid_test.cpp plug_flow_test.cpp threads_test.cpp
  LIBS fluid_core
  LABELS fluid)
