#include "container/FileSystem.h"

#include "awc/Error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <signal.h>
#include <unistd.h>
#include <vector>

namespace awc {

// "a directory", "a FIFO", ...: what a non-regular path is, for messages.
const char* kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISCHR(m) || S_ISBLK(m)) return "a device";
  return "not a regular file";
}

// Opening a FIFO for reading blocks until someone writes to it, so paths
// are checked before they are opened; only regular files are read.
void requireRegularFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode))
    throw Error(path + ": is " + std::string(kindOf(st.st_mode)) + ", not an AWC file (AWC reads regular files only)");
}

// Where a write to `path` goes: through a symlink to its target, so the
// link stays a link.
std::string resolveTarget(const std::string& path) {
  std::string target = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st;
    if (::lstat(target.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return target;
    std::vector<char> buffer(size_t(st.st_size > 0 ? st.st_size : 4096) + 1);
    const ssize_t n = ::readlink(target.c_str(), buffer.data(), buffer.size() - 1);
    if (n < 0) throw Error(path + ": cannot follow the symbolic link (" + std::strerror(errno) + ")");
    const std::string link(buffer.data(), size_t(n));
    const size_t slash = target.find_last_of('/');
    target = link[0] == '/' || slash == std::string::npos ? link : target.substr(0, slash + 1) + link;
  }
  throw Error(path + ": too many levels of symbolic links");
}

// Temporary files of writers that were killed (their process is gone):
// "NAME.tmp.PID" beside the target, and a blocked write's block streams,
// "NAME.tmp.PID.blockK" (and "NAME.tmp.PID.blockK.tmp.PID" while written).
void removeStaleTemporaries(const std::string& target) {
  const size_t slash = target.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : target.substr(0, slash == 0 ? 1 : slash);
  const std::string prefix = (slash == std::string::npos ? target : target.substr(slash + 1)) + ".tmp.";
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const std::string digits = rest.substr(0, rest.find('.'));
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    if (digits.size() < rest.size() && rest.compare(digits.size(), 6, ".block") != 0) continue;
    const pid_t pid = pid_t(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::remove((dir + "/" + name).c_str());
  }
  ::closedir(d);
}

} // namespace awc
