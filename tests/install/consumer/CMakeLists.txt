# A project outside the hdmc tree using an installed libhdmc (tests/install/run_test.sh):
#   cmake -S . -B BUILD -DCMAKE_PREFIX_PATH=PREFIX && cmake --build BUILD && BUILD/consumer
cmake_minimum_required(VERSION 3.16)
project(hdmc_consumer LANGUAGES CXX)

find_package(hdmc REQUIRED)
message(STATUS "hdmc ${hdmc_VERSION} from ${hdmc_DIR}")

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hdmc::hdmc)
