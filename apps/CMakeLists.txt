# The `ncp` command line: main.cpp, one cmd_*.cpp per subcommand, and their shared helpers.
set(ncp_cli_sources
  cmd_analyze.cpp
  cmd_bench.cpp
  cmd_circuit.cpp
  cmd_compare.cpp
  cmd_evaluate.cpp
  cmd_export.cpp
  cmd_plot.cpp
  cmd_reproduce.cpp
  cmd_run.cpp
  cmd_simulate.cpp
  cmd_tasks.cpp
  cmd_train.cpp
  cmd_view.cpp
  csv.cpp
  main.cpp
  task_options.cpp)
ncp_check_listed(${CMAKE_CURRENT_SOURCE_DIR} "${ncp_cli_sources}")
add_executable(ncp_cli ${ncp_cli_sources})
set_target_properties(ncp_cli PROPERTIES OUTPUT_NAME ncp RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(ncp_cli PRIVATE ncp ncp_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(ncp_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
# CLI11 and the other headers every command includes, parsed once instead of once per file.
target_precompile_headers(ncp_cli PRIVATE <CLI/CLI.hpp> <fmt/format.h> <nlohmann/json.hpp>
                          <tbb/global_control.h> <algorithm> <memory> <string> <vector>)
if(TARGET ncp_distributed)
  target_link_libraries(ncp_cli PRIVATE ncp_distributed)  # mpirun -n R ncp train ...
endif()
