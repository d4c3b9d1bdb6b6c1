// awc decode: an .awc file -> OUTDIR/<name>.pvd and one .vtp per frame,
// through vtkAWCReader at the chosen budget.
#include "Cli.h"
#include "Progress.h"

#include "vtkAWCReader.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkXMLPolyDataWriter.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include <cerrno>
#include <signal.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace awc_cli {
namespace {

// The staging directory of one decode: removed unless commit() moved its
// files into place.  Into an existing directory the .pvd moves last; a new
// output directory is the staging directory renamed.
struct StagingDirectory {
  fs::path path;            // the stage
  fs::path outDir;          // where its files go
  bool intoExisting;        // outDir existed: move the files, else rename the stage
  bool committed = false;
  ~StagingDirectory() {
    if (!committed) {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  }
  bool commit(const std::string& pvdName) {
    std::error_code ec;
    if (!intoExisting) {
      fs::rename(path, outDir, ec);
      committed = !ec;
      return committed;
    }
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (entry.path().filename() != pvdName) {
        fs::rename(entry.path(), outDir / entry.path().filename(), ec);
        if (ec) {
          return false;
        }
      }
    }
    fs::rename(path / pvdName, outDir / pvdName, ec);
    if (ec) {
      return false;
    }
    fs::remove(path, ec);
    committed = true;
    return true;
  }
};

// Staging directories of decodes that were killed (no such process any
// more): the same name as `stage` with another process id.
void removeStaleStages(const fs::path& stage) {
  const std::string name = stage.filename().string();
  const std::string prefix = name.substr(0, name.rfind('.') + 1);
  std::error_code ec;
  const fs::path dir = stage.parent_path().empty() ? fs::path(".") : stage.parent_path();
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string other = entry.path().filename().string();
    if (other.size() <= prefix.size() || other.compare(0, prefix.size(), prefix) != 0) {
      continue;
    }
    const std::string digits = other.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    if (::kill(pid_t(std::stol(digits)), 0) != 0 && errno == ESRCH) {
      fs::remove_all(entry.path(), ec);
    }
  }
}

} // namespace

const char* const kDecodeHelp =
  "usage: awc decode IN.awc OUTDIR [options]\n"
  "\n"
  "Decodes every frame of IN.awc into OUTDIR/NAME_0000.vtp, ... (zlib-compressed,\n"
  "inline binary) and the collection OUTDIR/NAME.pvd with each frame's time\n"
  "value, which ParaView opens as a time series.  OUTDIR is created if needed;\n"
  "the frames appear there only when all of them are decoded (a failed decode\n"
  "leaves no output).\n"
  "Each .vtp carries the original cells and arrays and the reader's AWC* field\n"
  "arrays (budget used, error bounds, drift).\n"
  "\n"
  "budget (one of; default: everything stored):\n"
  "  --bpv B          read B geometry bits per vertex of each frame\n"
  "  --rmse E         the least stored bits with RMSE <= E x diagonal\n"
  "  --max-error E    ... with max vertex error <= E x diagonal\n"
  "  --kg E           ... with KG error <= E percent\n"
  "\n"
  "  --name NAME      file name stem (default: IN's stem)\n"
  "  --progress       report frames done, and each segment's start-up stages, on\n"
  "                   stderr (default: where stderr is a terminal)\n"
  "  -q, --quiet      no summary line, no progress\n"
  "  -h, --help       this text\n";

