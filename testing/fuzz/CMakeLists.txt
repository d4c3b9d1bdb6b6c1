# Damaged copies of a small golden file through the real command line
# (`awc decode`, target awc_cli): refused with a message and no partial
# output, or decoded to the clean file's bytes; never a crash or a hang.
# Debian's python3 (no numpy needed).  Runs without clang.
if(TARGET awc_cli AND EXISTS /usr/bin/python3)
  add_test(NAME fuzz.decode_soak
    COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/decode_soak.py" $<TARGET_FILE:awc_cli>
            "${PROJECT_SOURCE_DIR}/testing/golden/v6.0/segments.awc" "${CMAKE_CURRENT_BINARY_DIR}/decode_soak"
            --cases 300 --seed 20241216 --jobs 2)
  set_tests_properties(fuzz.decode_soak PROPERTIES TIMEOUT 300 LABELS "fuzz" PROCESSORS 2)
endif()

# libFuzzer target on the decoder (clang only).  The project compiler may be
# gcc, so the fuzzer and an instrumented copy of the codec are built by a
# direct clang++ command.  ctest runs it for a short fixed time.
find_program(AWC_CLANGXX NAMES clang++-14 clang++)
if(NOT AWC_CLANGXX)
  message(STATUS "AWC: clang++ not found, decoder and encoder fuzzers not built")
  return()
endif()

add_executable(awc_fuzz_seeds FuzzSeeds.cpp)
target_link_libraries(awc_fuzz_seeds PRIVATE AWC::awc)

file(GLOB_RECURSE awc_codec_sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/codec/src/*.cpp")
file(GLOB_RECURSE awc_codec_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/codec/src/*.h"
     "${PROJECT_SOURCE_DIR}/codec/include/awc/*.h")
get_target_property(awc_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)

# awc_add_fuzzer(NAME SOURCE [HEADERS...]): NAME built from SOURCE and every
# codec source by one clang++ command (libFuzzer, ASan, UBSan); its path in
# the variable NAME.  AWC_FUZZ_THRESHOLDS lowers the sizes from which the
# codec's loops go to all threads (LevelMesh.h), so that the small fuzz
# meshes run the parallel paths a million-vertex file takes.
function(awc_add_fuzzer name source)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/${name}")
  set(extra)
  foreach(h IN LISTS ARGN)
    list(APPEND extra "${CMAKE_CURRENT_SOURCE_DIR}/${h}")
  endforeach()
  add_custom_command(
    OUTPUT "${out}"
    COMMAND "${AWC_CLANGXX}" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -fopenmp -DAWC_FUZZ_THRESHOLDS
            -I "${PROJECT_SOURCE_DIR}/codec/include" -I "${PROJECT_SOURCE_DIR}/codec/src"
            -I "${PROJECT_SOURCE_DIR}/testing/codec" -I "${awc_eigen_include}" ${awc_codec_sources}
            "${CMAKE_CURRENT_SOURCE_DIR}/${source}" -lzstd -o "${out}"
    DEPENDS ${awc_codec_sources} ${awc_codec_headers} "${CMAKE_CURRENT_SOURCE_DIR}/${source}" ${extra}
    COMMENT "Building ${name} with clang (libFuzzer, ASan, UBSan)"
    VERBATIM)
  add_custom_target(${name} ALL DEPENDS "${out}")
  set(${name} "${out}" PARENT_SCOPE)
endfunction()

awc_add_fuzzer(awc_decoder_fuzzer DecoderFuzzer.cpp)

add_test(NAME fuzz.decoder_short
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh" "${awc_decoder_fuzzer}" $<TARGET_FILE:awc_fuzz_seeds> 30)
set_tests_properties(fuzz.decoder_short PROPERTIES TIMEOUT 180 LABELS "fuzz")

# libFuzzer target on the encoder's mesh input (EncoderInput.h expands the
# fuzz bytes into a series), built the same way.  Seeds: a few valid series
# in that byte encoding (awc_fuzz_seeds --encoder).
awc_add_fuzzer(awc_encoder_fuzzer EncoderFuzzer.cpp EncoderInput.h EncoderSpec.h EncoderArrays.h EncoderSegments.h
               EncoderChecks.h ../codec/ArrayFixtures.h)
target_include_directories(awc_fuzz_seeds PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")

add_test(NAME fuzz.encoder_short
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh" --seed-arg --encoder
          "${awc_encoder_fuzzer}" $<TARGET_FILE:awc_fuzz_seeds> 30)
set_tests_properties(fuzz.encoder_short PROPERTIES TIMEOUT 180 LABELS "fuzz"
  ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
# The inputs the encoder fuzzer found (corpus/encoder/README.md), each once:
# a regression test for the bugs they showed.
add_test(NAME fuzz.encoder_reproducers
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh" --replay "${awc_encoder_fuzzer}"
          "${CMAKE_CURRENT_SOURCE_DIR}/corpus/encoder")
set_tests_properties(fuzz.encoder_reproducers PROPERTIES TIMEOUT 120 LABELS "fuzz"
  ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
