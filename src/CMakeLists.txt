# One library, one folder per module. Every source is listed here (no globbing): a new file
# is added to its module's group below. distributed/ is not in the core: it is its own library.
# Compiled-in copies of circuits/ and tasks/, so build/ncp works from any directory, and the
# episode viewer's page code (report/viewer/: `ncp view` writes it into every page).
ncp_embed_files(${CMAKE_BINARY_DIR}/generated/embedded_data.cpp
  ${PROJECT_SOURCE_DIR}/circuits ${PROJECT_SOURCE_DIR}/tasks ${PROJECT_SOURCE_DIR}/models
  ${CMAKE_CURRENT_SOURCE_DIR}/report/viewer)
# Two libraries: ncp_core (ncp::core when installed) is the circuit and what runs it — model,
# solver, engine, mappings, task files, C export — and needs neither MuJoCo nor Box2D nor TBB;
# ncp (ncp::ncp) adds the environments, rollouts, the trainer and the reports on top of it.
set(ncp_core_sources
  # circuit: the Circuit type, its .ncp/.bnn readers and writers, the wiring generators
  circuit/bnn_io.cpp
  circuit/circuit.cpp
  circuit/circuit_io.cpp
  circuit/generate.cpp
  # engine: the compiled circuit and its SIMD kernels (options below)
  engine/compile_registers.cpp
  engine/engine.cpp
  engine/kernels_avx2.cpp
  engine/kernels_avx512.cpp
  engine/kernels_scalar.cpp
  # export: the C code generator
  export/c_text.cpp
  export/c_header.cpp
  export/export_c.cpp
  export/export_network.cpp
  export/stack_usage.cpp
  # interface: the sensory and motor mappings between environment vectors and neurons
  interface/interface.cpp
  # model: a circuit compiled once for every back end (solver, engine, exporter)
  model/model.cpp
  # network: baseline MLP and LSTM policies (issue #18)
  network/network.cpp
  network/network_io.cpp
  # solver: the reference solver (model.md) and the circuit policy
  solver/policy.cpp
  solver/solver.cpp
  # task: task files, and a task's mapping onto a circuit or a network (trainable: either policy)
  task/overrides.cpp
  task/mapping.cpp
  task/task.cpp
  task/trainable.cpp
  # util: whole text files (bounded reads, atomic writes); parsing helpers of the readers
  util/files.cpp
  util/text.cpp
)
set(ncp_sources
  # env: the environments, their registry and pool, the embedded data
  env/embedded_data.cpp
  env/half_cheetah.cpp
  env/inverted_pendulum.cpp
  env/mountain_car.cpp
  env/mujoco_model.cpp
  env/parking.cpp
  env/pool.cpp
  env/registry.cpp
  env/rllab_box2d.cpp
  # report: analysis, ablations (`ncp analyze`), figures, traces, `ncp reproduce`, the episode
  # viewer (`ncp view`)
  report/ablation.cpp
  report/ablation_output.cpp
  report/analysis.cpp
  report/analysis_file.cpp
  report/animation.cpp
  report/cheetah_pose.cpp
  report/circuit_figures.cpp
  report/compare.cpp
  report/figures.cpp
  report/html.cpp
  report/reproduce.cpp
  report/tools.cpp
  report/trace.cpp
  report/trace_record.cpp
  report/viewer.cpp
  report/viewer_scene.cpp
  # rollout: episodes of a policy, the objective estimate, populations of parameter vectors
  rollout/population.cpp
  rollout/population_file.cpp
  rollout/rollout.cpp
  # search: the random-search agents, checkpoints, train()
  search/agent.cpp
  search/checkpoint.cpp
  search/shared_batches.cpp
  search/recorded_run.cpp
  search/run_identity.cpp
  search/train.cpp
)
ncp_check_listed(${CMAKE_CURRENT_SOURCE_DIR} "${ncp_core_sources};${ncp_sources}" distributed/)

# The built-in circuits and tasks are the core's (load_circuit("tw")); the MuJoCo models and the
# viewer's page code ride along in the same generated file.
add_library(ncp_core STATIC ${ncp_core_sources} ${NCP_EMBEDDED_SOURCE})
target_include_directories(ncp_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ncp_core PRIVATE $<BUILD_INTERFACE:ncp_warnings> fmt::fmt
                                       nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)

add_library(ncp STATIC ${ncp_sources})
target_include_directories(ncp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ncp PUBLIC ncp_core
                          fmt::fmt TBB::tbb
                          PRIVATE $<BUILD_INTERFACE:ncp_warnings>
                          nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus mujoco::mujoco
                          box2d::box2d)
set_target_properties(ncp_core ncp PROPERTIES POSITION_INDEPENDENT_CODE ON)
set_target_properties(ncp_core PROPERTIES EXPORT_NAME core OUTPUT_NAME ncp_core)

# The file readers alone, for the libFuzzer harnesses (tests/fuzz): a fraction of the library,
# so that a fuzz build takes a minute, not ten.
if(NCP_FUZZ)
  add_library(ncp_fuzz_core STATIC
    circuit/circuit.cpp circuit/circuit_io.cpp util/files.cpp util/text.cpp task/overrides.cpp
    circuit/bnn_io.cpp
    task/task.cpp task/trainable.cpp network/network.cpp network/network_io.cpp
    interface/interface.cpp search/checkpoint.cpp report/trace.cpp ${NCP_EMBEDDED_SOURCE})
  target_include_directories(ncp_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                                                  ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ncp_fuzz_core PUBLIC fmt::fmt
                        PRIVATE ncp_warnings nlohmann_json::nlohmann_json
                        tomlplusplus::tomlplusplus)
endif()

# Distributed training over MPI (docs/distributed.md), kept out of the core library.
if(NCP_WITH_MPI)
  add_library(ncp_distributed STATIC distributed/cluster.cpp distributed/session.cpp)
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
