# libFuzzer harnesses (tests/fuzz/README.md), built when NCP_FUZZ is on (clang only). Each
# harness runs once over its seed corpus as a CTest test; scripts/fuzz.sh runs campaigns.
set(ncp_fuzz_harnesses ncp bnn task set observations trace checkpoint network)
set(ncp_fuzz_seeds_ncp ${PROJECT_SOURCE_DIR}/circuits ${CMAKE_CURRENT_SOURCE_DIR}/seeds/ncp)
set(ncp_fuzz_seeds_bnn ${CMAKE_CURRENT_SOURCE_DIR}/seeds/bnn)
set(ncp_fuzz_seeds_task ${PROJECT_SOURCE_DIR}/tasks)
foreach(name set observations trace checkpoint network)
  set(ncp_fuzz_seeds_${name} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name})
endforeach()
# The original release's .bnn files seed the .bnn harness where they are (never copied in).
if(IS_DIRECTORY ${NCP_REFERENCE_DIR})
  list(APPEND ncp_fuzz_seeds_bnn ${NCP_REFERENCE_DIR})
endif()

foreach(name IN LISTS ncp_fuzz_harnesses)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src
                                                  ${PROJECT_SOURCE_DIR}/apps)
  target_link_libraries(fuzz_${name} PRIVATE ncp_fuzz_core ncp_warnings nlohmann_json::nlohmann_json)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  # -runs=0: run every seed once (and nothing else); any failed check or sanitizer report fails.
  add_test(NAME fuzz_${name}_corpus
           COMMAND fuzz_${name} -runs=0 ${ncp_fuzz_seeds_${name}})
  set_tests_properties(fuzz_${name}_corpus PROPERTIES TIMEOUT 300 LABELS fuzz)
endforeach()
# The observation table reader lives in the CLI's sources.
target_sources(fuzz_observations PRIVATE ${PROJECT_SOURCE_DIR}/apps/csv.cpp)
