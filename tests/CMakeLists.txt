# The suite: unit tests per library (in-process), process-level tests that run the real
# executables, and the dependency-rule check. Everything runs under ctest.
find_package(GTest REQUIRED)
include(GoogleTest)

# cgc_add_gtest(NAME SOURCES ... LIBS ...): one GoogleTest executable, its tests
# registered individually with ctest.
function(cgc_add_gtest name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main cgc_warnings)
  target_compile_definitions(${name} PRIVATE
    CGC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CGC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(serial FALSE)
  if(ARG_RUN_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                       PROPERTIES LABELS "${ARG_LABELS}" RUN_SERIAL ${serial})
endfunction()

# CGC_SKIP_TEST_DIRS (a list) leaves suites out of a developer build; CI builds them all.
set(CGC_SKIP_TEST_DIRS "" CACHE STRING "test folders not to build (developer use)")
foreach(dir core plumbing dem fluid coupling coupler process)
  if(NOT dir IN_LIST CGC_SKIP_TEST_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
# The LAMMPS engine's tests, where it is built (dem_service/CMakeLists.txt).
if(CGC_HAVE_LAMMPS AND NOT "lammps" IN_LIST CGC_SKIP_TEST_DIRS)
  add_subdirectory(lammps)
endif()

add_test(NAME dependency_rules
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dependency_rules.sh ${PROJECT_SOURCE_DIR})

# docs/SCENES.md is the generated scene reference; it must match the code.
add_test(NAME scene_reference_is_current
         COMMAND sh -c "\"$1\" --describe | diff -u \"$2\" - || { echo 'docs/SCENES.md is stale: run coupler --describe > docs/SCENES.md'; exit 1; }"
                 check $<TARGET_FILE:coupler> ${PROJECT_SOURCE_DIR}/docs/SCENES.md)

# The Python scripts: the study's metrics and the stability classes on synthetic data, and
# scripts/study through the real processes (Debian's python3, which has h5py, yaml and
# matplotlib).
add_test(NAME study_metrics COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_study_metrics.py)
add_test(NAME stability_classify COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_stability_classify.py)
add_test(NAME study COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_study.py)
set_tests_properties(study PROPERTIES ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR}" LABELS process RUN_SERIAL TRUE)
# compose/: docker-compose config of the three containers (tests/scripts/test_compose.sh).
add_test(NAME compose_config COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_compose.sh)
