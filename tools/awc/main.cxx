// awc: compress a mesh time series into an .awc file, decode one back into
// a .pvd series, or describe a file.  See kUsage below or `awc --help`.
#include "Cli.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

const char* const kUsageText =
  "usage: awc <command> [arguments] [options]\n"
  "\n"
  "Wavelet compression of time series of a surface mesh (one hierarchy per run\n"
  "of steps with the same points and cells; a changed mesh starts a new one).\n"
  "\n"
  "commands:\n"
  "  encode IN OUT.awc [options]   compress a .pvd series (or one .vtp) into OUT.awc\n"
  "  decode IN.awc OUTDIR [options] write the frames as OUTDIR/<name>.pvd + .vtp files\n"
  "  info IN.awc [options]          counts, times, rates and a per-frame table\n"
  "\n"
  "  awc <command> --help   every option of a command\n"
  "  awc --help             this text\n"
  "\n"
  "exit status: 0 done, 1 failed (the message says why), 2 bad command line\n";

} // namespace

namespace awc_cli {

int usageError(const char* command, const std::string& message) {
  std::fprintf(stderr, "awc %s: %s\n(see awc %s --help)\n", command, message.c_str(), command);
  return kUsage;
}

bool takeValue(const std::vector<std::string>& args, size_t& i, std::string& out) {
  if (i + 1 >= args.size()) {
    std::fprintf(stderr, "awc: option %s needs a value\n", args[i].c_str());
    return false;
  }
  out = args[++i];
  return true;
}

bool takeNumber(const std::vector<std::string>& args, size_t& i, double& out) {
  std::string text;
  if (!takeValue(args, i, text)) {
    return false;
  }
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') {
    std::fprintf(stderr, "awc: option %s: '%s' is not a number\n", args[i - 1].c_str(), text.c_str());
    return false;
  }
  if (!std::isfinite(out)) {
    std::fprintf(stderr, "awc: option %s: '%s' is not a finite number\n", args[i - 1].c_str(), text.c_str());
    return false;
  }
  return true;
}

bool takeInt(const std::vector<std::string>& args, size_t& i, int& out) {
  std::string text;
  if (!takeValue(args, i, text)) {
    return false;
  }
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0') {
    std::fprintf(stderr, "awc: option %s: '%s' is not an integer\n", args[i - 1].c_str(), text.c_str());
    return false;
  }
  // Out of int's range: refused with the value, never wrapped (4294967297
  // used to become 1).
  if (errno == ERANGE || value < INT_MIN || value > INT_MAX) {
    std::fprintf(stderr, "awc: option %s: %s is out of range (at most %d)\n", args[i - 1].c_str(), text.c_str(),
                 INT_MAX);
    return false;
  }
  out = int(value);
  return true;
}

} // namespace awc_cli

int main(int argc, char** argv) {
  using namespace awc_cli;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(kUsageText, stderr);
    return kUsage;
  }
  const std::string command = args.front();
  args.erase(args.begin());
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(kUsageText, stdout);
    return kOk;
  }
  installOutputWindow();
  if (command == "encode") {
    return encodeCommand(args);
  }
  if (command == "decode") {
    return decodeCommand(args);
  }
  if (command == "info") {
    return infoCommand(args);
  }
  std::fprintf(stderr, "awc: unknown command '%s'\n\n%s", command.c_str(), kUsageText);
  return kUsage;
}
