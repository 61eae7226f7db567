# install() rules: the CLI and viewer (component runtime), libhdmc with its one public header, a
# relocatable CMake package (find_package(hdmc) -> hdmc::hdmc) and hdmc.pc (component
# development). Included from the top-level CMakeLists.txt once every target exists.
#
#   cmake --install BUILD --prefix P
#   consumer: find_package(hdmc REQUIRED) + target_link_libraries(x PRIVATE hdmc::hdmc),
#             configured with -DCMAKE_PREFIX_PATH=P; or c++ x.cpp $(pkg-config --cflags --libs hdmc)
#
# tests/install/run_test.sh checks all of it against a throw-away prefix.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(HDMC_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/hdmc"
    CACHE STRING "Where hdmcConfig.cmake goes, relative to the prefix")

install(TARGETS hdmc_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
if(TARGET hdmc-view)
  install(TARGETS hdmc-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endif()

# Only hdmc.h: the other lib/ headers are internal, and the installed target's include path is
# the prefix's include dir alone ($<INSTALL_INTERFACE> in the target definition).
set_target_properties(hdmc PROPERTIES PUBLIC_HEADER ${PROJECT_SOURCE_DIR}/lib/hdmc.h)
install(TARGETS hdmc EXPORT hdmcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development)
install(EXPORT hdmcTargets NAMESPACE hdmc:: DESTINATION ${HDMC_INSTALL_CMAKEDIR}
        COMPONENT development)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hdmcConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/hdmcConfig.cmake
                              INSTALL_DESTINATION ${HDMC_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hdmcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hdmcConfig.cmake ${PROJECT_BINARY_DIR}/hdmcConfigVersion.cmake
        DESTINATION ${HDMC_INSTALL_CMAKEDIR} COMPONENT development)

# hdmc.pc. libhdmc is static C++ behind a C header: a C program linking it also needs the C++
# runtime, which is what the C++ compiler links implicitly and the C compiler does not.
set(HDMC_PC_LIBS_PRIVATE "")
set(hdmc_cxx_only_libs ${CMAKE_CXX_IMPLICIT_LINK_LIBRARIES})
if(CMAKE_C_IMPLICIT_LINK_LIBRARIES)
  list(REMOVE_ITEM hdmc_cxx_only_libs ${CMAKE_C_IMPLICIT_LINK_LIBRARIES})
endif()
list(REMOVE_DUPLICATES hdmc_cxx_only_libs)
foreach(lib IN LISTS hdmc_cxx_only_libs)
  if(lib MATCHES "^-" OR IS_ABSOLUTE "${lib}")
    string(APPEND HDMC_PC_LIBS_PRIVATE " ${lib}")
  else()
    string(APPEND HDMC_PC_LIBS_PRIVATE " -l${lib}")
  endif()
endforeach()
string(STRIP "${HDMC_PC_LIBS_PRIVATE}" HDMC_PC_LIBS_PRIVATE)
foreach(kind LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${kind}}")
    set(HDMC_PC_${kind} "${CMAKE_INSTALL_${kind}}")
  else()
    set(HDMC_PC_${kind} "\${prefix}/${CMAKE_INSTALL_${kind}}")
  endif()
endforeach()
# The prefix is only known at install time (cmake --install --prefix overrides the configured
# one), so the file is completed then: everything else is filled in now, the prefix by the
# install script, and the result is installed like any file (DESTDIR, install manifest).
set(HDMC_PC_PREFIX "@HDMC_PC_INSTALL_PREFIX@")
configure_file(${PROJECT_SOURCE_DIR}/cmake/hdmc.pc.in ${PROJECT_BINARY_DIR}/hdmc.pc.in @ONLY)
install(CODE "set(HDMC_PC_INSTALL_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
configure_file(\"${PROJECT_BINARY_DIR}/hdmc.pc.in\" \"${PROJECT_BINARY_DIR}/hdmc.pc\" @ONLY)"
        COMPONENT development)
install(FILES ${PROJECT_BINARY_DIR}/hdmc.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
        COMPONENT development)
