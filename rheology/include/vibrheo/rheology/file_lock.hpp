#pragma once
/// \file file_lock.hpp
/// An exclusive, non-blocking flock on a lock file, so that two processes never write the same output (a
/// sweep's run, a `dem run --out`). The kernel drops it when the process dies; the file is removed when the
/// lock is released.

#include <string>

namespace vibrheo::rheology {

class FileLock {
public:
  /// Tries to take the lock on `path` (created if missing); held() says whether it did.
  explicit FileLock(std::string path);
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock();
  /// True when this process holds the lock (or the file system cannot lock: see unsupported()).
  bool held() const { return fd_ >= 0; }
  /// Why it is not held, when the reason is not another process holding it ("" otherwise).
  const std::string& error() const { return error_; }
  /// Set when the file system cannot lock: held() is true but nothing is locked.
  const std::string& unsupported() const { return unsupported_; }

private:
  std::string path_;
  int fd_ = -1;
  std::string error_, unsupported_;
};

}  // namespace vibrheo::rheology
