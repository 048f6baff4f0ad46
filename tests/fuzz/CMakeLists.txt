# libFuzzer targets (CGC_FUZZ=ON, with clang: scripts/test builds them in their own build
# directory and runs each for a bounded time on the corpus in corpus/<target>/). Every
# source of the build is compiled with -fsanitize=fuzzer-no-link,address,undefined (the
# top-level CMakeLists.txt), so a crash, a leak or undefined behaviour stops the fuzzer.
foreach(target envelope scene)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE coupler_app cgc_plumbing cppzmq yaml-cpp cgc_warnings)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
