// VTK messages for a command line: vtkErrorMacro's text carries the source
// file, line and object address, which mean nothing to a user of `awc`.
#include "Cli.h"

#include "vtkLogger.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"

#include <cstdio>
#include <string>

namespace {

int errors = 0;

// "ERROR: In file.cxx, line 12\nvtkAWCWriter (0x1234): AWC writer: ..." ->
// "AWC writer: ...".  Text without that location (the writer's own one-line
// errors) passes unchanged: its "): " may be part of the message.
std::string stripLocation(const char* text) {
  std::string s = text ? text : "";
  if (s.rfind("ERROR: In ", 0) == 0 || s.rfind("Warning: In ", 0) == 0 || s.rfind("Generic Warning: In ", 0) == 0) {
    const size_t line = s.find('\n');
    s = line == std::string::npos ? std::string() : s.substr(line + 1);
    if (s.rfind("vtk", 0) == 0) {
      const size_t object = s.find("): ");
      const size_t space = s.find(' ');
      if (object != std::string::npos && space != std::string::npos && space < object &&
          s.compare(space, 4, " (0x") == 0) {
        s = s.substr(object + 3);
      }
    }
  }
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) {
    s.pop_back();
  }
  return s;
}

class CliOutputWindow : public vtkOutputWindow {
public:
  static CliOutputWindow* New();
  vtkTypeMacro(CliOutputWindow, vtkOutputWindow);

  void DisplayErrorText(const char* text) override {
    const std::string s = stripLocation(text);
    // The executive's follow-up to an error already reported.
    if (s.find("returned failure for request") != std::string::npos) {
      return;
    }
    ++errors;
    std::fprintf(stderr, "awc: error: %s\n", s.c_str());
  }
  void DisplayWarningText(const char* text) override {
    std::fprintf(stderr, "awc: warning: %s\n", stripLocation(text).c_str());
  }
  void DisplayGenericWarningText(const char* text) override { this->DisplayWarningText(text); }
  void DisplayText(const char* text) override { std::fprintf(stderr, "%s", text ? text : ""); }
};

vtkStandardNewMacro(CliOutputWindow);

} // namespace

namespace awc_cli {

void installOutputWindow() {
  // ParaView's VTK also logs every message to stderr through vtkLogger.
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  CliOutputWindow* window = CliOutputWindow::New();
  vtkOutputWindow::SetInstance(window);
  window->Delete();
}

int vtkErrorCount() {
  return errors;
}

} // namespace awc_cli
