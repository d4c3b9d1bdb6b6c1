// vtkAWCWriter: writes a time-varying surface mesh (vtkPolyData) to one .awc
// file with the AWC wavelet codec.
//
// With WriteAllTimeSteps on (the default) the writer asks its input for
// every entry of TIME_STEPS in turn and adds one frame per step, keeping the
// step's own time value; an input without TIME_STEPS, or WriteAllTimeSteps
// off, gives a one-frame file of the current step.  The loop is the
// pipeline's: RequestUpdateExtent sets UPDATE_TIME_STEP and RequestData sets
// CONTINUE_EXECUTING until the last step (vtkWriter only forwards
// REQUEST_DATA, hence the ProcessRequest override).
//
// What is kept (see docs/PARAVIEW.md):
//  - the polys exactly (triangles, quads, polygons); triangle strips become
//    triangles (with a warning); vertex and line cells are left out;
//  - every numeric point and cell data array of the first step, every
//    step: floating-point arrays lossily within a guaranteed error
//    (ArrayErrorMode / ArrayErrorTarget, default |error| <= 1e-3 x the
//    array's range over the steps so far, or per array through ArrayCodings),
//    integer arrays and everything under LosslessArrays bit-exact.  A step
//    whose array is bit-identical to the previous step's costs nothing; an
//    array that first appears after the first step is not written (warning).
// Refused, with an error and no file: non-polydata input, input without
// polygons (lines only, ...), and a point count or connectivity that changes
// between steps (the message names the first such step).
//
// Under MPI (ParaView's writer proxy sets NumberOfPieces to the number of
// ranks and Piece to this rank's), every rank asks its input for its piece,
// the pieces are sent to rank 0 and merged into the one mesh they are
// (awc::mergePieces: seams by global point ids or coincident points, the
// user's order back where global ids say it), and rank 0 writes the one
// file; with spatial blocks each rank encodes its share of the blocks
// (vtkAWCBlocksOnRanks.h).  Every rank then reports the same success or
// error (vtkAWCWriterPieces.cxx).  Created directly under mpirun, the writer is
// serial unless the script sets both on every rank.
//
// The class only moves data between VTK and awc::Encoder; the codec does
// all the compression.
#pragma once

#include "AWCFiltersModule.h" // export macro
#include "vtkWriter.h"

#include <memory>
#include <string>
#include <vector>

class vtkDataArraySelection;
class vtkMultiProcessController;
class vtkPolyData;
namespace awc {
struct DataArray;
struct EncoderOptions;
struct EncoderStats;
struct MeshPiece;
}
namespace awc_vtk {
struct SurfaceCells;
}

