file(GLOB ncp_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ncp_cli ${ncp_cli_sources})
set_target_properties(ncp_cli PROPERTIES OUTPUT_NAME ncp RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(ncp_cli PRIVATE ncp ncp_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(ncp_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
if(TARGET ncp_distributed)
  target_link_libraries(ncp_cli PRIVATE ncp_distributed)  # mpirun -n R ncp train ...
endif()
