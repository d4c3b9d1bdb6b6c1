// The `awc` command line: shared pieces of its subcommands.
//
// Each subcommand is one function taking the arguments after its name and
// returning the process exit status.  They drive the VTK classes
// (vtkAWCWriter, vtkAWCReader) exactly as ParaView does, so the command line
// writes and reads the same files as the plugin.
#pragma once

#include <string>
#include <vector>

namespace awc_cli {

// Exit statuses.
constexpr int kOk = 0;
constexpr int kFailed = 1;    // the work failed (unreadable input, refused mesh, ...)
constexpr int kUsage = 2;     // bad command line

int encodeCommand(const std::vector<std::string>& args);
int decodeCommand(const std::vector<std::string>& args);
int infoCommand(const std::vector<std::string>& args);

extern const char* const kEncodeHelp;
extern const char* const kDecodeHelp;
extern const char* const kInfoHelp;

// Reads the value of option args[i] (advancing i); false and a message on
// stderr when it is missing or not a number.
bool takeValue(const std::vector<std::string>& args, size_t& i, std::string& out);
bool takeNumber(const std::vector<std::string>& args, size_t& i, double& out);
bool takeInt(const std::vector<std::string>& args, size_t& i, int& out);

// Prints "awc <command>: <message>" and a pointer to --help; returns kUsage.
int usageError(const char* command, const std::string& message);

// Routes VTK's error and warning texts to stderr as "awc: error: ..." (no
// source file and line, no pipeline noise), and counts the errors.
void installOutputWindow();
int vtkErrorCount();

} // namespace awc_cli
