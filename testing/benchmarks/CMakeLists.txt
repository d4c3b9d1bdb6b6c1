# Benchmarks print numbers; they are programs, not tests.  They read the
# shared sequences through VTK, so they need the ParaView side.
if(TARGET awc_testing_vtk)
  add_executable(awc_transform_benchmark TransformBenchmark.cpp)
  target_link_libraries(awc_transform_benchmark PRIVATE AWC::awc awc_testing_vtk)
endif()
if(TARGET awc_testing_vtk)
  add_executable(awc_codec_benchmark CodecBenchmark.cpp)
  target_link_libraries(awc_codec_benchmark PRIVATE AWC::awc awc_testing_vtk)
endif()
if(TARGET awc_testing_vtk)
  add_executable(awc_series_benchmark SeriesBenchmark.cpp)
  target_link_libraries(awc_series_benchmark PRIVATE AWC::awc awc_testing_vtk)
endif()
