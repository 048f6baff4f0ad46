# The suite: unit tests per library (in-process), process-level tests that run the real
# executables, and the dependency-rule check. Everything runs under ctest.
find_package(GTest REQUIRED)
include(GoogleTest)

# cgc_add_gtest(NAME SOURCES ... LIBS ...): one GoogleTest executable, its tests
# registered individually with ctest.
function(cgc_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main cgc_warnings)
  target_compile_definitions(${name} PRIVATE
    CGC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CGC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

add_subdirectory(core)
add_subdirectory(plumbing)
add_subdirectory(dem)
add_subdirectory(fluid)
add_subdirectory(coupling)
add_subdirectory(process)

add_test(NAME dependency_rules
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dependency_rules.sh ${PROJECT_SOURCE_DIR})