int decodeCommand(const std::vector<std::string>& args) {
  std::vector<std::string> positional;
  vtkNew<vtkAWCReader> reader;
  std::string name;
  bool quiet = false, budgetGiven = false, progressFlag = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    double number = 0;
    if (a == "-h" || a == "--help") {
      std::fputs(kDecodeHelp, stdout);
      return kOk;
    } else if (a == "--bpv" || a == "--rmse" || a == "--max-error" || a == "--kg") {
      if (budgetGiven) {
        return usageError("decode", "give one of --bpv, --rmse, --max-error, --kg");
      }
      budgetGiven = true;
      if (!takeNumber(args, i, number)) {
        return kUsage;
      }
      if (a == "--bpv") {
        reader->SetBudgetMode(vtkAWCReader::BITS_PER_VERTEX);
        reader->SetBitsPerVertex(number);
      } else {
        reader->SetBudgetMode(a == "--rmse" ? vtkAWCReader::RELATIVE_RMSE
                                : a == "--kg" ? vtkAWCReader::KG_ERROR
                                              : vtkAWCReader::MAX_ERROR);
        reader->SetTargetError(number);
      }
    } else if (a == "--name") {
      if (!takeValue(args, i, name)) {
        return kUsage;
      }
    } else if (a == "-q" || a == "--quiet") {
      quiet = true;
    } else if (a == "--progress") {
      progressFlag = true;
    } else if (!a.empty() && a[0] == '-') {
      return usageError("decode", "unknown option " + a);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) {
    return usageError("decode", "needs IN.awc and OUTDIR");
  }
  const fs::path in = positional[0], outDir = positional[1];
  if (name.empty()) {
    name = in.stem().string();
  }

  reader->SetFileName(in.string().c_str());
  reader->UpdateInformation();
  if (vtkErrorCount() > 0) {
    return kFailed;
  }
  // Frames go to a staging directory and move into OUTDIR only when every
  // one is written: a decode that fails midway leaves nothing that looks
  // like a result (no .vtp files without their .pvd).
  std::error_code ec;
  const bool outExists = fs::exists(outDir, ec);
  if (outExists && !fs::is_directory(outDir, ec)) {
    std::fprintf(stderr, "awc: error: %s exists and is not a directory\n", outDir.string().c_str());
    return kFailed;
  }
  if (!outExists && !outDir.parent_path().empty()) {
    fs::create_directories(outDir.parent_path(), ec);
  }
  const std::string pid = std::to_string(::getpid());
  const fs::path stage = outExists ? outDir / ("." + name + ".partial." + pid)
                                   : fs::path(outDir.string() + ".partial." + pid);
  removeStaleStages(stage);
  fs::create_directory(stage, ec);
  if (ec) {
    std::fprintf(stderr, "awc: error: cannot create %s: %s\n", stage.string().c_str(), ec.message().c_str());
    return kFailed;
  }
  StagingDirectory staging{stage, outDir, outExists};

  // Time values as the file has them (TIME_STEPS through the pipeline).
  std::vector<double> times;
  {
    vtkInformation* info = reader->GetOutputInformation(0);
    const double* t = info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    times.assign(t, t + info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()));
  }

  std::ostringstream collection;
  collection << std::setprecision(17);
  collection << "<?xml version=\"1.0\"?>\n"
             << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
             << "  <Collection>\n";
  vtkNew<vtkXMLPolyDataWriter> writer;
  // Inline binary: raw appended data is what some VTK builds fail to read back.
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  Progress progress("awc decode", times.size(),
                    quiet ? Progress::Mode::Never : progressFlag ? Progress::Mode::Always : Progress::Mode::Auto);
  // A segment's first step builds its static part first (seconds at a
  // million points): its stages, the only progress text the reader sets.
  struct StageWatch {
    Progress* progress;
    std::string last;
  } watch{&progress, {}};
  vtkNew<vtkCallbackCommand> onProgress;
  onProgress->SetClientData(&watch);
  onProgress->SetCallback([](vtkObject* caller, unsigned long, void* data, void*) {
    auto* w = static_cast<StageWatch*>(data);
    const char* text = static_cast<vtkAlgorithm*>(caller)->GetProgressText();
    if (!text || w->last == text) return;
    w->last = text;
    w->progress->note(text);
  });
  reader->AddObserver(vtkCommand::ProgressEvent, onProgress);
  for (size_t i = 0; i < times.size(); ++i) {
    std::ostringstream file;
    file << name << "_" << std::setw(4) << std::setfill('0') << i << ".vtp";
    writer->SetFileName((stage / file.str()).string().c_str());
    // A copy rather than a pipeline connection: the XML writer must not
    // send time requests of its own to the reader.
    if (!reader->UpdateTimeStep(times[i]) || vtkErrorCount() > 0) {
      return kFailed;
    }
    vtkNew<vtkPolyData> frame;
    frame->ShallowCopy(reader->GetOutput());
    writer->SetInputData(frame);
    if (!writer->Write()) {
      return kFailed;
    }
    collection << "    <DataSet timestep=\"" << times[i] << "\" group=\"\" part=\"0\" file=\"" << file.str()
               << "\"/>\n";
    watch.last.clear();
    progress.update(i + 1);
  }
  progress.finish();
  collection << "  </Collection>\n</VTKFile>\n";

  {
    std::ofstream pvdFile(stage / (name + ".pvd"));
    pvdFile << collection.str();
    if (!pvdFile.flush()) {
      std::fprintf(stderr, "awc: error: cannot write %s\n", (outDir / (name + ".pvd")).string().c_str());
      return kFailed;
    }
  }
  const fs::path pvd = outDir / (name + ".pvd");
  if (!staging.commit(name + ".pvd")) {
    std::fprintf(stderr, "awc: error: cannot move the decoded frames into %s\n", outDir.string().c_str());
    return kFailed;
  }
  if (!quiet) {
    std::printf("%s: %zu frames\n", pvd.string().c_str(), times.size());
  }
  return kOk;
}

} // namespace awc_cli
