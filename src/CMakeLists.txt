# One library, one folder per module (circuit, solver, interface, env, task, rollout, search,
# report, util). New sources in these folders are picked up automatically.
# Compiled-in copies of circuits/ and tasks/, so build/ncp works from any directory.
ncp_embed_files(${CMAKE_BINARY_DIR}/generated/embedded_data.cpp
  ${PROJECT_SOURCE_DIR}/circuits ${PROJECT_SOURCE_DIR}/tasks ${PROJECT_SOURCE_DIR}/models)
file(GLOB_RECURSE ncp_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ncp_sources EXCLUDE REGEX "/distributed/")  # MPI: its own library, below
add_library(ncp STATIC ${ncp_sources} ${NCP_EMBEDDED_SOURCE})
target_include_directories(ncp PUBLIC ${PROJECT_SOURCE_DIR}/include
                               PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ncp PUBLIC fmt::fmt TBB::tbb
                          PRIVATE ncp_warnings nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus
                          mujoco::mujoco box2d::box2d)
set_target_properties(ncp PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The file readers alone, for the libFuzzer harnesses (tests/fuzz): a fraction of the library,
# so that a fuzz build takes a minute, not ten.
if(NCP_FUZZ)
  add_library(ncp_fuzz_core STATIC
    circuit/circuit.cpp circuit/circuit_io.cpp util/text.cpp task/task.cpp
    interface/interface.cpp search/checkpoint.cpp report/trace.cpp ${NCP_EMBEDDED_SOURCE})
  target_include_directories(ncp_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                                                  ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ncp_fuzz_core PUBLIC fmt::fmt
                        PRIVATE ncp_warnings nlohmann_json::nlohmann_json
                        tomlplusplus::tomlplusplus)
endif()

# Distributed training over MPI (docs/distributed.md), kept out of the core library.
if(NCP_WITH_MPI)
  file(GLOB ncp_distributed_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/distributed/*.cpp)
  add_library(ncp_distributed STATIC ${ncp_distributed_sources})
  target_link_libraries(ncp_distributed PUBLIC ncp PRIVATE ncp_warnings MPI::MPI_CXX)
  target_compile_definitions(ncp_distributed INTERFACE NCP_WITH_MPI=1
                                             PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)  # C API only
endif()

# The engine's SIMD kernels (src/engine/kernels_*.cpp) are built for their instruction set;
# engine.cpp calls one only after checking that the CPU has it (docs/performance.md).
# No contraction into FMAs behind our back: every kernel must round identically.
set_source_files_properties(engine/kernels_scalar.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
set_source_files_properties(engine/kernels_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
# (-Wno-maybe-uninitialized: GCC 12 false positive inside avx512fintrin.h's set1/undefined.)
# (clang has no -Wmaybe-uninitialized and would warn about the unknown option.)
set(ncp_avx512_options -mavx512f -mavx512dq -mavx2 -mfma -ffp-contract=off)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND ncp_avx512_options -Wno-maybe-uninitialized)
endif()
set_source_files_properties(engine/kernels_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "${ncp_avx512_options}")
