# Built with -DHDMC_FUZZ=ON and CXX=clang++ (libFuzzer comes with Debian's clang).
# fuzz_decode: stream decoder and concealing decoder; fuzz_gltf_read: load_morph_document,
# describe_file and decode_file; fuzz_gltf_encode: encode_file (every base choice) and
# compare-iframe of a glTF; fuzz_obj: the OBJ sequence reader and the encoder behind `hdmc
# encode`, or compare-iframe of the sequence. Seeds: tools/fuzz/make_seeds.sh.
function(hdmc_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

hdmc_fuzz_target(fuzz_decode hdmc)
hdmc_fuzz_target(fuzz_gltf_read hdmc_gltf)
hdmc_fuzz_target(fuzz_gltf_encode hdmc_gltf hdmc_cli_common)
hdmc_fuzz_target(fuzz_obj hdmc_cli_common hdmc_gltf)
