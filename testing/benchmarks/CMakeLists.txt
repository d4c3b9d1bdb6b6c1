# Benchmarks print numbers; they are programs, not tests.  They read the
# shared sequences through VTK, so they need the ParaView side.
if(TARGET awc_testing_vtk)
  add_executable(awc_transform_benchmark TransformBenchmark.cpp)
  target_link_libraries(awc_transform_benchmark PRIVATE AWC::awc awc_internal awc_testing_vtk)
endif()
if(TARGET awc_testing_vtk)
  add_executable(awc_codec_benchmark CodecBenchmark.cpp)
  target_link_libraries(awc_codec_benchmark PRIVATE AWC::awc awc_testing_vtk)
endif()
if(TARGET awc_testing_vtk)
  add_executable(awc_series_benchmark SeriesBenchmark.cpp)
  target_link_libraries(awc_series_benchmark PRIVATE AWC::awc awc_testing_vtk)
endif()

# The cost of the index's value checksums (no VTK needed).
add_executable(awc_integrity_benchmark IntegrityBenchmark.cpp ${PROJECT_SOURCE_DIR}/testing/codec/MeshFixtures.cpp)
target_include_directories(awc_integrity_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/testing/codec)
target_link_libraries(awc_integrity_benchmark PRIVATE AWC::awc awc_internal)

# Decoder start-up on a given file (the million-vertex cloth; no VTK needed).
add_executable(awc_startup_benchmark StartupBenchmark.cpp)
target_link_libraries(awc_startup_benchmark PRIVATE AWC::awc awc_internal)

# Smoke test of the benchmark command itself (a benchmark that no longer
# runs is found here, not when someone needs its numbers): the simulated
# ball, AWC at 1 and 4 bpv, the peers but Draco, no timing asserted;
# check_benchmark.py checks the properties of what it wrote.
find_program(AWC_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH
  DOC "Debian's python3 (numpy, matplotlib) for the benchmark scripts")
if(TARGET awc_series_benchmark AND TARGET awc_simulate AND AWC_SYSTEM_PYTHON)
  set(_out "${CMAKE_CURRENT_BINARY_DIR}/peers-quick")
  add_test(NAME benchmark.peers_quick
    COMMAND sh -c "rm -rf '${_out}' && '${AWC_SYSTEM_PYTHON}' '${CMAKE_CURRENT_SOURCE_DIR}/peers_benchmark.py' '${_out}' --datasets ball --quick --no-reader --build '${CMAKE_BINARY_DIR}' > '${_out}.log' 2>&1 || { tail -20 '${_out}.log'; exit 1; }; '${AWC_SYSTEM_PYTHON}' '${CMAKE_CURRENT_SOURCE_DIR}/check_benchmark.py' '${_out}'")
  set_tests_properties(benchmark.peers_quick PROPERTIES LABELS "benchmark" TIMEOUT 300)
endif()
if(TARGET awc_testing_vtk)
  add_executable(awc_field_benchmark FieldBenchmark.cpp)
  target_link_libraries(awc_field_benchmark PRIVATE AWC::awc awc_testing_vtk)
  target_include_directories(awc_field_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/testing/codec)
endif()

# Smoke test of the fields benchmark (issue 9): the simulated ball at 40
# frames, every float array at rel 1e-3, the peers (SZ3 only where SZ3_DIR is
# set) and AWC; check_fields_benchmark.py checks what it wrote and that
# corrupted copies of it are rejected.  No timing asserted.
if(TARGET awc_field_benchmark AND TARGET awc_simulate AND AWC_SYSTEM_PYTHON)
  set(_out "${CMAKE_CURRENT_BINARY_DIR}/fields-quick")
  add_test(NAME benchmark.fields_quick
    COMMAND sh -c "rm -rf '${_out}' && '${AWC_SYSTEM_PYTHON}' '${CMAKE_CURRENT_SOURCE_DIR}/fields_benchmark.py' '${_out}' --quick --build '${CMAKE_BINARY_DIR}' > '${_out}.log' 2>&1 || { tail -20 '${_out}.log'; exit 1; }; '${AWC_SYSTEM_PYTHON}' '${CMAKE_CURRENT_SOURCE_DIR}/check_fields_benchmark.py' '${_out}' --corruption-test")
  set_tests_properties(benchmark.fields_quick PROPERTIES LABELS "benchmark" TIMEOUT 300)
endif()
