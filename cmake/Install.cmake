# Installs what a C++ program needs to use ncp (docs/library.md):
#   bin/ncp                        the command line
#   include/ncp/*.hpp              the public headers (they include only the standard library)
#   lib/libncp_core.a, libncp.a    the core (circuit, model, solver, engine, mappings, tasks,
#                                  C export) and the rest (environments, rollouts, trainer,
#                                  reports); static, position-independent
#   lib/cmake/ncp/                 find_package(ncp [COMPONENTS core|full]): ncp::core, ncp::ncp
#   lib/pkgconfig/ncp-core.pc, ncp.pc
# The Python package is installed by python/CMakeLists.txt.
include(CMakePackageConfigHelpers)

set(NCP_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ncp)

install(TARGETS ncp_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/ncp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ncp_core EXPORT ncpCoreTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS ncp EXPORT ncpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT ncpCoreTargets NAMESPACE ncp:: DESTINATION ${NCP_CMAKE_INSTALL_DIR})
install(EXPORT ncpTargets NAMESPACE ncp:: DESTINATION ${NCP_CMAKE_INSTALL_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ncpConfig.cmake.in
  ${CMAKE_BINARY_DIR}/ncpConfig.cmake INSTALL_DESTINATION ${NCP_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ncpConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ncpConfig.cmake ${CMAKE_BINARY_DIR}/ncpConfigVersion.cmake
        DESTINATION ${NCP_CMAKE_INSTALL_DIR})

# The libraries are static, so their dependencies are the users' too: listed as Requires
# (not Requires.private) so that `pkg-config --libs` links without --static. The prefix is
# found from the file's own place, so that `cmake --install --prefix DIR` works too.
file(RELATIVE_PATH ncp_pc_to_prefix "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" ncp_pc_to_prefix "${ncp_pc_to_prefix}")
foreach(pc IN ITEMS ncp-core ncp)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/${pc}.pc.in ${CMAKE_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

# The installed package as a user meets it (tests/install/test_installed_package.py): not in
# sanitizer builds, whose instrumented libraries an ordinary program cannot link.
if(NCP_BUILD_TESTS AND NOT NCP_SANITIZE AND NOT NCP_FUZZ)
  set(ncp_python_dir_argument)
  if(NCP_BUILD_PYTHON)
    set(ncp_python_dir_argument --python-dir ${NCP_PYTHON_INSTALL_DIR})
  endif()
  add_test(NAME installed_package
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/install/test_installed_package.py
                   --build-dir ${CMAKE_BINARY_DIR} --source-dir ${PROJECT_SOURCE_DIR}
                   --out-dir ${CMAKE_BINARY_DIR}/install-test --cmake ${CMAKE_COMMAND}
                   --libdir ${CMAKE_INSTALL_LIBDIR} ${ncp_python_dir_argument})
  set_tests_properties(installed_package PROPERTIES LABELS install TIMEOUT 600
                       ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
endif()
