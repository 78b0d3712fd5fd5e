#include "core/checkpoint_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tribo {
namespace {

std::runtime_error failure(const std::string& path, const std::string& what) {
  return std::runtime_error("checkpoint " + path + ": " + what + " (" + std::strerror(errno) + ")");
}

}  // namespace

void write_checkpoint(const DemSystem& system, const std::string& path) {
  std::ostringstream text;
  system.save(text);
  write_file_atomically(path, text.str());
}

void write_file_atomically(const std::string& path, const std::string& data, bool keep_previous) {
  const std::string temporary = path + ".partial";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw failure(path, "cannot create " + temporary);
  std::size_t written = 0;
  while (written < data.size()) {
    const ssize_t n = ::write(fd, data.data() + written, data.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      throw failure(path, "cannot write " + temporary);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    throw failure(path, "cannot flush " + temporary);
  }
  ::close(fd);
  // The previous one is kept as a second name of the same file (a hard link), so that `path` names a whole
  // checkpoint at every instant: a rename of it to .previous left a moment with none (scripts/soak found a
  // reader there). Where hard links are refused, the rename does.
  if (keep_previous && ::access(path.c_str(), F_OK) == 0) {
    const std::string previous = path + ".previous";
    ::unlink(previous.c_str());
    if (::link(path.c_str(), previous.c_str()) != 0 && std::rename(path.c_str(), previous.c_str()) != 0)
      throw failure(path, "cannot keep the previous one as " + previous);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) throw failure(path, "cannot rename " + temporary);
  // the rename itself reaches the disk with the directory's fsync
  const std::string::size_type slash = path.rfind('/');
  const std::string directory = slash == std::string::npos ? "." : path.substr(0, slash == 0 ? 1 : slash);
  const int dir = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

void read_checkpoint(DemSystem& system, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("checkpoint " + path + ": cannot be read");
  try {
    system.restore(in);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace tribo
