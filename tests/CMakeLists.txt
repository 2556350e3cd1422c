find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One GoogleTest binary per kind of test; each TEST becomes a CTest test labelled with its kind,
# so that `ctest --test-dir build -L unit` runs one kind (README, "Tests"):
#   unit      unit/      in-process tests of the library (seconds)
#   cli       cli/       tests that run build/ncp (test::run_cli) or build and run other programs
#   training  training/  tests that run the trainer end to end (minutes)
#   browser   browser/   `ncp view`'s page in headless chromium over WebDriver (Python, stdlib)
# (python_tests, python/CMakeLists.txt, is labelled python; the fuzz corpus runs, fuzz.)
# Every file is listed: a new test file goes into its kind's list.

# The helpers shared by the three binaries (test_support.hpp).
add_library(ncp_test_support STATIC test_support.cpp)
target_include_directories(ncp_test_support PUBLIC ${PROJECT_SOURCE_DIR}/src
                                                   ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ncp_test_support PUBLIC ncp PRIVATE ncp_warnings)
target_compile_definitions(ncp_test_support PUBLIC
  NCP_REFERENCE_DIR="${NCP_REFERENCE_DIR}"
  NCP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  NCP_CLI="$<TARGET_FILE:ncp_cli>")

set(ncp_unit_test_sources
  unit/test_ablation.cpp
  unit/test_atomic_write.cpp
  unit/test_cheetah_pose.cpp
  unit/test_circuit_io.cpp
  unit/test_compare.cpp
  unit/test_early_rejection.cpp
  unit/test_engine.cpp
  unit/test_episodes_together.cpp
  unit/test_env_cartpole_rllab.cpp
  unit/test_env_half_cheetah.cpp
  unit/test_env_invpend_roboschool.cpp
  unit/test_env_invpend_v5.cpp
  unit/test_env_mountaincar_rllab.cpp
  unit/test_env_parking.cpp
  unit/test_environment_contract.cpp
  unit/test_environment_pool.cpp
  unit/test_export_text.cpp
  unit/test_fuzz_findings.cpp
  unit/test_generate.cpp
  unit/test_input_limits.cpp
  unit/test_integer_fields.cpp
  unit/test_interface.cpp
  unit/test_large_circuits.cpp
  unit/test_messages.cpp
  unit/test_model.cpp
  unit/test_mountain_car.cpp
  unit/test_network.cpp
  unit/test_nonfinite_steps.cpp
  unit/test_policy.cpp
  unit/test_population.cpp
  unit/test_projection.cpp
  unit/test_report.cpp
  unit/test_search.cpp
  unit/test_solver.cpp
  unit/test_task.cpp)
set(ncp_cli_test_sources
  cli/test_cli_analyze.cpp
  cli/test_cli_bench.cpp
  cli/test_cli_compare.cpp
  cli/test_cli_evaluate.cpp
  cli/test_cli_files.cpp
  cli/test_cli_messages.cpp
  cli/test_cli_report.cpp
  cli/test_cli_run.cpp
  cli/test_cli_tools.cpp
  cli/test_cli_train.cpp
  cli/test_cli_view.cpp
  cli/test_export.cpp
  cli/test_export_network.cpp
  cli/test_observation_csv.cpp
  cli/test_smoke.cpp)
set(ncp_training_test_sources
  training/test_distributed.cpp
  training/test_quickstart.cpp
  training/test_train.cpp
  training/test_train_extend.cpp
  training/test_train_interrupt.cpp
  training/test_train_lane_sharing.cpp
  training/test_train_networks.cpp
  training/test_train_resume.cpp
  training/test_train_tasks.cpp)

ncp_check_listed(${CMAKE_CURRENT_SOURCE_DIR}
                 "test_support.cpp;${ncp_unit_test_sources};${ncp_cli_test_sources};${ncp_training_test_sources}"
                 fuzz/)
foreach(kind IN ITEMS unit cli training)
  add_executable(ncp_${kind}_tests ${ncp_${kind}_test_sources})
  target_link_libraries(ncp_${kind}_tests PRIVATE ncp_test_support ncp ncp_warnings GTest::gmock
                                                  GTest::gtest_main nlohmann_json::nlohmann_json)
  # The headers nearly every test includes, parsed once per binary instead of once per file
  # (most of the test binaries' build time, above all under the sanitizers).
  target_precompile_headers(ncp_${kind}_tests PRIVATE <gmock/gmock.h> <gtest/gtest.h>
                            <nlohmann/json.hpp> <fmt/format.h> <algorithm> <cmath> <filesystem>
                            <fstream> <string> <vector>)
  gtest_discover_tests(ncp_${kind}_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 LABELS ${kind})
endforeach()
# The CLI and training tests run build/ncp: building them builds it.
add_dependencies(ncp_cli_tests ncp_cli)
add_dependencies(ncp_training_tests ncp_cli)
if(TARGET ncp_distributed)  # training/test_distributed.cpp runs the CLI under mpirun
  target_compile_definitions(ncp_training_tests PRIVATE NCP_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# The episode viewer's page in a real browser (tests/browser/test_viewer.py): Debian's chromium
# and chromedriver (scripts/install-deps.sh), driven over the W3C WebDriver protocol with
# Python's standard library. It exits 77 (skipped) only when they are not installed.
if(EXISTS /usr/bin/python3)
  set(ncp_browser_python /usr/bin/python3)
else()
  find_program(ncp_browser_python NAMES python3 REQUIRED)
endif()
add_test(NAME browser_viewer
         COMMAND ${ncp_browser_python} ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_viewer.py
                 --ncp $<TARGET_FILE:ncp_cli> --source-dir ${PROJECT_SOURCE_DIR}
                 --out-dir ${CMAKE_BINARY_DIR}/browser-test)
set_tests_properties(browser_viewer PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
