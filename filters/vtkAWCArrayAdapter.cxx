#include "vtkAWCArrayAdapter.h"

#include "vtkDataArray.h"
#include "vtkType.h"

#include "awc/HugePages.h"

#include <cstring>

namespace awc_vtk {

bool codecValueType(int vtkType, awc::ValueType& out) {
  switch (vtkType) {
  case VTK_CHAR:
  case VTK_SIGNED_CHAR: out = awc::ValueType::Int8; return true;
  case VTK_UNSIGNED_CHAR: out = awc::ValueType::UInt8; return true;
  case VTK_SHORT: out = awc::ValueType::Int16; return true;
  case VTK_UNSIGNED_SHORT: out = awc::ValueType::UInt16; return true;
  case VTK_INT: out = awc::ValueType::Int32; return true;
  case VTK_UNSIGNED_INT: out = awc::ValueType::UInt32; return true;
  case VTK_LONG: out = sizeof(long) == 8 ? awc::ValueType::Int64 : awc::ValueType::Int32; return true;
  case VTK_UNSIGNED_LONG:
    out = sizeof(unsigned long) == 8 ? awc::ValueType::UInt64 : awc::ValueType::UInt32;
    return true;
  case VTK_LONG_LONG: out = awc::ValueType::Int64; return true;
  case VTK_UNSIGNED_LONG_LONG: out = awc::ValueType::UInt64; return true;
  case VTK_ID_TYPE: out = sizeof(vtkIdType) == 8 ? awc::ValueType::Int64 : awc::ValueType::Int32; return true;
  case VTK_FLOAT: out = awc::ValueType::Float32; return true;
  case VTK_DOUBLE: out = awc::ValueType::Float64; return true;
  default: return false;
  }
}

namespace {

// The VTK type a codec array is read back as.  Int64 becomes vtkIdType
// because 64-bit integer arrays in VTK data are nearly always ids.
int vtkTypeOf(awc::ValueType type) {
  switch (type) {
  case awc::ValueType::Int8: return VTK_SIGNED_CHAR;
  case awc::ValueType::UInt8: return VTK_UNSIGNED_CHAR;
  case awc::ValueType::Int16: return VTK_SHORT;
  case awc::ValueType::UInt16: return VTK_UNSIGNED_SHORT;
  case awc::ValueType::Int32: return VTK_INT;
  case awc::ValueType::UInt32: return VTK_UNSIGNED_INT;
  case awc::ValueType::Int64: return sizeof(vtkIdType) == 8 ? VTK_ID_TYPE : VTK_LONG_LONG;
  case awc::ValueType::UInt64: return VTK_UNSIGNED_LONG_LONG;
  case awc::ValueType::Float32: return VTK_FLOAT;
  case awc::ValueType::Float64: return VTK_DOUBLE;
  }
  return VTK_DOUBLE;
}

} // namespace

bool toCodecArray(vtkAbstractArray* abstract, awc::Association association,
                  const std::vector<int64_t>& tupleIds, awc::DataArray& out) {
  vtkDataArray* array = vtkDataArray::SafeDownCast(abstract);
  awc::ValueType type;
  if (!array || !array->GetName() || !*array->GetName() ||
      !codecValueType(array->GetDataType(), type)) {
    return false;
  }
  // SOA and implicit arrays have no contiguous buffer: copy them into an
  // array-of-structs of the same type first.
  vtkSmartPointer<vtkDataArray> contiguous = array;
  if (!array->HasStandardMemoryLayout()) {
    contiguous = vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(array->GetDataType()));
    contiguous->DeepCopy(array);
  }

  const int components = array->GetNumberOfComponents();
  const size_t tupleBytes = size_t(components) * size_t(array->GetDataTypeSize());
  const auto* source = static_cast<const uint8_t*>(contiguous->GetVoidPointer(0));

  out.name = array->GetName();
  out.association = association;
  out.type = type;
  out.components = components;
  if (tupleIds.empty()) {
    out.tuples = array->GetNumberOfTuples();
    out.bytes.assign(source, source + size_t(out.tuples) * tupleBytes);
  } else {
    out.tuples = int64_t(tupleIds.size());
    out.bytes.resize(tupleIds.size() * tupleBytes);
    for (size_t i = 0; i < tupleIds.size(); ++i) {
      std::memcpy(out.bytes.data() + i * tupleBytes, source + size_t(tupleIds[i]) * tupleBytes, tupleBytes);
    }
  }
  return true;
}

void sizeLarge(vtkDataArray* array, int64_t tuples) {
  array->SetNumberOfTuples(vtkIdType(tuples));
  if (tuples > 0) {
    awc::adviseHugePages(array->GetVoidPointer(0), size_t(tuples) * size_t(array->GetNumberOfComponents()) *
                                                     size_t(array->GetDataTypeSize()));
  }
}

vtkSmartPointer<vtkDataArray> makeVTKArray(const awc::DataArray& described) {
  auto array = vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(vtkTypeOf(described.type)));
  array->SetName(described.name.c_str());
  array->SetNumberOfComponents(described.components);
  sizeLarge(array, described.tuples);
  return array;
}

vtkSmartPointer<vtkDataArray> toVTKArray(const awc::DataArray& in) {
  vtkSmartPointer<vtkDataArray> array = makeVTKArray(in);
  if (!in.bytes.empty()) {
    std::memcpy(array->GetVoidPointer(0), in.bytes.data(), in.bytes.size());
  }
  return array;
}

} // namespace awc_vtk
