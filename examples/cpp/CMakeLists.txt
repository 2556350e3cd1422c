# Two programs against an installed ncp (docs/library.md):
#   cmake --install build --prefix PREFIX          # from the ncp checkout
#   cmake -S examples/cpp -B build-cpp -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-cpp
# step_circuit needs only the core (ncp::core); run_task steps the task's environment (ncp::ncp).
cmake_minimum_required(VERSION 3.16)
project(ncp_cpp_example LANGUAGES CXX)

find_package(ncp 0.1 REQUIRED COMPONENTS core)
add_executable(step_circuit step_circuit.cpp)
target_link_libraries(step_circuit PRIVATE ncp::core)
target_compile_features(step_circuit PRIVATE cxx_std_20)

option(NCP_EXAMPLE_ENVIRONMENTS "Also build run_task (needs MuJoCo, Box2D and oneTBB)" ON)
if(NCP_EXAMPLE_ENVIRONMENTS)
  find_package(ncp 0.1 REQUIRED COMPONENTS full)
  add_executable(run_task run_task.cpp)
  target_link_libraries(run_task PRIVATE ncp::ncp)
  target_compile_features(run_task PRIVATE cxx_std_20)
endif()
