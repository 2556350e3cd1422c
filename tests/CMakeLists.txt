find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Every tests/*.cpp goes into one binary; each TEST becomes a CTest test.
file(GLOB ncp_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ncp_tests ${ncp_test_sources})
target_include_directories(ncp_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ncp_tests PRIVATE ncp ncp_warnings GTest::gmock GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(ncp_tests PRIVATE
  NCP_REFERENCE_DIR="${NCP_REFERENCE_DIR}"
  NCP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  NCP_CLI="$<TARGET_FILE:ncp_cli>")
add_dependencies(ncp_tests ncp_cli)
if(TARGET ncp_distributed)  # tests/test_distributed.cpp runs the CLI under mpirun
  target_compile_definitions(ncp_tests PRIVATE NCP_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
gtest_discover_tests(ncp_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
