# Google Benchmark microbenchmarks of the engine: build/bench/ncp_bench (see docs/performance.md).
find_package(benchmark CONFIG REQUIRED)
add_executable(ncp_bench bench_engine.cpp)
target_link_libraries(ncp_bench PRIVATE ncp ncp_warnings benchmark::benchmark)
target_include_directories(ncp_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(ncp_bench PRIVATE NCP_REFERENCE_DIR="${NCP_REFERENCE_DIR}")
