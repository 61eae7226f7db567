cmake_minimum_required(VERSION 3.16)
project(hdmc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(HDMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HDMC_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(HDMC_BUILD_VIEWER "Build hdmc-view (needs GLFW, OpenGL, Dear ImGui)" ON)
option(HDMC_BUILD_TESTS "Build the doctest suite" ON)

# The decoder's reconstruction must not depend on how the compiler fuses multiply-adds.
add_compile_options(-ffp-contract=off -Wall -Wextra)
if(HDMC_FUZZ)
  # Coverage instrumentation for everything but library code (tools/fuzz/coverage_ignore.txt);
  # the fuzzer's main is linked into the target only.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/tools/fuzz/coverage_ignore.txt)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HDMC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
include(GNUInstallDirs)

# libhdmc: the codec; depends on nothing graphical.
add_library(hdmc STATIC
  lib/bitstream.cpp
  lib/rangecoder.cpp
  lib/golomb.cpp
  lib/quantizer.cpp
  lib/dct.cpp
  lib/meshpredict.cpp
  lib/predict.cpp
  lib/framecodec.cpp
  lib/contexts.cpp
  lib/connectivity.cpp
  lib/stream.cpp
  lib/conceal.cpp
  lib/metrics.cpp
  lib/sample.cpp)
# The build tree sees every lib/ header; an installed libhdmc only the prefix's include dir (hdmc.h).
target_include_directories(hdmc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib>
                                       $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
add_library(hdmc::hdmc ALIAS hdmc) # the installed package's name, for add_subdirectory users

add_subdirectory(gltf_ext)
if(HDMC_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()
if(HDMC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HDMC_FUZZ)
  add_subdirectory(tools/fuzz)
endif()
include(cmake/hdmcInstall.cmake) # cmake --install: hdmc, hdmc-view, libhdmc, package config

if(HDMC_BUILD_TESTS)
  # Every file hdmc writes must pass the Khronos glTF-Validator (tools/gltf-validator, npm ci).
  add_test(NAME gltf_roundtrip
           COMMAND ${PROJECT_SOURCE_DIR}/tests/gltf/roundtrip.sh $<TARGET_FILE:hdmc_tool>)
  add_test(NAME babylon COMMAND ${PROJECT_SOURCE_DIR}/tools/babylon/run_test.sh $<TARGET_FILE:hdmc_tool>)
  add_test(NAME cli COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/cli_test.sh $<TARGET_FILE:hdmc_tool>)
  add_test(NAME cli_hostile COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/hostile_test.sh $<TARGET_FILE:hdmc_tool>)
  add_test(NAME conformance COMMAND ${PROJECT_SOURCE_DIR}/tests/conformance/run_test.sh $<TARGET_FILE:hdmc_tool>)
  # docs/FORMAT.md states the constants and rules of lib/format.h (and the limits) correctly.
  add_test(NAME format_doc COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/check_format_doc.py ${PROJECT_SOURCE_DIR})
  # Hostile glTF files through the CLI: bounded time and memory, one-line errors, no output left.
  add_test(NAME gltf_hostile COMMAND ${PROJECT_SOURCE_DIR}/tests/gltf/hostile.sh $<TARGET_FILE:hdmc_tool>)
  # Crafted files as a service running hdmc on uploads sees them: local files, Draco, temporary
  # outputs, the memory budget, hangs, eval's complexity, error text (tests/untrusted/cases).
  add_test(NAME untrusted COMMAND ${PROJECT_SOURCE_DIR}/tests/untrusted/run.sh $<TARGET_FILE:hdmc_tool>)
  # cmake --install into a temporary prefix, then find_package(hdmc) and pkg-config consumers.
  # Not for instrumented builds: their archive needs the sanitizer runtime the package omits.
  if(NOT HDMC_SANITIZE AND NOT HDMC_FUZZ)
    add_test(NAME install_consumer
             COMMAND ${PROJECT_SOURCE_DIR}/tests/install/run_test.sh ${PROJECT_BINARY_DIR}
                     ${CMAKE_CXX_COMPILER} ${CMAKE_C_COMPILER})
    set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
  endif()
  # The WASM decoder and three.js plugin in headless chromium, against this build's hdmc.
  add_test(NAME web_browser COMMAND ${PROJECT_SOURCE_DIR}/web/test/run.sh)
  set_tests_properties(web_browser PROPERTIES ENVIRONMENT "HDMC_CLI=$<TARGET_FILE:hdmc_tool>")
  # npm pack of web/: the tarball's files, installed into an empty project, imported and typed.
  add_test(NAME web_pack COMMAND ${PROJECT_SOURCE_DIR}/web/test/pack_check.sh)
  set_tests_properties(web_pack PROPERTIES ENVIRONMENT "HDMC_CLI=$<TARGET_FILE:hdmc_tool>")
  # Both reinstall web/node_modules and rebuild web/dist.
  set_tests_properties(web_browser web_pack PROPERTIES RESOURCE_LOCK web_dist)
endif()
