#pragma once
/// \file atomic_write.hpp
/// Loss-free output: a file appears complete under its name or not at all.

#include <sstream>
#include <string>

namespace vibrheo::rheology {

/// Writes `content` to a temporary file next to `path` (PATH.tmp.PID), flushes it to disk and renames it
/// over `path`. Throws std::runtime_error (with the path and the system's reason) on failure, leaving any
/// previous file at `path` untouched. Temporaries of `path` that a dead process left are removed first.
void write_file_atomically(const std::string& path, const std::string& content);
/// The same for text composed in a stream: a stream that failed while it was filled (out of memory: a
/// std::ostringstream then stops growing and says so only in its state) is refused, never written.
void write_file_atomically(const std::string& path, const std::ostringstream& content);

/// Removes PATH.tmp.PID files next to `path` whose process PID is no longer alive (left by a killed run).
void remove_stale_temporaries(const std::string& path);

}  // namespace vibrheo::rheology
