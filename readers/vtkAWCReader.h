// vtkAWCReader: reads an .awc file (a compressed time series of one surface
// mesh) one time step at a time, at a chosen budget.
//
// RequestInformation reads the file's header and frame index only (no frame
// is decoded) and publishes TIME_STEPS / TIME_RANGE, so ParaView's time
// controls follow the file.  RequestData snaps UPDATE_TIME_STEP to a step
// (the last one at or before the requested time; the first one before it),
// decodes that step only and stamps DATA_TIME_STEP.  One awc::Decoder is
// kept between calls: it holds the static part (parametric mesh, hierarchy,
// stencils) and the reference chain, so playing forward costs one frame per
// step and a budget change or a jump costs at most one keyframe interval.
//
// Budget (BudgetMode): everything stored (FULL, the default), a number of
// geometry bits per vertex (BitsPerVertex, within BitsPerVertexRange), or
// the least bits whose recorded error meets TargetError (relative RMSE and
// max error as fractions of the first frame's bounding-box diagonal, KG
// error in percent).  Below a P-frame file's reference budget the P-frames
// drift: the output then says AWCDrift = 1, GetDriftStatus() says that the
// budget drifts, and a warning is printed once per file.
//
// Arrays: the point and cell arrays the file holds are listed in
// PointDataArraySelection / CellDataArraySelection (ParaView's
// PointArrayStatus / CellArrayStatus); unselected arrays are never read.
// Each comes back at its stored quality (lossless, or within the error
// bound the writer guaranteed), or with FieldBitsPerValue > 0 at most that
// many bits per value of each lossy point array (the bound is then void).
//
// Output: the original cells (polys), the selected arrays, double points,
// and field data with the step's figures a user plots against time (see
// docs/PARAVIEW.md): AWCBitsPerVertex (read), AWCDiagonal (the bounds'
// unit), AWCRelativeRMSEBound, AWCRelativeMaxErrorBound, AWCKGErrorBound
// (NaN where there is no bound), AWCDrift, and with arrays read
// AWCArrayMaxErrorBound and AWCArrayDrift (one component per array).
// Pieces: the whole mesh goes to piece 0, other pieces are empty (the format
// has a single spatial block so far).
#pragma once

#include "AWCReadersModule.h" // export macro
#include "vtkPolyDataAlgorithm.h"

#include <memory>

class vtkDataArraySelection;

class AWCREADERS_EXPORT vtkAWCReader : public vtkPolyDataAlgorithm {
public:
  static vtkAWCReader* New();
  vtkTypeMacro(vtkAWCReader, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Values of BudgetMode (the codec's awc::Budget::Kind).
  enum BudgetModes { FULL = 0, BITS_PER_VERTEX = 1, RELATIVE_RMSE = 2, KG_ERROR = 3, MAX_ERROR = 4 };

  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);

  // 1 if the file starts with the .awc signature (it may still be damaged;
  // reading it then reports what is wrong).
  int CanReadFile(const char* fileName);

  vtkSetClampMacro(BudgetMode, int, FULL, MAX_ERROR);
  vtkGetMacro(BudgetMode, int);
  vtkSetMacro(BitsPerVertex, double);
  vtkGetMacro(BitsPerVertex, double);
  vtkSetMacro(TargetError, double);
  vtkGetMacro(TargetError, double);

  // From the file, after UpdateInformation(): 0 and the largest stored
  // geometry bits per vertex of any frame rounded up to two significant
  // digits (the BitsPerVertex slider's range; its top reads everything),
  // and the largest reference budget of any frame (decoding at or above it
  // never drifts).
  vtkGetVector2Macro(BitsPerVertexRange, double);
  vtkGetMacro(ReferenceBitsPerVertex, double);
  vtkGetMacro(NumberOfTimeSteps, int);

  // Whether the budget makes P-frames drift, in words (ParaView's read-only
  // Drift property; "" without a readable file): "yes (below B bpv)", "no
  // (drifts below B bpv)", "no (full budget)", "no (I-frames only)", or
  // "per step (AWCDrift)" for an error target, B the reference budget
  // rounded up.  It follows the budget, not a step, so that it is current
  // when ParaView asks (before it updates the data).
  const char* GetDriftStatus();
  // The frame type of the step last read, "I" or "P" ("" before a read).
  const char* GetFrameType();

  // The file's arrays, filled by UpdateInformation(); all enabled by default.
  vtkDataArraySelection* GetPointDataArraySelection();
  vtkDataArraySelection* GetCellDataArraySelection();
  int GetNumberOfPointArrays();
  const char* GetPointArrayName(int index);
  int GetPointArrayStatus(const char* name);
  void SetPointArrayStatus(const char* name, int status);
  int GetNumberOfCellArrays();
  const char* GetCellArrayName(int index);
  int GetCellArrayStatus(const char* name);
  void SetCellArrayStatus(const char* name, int status);

  // Bits per value read of each lossy point array (0: everything stored).
  vtkSetClampMacro(FieldBitsPerValue, double, 0.0, 64.0);
  vtkGetMacro(FieldBitsPerValue, double);

  // Megabytes of decoded reference frames kept between steps (default 64):
  // a step whose references are kept decodes its own stream only, so
  // scrubbing back and forth replays a P-chain or a group once.  Playback's
  // few frames are always kept.
  vtkSetClampMacro(ReferenceMemoryMB, int, 0, 1 << 20);
  vtkGetMacro(ReferenceMemoryMB, int);

protected:
  vtkAWCReader();
  ~vtkAWCReader() override;

  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
                         vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
                  vtkInformationVector* outputVector) override;

  char* FileName = nullptr;
  int BudgetMode = FULL;
  double BitsPerVertex = 4.0;
  double TargetError = 1e-4;
  double FieldBitsPerValue = 0.0;
  int ReferenceMemoryMB = 0;  // the constructor sets awc::Decoder::kDefaultReferenceMemory
  double BitsPerVertexRange[2] = {0.0, 0.0};
  double ReferenceBitsPerVertex = 0.0;
  int NumberOfTimeSteps = 0;

private:
  vtkAWCReader(const vtkAWCReader&) = delete;
  void operator=(const vtkAWCReader&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
};
