# dem_core unit tests: analytic answers (restitution, contact time, rolling, slopes,
# drag), invariants (energy, momentum, determinism), the settled 6 mm bed of the paper,
# and the lattice of cgc_core used to fill it.
cgc_add_gtest(dem_core_tests
  SOURCES
    test_bed.cpp
    test_conservation.cpp
    test_contact.cpp
    test_contact_law.cpp
    test_determinism.cpp
    test_drag.cpp
    test_friction.cpp
    test_lattice.cpp
    test_neighbour.cpp
    test_open_domain.cpp
    test_sleep.cpp
    test_time_step.cpp
    test_validation.cpp
  LIBS dem_core cgc_core
  LABELS dem)
