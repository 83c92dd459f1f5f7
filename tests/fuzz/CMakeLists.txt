# libFuzzer targets, one per reader (scripts/fuzz --libfuzzer TARGET SECONDS
# configures a clang build with NOMOTO_LIBFUZZER=ON and the sanitizers; never
# part of the ordinary build or of ctest, which replays their corpora in
# tests/fuzz_test.cpp). Corpora: tests/data/fuzz_corpus/TARGET/.
foreach(target csv nmea lcm_log)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE nomoto_lcm)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
