find_package(doctest REQUIRED)
file(GLOB HDMC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(hdmc_tests main.cpp ${HDMC_TEST_SOURCES})
target_link_libraries(hdmc_tests PRIVATE hdmc hdmc_cli_common doctest::doctest Threads::Threads)
target_compile_definitions(hdmc_tests PRIVATE
  HDMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HDMC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
add_test(NAME unit COMMAND hdmc_tests)
find_package(meshoptimizer REQUIRED)
target_link_libraries(hdmc_tests PRIVATE hdmc_gltf meshoptimizer::meshoptimizer)
# Paper mode version 1 vs 4: size, RMS and speed ratios (docs/RESULTS.md); not a test.
add_executable(hdmc_bench_paper EXCLUDE_FROM_ALL bench_paper_versions.cpp)
target_link_libraries(hdmc_bench_paper PRIVATE hdmc hdmc_cli_common)
