// awc encode: a .pvd series (or one .vtp) -> one .awc file, through
// vtkAWCWriter with the same options ParaView's writer proxy has.
#include "Cli.h"
#include "Progress.h"

#include "vtkAWCWriter.h"

#include "awc/Error.h"
#include "awc/FieldCoding.h"

#include "vtkAlgorithm.h"
#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkInformation.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkDataArraySelection.h"
#include "vtkNew.h"
#include "vtkPVDReader.h"
#include "vtkSmartPointer.h"
#include "vtkXMLDataElement.h"
#include "vtkXMLDataParser.h"
#include "vtkXMLPolyDataReader.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace awc_cli {
namespace {

// Every data set a .pvd names must exist before the series is read: the
// PVD reader turns a missing file into an empty step, which the writer
// could only report as "0 points".  Returns "" or the error.
std::string missingSeriesFile(const std::string& pvd) {
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(pvd.c_str());
  if (!parser->Parse()) {
    return pvd + ": not a readable .pvd collection (XML parse error)";
  }
  vtkXMLDataElement* root = parser->GetRootElement();
  vtkXMLDataElement* collection = root ? root->FindNestedElementWithName("Collection") : nullptr;
  if (!collection) {
    return pvd + ": not a .pvd collection (no Collection element)";
  }
  const std::filesystem::path dir = std::filesystem::path(pvd).parent_path();
  int step = 0;
  for (int k = 0; k < collection->GetNumberOfNestedElements(); ++k) {
    vtkXMLDataElement* e = collection->GetNestedElement(k);
    if (std::string(e->GetName()) != "DataSet") {
      continue;
    }
    const char* file = e->GetAttribute("file");
    const char* time = e->GetAttribute("timestep");
    const std::filesystem::path path = file ? std::filesystem::path(file) : std::filesystem::path();
    const std::filesystem::path full = path.is_absolute() ? path : dir / path;
    std::error_code ec;
    if (!file || !std::filesystem::is_regular_file(full, ec)) {
      return pvd + ": data set " + std::to_string(step) + (time ? std::string(" (t = ") + time + ")" : "") +
        ": " + (file ? full.string() + " is missing" : "no file attribute");
    }
    ++step;
  }
  return "";
}

} // namespace

const char* const kEncodeHelp =
  "usage: awc encode IN OUT.awc [options]\n"
  "\n"
  "Compresses the time series IN into OUT.awc.  IN is a .pvd collection of\n"
  ".vtp files (every time step becomes a frame with its time value) or one\n"
  ".vtp file (a one-frame file).  Where the points or cells change from one\n"
  "step to the next, the file starts a new segment (its own static part and\n"
  "an I-frame); polys are kept exactly, triangle strips become triangles,\n"
  "vertex and line cells are left out.  Every numeric point and cell array\n"
  "of the first step is kept: floating-point arrays within a guaranteed error\n"
  "(default rel-max:1e-3, every value within 1e-3 x the array's range over\n"
  "the steps so far), integer arrays bit-exact.\n"
  "\n"
  "rate (one of; default --rmse 1e-4):\n"
  "  --bpv B                fixed geometry bits per vertex per frame\n"
  "  --rmse E               per frame the least bits with RMSE <= E x bounding-box\n"
  "                         diagonal (of the first frame)\n"
  "  --max-error E          ... with max vertex error <= E x diagonal (guaranteed)\n"
  "  --kg E                 ... with KG error <= E percent\n"
  "  --run-rmse E           RMSE over every vertex of every frame <= E x diagonal,\n"
  "                         bits spread over the frames at equal slope\n"
  "\n"
  "frames:\n"
  "  --iframes              I-frames only (every budget decodes without drift)\n"
  "  --keyframe-interval N  P-frames with an I-frame every N frames (default 32)\n"
  "  --group N              B-frames between anchors every N frames, predicted\n"
  "                         from both sides; 0: the I/P chain (default: 8 under\n"
  "                         an error target, 0 at a fixed rate)\n"
  "  --refuse-changing-mesh fail at a step whose points or cells differ from the\n"
  "                         previous step's, instead of starting a new segment\n"
  "  --segment-at S,S,...   also start a new segment at these steps (0-based)\n"
  "  --reference-bpv B      P-frame references at B bits per vertex; readers at or\n"
  "                         above B never drift (default 0: the full stored frame)\n"
  "\n"
  "codec:\n"
  "  --isotropic            isotropic predictor weights (default anisotropic)\n"
  "  --first-order          P-frames predict from the previous frame only, B-frames\n"
  "                         interpolate every level (default: per level second\n"
  "                         order, or one reference alone, where it measures better)\n"
  "  --parametric-bits N    quantization of the first frame, bits per coordinate,\n"
  "                         8..30 (default 0: automatic, 10..20 from the edge lengths)\n"
  "  --scale-exponent E     detail scales: the area a coefficient moves to the\n"
  "                         power E, in (0, 1] (default 0.35; 0.5 before format 13)\n"
  "  --blocks K             K spatial blocks that parallel readers decode\n"
  "                         rank by rank; 0: one per 524,288 points (default 1)\n"
  "\n"
  "array coding (CODING: lossless, abs-max:E, rel-max:E, rel-rmse:E, bpv:B;\n"
  "relative = fraction of the range so far, the largest max - min of any\n"
  "component over this and the earlier steps):\n"
  "  --arrays CODING        every floating-point array (default rel-max:1e-3)\n"
  "  --array NAME=CODING    this array (repeatable; overrides --arrays)\n"
  "  --lossless-arrays      every array bit-exact\n"
  "\n"
  "arrays (default: all):\n"
  "  --point-arrays A,B,... write only these point arrays ('' for none)\n"
  "  --cell-arrays A,B,...  write only these cell arrays ('' for none)\n"
  "\n"
  "  --progress             report frames done on stderr (default: where stderr\n"
  "                         is a terminal)\n"
  "  -q, --quiet            no summary (the file's size, its static part's pieces),\n"
  "                         no progress\n"
  "  -h, --help             this text\n";

