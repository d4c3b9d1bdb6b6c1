// The paths the container reads and writes: only regular files are read (a
// FIFO would block open()), writes follow symlinks to their target, and the
// temporaries of killed writers are found by their process id.
#pragma once

#include <string>
#include <sys/stat.h>

namespace awc {

// "a directory", "a FIFO", ...: what a non-regular path is, for messages.
const char* kindOf(mode_t m);
// Throws awc::Error naming the path unless it is a regular file.
void requireRegularFile(const std::string& path);
// Where a write to `path` goes: through symlinks to their target.
std::string resolveTarget(const std::string& path);
// Removes "TARGET.tmp.PID" files beside target whose process is gone.
void removeStaleTemporaries(const std::string& target);

} // namespace awc