class AWCFILTERS_EXPORT vtkAWCWriter : public vtkWriter {
public:
  static vtkAWCWriter* New();
  vtkTypeMacro(vtkAWCWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Values of RateMode (0-4: the codec's awc::RateMode).  AUTOMATIC, the
  // default: a fixed rate if BitsPerVertex is set (> 0), else a per-frame
  // relative RMSE of TargetError, so a script that sets only BitsPerVertex
  // (or only TargetError) gets what it asked for.
  enum RateModes {
    FIXED_BITS_PER_VERTEX = 0,
    RELATIVE_RMSE = 1,
    KG_ERROR = 2,
    MAX_ERROR = 3,
    SEQUENCE_RMSE = 4,
    AUTOMATIC = 5
  };
  // Values of ArrayErrorMode (the codec's awc::FieldMode).
  enum ArrayErrorModes { ARRAYS_LOSSLESS = 0, ABSOLUTE_MAX = 1, RELATIVE_MAX = 2, RELATIVE_ARRAY_RMSE = 3,
                         BITS_PER_VALUE = 4 };
  // Values of FrameMode (the codec's awc::FrameMode).
  enum FrameModes { I_FRAMES_ONLY = 0, P_FRAMES = 1 };
  // Values of ChangingMesh: what a step whose points or cells differ from
  // the previous step's does.
  enum ChangingMeshModes { NEW_SEGMENT = 0, REFUSE_CHANGING_MESH = 1 };

  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);

  // Every input time step (default) or only the current one.
  vtkSetMacro(WriteAllTimeSteps, bool);
  vtkGetMacro(WriteAllTimeSteps, bool);
  vtkBooleanMacro(WriteAllTimeSteps, bool);

  // How each frame's size is chosen: a fixed number of geometry bits per
  // vertex (BitsPerVertex; 0 there means 4) or the least bits meeting
  // TargetError in one of the error metrics (relative RMSE and max error:
  // fractions of the first frame's bounding-box diagonal; KG error:
  // percent), or AUTOMATIC (above; BitsPerVertex defaults to 0, unset).
  vtkSetClampMacro(RateMode, int, FIXED_BITS_PER_VERTEX, AUTOMATIC);
  vtkGetMacro(RateMode, int);
  vtkSetMacro(BitsPerVertex, double);
  vtkGetMacro(BitsPerVertex, double);
  vtkSetMacro(TargetError, double);
  vtkGetMacro(TargetError, double);

  // I-frames only, or P-frames with an I-frame every KeyframeInterval frames.
  vtkSetClampMacro(FrameMode, int, I_FRAMES_ONLY, P_FRAMES);
  vtkGetMacro(FrameMode, int);
  vtkSetMacro(KeyframeInterval, int);
  vtkGetMacro(KeyframeInterval, int);

  // A step whose point count or cells differ from the previous step's
  // starts a new segment (default: its own static part and hierarchy, an
  // I-frame; readers cross segments transparently), or fails the write
  // (REFUSE_CHANGING_MESH, the behaviour before format 5).
  vtkSetClampMacro(ChangingMesh, int, NEW_SEGMENT, REFUSE_CHANGING_MESH);
  vtkGetMacro(ChangingMesh, int);
  // Steps (0-based indices into the written steps) that start a new
  // segment even though the mesh is the same: e.g. where the shape has
  // moved far from the first step's, which every later step is coded on.
  void AddSegmentStep(int step);
  void RemoveAllSegmentSteps();

  // Budget at which a P-frame's reference is reconstructed; readers at or
  // above it decode without drift.  0: the full stored frame.
  vtkSetMacro(ReferenceBitsPerVertex, double);
  vtkGetMacro(ReferenceBitsPerVertex, double);

  // Anisotropic (default) or isotropic second-difference predictor weights.
  vtkSetMacro(Anisotropic, bool);
  vtkGetMacro(Anisotropic, bool);
  vtkBooleanMacro(Anisotropic, bool);
  // P-frames may predict each hierarchy level to second order (linear
  // extrapolation of the two previous frames) where that measures better
  // (default on).
  vtkSetMacro(SecondOrderPrediction, bool);
  vtkGetMacro(SecondOrderPrediction, bool);
  vtkBooleanMacro(SecondOrderPrediction, bool);
  // Hierarchical groups (format 7): frames between anchors every GroupSize
  // frames are B-frames, predicted from the frames on both sides, so a jump
  // in time decodes a few frames instead of the chain since the keyframe.
  // 0 or 1: the I/P chain; -1 (default): 8 under an error target, the chain
  // at a fixed bit rate.
  vtkSetClampMacro(GroupSize, int, -1, 256);
  vtkGetMacro(GroupSize, int);

  // Quantization of the parametric (first) frame, bits per coordinate.
  vtkSetMacro(ParametricBits, int);
  vtkGetMacro(ParametricBits, int);

  // Detail scales: the area a coefficient moves to this power (format 13;
  // 0.35 by default, 0.5 the square root of earlier formats), in (0, 1].
  vtkSetMacro(DetailScaleExponent, double);
  vtkGetMacro(DetailScaleExponent, double);

  // Spatial blocks (format 8): 1 (default) one stream; K > 1 the mesh cut
  // into K blocks that a parallel reader decodes rank by rank; 0 one block
  // per 2^19 points.  A blocked file holds one mesh (no segments).
  vtkSetClampMacro(SpatialBlocks, int, 0, 256);
  vtkGetMacro(SpatialBlocks, int);

  // Floating-point arrays: the error every value of every step keeps
  // (guaranteed for the max modes: the encoder verifies each stored step).
  // Relative targets are fractions of the array's range so far (the largest
  // max - min of any component over this and the earlier steps).
  vtkSetClampMacro(ArrayErrorMode, int, ARRAYS_LOSSLESS, BITS_PER_VALUE);
  vtkGetMacro(ArrayErrorMode, int);
  vtkSetMacro(ArrayErrorTarget, double);
  vtkGetMacro(ArrayErrorTarget, double);
  // Every array bit-exact, whatever ArrayErrorMode and ArrayCodings say.
  vtkSetMacro(LosslessArrays, bool);
  vtkGetMacro(LosslessArrays, bool);
  vtkBooleanMacro(LosslessArrays, bool);
  // Per-array codings: "NAME=CODING;NAME=CODING", CODING one of lossless,
  // abs-max:E, rel-max:E, rel-rmse:E, bpv:B (e.g.
  // "Velocity=rel-max:1e-3;Contact=lossless").  A name applies to point and
  // cell arrays alike.  An entry that does not parse fails the write.
  vtkSetStringMacro(ArrayCodings);
  vtkGetStringMacro(ArrayCodings);

  // Array selection: with ChooseArraysToWrite off (default) every numeric
  // point and cell array is written; on, only the arrays enabled in these
  // selections (an array they do not list is not written).
  vtkSetMacro(ChooseArraysToWrite, bool);
  vtkGetMacro(ChooseArraysToWrite, bool);
  vtkBooleanMacro(ChooseArraysToWrite, bool);
  vtkDataArraySelection* GetPointDataArraySelection();
  vtkDataArraySelection* GetCellDataArraySelection();

  // Parallel writing: the number of pieces (MPI ranks taking part, 1 =
  // serial) and this rank's piece.  ParaView sets both on its writer proxy;
  // they must match the global controller's ranks.
  vtkSetMacro(NumberOfPieces, int);
  vtkGetMacro(NumberOfPieces, int);
  vtkSetMacro(Piece, int);
  vtkGetMacro(Piece, int);

  // After a successful write: frames and segments written, file size in bytes.
  vtkGetMacro(NumberOfWrittenFrames, int);
  vtkGetMacro(NumberOfWrittenSegments, int);
  vtkGetMacro(WrittenFileBytes, vtkTypeInt64);
  // ... and of those bytes, every segment's static part (its STAT sections),
  // in which the cells with their quad diagonals, the parametric frames and
  // the hierarchy records (what `awc encode` reports).
  vtkGetMacro(WrittenStaticBytes, vtkTypeInt64);
  vtkGetMacro(WrittenCellBytes, vtkTypeInt64);
  vtkGetMacro(WrittenParametricFrameBytes, vtkTypeInt64);
  vtkGetMacro(WrittenHierarchyBytes, vtkTypeInt64);
  // Under MPI with spatial blocks: the blocks the other ranks encoded.
  vtkGetMacro(NumberOfBlocksFromOtherRanks, int);
  // After a failed write: why, in one line naming the file and time step
  // ("" after a successful one).  ParaView shows it as the ErrorMessage
  // information property, so a pvbatch script can stop on it
  // (docs/PARAVIEW.md, "Knowing that a write failed").
  const char* GetErrorMessage() const { return this->ErrorMessage.c_str(); }

protected:
  vtkAWCWriter();
  ~vtkAWCWriter() override;

  vtkTypeBool ProcessRequest(vtkInformation* request, vtkInformationVector** inputVector,
                             vtkInformationVector* outputVector) override;
  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
                         vtkInformationVector* outputVector);
  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
                          vtkInformationVector* outputVector);
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
                  vtkInformationVector* outputVector) override;
  // Unused: RequestData does the writing, one step per call.
  void WriteData() override {}
  // Any data object, so that a wrong type gets this writer's explanation
  // rather than the pipeline's generic type error.
  int FillInputPortInformation(int port, vtkInformation* info) override;

  void ReportWriteError(const std::string& message);
  // RequestData's passes (vtkAWCWriter.cxx).
  awc::EncoderOptions CodecOptions() const;
  std::vector<awc::DataArray> CollectArrays(vtkPolyData* mesh, const awc_vtk::SurfaceCells& surface,
                                            std::vector<std::string>& skipped);
  // positions and arrays are taken (the frame is coded on its own thread).
  void StartSeries(const std::string& where, double time, const awc_vtk::SurfaceCells& surface,
                   std::vector<double>& positions, std::vector<awc::DataArray>& arrays,
                   const std::vector<std::string>& skipped, bool float32Points);
  void ContinueSeries(const std::string& where, double time, const awc_vtk::SurfaceCells& surface,
                      std::vector<double>& positions, std::vector<awc::DataArray>& arrays);
  // One step of the series (either path): the encoder's part.
  void WriteStep(const std::string& where, double time, const awc_vtk::SurfaceCells& surface,
                 std::vector<double>& positions, std::vector<awc::DataArray>& arrays,
                 const std::vector<std::string>& skipped, bool float32Points);
  // The parallel step (vtkAWCWriterPieces.cxx): gather, merge on rank 0,
  // write there, and the same outcome on every rank.
  int RequestDataInParallel(vtkInformation* request, vtkInformationVector** inputVector,
                            vtkMultiProcessController* controller);
  // With spatial blocks, each rank's share of the step (every rank).
  void EncodeBlocksOnRanks(vtkMultiProcessController* controller, bool last, int& failed, std::string& message);
  // A gathered piece as the codec's merge takes it (ghost cells dropped).
  awc::MeshPiece PieceOf(vtkPolyData* mesh, awc_vtk::SurfaceCells& totals, std::vector<std::string>& skipped,
                         bool& float32Points);
  size_t CurrentStep() const;
  size_t StepCount() const;
  double StepTime(vtkDataObject* input, size_t step) const;
  // After a step: continue, or finish the file at the last step.
  void StepDone(vtkInformation* request, size_t step, size_t total);
  void StepFailed(vtkInformation* request, const std::string& message, bool report);
  // The Written* figures of a finished file (zero: none).
  void RecordWritten(const awc::EncoderStats* stats);

  char* FileName = nullptr;
  std::string ErrorMessage;
  bool WriteAllTimeSteps = true;
  // The codec's options; the constructor sets them from awc::EncoderOptions{}
  // so the VTK class and the codec have one set of defaults.
  int RateMode;
  double BitsPerVertex;
  double TargetError;
  int FrameMode;
  int KeyframeInterval;
  double ReferenceBitsPerVertex;
  bool Anisotropic;
  bool SecondOrderPrediction;
  int GroupSize;
  int ParametricBits;
  double DetailScaleExponent;
  int SpatialBlocks;
  bool ChooseArraysToWrite = false;
  int ArrayErrorMode;
  double ArrayErrorTarget;
  bool LosslessArrays = false;
  char* ArrayCodings = nullptr;
  int ChangingMesh = NEW_SEGMENT;
  std::vector<int> SegmentSteps;
  int NumberOfPieces = 1;
  int Piece = 0;
  int NumberOfWrittenFrames = 0;
  int NumberOfWrittenSegments = 0;
  vtkTypeInt64 WrittenFileBytes = 0;
  vtkTypeInt64 WrittenStaticBytes = 0, WrittenCellBytes = 0, WrittenParametricFrameBytes = 0, WrittenHierarchyBytes = 0;
  int NumberOfBlocksFromOtherRanks = 0;

private:
  vtkAWCWriter(const vtkAWCWriter&) = delete;
  void operator=(const vtkAWCWriter&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
};
