cgc_add_gtest(core_tests SOURCES core_test.cpp LIBS cgc_core LABELS unit)
