# libFuzzer targets (clang only), each run for a bounded time from a seed corpus in corpus/<name>.
# CTest label `fuzz`; the sanitizer build of setup.sh runs them. A crash found becomes a test case.
set(HDRVR_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs in CTest")
function(hdrvr_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${F_SOURCES})
  string(REGEX REPLACE "^fuzz_|\\.cpp$" "" seed "${F_SOURCES}")
  set(work ${CMAKE_BINARY_DIR}/fuzz/${name}_corpus)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
      sh -c "mkdir -p ${work} && $<TARGET_FILE:${name}> -max_total_time=${HDRVR_FUZZ_SECONDS} -max_len=8192 -rss_limit_mb=2048 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${seed}")
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

hdrvr_add_fuzzer(fuzz_display_profile SOURCES fuzz_display_profile.cpp LIBS hdrvr::hdr hdrvr::hdr_io)
