# coupler_core: drag laws, coarse grain, particle-grid mapping, forces and exchange.
cgc_add_gtest(test_coupling
  SOURCES test_drag.cpp test_ergun.cpp test_overlap.cpp test_mapping.cpp test_forces.cpp
          test_determinism.cpp test_measure.cpp test_statistics.cpp
  LIBS coupler_core
  LABELS coupling unit)
