# Built with -DHDMC_FUZZ=ON and CXX=clang++ (libFuzzer comes with Debian's clang).
add_executable(fuzz_decode fuzz_decode.cpp)
target_compile_options(fuzz_decode PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_decode PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_decode PRIVATE hdmc)
