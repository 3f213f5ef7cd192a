#include "vibrheo/rheology/file_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace vibrheo::rheology {

FileLock::FileLock(std::string path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    error_ = "cannot open the lock file " + path_ + ": " + std::strerror(errno);
  } else if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK) {  // another process holds it
      ::close(fd_);
      fd_ = -1;
    } else {  // a file system without locks: go on unlocked, and say so
      unsupported_ = "file locks do not work in " + std::filesystem::path(path_).parent_path().string() + " (" +
                     std::strerror(errno) + "): two processes started at once could write the same output";
    }
  }
}

FileLock::~FileLock() {
  if (fd_ < 0) return;
  // Removed while held: a process that opened the old file finds the work finished once it holds it.
  std::error_code ec;
  std::filesystem::remove(path_, ec);
  ::close(fd_);
}

}  // namespace vibrheo::rheology
