# The golden-file generator: run by hand for a deliberate format change
# (see MakeGoldenFiles.cpp); the test that decodes the committed files is
# part of awc_codec_tests (GoldenFileTest.cpp).
add_executable(awc_make_golden MakeGoldenFiles.cpp ${PROJECT_SOURCE_DIR}/testing/codec/MeshFixtures.cpp)
target_include_directories(awc_make_golden PRIVATE ${PROJECT_SOURCE_DIR}/testing/codec)
target_link_libraries(awc_make_golden PRIVATE AWC::awc)
