# libawc: the VTK-free codec.  No VTK header may be included under codec/.
# Sources by stage, in the order data flows through them (README, "Code map"):
#   mesh/       the user's cells as a triangle mesh, the progressive hierarchy
#   transform/  predictor stencils, local frames, the wavelet transform, fields
#   entropy/    range coder, bit planes, cells, integers, zstd
#   sequence/   rate control, reference chain, encoder and decoder
#   blocks/     spatial blocks (format 8): the cut, BLKS, the blocked encoder and decoder
#   parallel/   the decoder's threads (no spinning, caller takes part)
#   container/  sections, CRCs, the static part, the frame index
add_library(awc
  src/mesh/TriangleMesh.cpp
  src/mesh/LevelMesh.cpp
  src/mesh/LevelRings.cpp
  src/mesh/ProgressiveHierarchy.cpp
  src/mesh/HierarchyRecord.cpp
  src/mesh/HierarchyRecordCoder.cpp
  src/mesh/MeshPieces.cpp
  src/mesh/MeshPieceBytes.cpp
  src/transform/SecondDifference.cpp
  src/transform/PredictionStencil.cpp
  src/transform/LocalFrame.cpp
  src/transform/WaveletTransform.cpp
  src/transform/ParametricGeometry.cpp
  src/transform/BaseMotion.cpp
  src/transform/FieldTransform.cpp
  src/entropy/RangeCoder.cpp
  src/entropy/BitplaneCoder.cpp
  src/entropy/CellCoder.cpp
  src/entropy/RecentVertexCells.cpp
  src/entropy/IntegerCoder.cpp
  src/entropy/StaticCodec.cpp
  src/entropy/Zstd.cpp
  src/sequence/Metrics.cpp
  src/sequence/SequenceModel.cpp
  src/sequence/RateControl.cpp
  src/sequence/ReferenceStore.cpp
  src/sequence/ReferenceSlab.cpp
  src/sequence/PredictionStructure.cpp
  src/sequence/FieldCoding.cpp
  src/sequence/FieldCoder.cpp
  src/sequence/FieldEncoder.cpp
  src/sequence/EncoderChecks.cpp
  src/sequence/InheritedFrame.cpp
  src/sequence/Encoder.cpp
  src/sequence/EncoderPredictors.cpp
  src/sequence/EncoderSegment.cpp
  src/sequence/EncoderTargets.cpp
  src/sequence/DecoderSegment.cpp
  src/sequence/Decoder.cpp
  src/sequence/DecoderReferences.cpp
  src/sequence/DecoderAhead.cpp
  src/blocks/SpatialPartition.cpp
  src/blocks/BlockTable.cpp
  src/blocks/BlockedEncoder.cpp
  src/blocks/BlockedFileEncoder.cpp
  src/blocks/BlockStreamEncoder.cpp
  src/blocks/BlockMessages.cpp
  src/blocks/BlockedDecoder.cpp
  src/blocks/GhostRings.cpp
  src/memory/HugePages.cpp
  src/parallel/WorkPool.cpp
  src/container/Error.cpp
  src/container/Crc32.cpp
  src/container/StaticPart.cpp
  src/container/FileSystem.cpp
  src/container/SequenceHeader.cpp
  src/container/SequenceIndex.cpp
  src/container/IndexErrors.cpp
  src/container/AwcFile.cpp
  src/container/ArrayBytes.cpp
)
add_library(AWC::awc ALIAS awc)
# The codec's internal headers, for its own unit tests and benchmarks only:
# include/awc/ is the public API, src/ is not.
add_library(awc_internal INTERFACE)
target_include_directories(awc_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(awc_internal INTERFACE awc)
target_include_directories(awc
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(awc PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE PkgConfig::ZSTD)
target_compile_options(awc PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# sqrt without the errno branch (nothing reads errno; IEEE results unchanged),
# so the per-vertex frame code of the transform stays branch-free.
target_compile_options(awc PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
# No fused multiply-add contraction: the decoded values (and the checksums
# the index holds of them, and the golden files' checksums) must be the same
# bits on every IEEE platform, not only on x86-64 without FMA.
target_compile_options(awc PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
# The codec is position-independent code linked into the ParaView plugin,
# where by default every call between its own global functions may be
# interposed by another library: it goes through the PLT and is not
# inlined.  Nothing interposes them, so let calls bind directly (the same
# arithmetic, the same bits; the plugin's first step of a million-vertex
# file 3.7-3.8 s instead of 3.9-4.1, docs/BENCHMARKS.md).
target_compile_options(awc PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-semantic-interposition>)
