add_executable(awc_codec_tests
  MeshFixtures.cpp
  TriangleMeshTest.cpp
  SecondDifferenceTest.cpp
  ProgressiveHierarchyTest.cpp
  WaveletTransformTest.cpp
)
target_link_libraries(awc_codec_tests PRIVATE AWC::awc GTest::gtest GTest::gtest_main)
target_include_directories(awc_codec_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(awc_codec_tests PRIVATE AWC_SHARED_DATA_DEFAULT="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(awc_codec_tests TEST_PREFIX "codec." DISCOVERY_TIMEOUT 60)