namespace {

void enableList(vtkDataArraySelection* selection, const std::string& list) {
  std::stringstream s(list);
  std::string name;
  while (std::getline(s, name, ',')) {
    if (!name.empty()) {
      selection->EnableArray(name.c_str());
    }
  }
}

} // namespace

int encodeCommand(const std::vector<std::string>& args) {
  std::vector<std::string> positional;
  vtkNew<vtkAWCWriter> writer;
  bool quiet = false, rateGiven = false, chooseArrays = false, progressFlag = false;
  std::string pointArrays, cellArrays, arrayCodings;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    double number = 0;
    int integer = 0;
    auto rate = [&](int mode) {
      if (rateGiven) {
        return false;
      }
      rateGiven = true;
      writer->SetRateMode(mode);
      return true;
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kEncodeHelp, stdout);
      return kOk;
    } else if (a == "--bpv" || a == "--rmse" || a == "--max-error" || a == "--kg" || a == "--run-rmse") {
      if (!takeNumber(args, i, number)) {
        return kUsage;
      }
      const int mode = a == "--bpv" ? vtkAWCWriter::FIXED_BITS_PER_VERTEX
        : a == "--rmse"             ? vtkAWCWriter::RELATIVE_RMSE
        : a == "--kg"               ? vtkAWCWriter::KG_ERROR
        : a == "--run-rmse"         ? vtkAWCWriter::SEQUENCE_RMSE
                                    : vtkAWCWriter::MAX_ERROR;
      if (!rate(mode)) {
        return usageError("encode", "give one of --bpv, --rmse, --max-error, --kg");
      }
      if (mode == vtkAWCWriter::FIXED_BITS_PER_VERTEX) {
        writer->SetBitsPerVertex(number);
      } else {
        writer->SetTargetError(number);
      }
    } else if (a == "--iframes") {
      writer->SetFrameMode(vtkAWCWriter::I_FRAMES_ONLY);
    } else if (a == "--keyframe-interval") {
      if (!takeInt(args, i, integer)) {
        return kUsage;
      }
      writer->SetKeyframeInterval(integer);
    } else if (a == "--group") {
      if (!takeInt(args, i, integer)) {
        return kUsage;
      }
      if (integer < 0 || integer > 256) {
        return usageError("encode", "--group needs 0..256, got " + std::to_string(integer));
      }
      writer->SetGroupSize(integer);
    } else if (a == "--refuse-changing-mesh") {
      writer->SetChangingMesh(vtkAWCWriter::REFUSE_CHANGING_MESH);
    } else if (a == "--segment-at") {
      std::string list;
      if (!takeValue(args, i, list)) {
        return kUsage;
      }
      std::stringstream items(list);
      std::string item;
      while (std::getline(items, item, ',')) {
        char* end = nullptr;
        errno = 0;
        const long step = std::strtol(item.c_str(), &end, 10);
        if (item.empty() || *end != '\0' || errno != 0 || step < 1 || step > INT32_MAX) {
          return usageError("encode", "--segment-at needs step indices >= 1 separated by commas, got " + list);
        }
        writer->AddSegmentStep(int(step));
      }
    } else if (a == "--reference-bpv") {
      if (!takeNumber(args, i, number)) {
        return kUsage;
      }
      writer->SetReferenceBitsPerVertex(number);
    } else if (a == "--isotropic") {
      writer->AnisotropicOff();
    } else if (a == "--first-order") {
      writer->SecondOrderPredictionOff();
    } else if (a == "--parametric-bits") {
      if (!takeInt(args, i, integer)) {
        return kUsage;
      }
      writer->SetParametricBits(integer);
    } else if (a == "--scale-exponent") {
      if (!takeNumber(args, i, number)) {
        return kUsage;
      }
      if (!(number > 0 && number <= 1)) {
        return usageError("encode", "--scale-exponent needs a number in (0, 1], got " + args[i]);
      }
      writer->SetDetailScaleExponent(number);
    } else if (a == "--blocks") {
      if (!takeInt(args, i, integer)) {
        return kUsage;
      }
      if (integer < 0 || integer > 256) {
        return usageError("encode", "--blocks needs 0..256, got " + std::to_string(integer));
      }
      writer->SetSpatialBlocks(integer);
    } else if (a == "--arrays" || a == "--array") {
      std::string value;
      if (!takeValue(args, i, value)) {
        return kUsage;
      }
      try {
        if (a == "--arrays") {
          const awc::FieldCoding c = awc::parseFieldCoding(value);
          writer->SetArrayErrorMode(int(c.mode));
          writer->SetArrayErrorTarget(c.target);
        } else {
          const size_t eq = value.find('=');
          if (eq == std::string::npos || eq == 0) {
            return usageError("encode", "--array needs NAME=CODING, got " + value);
          }
          awc::parseFieldCoding(value.substr(eq + 1));
          arrayCodings += (arrayCodings.empty() ? "" : ";") + value;
        }
      } catch (const awc::Error& e) {
        return usageError("encode", e.what());
      }
    } else if (a == "--lossless-arrays") {
      writer->LosslessArraysOn();
    } else if (a == "--point-arrays" || a == "--cell-arrays") {
      if (!takeValue(args, i, a == "--point-arrays" ? pointArrays : cellArrays)) {
        return kUsage;
      }
      chooseArrays = true;
    } else if (a == "-q" || a == "--quiet") {
      quiet = true;
    } else if (a == "--progress") {
      progressFlag = true;
    } else if (!a.empty() && a[0] == '-') {
      return usageError("encode", "unknown option " + a);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) {
    return usageError("encode", "needs IN and OUT.awc");
  }
  const std::string& in = positional[0];
  const std::string& out = positional[1];
  std::error_code ec;
  if (!std::filesystem::is_regular_file(in, ec)) {
    std::fprintf(stderr, "awc: error: %s: no such file\n", in.c_str());
    return kFailed;
  }

  const std::string ext = std::filesystem::path(in).extension().string();
  vtkSmartPointer<vtkAlgorithm> reader;
  if (ext == ".pvd") {
    if (const std::string missing = missingSeriesFile(in); !missing.empty()) {
      std::fprintf(stderr, "awc: error: %s\n", missing.c_str());
      return kFailed;
    }
    auto pvd = vtkSmartPointer<vtkPVDReader>::New();
    pvd->SetFileName(in.c_str());
    reader = pvd;
  } else if (ext == ".vtp") {
    auto vtp = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    vtp->SetFileName(in.c_str());
    reader = vtp;
  } else {
    return usageError("encode", "IN must be a .pvd or .vtp file, got " + in);
  }

  writer->SetArrayCodings(arrayCodings.c_str());
  if (chooseArrays) {
    writer->ChooseArraysToWriteOn();
    enableList(writer->GetPointDataArraySelection(), pointArrays);
    enableList(writer->GetCellDataArraySelection(), cellArrays);
  }
  writer->SetInputConnection(reader->GetOutputPort());
  writer->SetFileName(out.c_str());
  // The writer reports the frames it has coded after each step (the last
  // step's once the file is finished).
  reader->UpdateInformation();
  vtkInformation* outInfo = reader->GetOutputInformation(0);
  const size_t steps = outInfo->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS())
    ? size_t(outInfo->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()))
    : 1;
  Progress progress("awc encode", steps,
                    quiet ? Progress::Mode::Never : progressFlag ? Progress::Mode::Always : Progress::Mode::Auto);
  vtkNew<vtkCallbackCommand> onProgress;
  onProgress->SetClientData(&progress);
  onProgress->SetCallback([](vtkObject* caller, unsigned long, void* client, void*) {
    auto* algorithm = static_cast<vtkAlgorithm*>(caller);
    auto* p = static_cast<Progress*>(client);
    p->update(size_t(std::llround(algorithm->GetProgress() * double(p->total()))));
  });
  writer->AddObserver(vtkCommand::ProgressEvent, onProgress);
  const bool written = writer->Write() && vtkErrorCount() == 0;
  progress.finish();
  if (!written) {
    return kFailed;
  }
  if (!quiet) {
    const int segments = writer->GetNumberOfWrittenSegments();
    std::printf("%s: %d frames%s, %lld bytes\n", out.c_str(), writer->GetNumberOfWrittenFrames(),
                segments > 1 ? (" in " + std::to_string(segments) + " segments").c_str() : "",
                static_cast<long long>(writer->GetWrittenFileBytes()));
    std::printf("  static part %lld bytes: cells %lld, parametric frame %lld, hierarchy %lld\n",
                static_cast<long long>(writer->GetWrittenStaticBytes()),
                static_cast<long long>(writer->GetWrittenCellBytes()),
                static_cast<long long>(writer->GetWrittenParametricFrameBytes()),
                static_cast<long long>(writer->GetWrittenHierarchyBytes()));
  }
  return kOk;
}

} // namespace awc_cli
