#pragma once
/// \file atomic_write.hpp
/// Loss-free output: a file appears complete under its name or not at all.

#include <string>

namespace vibrheo::rheology {

/// Writes `content` to a temporary file next to `path`, flushes it to disk and
/// renames it over `path`.  Throws std::runtime_error (with the path and the
/// system's reason) on failure, leaving any previous file at `path` untouched.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace vibrheo::rheology
