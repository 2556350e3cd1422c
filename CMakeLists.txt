cmake_minimum_required(VERSION 3.25)
project(ncp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NCP_WERROR "Treat compiler warnings as errors" OFF)
option(NCP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NCP_BUILD_TESTS "Build the tests" ON)
option(NCP_BUILD_BENCH "Build the Google Benchmark microbenchmarks" ON)
option(NCP_BUILD_PYTHON "Build the Python package (pybind11)" ON)
# libFuzzer harnesses of the file readers (tests/fuzz/README.md): clang only; everything is
# then built with ASan + UBSan and libFuzzer's coverage instrumentation.
option(NCP_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang; implies ASan+UBSan)" OFF)

find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(mujoco CONFIG REQUIRED)
find_package(box2d CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Distributed training (docs/distributed.md): on when an MPI is found; the core never needs it.
find_package(MPI COMPONENTS CXX QUIET)
option(NCP_WITH_MPI "Distributed training over MPI (mpirun -n R ncp train ...)" ${MPI_CXX_FOUND})
if(NCP_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "NCP_WITH_MPI is ON but no MPI was found: install libopenmpi-dev openmpi-bin "
                      "(scripts/install-deps.sh) or configure with -DNCP_WITH_MPI=OFF")
elseif(NOT NCP_WITH_MPI)
  message(STATUS "ncp: distributed training is off; to enable it install libopenmpi-dev "
                 "openmpi-bin and configure with -DNCP_WITH_MPI=ON (docs/distributed.md)")
endif()

# The reference circuits of the original release live beside the checkout (never copied in).
set(NCP_REFERENCE_DIR "${PROJECT_SOURCE_DIR}/../shared/reference" CACHE PATH
    "Directory of the original release's reference circuits (for tests)")

add_library(ncp_warnings INTERFACE)
target_compile_options(ncp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                              -Wno-sign-conversion $<$<BOOL:${NCP_WERROR}>:-Werror>)
if(NCP_SANITIZE)
  # GCC 12's -Wmaybe-uninitialized reports false positives inside libstdc++ (std::regex)
  # once ASan instruments the code; the release build keeps the warning.
  target_compile_options(ncp_warnings INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  # GCC's -fsanitize=undefined leaves out float-cast-overflow (a double out of an int's range
  # converted to int: undefined behaviour that .bnn indices and trace steps once had).
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

if(NCP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "NCP_FUZZ needs clang (libFuzzer): configure with "
                        "CC=clang-14 CXX=clang++-14 (scripts/fuzz.sh does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(cmake/EmbedFiles.cmake)
include(cmake/CheckListed.cmake)

add_subdirectory(src)
add_subdirectory(apps)
if(NCP_BUILD_TESTS OR NCP_FUZZ)
  enable_testing()
endif()
if(NCP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(NCP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(NCP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(NCP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# `cmake --install`: the CLI, the headers, the libraries with a CMake package and pkg-config
# files (docs/library.md).
include(cmake/Install.cmake)
