add_executable(awc_codec_tests
  MeshFixtures.cpp
  TriangleMeshTest.cpp
  SecondDifferenceTest.cpp
  ProgressiveHierarchyTest.cpp
  WaveletTransformTest.cpp
  RangeCoderTest.cpp
  CellCoderTest.cpp
  IndexErrorsTest.cpp
  BitplaneCoderTest.cpp
  SequenceCodecTest.cpp
  DecodeAheadTest.cpp
  KeptArrayStatesTest.cpp
  SegmentTest.cpp
  GroupCodingTest.cpp
  QuadraticBFramesTest.cpp
  IntraPredictionTest.cpp
  ReferenceSlabTest.cpp
  FieldCodecTest.cpp
  BadFileTest.cpp
  ForgedFileTest.cpp
  FileHandlingTest.cpp
  WorkPoolTest.cpp
  MeshPiecesTest.cpp
  SpatialBlocksTest.cpp
  BlockedEncodingTest.cpp
  EncoderStateTest.cpp
  ParametricGeometryTest.cpp
  ${PROJECT_SOURCE_DIR}/testing/golden/GoldenFileTest.cpp
)
target_link_libraries(awc_codec_tests PRIVATE AWC::awc awc_internal GTest::gtest GTest::gtest_main)
target_include_directories(awc_codec_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/testing/golden)
target_compile_definitions(awc_codec_tests PRIVATE AWC_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/testing/golden")
if(TARGET awc_testing_vtk)
  # The shared reference sequences are read through VTK; without the ParaView
  # side these tests are not built.
  target_sources(awc_codec_tests PRIVATE SharedDataTest.cpp)
  target_link_libraries(awc_codec_tests PRIVATE awc_testing_vtk)
endif()
gtest_discover_tests(awc_codec_tests TEST_PREFIX "codec." DISCOVERY_TIMEOUT 60)
