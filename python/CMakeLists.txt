# The Python package `ncp` (docs/python.md): a pybind11 extension `ncp._ncp` plus pure-Python
# helpers, laid out in ${CMAKE_BINARY_DIR}/python/ncp so that PYTHONPATH=build/python works.
if(NCP_SANITIZE)
  # An ASan-instrumented extension cannot be loaded into an uninstrumented interpreter; the
  # sanitizer run covers the C++ side through the C++ tests.
  message(STATUS "ncp: NCP_SANITIZE is ON, not building the Python module")
  return()
endif()

# Debian's interpreter has numpy and pytest; a `python3` earlier on PATH (e.g. pyenv) may not.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the ncp module")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "ncp: the Python module needs pybind11-dev and python3-dev "
                      "(scripts/install-deps.sh), or configure with -DNCP_BUILD_PYTHON=OFF")
endif()

set(ncp_python_dir ${CMAKE_BINARY_DIR}/python/ncp)
set(ncp_binding_sources
  bindings/bind_circuit.cpp
  bindings/bind_environment.cpp
  bindings/bind_evaluate.cpp
  bindings/bind_network.cpp
  bindings/bind_policy.cpp
  bindings/bind_population.cpp
  bindings/bind_task.cpp
  bindings/bind_train.cpp
  bindings/module.cpp
  bindings/python_environment.cpp)
# NO_EXTRAS: no LTO, which made every link take minutes here; the work is done in libncp,
# not in this glue.
ncp_check_listed(${CMAKE_CURRENT_SOURCE_DIR} "${ncp_binding_sources}")
pybind11_add_module(ncp_python MODULE NO_EXTRAS ${ncp_binding_sources})
target_include_directories(ncp_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bindings)
target_link_libraries(ncp_python PRIVATE ncp ncp_warnings)
set_target_properties(ncp_python PROPERTIES OUTPUT_NAME _ncp LIBRARY_OUTPUT_DIRECTORY ${ncp_python_dir})

# The pure-Python part of the package (every module listed), copied beside the extension on
# every build.
set(ncp_python_sources
  ${CMAKE_CURRENT_SOURCE_DIR}/ncp/__init__.py
  ${CMAKE_CURRENT_SOURCE_DIR}/ncp/_loading.py
  ${CMAKE_CURRENT_SOURCE_DIR}/ncp/circuit_policy.py
  ${CMAKE_CURRENT_SOURCE_DIR}/ncp/envs.py
  ${CMAKE_CURRENT_SOURCE_DIR}/ncp/rendering.py
  ${CMAKE_CURRENT_SOURCE_DIR}/ncp/spaces.py)
set(ncp_python_copies)
foreach(source IN LISTS ncp_python_sources)
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${ncp_python_dir}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${ncp_python_dir}/${name}
    DEPENDS ${source} VERBATIM)
  list(APPEND ncp_python_copies ${ncp_python_dir}/${name})
endforeach()
add_custom_target(ncp_python_files ALL DEPENDS ${ncp_python_copies})
add_dependencies(ncp_python ncp_python_files)

# `cmake --install`: under the install prefix where the interpreter looks (Debian's python3
# reads /usr/local/lib/python3.X/dist-packages), unless NCP_PYTHON_INSTALL_DIR says otherwise.
if(Python_SITEARCH MATCHES "dist-packages")
  set(ncp_site_dir dist-packages)
else()
  set(ncp_site_dir site-packages)
endif()
set(NCP_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${ncp_site_dir}"
    CACHE PATH "Where `cmake --install` puts the ncp package (relative: to the prefix)")
install(TARGETS ncp_python LIBRARY DESTINATION ${NCP_PYTHON_INSTALL_DIR}/ncp)
install(FILES ${ncp_python_sources} DESTINATION ${NCP_PYTHON_INSTALL_DIR}/ncp)

if(NCP_BUILD_TESTS)
  add_test(NAME python_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;NCP_CLI=$<TARGET_FILE:ncp_cli>;NCP_REFERENCE_DIR=${NCP_REFERENCE_DIR}"
    TIMEOUT 300 LABELS python)
endif()
