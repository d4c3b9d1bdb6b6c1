# libFuzzer target on the decoder (clang only).  The project compiler may be
# gcc, so the fuzzer and an instrumented copy of the codec are built by a
# direct clang++ command.  ctest runs it for a short fixed time.
find_program(AWC_CLANGXX NAMES clang++-14 clang++)
if(NOT AWC_CLANGXX)
  message(STATUS "AWC: clang++ not found, decoder fuzzer not built")
  return()
endif()

add_executable(awc_fuzz_seeds FuzzSeeds.cpp)
target_link_libraries(awc_fuzz_seeds PRIVATE AWC::awc)

file(GLOB_RECURSE awc_codec_sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/codec/src/*.cpp")
file(GLOB_RECURSE awc_codec_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/codec/src/*.h"
     "${PROJECT_SOURCE_DIR}/codec/include/awc/*.h")
get_target_property(awc_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(awc_fuzzer "${CMAKE_CURRENT_BINARY_DIR}/awc_decoder_fuzzer")
add_custom_command(
  OUTPUT "${awc_fuzzer}"
  COMMAND "${AWC_CLANGXX}" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
          -fno-sanitize-recover=undefined -fopenmp
          -I "${PROJECT_SOURCE_DIR}/codec/include" -I "${PROJECT_SOURCE_DIR}/codec/src"
          -I "${awc_eigen_include}" ${awc_codec_sources}
          "${CMAKE_CURRENT_SOURCE_DIR}/DecoderFuzzer.cpp" -lzstd -o "${awc_fuzzer}"
  DEPENDS ${awc_codec_sources} ${awc_codec_headers} "${CMAKE_CURRENT_SOURCE_DIR}/DecoderFuzzer.cpp"
  COMMENT "Building the decoder fuzzer with clang (libFuzzer, ASan, UBSan)"
  VERBATIM)
add_custom_target(awc_decoder_fuzzer ALL DEPENDS "${awc_fuzzer}")

add_test(NAME fuzz.decoder_short
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh" "${awc_fuzzer}" $<TARGET_FILE:awc_fuzz_seeds> 30)
set_tests_properties(fuzz.decoder_short PROPERTIES TIMEOUT 180 LABELS "fuzz")
