# Builds the embedded example against a policy written by `ncp export`, standalone:
#   ncp export mountaincar-gym --circuit trained --out exported
#   cmake -S examples/embedded -B build-embedded -DNCP_EXPORT_DIR=$PWD/exported \
#         -DNCP_EXPORT_NAME=mountaincar_gym
#   cmake --build build-embedded
# Targets: `controller` (a fixed-rate loop, CSV in and out) and `step_timing`.
cmake_minimum_required(VERSION 3.16)
project(ncp_embedded_example LANGUAGES C)

set(NCP_EXPORT_DIR "" CACHE PATH "The --out directory of `ncp export`")
set(NCP_EXPORT_NAME "" CACHE STRING "The --name of `ncp export` (stem of NAME.h and NAME.c)")
option(NCP_EXAMPLE_WERROR "Treat warnings as errors" OFF)

if(NOT NCP_EXPORT_DIR OR NOT NCP_EXPORT_NAME)
  message(FATAL_ERROR "set NCP_EXPORT_DIR and NCP_EXPORT_NAME (see the top of this file)")
endif()
string(TOUPPER "${NCP_EXPORT_NAME}" export_macro)
if(export_macro STREQUAL "POLICY")
  # policy.h's own aliases are POLICY_* (and its guard POLICY_H): an export named so would
  # define them too.
  message(FATAL_ERROR "NCP_EXPORT_NAME '${NCP_EXPORT_NAME}' clashes with the example's own "
                      "POLICY_* macros: run `ncp export` with another --name")
endif()
set(policy_source "${NCP_EXPORT_DIR}/${NCP_EXPORT_NAME}.c")
if(NOT EXISTS "${policy_source}" OR NOT EXISTS "${NCP_EXPORT_DIR}/${NCP_EXPORT_NAME}.h")
  message(FATAL_ERROR "${NCP_EXPORT_DIR} has no ${NCP_EXPORT_NAME}.c and .h: run `ncp export`")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion
                      $<$<BOOL:${NCP_EXAMPLE_WERROR}>:-Werror>)
endif()

# The exported policy: one C file, only <math.h>.
add_library(ncp_policy STATIC "${policy_source}")
target_include_directories(ncp_policy PUBLIC "${NCP_EXPORT_DIR}")
find_library(MATH_LIBRARY m)
if(MATH_LIBRARY)
  target_link_libraries(ncp_policy PUBLIC ${MATH_LIBRARY})
endif()

string(TOUPPER "${NCP_EXPORT_NAME}" policy_macro)
foreach(program controller step_timing)
  add_executable(${program} ${program}.c observation_csv.c)
  target_link_libraries(${program} PRIVATE ncp_policy)
  target_compile_definitions(${program} PRIVATE NCP_POLICY=${NCP_EXPORT_NAME}
                             NCP_POLICY_MACRO=${policy_macro}
                             NCP_POLICY_HEADER="${NCP_EXPORT_NAME}.h")
endforeach()
