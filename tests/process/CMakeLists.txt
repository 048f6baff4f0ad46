# Process-level tests: the real executables, launched by scripts/run, over real sockets.
cgc_add_gtest(process_tests
  SOURCES process.cpp scene_errors_test.cpp falling_particle_test.cpp faults_test.cpp
          python_fluid_test.cpp bed_test.cpp sweep_test.cpp xdmf_test.cpp checkpoint_test.cpp curve_test.cpp
          three_hosts_test.cpp hostile_test.cpp guards_test.cpp open_domain_test.cpp
  LIBS cgc_plumbing cppzmq
  LABELS process
  RUN_SERIAL)
# They need the three executables built.
add_dependencies(process_tests coupler dem_service fluid_service cgc_proto_python)
