# libawc: the VTK-free codec.  No VTK header may be included under codec/.
add_library(awc
  src/TriangleMesh.cpp
  src/LevelMesh.cpp
  src/ProgressiveHierarchy.cpp
  src/HierarchyRecord.cpp
  src/SecondDifference.cpp
  src/PredictionStencil.cpp
  src/LocalFrame.cpp
  src/WaveletTransform.cpp
  src/RangeCoder.cpp
  src/BitplaneCoder.cpp
  src/Crc32.cpp
  src/Metrics.cpp
  src/Zstd.cpp
  src/StaticCodec.cpp
  src/CellCoder.cpp
  src/StaticPart.cpp
  src/ParametricGeometry.cpp
  src/SequenceModel.cpp
  src/FieldCoding.cpp
  src/FieldTransform.cpp
  src/IntegerCoder.cpp
  src/FieldCoder.cpp
  src/BaseMotion.cpp
  src/AwcFile.cpp
  src/Encoder.cpp
  src/Decoder.cpp
)
add_library(AWC::awc ALIAS awc)
target_include_directories(awc
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(awc PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE PkgConfig::ZSTD)
target_compile_options(awc PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# sqrt without the errno branch (nothing reads errno; IEEE results unchanged),
# so the per-vertex frame code of the transform stays branch-free.
target_compile_options(awc PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
